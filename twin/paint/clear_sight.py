"""Gun-to-cell segments that need no ray: proved free of faces by the elevation of occluders.

A face can block the segment from a gun P to a cell p only where the face lies strictly in front
of the cell's plane (the open half-space the cell's normal points into: the whole segment lies
in it, since a painted cell faces the gun), and a point q of it on the segment is seen from p at
the elevation of P above the plane. For a *planar* block (every cell on one plane with one
normal) the faces with a vertex in front of that plane are its possible occluders, known before
any gun moves (docs/architecture.md §9, "meshes"); the steepest elevation ``phi`` at which any
point of them can be seen from any cell of the block is bounded by their blocks' heights above
the plane over their in-plane distances (less both blocks' radii). A segment is clear when the
gun's elevation from every cell of the block exceeds ``phi``: ``sin(elevation) >= height of P /
(|P - centre| + radius)``. Only the ``MAX_PLANES`` planes with the most blocks are indexed, as
long as their (block, occluder) pairs fit in ``MAX_PAIRS`` together; the cells of the other
blocks always get rays.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from twin.paint.cell_blocks import BlockIndex

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

MAX_PLANES = 32
MAX_PAIRS = 20_000_000  # (block, occluder) pairs over all planes: bounds the set-up
PAIR_CHUNK = 1 << 20
NORMAL_STEP = 1e-9  # normals equal to this are one plane's
OFFSET_STEP_MM = 1e-6
# A vertex counts in front of a plane beyond this height [mm] (far inside the last 0.01 mm of a
# segment, which no ray tests either).
FRONT_TOLERANCE_MM = 1e-6


@dataclass(frozen=True, eq=False)
class _Plane:
    normal: FloatArray
    offset_mm: float
    blocks: IntArray


class ClearSight:
    """Which (node, block) pairs have every gun-to-cell segment free of faces."""

    def __init__(
        self,
        vertices_mm: FloatArray,
        faces: IntArray,
        normals: FloatArray,
        cell_face: IntArray,
        cell_reach_mm: FloatArray,
        index: BlockIndex,
    ) -> None:
        """Find the planar blocks and the steepest elevation of their planes' occluders.

        Args:
            vertices_mm: mesh vertices (V, 3) [mm].
            faces: mesh faces (F, 3).
            normals: cell normals (N, 3).
            cell_face: the face of each cell (N,).
            cell_reach_mm: distance from each cell's centre to its farthest corner (N,) [mm].
            index: the blocks.

        """
        self._index = index
        live = index.cells >= 0
        cell = np.maximum(index.cells, 0)
        # Every point of a block's faces lies within this of the block's centre.
        spread = np.linalg.norm(index.cell_centres_mm[cell] - index.centre_mm[:, None], axis=2)
        reach = np.where(live, spread + cell_reach_mm[cell], 0.0).max(axis=1)
        blocks = index.cells.shape[0]
        self._normal = np.zeros((blocks, 3))
        self._sin_steepest = np.full(blocks, np.inf)  # no block is clear unless shown
        scale = float(np.abs(vertices_mm).max())
        budget = MAX_PAIRS
        for plane in self._planes(index, normals, cell, live):
            height = vertices_mm @ plane.normal - plane.offset_mm
            face_height = height[faces].max(axis=1)
            block_height = np.where(live, face_height[cell_face[cell]], -np.inf).max(axis=1)
            occluders = np.flatnonzero(block_height > FRONT_TOLERANCE_MM + 1e-12 * scale)
            pairs = plane.blocks.size * occluders.size
            if pairs > budget:
                continue
            budget -= pairs
            self._normal[plane.blocks] = plane.normal
            self._sin_steepest[plane.blocks] = self._steepest(
                plane, occluders, block_height[occluders], reach[occluders]
            )

    def _steepest(
        self, plane: _Plane, occluders: IntArray, height: FloatArray, reach: FloatArray
    ) -> FloatArray:
        """The sine of the steepest elevation of an occluder seen from each block of ``plane``."""
        index = self._index
        targets = plane.blocks
        result = np.zeros(targets.size)
        if occluders.size == 0:
            return result
        step = max(1, PAIR_CHUNK // occluders.size)
        for s in range(0, targets.size, step):
            chosen = targets[s : s + step]
            offset = index.centre_mm[occluders][None, :, :] - index.centre_mm[chosen][:, None, :]
            along = offset @ plane.normal
            flat = np.sqrt(np.maximum(np.einsum("toj,toj->to", offset, offset) - along**2, 0.0))
            gap = flat - reach[None, :] - index.radius_mm[chosen][:, None]
            with np.errstate(divide="ignore"):
                sin = height[None, :] / np.hypot(height[None, :], np.maximum(gap, 0.0))
            result[s : s + step] = sin.max(axis=1)
        return result

    @staticmethod
    def _planes(
        index: BlockIndex, normals: FloatArray, cell: IntArray, live: BoolArray
    ) -> list[_Plane]:
        """The planes of the planar blocks, most blocks first."""
        centres = index.cell_centres_mm[cell]
        first = normals[cell[:, 0]]
        offset = np.einsum("bj,bj->b", centres[:, 0], first)
        same_normal = np.all(np.abs(normals[cell] - first[:, None, :]) <= NORMAL_STEP, axis=2)
        heights = np.einsum("bkj,bj->bk", centres, first) - offset[:, None]
        flat = np.abs(heights) <= OFFSET_STEP_MM * (1.0 + np.abs(offset))[:, None]
        planar = np.flatnonzero(
            np.all((same_normal & flat) | ~live, axis=1) & (np.abs(first).sum(axis=1) > 0)
        )
        if planar.size == 0:
            return []
        key = np.column_stack(
            (np.round(first[planar] / NORMAL_STEP), np.round(offset[planar] / OFFSET_STEP_MM))
        ).astype(np.int64)
        _, plane_of, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        plane_of = plane_of.ravel()
        chosen = []
        for k in np.argsort(-counts, kind="stable")[:MAX_PLANES].tolist():
            blocks = planar[plane_of == k]
            chosen.append(_Plane(first[blocks[0]], float(offset[blocks[0]]), blocks))
        return chosen

    def clear(self, pos: FloatArray, node: IntArray, block: IntArray) -> BoolArray:
        """Which (node, block) pairs (Q,) need no ray for any of their cells.

        Args:
            pos: TCP positions (E, 3) [mm].
            node: node of each pair (Q,) (indices into ``pos``).
            block: block of each pair (Q,).

        """
        index = self._index
        offset = pos[node] - index.centre_mm[block]
        height = np.einsum("qj,qj->q", offset, self._normal[block])
        reach = np.sqrt(np.einsum("qj,qj->q", offset, offset)) + index.radius_mm[block]
        return height > self._sin_steepest[block] * reach
