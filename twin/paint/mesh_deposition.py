"""Deposition on mesh cells: candidates from a spatial index, the projection law, occlusion.

The same spray physics as the analytic surfaces (:mod:`twin.paint.projection`) on unstructured
cells (docs/architecture.md §9, "meshes"):

* **Spatial index.** The cells are sorted along a Morton curve of a fine grid and cut into
  blocks of at most ``BLOCK_CELLS`` cells that share one voxel of about ``BLOCK_CELLS`` cells'
  area, so a block is compact; ``GROUP_BLOCKS`` consecutive blocks make a group. Each block and
  group has a bounding sphere of its cell centres.
* **Candidates.** For a block of ``NODE_BLOCK`` nodes at once, the spheres are tested against
  the pyramid that circumscribes the footprint's support ellipse (semi-axes a, b at the
  standoff h): a sphere (gun-frame centre (x, y, z), radius rho) can hold a cell in the spray
  only if ``|x| - z a/h <= rho sqrt(1 + (a/h)^2)``, likewise for y, and ``z >= -rho``; groups
  first, then the blocks of the groups that pass.
* **Film.** The projection law on every cell of every candidate block (padded blocks: a pad has
  a zero normal, so it never faces the gun), ``dt * rate``.
* **Occlusion.** A lit cell keeps its paint only when the segment from the gun to its centre
  meets no face (:mod:`twin.paint.ray_casting`: ``"embree"``, the default, or ``"mujoco"``), or,
  for comparison, when the depth buffer of the analytic parts (:mod:`twin.paint.occlusion`,
  ``"depth_buffer"``) keeps it.
"""

import os
from concurrent.futures import ThreadPoolExecutor
from functools import cache

import numpy as np
from numpy.typing import NDArray

from twin.paint.brushes import Brush
from twin.paint.mesh_surface import MeshSurface
from twin.paint.occlusion import visible_mask
from twin.paint.projection import gun_frame_rate_mm_s
from twin.paint.ray_casting import MujocoRays, RayEngine

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

MESH_OCCLUSION_ENGINES = ("embree", "mujoco", "depth_buffer")
BLOCK_CELLS = 64
GROUP_BLOCKS = 32
NODE_BLOCK = 32
# Candidate blocks evaluated at once (BLOCK_CELLS cells each): temporaries that stay in cache.
PAIR_BLOCKS = 256
THREADS = max(1, min(2, os.cpu_count() or 1))
MORTON_BITS = 21
# The cone test before the law is this much looser than the support, so it never drops a cell
# the law paints (the law itself gives 0 outside the support).
SUPPORT_SLACK = 1.0 + 1e-9
FINE_LEVELS = 3  # the Morton grid is 2^FINE_LEVELS finer than a block's voxel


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


def _spheres(centres: FloatArray, members: NDArray[np.bool_]) -> tuple[FloatArray, FloatArray]:
    """Bounding spheres (centre (M, 3), radius (M,)) of padded point sets (M, K, 3)."""
    low = np.where(members[..., None], centres, np.inf).min(axis=1)
    high = np.where(members[..., None], centres, -np.inf).max(axis=1)
    middle = 0.5 * (low + high)
    reach = np.linalg.norm(centres - middle[:, None, :], axis=2)
    return middle, np.where(members, reach, 0.0).max(axis=1)


@cache
def _pool() -> ThreadPoolExecutor:
    """The threads that evaluate blocks of nodes (numpy and embree release the GIL)."""
    return ThreadPoolExecutor(THREADS, thread_name_prefix="mesh-paint")


def _in_pyramid(local: FloatArray, radius: FloatArray, brush: Brush) -> BoolArray:
    """Whether spheres (gun-frame centres (..., 3), radii (...)) reach the spray's pyramid."""
    a, b = brush.footprint.semi_axes_mm
    h = brush.standoff_mm
    x, y, z = local[..., 0], local[..., 1], local[..., 2]
    return (
        (z >= -radius)
        & (np.abs(x) - z * (a / h) <= radius * np.hypot(1.0, a / h))
        & (np.abs(y) - z * (b / h) <= radius * np.hypot(1.0, b / h))
    )


