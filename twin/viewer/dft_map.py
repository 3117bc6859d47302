"""The final DFT map of a workpiece (``dft.png``): one matplotlib axes per patch, one colour bar.

Each surface patch is drawn as its cell grid in its own axes, first cell axis to the right and
second upward, with the patch's mm coordinates on both: work-object x, y or z along an edge
that follows a work-object axis, the length along the edge otherwise, the arc length along a
curved one. All patches share one scale [in/mm] (a side shorter than :data:`MIN_SIDE_IN` is
widened to it), laid out in rows in patch order at the largest scale that fits
:data:`MAP_W_IN` x :data:`MAP_H_IN`; cells not to be painted are light grey. One colour bar on
the right shows :func:`twin.viewer.colormap.dft_colormap` from 0 to 1.5 x target [µm] (heavier
film shows as the top colour: the bar's arrow), with the target band (±10 %) outlined and the
coverage threshold (80 % of the target) marked (docs/architecture.md §9 and §5).

A mesh part has no patches: it is drawn in the views of :func:`twin.viewer.mesh_views.mesh_views`
(front along its painting normal, oblique), each axes its triangles
(:func:`twin.viewer.mesh_part_display.mesh_part_display`, refined towards the cells within
``PICTURE_MAX_VERTICES``) projected to the view and drawn far ones first, each in the colour of
the mean film of its cells; faces not to be painted light grey, the backs of faces dark grey.

Matplotlib draws it on an Agg canvas (a ``Figure`` of its own: no pyplot, no global state),
imported on first use.
"""

import itertools
import os
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.files import write_bytes_atomic
from twin.paint import MeshSurface, SurfacePatch, Workpiece
from twin.paint.score import COVERAGE_FRACTION_OF_TARGET
from twin.viewer.colormap import (
    BACK_FACE_RGB,
    DFT_SCALE_MAX_FRACTION,
    NOT_PAINTED_RGB,
    TARGET_BAND_FRACTION,
    WIDE_BAND_FRACTION,
    dft_colormap,
    dft_colors,
)
from twin.viewer.mesh_part_display import (
    PICTURE_MAX_VERTICES,
    MeshPartDisplay,
    mesh_part_display,
)
from twin.viewer.mesh_views import MeshView, mesh_views
from twin.viewer.png import encode_figure_png

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

