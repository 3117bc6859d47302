"""Unit conversions between file/wire units (mm, deg) and internal units (m, rad).

This is the only place in ``twin`` where lengths and angles change unit.
"""

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

MM_PER_M = 1000.0
MM_PER_INCH = 25.4
LENGTH_UNITS_MM: dict[str, float] = {"mm": 1.0, "m": MM_PER_M, "in": MM_PER_INCH}
"""Millimetres per unit of the length units a file may be in (a mesh's ``--units``)."""


def mm_to_m(value_mm: ArrayLike) -> NDArray[np.float64]:
    """Convert millimetres to metres (array in, float64 array out)."""
    return np.asarray(value_mm, dtype=np.float64) / MM_PER_M


def m_to_mm(value_m: ArrayLike) -> NDArray[np.float64]:
    """Convert metres to millimetres (array in, float64 array out)."""
    return np.asarray(value_m, dtype=np.float64) * MM_PER_M


def length_to_mm(value: ArrayLike, units: str) -> NDArray[np.float64]:
    """Convert lengths in ``units`` (a key of :data:`LENGTH_UNITS_MM`) to millimetres.

    Raises:
        KeyError: unknown units (the callers check the name first).

    """
    return np.asarray(value, dtype=np.float64) * LENGTH_UNITS_MM[units]


def deg_to_rad(value_deg: ArrayLike) -> NDArray[np.float64]:
    """Convert degrees to radians (array in, float64 array out)."""
    return np.deg2rad(np.asarray(value_deg, dtype=np.float64))


def rad_to_deg(value_rad: ArrayLike) -> NDArray[np.float64]:
    """Convert radians to degrees (array in, float64 array out)."""
    return np.rad2deg(np.asarray(value_rad, dtype=np.float64))


_RAD_PER_DEG = np.pi / 180.0
_DEG_PER_RAD = 180.0 / np.pi


def deg_to_rad_floats(values_deg: Iterable[float]) -> list[float]:
    """:func:`deg_to_rad` of a few plain floats, as a list (the per-tick path, no numpy)."""
    return [v * _RAD_PER_DEG for v in values_deg]


def rad_to_deg_floats(values_rad: Iterable[float]) -> list[float]:
    """:func:`rad_to_deg` of a few plain floats, as a list (the per-tick path, no numpy)."""
    return [v * _DEG_PER_RAD for v in values_rad]


UM_PER_MM = 1000.0
MM3_PER_ML = 1000.0
S_PER_MIN = 60.0


def mm_to_um(value_mm: ArrayLike) -> NDArray[np.float64]:
    """Convert millimetres to micrometres (film thickness)."""
    return np.asarray(value_mm, dtype=np.float64) * UM_PER_MM


def um_to_mm(value_um: ArrayLike) -> NDArray[np.float64]:
    """Convert micrometres to millimetres (film thickness)."""
    return np.asarray(value_um, dtype=np.float64) / UM_PER_MM


def ml_min_to_mm3_s(value_ml_min: ArrayLike) -> NDArray[np.float64]:
    """Convert a volume flow in ml/min to mm^3/s."""
    return np.asarray(value_ml_min, dtype=np.float64) * MM3_PER_ML / S_PER_MIN


def mm3_to_ml(value_mm3: ArrayLike) -> NDArray[np.float64]:
    """Convert a volume in mm^3 to ml."""
    return np.asarray(value_mm3, dtype=np.float64) / MM3_PER_ML
