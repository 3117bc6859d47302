"""Raster defaults from a brush: the pitch its stripes overlap evenly at, the overrun it needs.

The generated raster runs every pass along the gun's TCP x axis (docs/raster.md; along TCP y
when the gun is rolled nearer a quarter turn), so the passes lie side by side along TCP y. A
straight pass leaves the stripe ``L(o)`` (the footprint integrated along the pass,
``twin.paint.calibration``); passes ``p`` apart add up to ``sum_k L(o + k p)``, a film of mean
``1 / p`` that ripples more the wider the pitch. The default pitch is the largest one, in whole
:data:`PITCH_ROUNDING_MM`, whose film stays within :data:`RIPPLE_LIMIT` of its mean everywhere
(and at every narrower pitch): 100 mm for brush 2 of the bundled table (a Gaussian of sigma
40 mm). The default overrun carries the whole footprint past the edge: the support's half-extent
along the pass. Both are given at the brush's reference standoff h and scale with the standoff d
as the footprint does (by d / h).
"""

import math

import numpy as np

from twin.exceptions import InvalidInputError
from twin.paint import Brush
from twin.paint.calibration import STRIPE_AXES, line_integral_per_mm
from twin.paint.calibration.stripe_model import Axis

RIPPLE_LIMIT = 0.10
PITCH_ROUNDING_MM = 5.0
_SCAN_STEP_MM = 0.5
_SAMPLES_PER_PITCH = 64
_STRIPE_SAMPLES = 4001


def across_axis(roll_deg: float) -> Axis:
    """The TCP axis across the passes: y, or x when the gun is rolled nearer a quarter turn."""
    return "x" if abs(math.sin(math.radians(roll_deg))) > math.sqrt(0.5) else "y"


def _stripe(brush: Brush, axis: Axis) -> tuple[np.ndarray, np.ndarray]:
    """The stripe ``L`` tabulated across the pass (offsets [mm], values [1/mm]) at h."""
    reach = brush.footprint.semi_axes_mm[STRIPE_AXES.index(axis)]
    offsets = np.linspace(-reach, reach, _STRIPE_SAMPLES)
    return offsets, line_integral_per_mm(brush.footprint, offsets, axis)


def _ripple(stripe: tuple[np.ndarray, np.ndarray], pitch_mm: float) -> float:
    """Largest relative deviation from the mean of passes ``pitch_mm`` apart (at h)."""
    offsets, values = stripe
    reach = float(offsets[-1])
    copies = np.arange(-math.ceil(reach / pitch_mm) - 1, math.ceil(reach / pitch_mm) + 2)
    points = np.arange(_SAMPLES_PER_PITCH) * (pitch_mm / _SAMPLES_PER_PITCH)
    at = points[:, None] + copies[None, :] * pitch_mm
    film = np.interp(at, offsets, values, left=0.0, right=0.0).sum(axis=1)
    return float(np.abs(film * pitch_mm - 1.0).max())


def _check_standoff(standoff_mm: float) -> None:
    if not (math.isfinite(standoff_mm) and standoff_mm > 0):
        raise InvalidInputError(f"standoff {standoff_mm} mm: must be > 0")


def default_pitch_mm(brush: Brush, standoff_mm: float, roll_deg: float = 0.0) -> float:
    """The pitch [mm] at which ``brush``'s passes at ``standoff_mm`` overlap evenly.

    ``roll_deg`` is the raster's gun roll (:class:`~twin.part.raster.RasterSettings`): rolled
    nearer a quarter turn, the passes run along TCP y and lie side by side along TCP x.

    Raises:
        InvalidInputError: ``standoff_mm`` is not positive.

    """
    _check_standoff(standoff_mm)
    axis = across_axis(roll_deg)
    widest = 2.0 * brush.footprint.semi_axes_mm[STRIPE_AXES.index(axis)]
    stripe = _stripe(brush, axis)
    pitch = _SCAN_STEP_MM
    while (
        pitch + _SCAN_STEP_MM <= widest and _ripple(stripe, pitch + _SCAN_STEP_MM) <= RIPPLE_LIMIT
    ):
        pitch += _SCAN_STEP_MM
    pitch *= standoff_mm / brush.standoff_mm
    if pitch >= PITCH_ROUNDING_MM:
        return PITCH_ROUNDING_MM * math.floor(pitch / PITCH_ROUNDING_MM)
    return max(math.floor(pitch), 1.0)


def default_overrun_mm(brush: Brush, standoff_mm: float, roll_deg: float = 0.0) -> float:
    """How far a pass runs on past the part's edge [mm]: the footprint's reach along the pass.

    Raises:
        InvalidInputError: ``standoff_mm`` is not positive.

    """
    _check_standoff(standoff_mm)
    along = 1 - STRIPE_AXES.index(across_axis(roll_deg))
    return brush.footprint.semi_axes_mm[along] * standoff_mm / brush.standoff_mm