DPI = 100
MAP_W_IN = 7.0
MAP_H_IN = 5.0
MIN_SIDE_IN = 0.4
TICK_SPACING_IN = 0.6
LEFT_IN = 0.8
COLUMN_GAP_IN = 0.8
AXES_TITLE_IN = 0.3
XLABEL_IN = 0.55
ROW_GAP_IN = 0.1
TOP_IN = 0.12
HEAD_IN = 0.28
SUBTITLE_IN = 0.25
BOTTOM_IN = 0.1
BAR_PAD_IN = 1.3
BAR_W_IN = 0.3
BAR_RIGHT_IN = 0.9
MIN_BAR_H_IN = 3.0
INK = "#141414"
TITLE_PT, SUBTITLE_PT, LABEL_PT, TICK_PT = 13, 10, 9, 8
BAR_TICK_FRACTIONS = (
    0.0,
    0.5,
    COVERAGE_FRACTION_OF_TARGET,
    1.0 - TARGET_BAND_FRACTION,
    1.0,
    1.0 + TARGET_BAND_FRACTION,
    1.0 + WIDE_BAND_FRACTION,
    DFT_SCALE_MAX_FRACTION,
)
"""Where the colour bar has ticks (fractions of the target)."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PatchAxis:
    """One mm axis of a patch's cell grid.

    Attributes:
        label: the axis label (``"x [mm]"``, ``"arc length [mm]"`` ...).
        start_mm: coordinate at the grid's first edge [mm].
        stop_mm: coordinate at its last edge [mm] (below ``start_mm`` if the axis runs down).

    """

    label: str
    start_mm: float
    stop_mm: float

    @property
    def length_mm(self) -> float:
        """Length of the grid along the axis [mm]."""
        return abs(self.stop_mm - self.start_mm)


def _straight_axis(start_mm: FloatArray, direction: FloatArray, length_mm: float) -> PatchAxis:
    k = int(np.argmax(np.abs(direction)))
    if abs(direction[k]) < 1.0 - 1e-9:
        return PatchAxis("along the edge [mm]", 0.0, length_mm)
    start = float(start_mm[k])
    return PatchAxis(f"{'xyz'[k]} [mm]", start, start + float(np.sign(direction[k])) * length_mm)


def patch_axes(patch: SurfacePatch) -> tuple[PatchAxis, PatchAxis]:
    """The two mm axes of a patch's cell grid (first and second cell axis), see the module.

    Read from the patch's separable cell layout (``SurfacePatch.cell_rows_and_columns``): the
    second axis is straight, its column offsets start half a cell from the patch's edge; the
    first is straight where every row has the same normal.
    """
    rows, columns, normals = patch.cell_rows_and_columns()
    n1, n2 = patch.shape
    step2_mm = 2.0 * float(np.linalg.norm(columns[0]))  # column j sits at (j + 1/2) steps
    along2 = columns[0] / (0.5 * step2_mm)
    step1_mm = patch.cell_area_mm2 / step2_mm
    second = _straight_axis(rows[0], along2, n2 * step2_mm)
    if np.ptp(normals, axis=0).max() > 1e-9:  # the surface turns along the first axis
        return PatchAxis("arc length [mm]", 0.0, n1 * step1_mm), second
    along1 = np.cross(along2, normals[0])
    return _straight_axis(rows[0] - 0.5 * step1_mm * along1, along1, n1 * step1_mm), second


def _rows(sizes_mm: list[tuple[float, float]]) -> tuple[float, list[list[int]]]:
    """Scale [in/mm] and rows (patch numbers in order) with the largest scale that fits the map.

    Every split of the patch sequence into rows is tried (parts have a handful of patches);
    of equal scales the split tried first wins (one row is tried first).
    """
    best: tuple[float, list[list[int]]] = (0.0, [])
    for cuts in itertools.product((False, True), repeat=len(sizes_mm) - 1):
        rows: list[list[int]] = [[0]]
        for k, cut in enumerate(cuts, start=1):
            if cut:
                rows.append([])
            rows[-1].append(k)
        width_mm = max(sum(sizes_mm[k][0] for k in row) for row in rows)
        height_mm = sum(max(sizes_mm[k][1] for k in row) for row in rows)
        scale = min(MAP_W_IN / width_mm, MAP_H_IN / height_mm)
        if scale > best[0] * (1.0 + 1e-9):
            best = (scale, rows)
    return best


Box = tuple[float, float, float, float]
"""(left, top, width, height) [in], from the top left corner of the figure."""


@dataclass(frozen=True)
class _Layout:
    """Where the parts of the figure go: its size and the boxes of the axes [in]."""

    size_in: tuple[float, float]
    patches_in: list[Box]
    bar_in: Box

    def fraction(self, left_in: float, top_in: float) -> tuple[float, float]:
        """A point from the top left [in] in figure fractions (from the bottom left)."""
        width_in, height_in = self.size_in
        return left_in / width_in, 1.0 - top_in / height_in

    def rect(self, box_in: Box) -> list[float]:
        """An axes box as matplotlib's ``[left, bottom, width, height]`` figure fractions."""
        left_in, top_in, w_in, h_in = box_in
        left, bottom = self.fraction(left_in, top_in + h_in)
        return [left, bottom, w_in / self.size_in[0], h_in / self.size_in[1]]


def _layout(grid_axes: list[tuple[PatchAxis, PatchAxis]], has_subtitle: bool) -> _Layout:
    """Patch axes in rows (:func:`_rows`) under the title, the colour bar on their right."""
    scale, rows = _rows([(a.length_mm, b.length_mm) for a, b in grid_axes])
    sizes_in = [
        (max(MIN_SIDE_IN, scale * a.length_mm), max(MIN_SIDE_IN, scale * b.length_mm))
        for a, b in grid_axes
    ]
    maps_top_in = TOP_IN + HEAD_IN + (SUBTITLE_IN if has_subtitle else 0.0) + AXES_TITLE_IN
    patches_in: dict[int, Box] = {}
    top_in, maps_w_in = maps_top_in, 0.0
    for row in rows:
        left_in = LEFT_IN
        for k in row:
            patches_in[k] = (left_in, top_in, *sizes_in[k])
            left_in += sizes_in[k][0] + COLUMN_GAP_IN
        maps_w_in = max(maps_w_in, left_in - COLUMN_GAP_IN - LEFT_IN)
        top_in += max(sizes_in[k][1] for k in row) + XLABEL_IN + ROW_GAP_IN + AXES_TITLE_IN
    maps_h_in = top_in - AXES_TITLE_IN - ROW_GAP_IN - XLABEL_IN - maps_top_in
    bar_in = (LEFT_IN + maps_w_in + BAR_PAD_IN, maps_top_in, BAR_W_IN, max(MIN_BAR_H_IN, maps_h_in))
    width_in = bar_in[0] + BAR_W_IN + BAR_RIGHT_IN
    height_in = maps_top_in + bar_in[3] + XLABEL_IN + BOTTOM_IN
    size_px = np.ceil(np.array([width_in, height_in]) * DPI)  # whole pixels
    return _Layout(
        (float(size_px[0] / DPI), float(size_px[1] / DPI)),
        [patches_in[k] for k in range(len(grid_axes))],
        bar_in,
    )


