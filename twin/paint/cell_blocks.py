"""The spatial index of a mesh's cells: compact blocks along a Morton curve.

The cells are sorted along a Morton (Z-order) curve of a grid ``2^FINE_LEVELS`` times finer than
a voxel of about ``BLOCK_CELLS`` cells' area, then cut into blocks of at most ``BLOCK_CELLS``
cells that share one voxel, so a block is compact (docs/architecture.md §9, "meshes"). Each
block has a bounding sphere of its cell centres.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

BLOCK_CELLS = 32
MORTON_BITS = 21
FINE_LEVELS = 3  # the Morton grid is 2^FINE_LEVELS finer than a block's voxel


@dataclass(frozen=True, eq=False)
class BlockIndex:
    """Compact blocks of a mesh's cells with their bounding spheres.

    Attributes:
        cells: cell of each block slot (blocks, B), -1 for a pad.
        centre_mm: block sphere centres (blocks, 3) [mm] (of the cell centres).
        radius_mm: block sphere radii (blocks,) [mm].
        cell_centres_mm: the centre of every cell (N, 3) [mm].

    """

    cells: IntArray
    centre_mm: FloatArray
    radius_mm: FloatArray
    cell_centres_mm: FloatArray


def _spread_bits(values: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """Insert two zero bits after each of the low 21 bits (for 3-D Morton keys)."""
    v = values & np.uint64(0x1FFFFF)
    for shift, mask in (
        (32, 0x1F00000000FFFF),
        (16, 0x1F0000FF0000FF),
        (8, 0x100F00F00F00F00F),
        (4, 0x10C30C30C30C30C3),
        (2, 0x1249249249249249),
    ):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def morton_order(points_mm: FloatArray, step_mm: float) -> tuple[IntArray, NDArray[np.uint64]]:
    """Sort points along a Z-order curve of a grid of ``step_mm``: (order, sorted keys)."""
    cells = np.floor((points_mm - points_mm.min(axis=0)) / step_mm)
    cells = np.minimum(cells, 2**MORTON_BITS - 1).astype(np.uint64)
    key = (
        _spread_bits(cells[:, 0])
        | (_spread_bits(cells[:, 1]) << np.uint64(1))
        | (_spread_bits(cells[:, 2]) << np.uint64(2))
    )
    order = np.argsort(key, kind="stable")
    return order, key[order]


def bounding_spheres(
    centres: FloatArray, members: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray]:
    """Bounding spheres (centre (M, 3), radius (M,)) of padded point sets (M, K, 3)."""
    low = np.where(members[..., None], centres, np.inf).min(axis=1)
    high = np.where(members[..., None], centres, -np.inf).max(axis=1)
    middle = 0.5 * (low + high)
    reach = np.linalg.norm(centres - middle[:, None, :], axis=2)
    return middle, np.where(members, reach, 0.0).max(axis=1)


def cell_blocks(centres_mm: FloatArray, areas_mm2: FloatArray) -> BlockIndex:
    """Blocks of the cells (centres (N, 3) [mm], areas (N,) [mm^2]); voxels by the median area."""
    count = centres_mm.shape[0]
    positive = areas_mm2[areas_mm2 > 0]
    cell_area = float(np.median(positive)) if positive.size else 1.0
    voxel_mm = float(np.sqrt(BLOCK_CELLS * cell_area))
    order, key = morton_order(centres_mm, voxel_mm / 2**FINE_LEVELS)
    voxel = key >> np.uint64(3 * FINE_LEVELS)
    run_start = np.flatnonzero(np.r_[True, voxel[1:] != voxel[:-1]])
    position = np.arange(count) - np.repeat(run_start, np.diff(np.r_[run_start, count]))
    slot = position % BLOCK_CELLS
    block = np.cumsum(slot == 0) - 1
    cells = np.full((int(block[-1]) + 1, BLOCK_CELLS), -1, dtype=np.int64)
    cells[block, slot] = order
    members = cells >= 0
    centre, radius = bounding_spheres(centres_mm[np.where(members, cells, cells[:, :1])], members)
    return BlockIndex(cells, centre, radius, centres_mm)
