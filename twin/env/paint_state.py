"""The environment's paint: a deposition on a coarse grid, in-band area, overspray, DFT map.

In band means ``|DFT - target| <= band * target`` on a cell to be painted; coverage counts
``DFT >= 0.8 * target`` (docs/architecture.md §5). Overspray is the depositable solids that missed
the part (:attr:`twin.paint.VolumeAccount.missed_ml`). The coarse DFT map holds, for every surface
patch, the mean DFT of ``map_shape`` blocks of cells in units of the target (rows along the patch's
first parameter, columns along its second); a mesh part has one map, its cells binned by their
work-object x (rows) and y (columns) over the part's extent.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint import Deposition, Workpiece, load_brush_table
from twin.part import PartDefinition
from twin.units import mm3_to_ml, um_to_mm

FloatArray = NDArray[np.float64]
COVERAGE_FRACTION = 0.8


@dataclass(frozen=True)
class PaintState:
    """The paint on the part after some steps.

    Attributes:
        in_band_mm2: area of painted cells within the band [mm^2].
        covered_mm2: area of painted cells at >= 80 % of the target [mm^2].
        missed_ml: depositable solids that missed the part so far [ml].
        sprayed_ml: liquid paint sprayed so far [ml].
        dft_map: mean DFT per block / target, shape (patches, rows, cols).

    """

    in_band_mm2: float
    covered_mm2: float
    missed_ml: float
    sprayed_ml: float
    dft_map: FloatArray


class PaintTracker:
    """A fresh deposition per episode on ``part`` meshed at ``cell_mm``; evaluated every step."""

    def __init__(
        self,
        part: PartDefinition,
        cell_mm: float,
        target_um: float,
        band_fraction: float,
        map_shape: tuple[int, int],
    ) -> None:
        """Mesh the part and prepare the block reduction of the DFT map.

        Raises:
            InvalidInputError: unknown part, or a patch with fewer cells than map blocks.

        """
        self.workpiece: Workpiece = part.workpiece(cell_mm)
        self.brushes = load_brush_table()
        self.target_mm = float(um_to_mm(target_um))
        self._low_mm = (1.0 - band_fraction) * self.target_mm
        self._high_mm = (1.0 + band_fraction) * self.target_mm
        self._cover_mm = COVERAGE_FRACTION * self.target_mm
        wp = self.workpiece
        self._areas = np.where(wp.paint_mask, wp.areas_mm2, 0.0)
        self.painted_area_mm2 = wp.painted_area_mm2
        self.target_volume_ml = float(mm3_to_ml(self.painted_area_mm2 * self.target_mm))
        rows, cols = map_shape
        self._blocks = []
        self._cell_blocks = None if part.mesh is None else _xy_blocks(wp.centres_mm, map_shape)
        self._patches = wp.patches if part.mesh is None else ()  # a mesh part: one x-y map
        for patch in self._patches:
            n1, n2 = patch.shape
            if n1 < rows or n2 < cols:
                raise InvalidInputError(
                    f"{part.name} patch {patch.name}: {n1} x {n2} cells, fewer than the map's "
                    f"{rows} x {cols} blocks (use a smaller cell_mm or map_shape)"
                )
            r_edges = np.linspace(0, n1, rows + 1).astype(np.int64)
            c_edges = np.linspace(0, n2, cols + 1).astype(np.int64)
            counts = np.diff(r_edges)[:, None] * np.diff(c_edges)[None, :]
            self._blocks.append((r_edges[:-1], c_edges[:-1], counts.astype(np.float64)))
        self.map_shape = (max(len(self._blocks), 1), rows, cols)
        self.deposition = Deposition(wp, self.brushes)

    def reset(self) -> None:
        """Start an unpainted part."""
        self.deposition = Deposition(self.workpiece, self.brushes)

    def add(self, t_s: ArrayLike, pos_mm: ArrayLike, quat: ArrayLike, brush: ArrayLike) -> None:
        """Spray samples (see :meth:`twin.paint.Deposition.add`).

        Raises:
            InvalidInputError: as :meth:`twin.paint.Deposition.add`.

        """
        self.deposition.add(t_s, pos_mm, quat, brush)

    def state(self) -> PaintState:
        """Evaluate what is pending and measure the paint."""
        dft = self.deposition.dft_mm
        volumes = self.deposition.volumes
        in_band = (dft >= self._low_mm) & (dft <= self._high_mm)
        covered = dft >= self._cover_mm
        maps = np.empty(self.map_shape)
        if self._cell_blocks is not None:
            block, counts = self._cell_blocks
            sums = np.bincount(block, weights=dft, minlength=counts.size)
            maps[0] = (sums / np.maximum(counts, 1.0) / self.target_mm).reshape(maps.shape[1:])
        for k, (patch, (r0, c0, counts)) in enumerate(
            zip(self._patches, self._blocks, strict=True)
        ):
            offsets = self.workpiece.patch_offsets
            grid = dft[offsets[k] : offsets[k + 1]].reshape(patch.shape)
            sums = np.add.reduceat(np.add.reduceat(grid, r0, axis=0), c0, axis=1)
            maps[k] = sums / counts / self.target_mm
        return PaintState(
            in_band_mm2=float(self._areas @ in_band),
            covered_mm2=float(self._areas @ covered),
            missed_ml=volumes.missed_ml,
            sprayed_ml=volumes.sprayed_ml,
            dft_map=maps,
        )


def _xy_blocks(
    centres_mm: FloatArray, map_shape: tuple[int, int]
) -> tuple[NDArray[np.int64], FloatArray]:
    """Each cell's block of a mesh part's map (x -> rows, y -> columns) and the blocks' counts."""
    rows, cols = map_shape
    low, high = centres_mm[:, :2].min(axis=0), centres_mm[:, :2].max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    cells = np.floor((centres_mm[:, :2] - low) / span * (rows, cols)).astype(np.int64)
    row = np.clip(cells[:, 0], 0, rows - 1)
    col = np.clip(cells[:, 1], 0, cols - 1)
    block = row * cols + col
    return block, np.bincount(block, minlength=rows * cols).astype(np.float64)
