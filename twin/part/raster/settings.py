"""What a generated raster is asked for: pitch, standoff, speed, direction and the extras.

Definitions (docs/raster.md): the passes run along the direction DIR (projected onto each face
group's mean plane) and are stacked ``pitch_mm`` apart across it, along ``normal x DIR``; the
gun sits ``standoff_mm`` from the surface along its normal; ``speed_mm_s`` is the TCP speed
along the passes; a pass runs on ``overrun_mm`` past the part's edge with the gun on; the gun
comes in and leaves ``approach_mm`` along the normal with the gun off.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from twin.exceptions import InvalidInputError

DIRECTION_NAMES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0)}
DIRECTION_CHOICES = "x, y or DX,DY,DZ (a vector in the work-object frame)"
DEFAULT_DIRECTION = "x"
DEFAULT_SPEED_MM_S = 400.0
DEFAULT_APPROACH_MM = 100.0
DEFAULT_BRUSH = 2


def parse_direction(text: str) -> NDArray[np.float64]:
    """The unit pass direction of ``--direction`` text: ``x``, ``y`` or ``DX,DY,DZ``.

    Raises:
        InvalidInputError: not one of those, or a zero or non-finite vector.

    """
    if text.strip() in DIRECTION_NAMES:
        return np.array(DIRECTION_NAMES[text.strip()])
    try:
        vector = np.array([float(part) for part in text.split(",")])
    except ValueError:
        vector = np.zeros(0)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise InvalidInputError(f"--direction {text!r}: expected {DIRECTION_CHOICES}")
    length = float(np.linalg.norm(vector))
    if length < 1e-9:
        raise InvalidInputError(f"--direction {text!r}: the vector must not be zero")
    return vector / length


def _positive(value: float, option: str) -> None:
    if not (math.isfinite(value) and value > 0):
        raise InvalidInputError(f"{option} {value:g}: must be a number > 0")


@dataclass(frozen=True)
class RasterSettings:
    """The raster's parameters (lengths mm, speed mm/s, direction in the work object).

    Attributes:
        pitch_mm: distance between neighbouring passes, across the pass direction.
        standoff_mm: gun-to-surface distance along the surface normal.
        speed_mm_s: TCP speed along the passes.
        direction: unit pass direction in the work-object frame.
        overrun_mm: how far each pass runs on past the part's edge, gun on.
        approach_mm: length of the approach and retract moves along the normal, gun off.
        brush: the brush the script selects.
        groups: the face groups to paint (names like ``+z``; None: every group with paint).
        roll_deg: the gun's turn about its axis from "TCP x along the pass" [deg] (the same
            on every pass; 180: TCP x against the pass direction).

    """

    pitch_mm: float
    standoff_mm: float
    speed_mm_s: float
    direction: tuple[float, float, float]
    overrun_mm: float
    approach_mm: float = DEFAULT_APPROACH_MM
    brush: int = DEFAULT_BRUSH
    groups: tuple[str, ...] | None = None
    roll_deg: float = 0.0

    def __post_init__(self) -> None:
        _positive(self.pitch_mm, "--pitch-mm")
        _positive(self.standoff_mm, "--standoff-mm")
        _positive(self.speed_mm_s, "--speed-mm-s")
        _positive(self.approach_mm, "--approach-mm")
        if not (math.isfinite(self.overrun_mm) and self.overrun_mm >= 0):
            raise InvalidInputError(f"--overrun-mm {self.overrun_mm:g}: must be a number >= 0")
        if not math.isfinite(self.roll_deg):
            raise InvalidInputError(f"--roll-deg {self.roll_deg}: must be a finite number")
        if abs(float(np.linalg.norm(self.direction)) - 1.0) > 1e-9:
            raise InvalidInputError(f"direction {self.direction}: must be a unit vector")
