"""Deposition on mesh cells: candidates from a spatial index, the projection law, occlusion.

The same spray physics as the analytic surfaces (:mod:`twin.paint.projection`) on unstructured
cells (docs/architecture.md §9, "meshes"):

* **Spatial index.** Compact blocks of cells along a Morton curve
  (:mod:`twin.paint.cell_blocks`); ``GROUP_BLOCKS`` consecutive blocks make a group. Each block
  and group has a bounding sphere of its cell centres.
* **Candidates.** For a block of ``NODE_BLOCK`` nodes at once, the spheres are tested against
  the solid that circumscribes the spray's cone (:mod:`twin.paint.spray_cone`): groups first,
  then the blocks of the groups that pass.
* **Film.** The projection law on every cell of every candidate block (padded blocks: a pad has
  a zero normal, so it never faces the gun), ``dt * rate``.
* **Occlusion.** A lit cell keeps its paint only when the segment from the gun to its centre
  meets no face (:mod:`twin.paint.ray_casting`: ``"embree"``, the default, or ``"mujoco"``;
  segments that :mod:`twin.paint.clear_sight` proves free need no ray), or, for comparison, when
  the depth buffer of the analytic parts (:mod:`twin.paint.occlusion`, ``"depth_buffer"``) keeps
  it.
"""

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numpy.typing import NDArray

from twin.paint.brushes import Brush
from twin.paint.cell_blocks import BLOCK_CELLS, bounding_spheres, cell_blocks
from twin.paint.clear_sight import ClearSight
from twin.paint.mesh_surface import MeshSurface
from twin.paint.occlusion import visible_mask
from twin.paint.projection import gun_frame_rate_mm_s
from twin.paint.ray_casting import MujocoRays, RayEngine
from twin.paint.spray_cone import spheres_in_spray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

MESH_OCCLUSION_ENGINES = ("embree", "mujoco", "depth_buffer")
GROUP_BLOCKS = 32
NODE_BLOCK = 32
# Candidate blocks evaluated at once (BLOCK_CELLS cells each): temporaries of about 0.5 MB.
PAIR_BLOCKS = 2048
THREADS = max(1, min(2, os.cpu_count() or 1))
# The cone test before the law is this much looser than the support, so it never drops a cell
# the law paints (the law itself gives 0 outside the support).
SUPPORT_SLACK = 1.0 + 1e-9
_POOLS: dict[int, ThreadPoolExecutor] = {}


def _pool() -> ThreadPoolExecutor:
    """The threads of this process that evaluate blocks of nodes (numpy and embree free the GIL).

    One pool per process id: a forked child does not inherit its parent's threads.
    """
    pid = os.getpid()
    pool = _POOLS.get(pid)
    if pool is None:
        pool = _POOLS[pid] = ThreadPoolExecutor(THREADS, thread_name_prefix="mesh-paint")
    return pool