def _tick_label(value: float) -> str:
    return f"{value:.0f}" if abs(value - round(value)) < 0.05 else f"{value:.1f}"


def _label_axes(axes: "Axes", title: str, grid_axes: tuple[PatchAxis, PatchAxis]) -> None:
    """Title, axis labels and ticks of a map's axes (a narrow side: its two edges only)."""
    from matplotlib.ticker import MaxNLocator

    first, second = grid_axes
    axes.set_title(title, fontsize=LABEL_PT)
    axes.set_xlabel(first.label, fontsize=LABEL_PT)
    axes.set_ylabel(second.label, fontsize=LABEL_PT)
    axes.tick_params(labelsize=TICK_PT)
    width_in, height_in = axes.get_position().size * axes.figure.get_size_inches()
    for axis, axis_mm, size_in in ((axes.xaxis, first, width_in), (axes.yaxis, second, height_in)):
        if size_in >= 2 * TICK_SPACING_IN:
            axis.set_major_locator(MaxNLocator(int(size_in / TICK_SPACING_IN)))
        else:
            edges = (axis_mm.start_mm, axis_mm.stop_mm)
            axis.set_ticks(edges, labels=[_tick_label(e) for e in edges])
    if width_in < 2 * TICK_SPACING_IN:
        axes.tick_params(axis="x", labelrotation=90)


def _draw_patch(
    axes: "Axes",
    patch: SurfacePatch,
    rgb: NDArray[np.uint8],
    grid_axes: tuple[PatchAxis, PatchAxis],
) -> None:
    first, second = grid_axes
    axes.imshow(
        np.swapaxes(rgb.reshape(*patch.shape, 3), 0, 1),
        origin="lower",
        extent=(first.start_mm, first.stop_mm, second.start_mm, second.stop_mm),
        interpolation="nearest",
        aspect="auto",
    )
    title = patch.name if patch.painted else f"{patch.name} (not painted)"
    _label_axes(axes, title, grid_axes)


def _draw_view(
    axes: "Axes",
    view: MeshView,
    display: MeshPartDisplay,
    rgb: NDArray[np.uint8],
    grid_axes: tuple[PatchAxis, PatchAxis],
) -> None:
    """A mesh part's triangles in one view, far ones first; the backs of faces dark grey."""
    from matplotlib.collections import PolyCollection

    corners = display.vertices_mm[display.triangles]
    order = np.argsort(view.depth_mm(corners.mean(axis=1)), kind="stable")
    facing = display.element_normals[display.triangle_element] @ view.toward > 0.0
    colors = np.where(facing[:, None], rgb, np.array(BACK_FACE_RGB, np.uint8))[order]
    axes.add_collection(
        PolyCollection(
            view.project(corners[order]),
            facecolors=colors / 255.0,
            edgecolors="none",
            antialiaseds=False,
        )
    )
    first, second = grid_axes
    axes.set_xlim(first.start_mm, first.stop_mm)
    axes.set_ylim(second.start_mm, second.stop_mm)
    _label_axes(axes, view.title, grid_axes)


def _draw_colour_bar(figure: "Figure", bar_axes: "Axes", target_um: float) -> None:
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    scale = ScalarMappable(Normalize(0.0, DFT_SCALE_MAX_FRACTION * target_um), dft_colormap())
    bar = figure.colorbar(scale, cax=bar_axes, extend="max")
    ticks = [f * target_um for f in BAR_TICK_FRACTIONS]
    bar.set_ticks(ticks, labels=[_tick_label(t) for t in ticks], fontsize=TICK_PT)
    bar.set_label("DFT [µm]", fontsize=LABEL_PT)
    low, high = (1.0 - TARGET_BAND_FRACTION) * target_um, (1.0 + TARGET_BAND_FRACTION) * target_um
    coverage_um = COVERAGE_FRACTION_OF_TARGET * target_um
    bar_axes.axhspan(low, high, fill=False, edgecolor=INK, linewidth=1.6)
    bar_axes.axhline(coverage_um, color=INK, linewidth=1.6, linestyle=(0, (2, 1.5)))
    for value_um, text in (
        (target_um, f"target ±{100 * TARGET_BAND_FRACTION:.0f} %"),
        (coverage_um, f"coverage ≥ {100 * COVERAGE_FRACTION_OF_TARGET:.0f} %"),
    ):
        bar_axes.annotate(
            text,
            xy=(0.0, value_um),
            xycoords=bar_axes.get_yaxis_transform(),
            xytext=(-5, 0),
            textcoords="offset points",
            ha="right",
            va="center",
            fontsize=TICK_PT,
        )