class MeshDeposition:
    """Deposits spray nodes on the cells of one mesh surface."""

    def __init__(self, surface: MeshSurface, occlusion: str = "embree") -> None:
        """Index the cells; ``occlusion`` is one of ``MESH_OCCLUSION_ENGINES``."""
        self.surface = surface
        self.occlusion = occlusion
        self._rays: RayEngine | None = None
        if occlusion == "embree":
            self._rays = surface.rays
        elif occlusion == "mujoco":
            self._rays = MujocoRays(surface.vertices_mm, surface.faces)
        centres = surface.centres_mm
        count = centres.shape[0]
        areas = surface.areas_mm2
        positive = areas[areas > 0]
        cell_area = float(np.median(positive)) if positive.size else 1.0
        self._cell_mm = float(np.sqrt(2.0 * cell_area))  # a sub-triangle's leg
        voxel_mm = float(np.sqrt(BLOCK_CELLS * cell_area))
        order, key = morton_order(centres, voxel_mm / 2**FINE_LEVELS)
        voxel = key >> np.uint64(3 * FINE_LEVELS)
        run_start = np.flatnonzero(np.r_[True, voxel[1:] != voxel[:-1]])
        position = np.arange(count) - np.repeat(run_start, np.diff(np.r_[run_start, count]))
        slot = position % BLOCK_CELLS
        block = np.cumsum(slot == 0) - 1
        blocks = int(block[-1]) + 1
        cells = np.full((blocks, BLOCK_CELLS), -1, dtype=np.int64)
        cells[block, slot] = order
        members = cells >= 0
        first = cells[:, :1]
        self._cells = cells
        padded_centres = centres[np.where(members, cells, first)]
        normals = np.where(members[..., None], surface.normals[np.maximum(cells, 0)], 0.0)
        self._coords = [np.ascontiguousarray(padded_centres[..., i]) for i in range(3)]
        self._normal_coords = [np.ascontiguousarray(normals[..., i]) for i in range(3)]
        self._block_centre, self._block_radius = _spheres(padded_centres, members)
        groups = -(-blocks // GROUP_BLOCKS)
        padded = np.full(groups * GROUP_BLOCKS, blocks - 1)
        padded[:blocks] = np.arange(blocks)
        grouped = padded.reshape(groups, GROUP_BLOCKS)
        self._group_blocks = grouped
        self._group_live = np.arange(groups * GROUP_BLOCKS).reshape(groups, GROUP_BLOCKS) < blocks
        centre, _ = _spheres(self._block_centre[grouped], self._group_live)
        reach = np.linalg.norm(self._block_centre[grouped] - centre[:, None, :], axis=2)
        reach += self._block_radius[grouped]
        self._group_centre = centre
        self._group_radius = np.where(self._group_live, reach, 0.0).max(axis=1)

    # --------------------------------------------------------------- candidates
    def _candidates(
        self, brush: Brush, pos: FloatArray, rot: FloatArray
    ) -> tuple[IntArray, IntArray]:
        """(node, block) pairs whose block may hold cells in the node's spray, node-major."""
        local = np.matmul(self._group_centre[None, :, :] - pos[:, None, :], rot)
        node, group = np.nonzero(_in_pyramid(local, self._group_radius, brush))
        blocks = self._group_blocks[group]  # (P, GROUP_BLOCKS)
        local = np.matmul(self._block_centre[blocks] - pos[node][:, None, :], rot[node])
        hit = self._group_live[group] & _in_pyramid(local, self._block_radius[blocks], brush)
        pair, member = np.nonzero(hit)
        return node[pair], blocks[pair, member]

    # ---------------------------------------------------------------- deposit
    def deposit(
        self, brush: Brush, pos: FloatArray, rot: FloatArray, dt: FloatArray, film_mm: FloatArray
    ) -> None:
        """Add the film [mm] of nodes (E,) of one brush to ``film_mm`` (N,) in place.

        Blocks of nodes are evaluated in up to ``THREADS`` threads; their films are added in
        node order, so the result does not depend on the threads.

        Args:
            brush: the brush of every node.
            pos: TCP positions (E, 3) [mm] in the work object.
            rot: TCP rotation matrices (E, 3, 3).
            dt: spray duration of each node (E,) [s].
            film_mm: the film per cell of the surface (N,) [mm], updated.

        """
        firsts = range(0, pos.shape[0], NODE_BLOCK)

        def film_of(first: int) -> tuple[IntArray, FloatArray]:
            return self._node_block_film(brush, pos, rot, dt, first)

        safe = self._rays is None or self._rays.thread_safe
        threaded = THREADS > 1 and len(firsts) > 1 and safe
        for cells, sums in (_pool().map if threaded else map)(film_of, firsts):
            film_mm[cells] += sums

    def _node_block_film(
        self, brush: Brush, pos: FloatArray, rot: FloatArray, dt: FloatArray, first: int
    ) -> tuple[IntArray, FloatArray]:
        """The film [mm] nodes ``first..first + NODE_BLOCK`` leave: (distinct cells, sums)."""
        nodes = slice(first, first + NODE_BLOCK)
        node, block = self._candidates(brush, pos[nodes], rot[nodes])
        if node.size == 0:
            return np.zeros(0, np.int64), np.zeros(0)
        node += first
        used, inverse = np.unique(block, return_inverse=True)
        chunks = []
        for s in range(0, node.size, PAIR_BLOCKS):
            pairs = slice(s, s + PAIR_BLOCKS)
            flat, *lit = self._lit_cells(brush, node[pairs], block[pairs], pos, rot)
            target = inverse[pairs][flat // BLOCK_CELLS] * BLOCK_CELLS + flat % BLOCK_CELLS
            chunks.append((target, node[pairs][flat // BLOCK_CELLS], *lit))
        target, lit_node, rate, offsets, x, y, axial, facing = (
            np.concatenate(c) for c in zip(*chunks, strict=True)
        )
        seen = self._visible(brush, pos, lit_node, offsets, x, y, axial, facing)
        sums = np.bincount(
            target[seen], rate[seen] * dt[lit_node[seen]], minlength=used.size * BLOCK_CELLS
        )
        cells = self._cells[used].ravel()
        live = cells >= 0
        return cells[live], sums[live]

    def _lit_cells(
        self, brush: Brush, node: IntArray, block: IntArray, pos: FloatArray, rot: FloatArray
    ) -> tuple[IntArray, ...]:
        """The cells of (node, block) pairs (Q,) that the spray reaches, before occlusion.

        The offsets ``r = c - P`` are taken to the gun frame component by component (Q, B); only
        the cells inside the support's cone that face the gun go on to the projection law.

        Returns:
            For each cell with a film rate > 0: its flat index ``pair * BLOCK_CELLS + slot``,
            the rate [mm/s], the offset r (L, 3) [mm] and the gun-frame x, y, axial and facing
            ``-r . n`` [mm].

        """
        frame = rot[node][:, :, :, None]  # (Q, 3, 3, 1): frame[q, i, j] = R_ij
        r = [self._coords[i][block] - pos[node, i][:, None] for i in range(3)]

        def gun_axis(j: int) -> FloatArray:
            return r[0] * frame[:, 0, j] + r[1] * frame[:, 1, j] + r[2] * frame[:, 2, j]

        axial = gun_axis(2)
        facing = r[0] * self._normal_coords[0][block]
        facing += r[1] * self._normal_coords[1][block]
        facing += r[2] * self._normal_coords[2][block]
        np.negative(facing, out=facing)
        x, y = gun_axis(0), gun_axis(1)
        a, b = brush.footprint.semi_axes_mm
        h = brush.standoff_mm
        spread = np.square(x * (h / a))
        spread += np.square(y * (h / b))
        inside = (axial > 0.0) & (facing > 0.0) & (spread <= SUPPORT_SLACK * np.square(axial))
        flat = np.flatnonzero(inside)
        lit = [np.take(v, flat) for v in (x, y, axial, facing)]
        rate = gun_frame_rate_mm_s(*lit, brush)
        keep = np.flatnonzero(rate)
        flat = flat[keep]
        offsets = np.column_stack([np.take(c, flat) for c in r])
        return flat, rate[keep], offsets, *(v[keep] for v in lit)

    def _visible(
        self,
        brush: Brush,
        pos: FloatArray,
        node: IntArray,
        r: FloatArray,
        x: FloatArray,
        y: FloatArray,
        axial: FloatArray,
        facing: FloatArray,
    ) -> BoolArray:
        """Which lit cells the gun sees (offsets ``r`` (L, 3); gun-frame x, y, axial, facing)."""
        if node.size == 0:
            return np.zeros(0, dtype=bool)
        distance = np.sqrt(np.einsum("ij,ij->i", r, r))
        if self._rays is not None:
            return ~self._rays.blocked(pos[node], r / distance[:, None], distance)
        h = brush.standoff_mm
        scale = h / axial
        return visible_mask(
            node - node[0],
            x * scale,
            y * scale,
            distance,
            facing / distance,
            axial,
            h,
            self._cell_mm,
        )