class MeshDeposition:
    """Deposits spray nodes on the cells of one mesh surface."""

    def __init__(self, surface: MeshSurface, occlusion: str = "embree") -> None:
        """Index the cells; ``occlusion`` is one of ``MESH_OCCLUSION_ENGINES``."""
        self._rays: RayEngine | None = None
        if occlusion == "embree":
            self._rays = surface.rays
        elif occlusion == "mujoco":
            self._rays = MujocoRays(surface.vertices_mm, surface.faces)
        centres = surface.centres_mm
        self._surface_centres, self._surface_normals = centres, surface.normals
        positive = surface.areas_mm2[surface.areas_mm2 > 0]
        self._cell_mm = float(np.sqrt(2.0 * np.median(positive))) if positive.size else 1.0
        index = cell_blocks(centres, surface.areas_mm2)
        cells = index.cells
        members = cells >= 0
        self._cells = cells
        padded_centres = centres[np.where(members, cells, cells[:, :1])]
        normals = np.where(members[..., None], surface.normals[np.maximum(cells, 0)], 0.0)
        self._coords = [np.ascontiguousarray(padded_centres[..., i]) for i in range(3)]
        self._normal_coords = [np.ascontiguousarray(normals[..., i]) for i in range(3)]
        self._block_centre, self._block_radius = index.centre_mm, index.radius_mm
        blocks = cells.shape[0]
        groups = -(-blocks // GROUP_BLOCKS)
        padded = np.full(groups * GROUP_BLOCKS, blocks - 1)
        padded[:blocks] = np.arange(blocks)
        grouped = padded.reshape(groups, GROUP_BLOCKS)
        self._group_blocks = grouped
        self._group_live = np.arange(groups * GROUP_BLOCKS).reshape(groups, GROUP_BLOCKS) < blocks
        centre, _ = bounding_spheres(self._block_centre[grouped], self._group_live)
        reach = np.linalg.norm(self._block_centre[grouped] - centre[:, None, :], axis=2)
        reach += self._block_radius[grouped]
        self._group_centre = centre
        self._group_radius = np.where(self._group_live, reach, 0.0).max(axis=1)
        self._sight = None
        if self._rays is not None:
            self._sight = ClearSight(
                surface.vertices_mm,
                surface.faces,
                surface.normals,
                surface.cell_face,
                surface.cell_reach_mm,
                index,
            )

    # --------------------------------------------------------------- candidates
    def _candidates(
        self, brush: Brush, pos: FloatArray, rot: FloatArray
    ) -> tuple[IntArray, IntArray]:
        """(node, block) pairs whose block may hold cells in the node's spray, node-major."""
        local = np.matmul(self._group_centre[None, :, :] - pos[:, None, :], rot)
        node, group = np.nonzero(spheres_in_spray(local, self._group_radius, brush))
        blocks = self._group_blocks[group]  # (P, GROUP_BLOCKS)
        local = np.matmul(self._block_centre[blocks] - pos[node][:, None, :], rot[node])
        hit = self._group_live[group] & spheres_in_spray(local, self._block_radius[blocks], brush)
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
            flat, rate = self._lit_cells(brush, node[pairs], block[pairs], pos, rot)
            pair = s + flat // BLOCK_CELLS
            chunks.append((inverse[pair] * BLOCK_CELLS + flat % BLOCK_CELLS, pair, rate))
        target, pair, rate = (np.concatenate(c) for c in zip(*chunks, strict=True))
        lit_node = node[pair]
        film = rate * dt[lit_node]
        rays = slice(None) if self._sight is None else ~self._sight.clear(pos, node, block)[pair]
        cell = self._cells[block[pair[rays]], target[rays] % BLOCK_CELLS]
        film[rays] *= self._visible(brush, pos, rot, lit_node[rays], cell)
        sums = np.bincount(target, film, minlength=used.size * BLOCK_CELLS)
        cells = self._cells[used].ravel()
        live = cells >= 0
        return cells[live], sums[live]

    def _lit_cells(
        self, brush: Brush, node: IntArray, block: IntArray, pos: FloatArray, rot: FloatArray
    ) -> tuple[IntArray, FloatArray]:
        """The cells of (node, block) pairs (Q,) that the spray reaches, before occlusion.

        The offsets ``r = c - P`` are taken to the gun frame component by component (Q, B); only
        the cells inside the support's cone that face the gun go on to the projection law.

        Returns:
            For each cell with a film rate > 0: its flat index ``pair * BLOCK_CELLS + slot`` and
            the rate [mm/s].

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
        rate = gun_frame_rate_mm_s(*(np.take(v, flat) for v in (x, y, axial, facing)), brush)
        keep = np.flatnonzero(rate)
        return flat[keep], rate[keep]

    def _visible(
        self, brush: Brush, pos: FloatArray, rot: FloatArray, node: IntArray, cell: IntArray
    ) -> BoolArray:
        """Which lit cells (L,) the gun of their node (L,) sees."""
        if node.size == 0:
            return np.zeros(0, dtype=bool)
        r = self._surface_centres[cell] - pos[node]
        distance = np.sqrt(np.einsum("ij,ij->i", r, r))
        if self._rays is not None:
            return ~self._rays.blocked(pos[node], r / distance[:, None], distance)
        h = brush.standoff_mm
        local = np.einsum("ij,ijk->ik", r, rot[node])
        facing = -np.einsum("ij,ij->i", r, self._surface_normals[cell])
        scale = h / local[:, 2]
        return visible_mask(
            node - node[0],
            local[:, 0] * scale,
            local[:, 1] * scale,
            distance,
            facing / distance,
            local[:, 2],
            h,
            self._cell_mm,
        )