Panel = tuple[tuple[PatchAxis, PatchAxis], Callable[["Axes"], None]]
"""The mm axes of one map axes and the function drawing into it."""


def _patch_panels(workpiece: Workpiece, film_um: FloatArray, target_um: float) -> list[Panel]:
    """One flat map per surface patch of an analytic part."""
    colors = dft_colors(film_um, target_um)
    colors[~workpiece.paint_mask] = NOT_PAINTED_RGB
    panels: list[Panel] = []
    for k, patch in enumerate(workpiece.patches):
        rgb = colors[workpiece.patch_offsets[k] : workpiece.patch_offsets[k + 1]]
        grid_axes = patch_axes(patch)
        panels.append((grid_axes, partial(_draw_patch, patch=patch, rgb=rgb, grid_axes=grid_axes)))
    return panels


def _view_panels(
    workpiece: Workpiece, mesh: MeshSurface, film_um: FloatArray, target_um: float
) -> list[Panel]:
    """The rendered views of a mesh part (:func:`twin.viewer.mesh_views.mesh_views`)."""
    display = mesh_part_display(workpiece, mesh.cell_mm, PICTURE_MAX_VERTICES)
    rgb = dft_colors(display.triangle_values(film_um), target_um)
    rgb[~display.element_painted[display.triangle_element]] = NOT_PAINTED_RGB
    panels: list[Panel] = []
    for view in mesh_views(workpiece):
        (x0, x1), (y0, y1) = view.extents_mm(display.vertices_mm)
        x_label, y_label = view.labels
        grid_axes = (PatchAxis(x_label, x0, x1), PatchAxis(y_label, y0, y1))
        draw = partial(_draw_view, view=view, display=display, rgb=rgb, grid_axes=grid_axes)
        panels.append((grid_axes, draw))
    return panels


def render_dft_figure(
    workpiece: Workpiece, dft_um: ArrayLike, target_um: float, *, subtitle: str | None = None
) -> "Figure":
    """The DFT map as a matplotlib figure (see the module docstring).

    Args:
        workpiece: the part whose cells ``dft_um`` belongs to.
        dft_um: film thickness per cell (N,) [µm].
        target_um: target DFT [µm]; the scale runs to 1.5 x target.
        subtitle: an optional second title line (e.g. score figures).

    Returns:
        The figure (an Agg canvas, ``DPI`` dots per inch, a whole number of pixels each way):
        its axes are the patches' in patch order (a mesh part's: its front and oblique
        views), then the colour bar's.

    Raises:
        InvalidInputError: wrong number of values, non-finite values or a bad target.

    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    film_um = workpiece.cell_values(dft_um)
    dft_colors(0.0, target_um)  # validates the target
    mesh = workpiece.mesh
    panels = (
        _patch_panels(workpiece, film_um, target_um)
        if mesh is None
        else _view_panels(workpiece, mesh, film_um, target_um)
    )
    layout = _layout([grid_axes for grid_axes, _ in panels], subtitle is not None)
    figure = Figure(figsize=layout.size_in, dpi=DPI, facecolor="white")
    FigureCanvasAgg(figure)
    left, top = layout.fraction(LEFT_IN, TOP_IN)
    title = f"{workpiece.name}: dry film thickness, target {target_um:g} µm"
    figure.text(left, top, title, fontsize=TITLE_PT, va="top")
    if subtitle is not None:
        left, top = layout.fraction(LEFT_IN, TOP_IN + HEAD_IN)
        figure.text(left, top, subtitle, fontsize=SUBTITLE_PT, va="top")
    for box_in, (_, draw) in zip(layout.patches_in, panels, strict=True):
        draw(figure.add_axes(layout.rect(box_in)))
    _draw_colour_bar(figure, figure.add_axes(layout.rect(layout.bar_in)), target_um)
    return figure


def write_dft_png(
    path: str | os.PathLike[str],
    workpiece: Workpiece,
    dft_um: ArrayLike,
    target_um: float,
    *,
    subtitle: str | None = None,
) -> Path:
    """Write the final DFT map (:func:`render_dft_figure`) as a PNG, atomically.

    The same arguments give the same bytes.

    Args:
        path: the PNG file to write.
        workpiece: the part whose cells ``dft_um`` belongs to.
        dft_um: film thickness per cell (N,) [µm].
        target_um: target DFT [µm].
        subtitle: an optional second title line (e.g. score figures).

    Raises:
        InvalidInputError: wrong number of values, non-finite values or a bad target.
        OSError: the folder does not exist or is not writable.

    """
    figure = render_dft_figure(workpiece, dft_um, target_um, subtitle=subtitle)
    return write_bytes_atomic(path, encode_figure_png(figure))
