"""Colours of the viewer and the DFT map: film thickness against its target, and brushes.

Both scales are matplotlib colour maps, built on first use (importing this module does not import
matplotlib). The DFT scale (:func:`dft_colormap`) runs from 0 to
:data:`DFT_SCALE_MAX_FRACTION` times the target, heavier film clipped to its top colour. It is
made of matplotlib's sequential maps, one family per acceptance zone of docs/architecture.md §9
and §5 (fractions of the target), so that a zone shows at a glance and the film within it
still shades:

* 0 .. 0.8: below the coverage threshold (``coverage_pct``): ``Blues``, navy when bare;
* 0.8 .. 0.9: covered, thin side of the 80/120 band (``in_band_20_pct``): pale ``Blues``;
* 0.9 .. 1.1: the target band (``in_band_10_pct``): ``Greens``;
* 1.1 .. 1.2: heavy side of the 80/120 band: pale ``YlOrBr``;
* 1.2 .. 1.5: too heavy: ``Reds``.

Brushes (:func:`brush_colors`) take matplotlib's ``tab10`` palette without its grey, which is
kept for the gun off.
"""

from functools import cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint.score import COVERAGE_FRACTION_OF_TARGET

if TYPE_CHECKING:
    from matplotlib.colors import ListedColormap

DFT_SCALE_MAX_FRACTION = 1.5
"""Top of the DFT scale as a fraction of the target; heavier film shows as the top colour."""
TARGET_BAND_FRACTION = 0.10
"""Half width of the target band as a fraction of the target (the band of ``in_band_10_pct``)."""
WIDE_BAND_FRACTION = 0.20
"""Half width of the 80/120 band as a fraction of the target (the band of ``in_band_20_pct``)."""
DFT_SCALE_STEP_FRACTION = 0.005
"""Colour step of the DFT scale as a fraction of the target (every zone edge lies on a step)."""
DFT_ZONES: tuple[tuple[float, float, str, float, float], ...] = (
    (0.0, COVERAGE_FRACTION_OF_TARGET, "Blues", 0.95, 0.55),
    (COVERAGE_FRACTION_OF_TARGET, 1.0 - TARGET_BAND_FRACTION, "Blues", 0.35, 0.25),
    (1.0 - TARGET_BAND_FRACTION, 1.0 + TARGET_BAND_FRACTION, "Greens", 0.45, 0.75),
    (1.0 + TARGET_BAND_FRACTION, 1.0 + WIDE_BAND_FRACTION, "YlOrBr", 0.2, 0.35),
    (1.0 + WIDE_BAND_FRACTION, DFT_SCALE_MAX_FRACTION, "Reds", 0.55, 0.95),
)
"""(from, to [fractions of the target], matplotlib colour map, its value at from, at to)."""

NOT_PAINTED_RGB = (210, 210, 210)
"""Cells that are part of the part but not to be painted (the DFT map and the snapshot)."""
BACK_FACE_RGB = (105, 105, 105)
"""The back (unpainted side) of a mesh part's face where a view of the DFT map shows it."""
BRUSH_OFF_RGB = (150, 150, 150)
"""The gun off (brush 0)."""
_TAB10_GREY = 7


def _target(target_um: float) -> float:
    if not (np.isfinite(target_um) and target_um > 0):
        raise InvalidInputError(f"target_um = {target_um!r}: must be a finite number > 0")
    return float(target_um)


@cache
def dft_colormap() -> "ListedColormap":
    """The DFT colour scale over 0..:data:`DFT_SCALE_MAX_FRACTION` x target (see the module)."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    parts = []
    for start, stop, name, value_start, value_stop in DFT_ZONES:
        steps = round((stop - start) / DFT_SCALE_STEP_FRACTION)
        centres = (np.arange(steps) + 0.5) / steps
        parts.append(colormaps[name](value_start + (value_stop - value_start) * centres))
    return ListedColormap(np.concatenate(parts), name="paint_twin_dft")


@cache
def _brush_palette() -> NDArray[np.uint8]:
    from matplotlib import colormaps

    tab10 = np.asarray(colormaps["tab10"].colors)
    return np.rint(255 * np.delete(tab10, _TAB10_GREY, axis=0)).astype(np.uint8)


def dft_colors(dft_um: ArrayLike, target_um: float) -> NDArray[np.uint8]:
    """RGB (..., 3) uint8 of film thicknesses [um] on the scale of a target [um].

    NaN shows as bare film; negative film as bare, film above the scale as its top colour.

    Raises:
        InvalidInputError: ``target_um`` is not a finite number > 0.

    """
    fraction = np.asarray(dft_um, dtype=np.float64) / _target(target_um)
    scaled = np.clip(np.nan_to_num(fraction, nan=0.0) / DFT_SCALE_MAX_FRACTION, 0.0, 1.0)
    return np.asarray(dft_colormap()(scaled, bytes=True), dtype=np.uint8)[..., :3]


def brush_colors(brush: ArrayLike) -> NDArray[np.uint8]:
    """RGB (..., 3) uint8 per brush number: grey for 0 (off), a palette colour otherwise."""
    b = np.asarray(brush, dtype=np.int64)
    palette = _brush_palette()
    colors = palette[(np.maximum(b, 1) - 1) % len(palette)]
    return np.where((b == 0)[..., None], np.array(BRUSH_OFF_RGB, np.uint8), colors)
