"""Surface cells of a triangle-mesh workpiece (docs/architecture.md §9, "meshes").

Mesh coordinates are mm in the work-object frame; the painted side of a face is the side its
normal points to (counter-clockwise vertices, right hand). Every face is split into k^2 similar
sub-triangles, ``k = max(1, ceil(longest edge / cell_mm))``, so that no cell is larger than the
cell size. A cell is one sub-triangle: its centroid, its face's unit normal and a k^2-th of the
face's area. Cells are ordered face by face (``cell_face`` does not decrease); within a face
come the k(k+1)/2 upright sub-triangles, then the k(k-1)/2 inverted ones. A face of zero area
gives cells of zero area and zero normal: they neither catch paint nor weigh in the score.
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint.ray_casting import EmbreeRays
from twin.paint.workpieces import Workpiece

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

DEFAULT_MESH_CELL_MM = 5.0
# Bisection steps when the cell limit asks for the finest cell size a mesh allows.
LEAST_CELL_STEPS = 60


def _frozen(array: NDArray) -> NDArray:
    array.flags.writeable = False
    return array


def _lattice(k: int) -> tuple[FloatArray, FloatArray]:
    """Barycentric (u, v) of the k^2 sub-triangle centroids along (B - A) and (C - A)."""
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    up = (i + j) <= k - 1
    down = (i + j) <= k - 2
    u = np.concatenate((i[up] + 1.0 / 3.0, i[down] + 2.0 / 3.0)) / k
    v = np.concatenate((j[up] + 1.0 / 3.0, j[down] + 2.0 / 3.0)) / k
    return u, v


@dataclass(frozen=True, eq=False)
class MeshSurface:
    """A triangle mesh [mm, work-object frame] divided into cells of at most ``cell_mm``.

    Attributes:
        vertices_mm: vertices (V, 3) [mm] (read-only).
        faces: vertex indices of each face (F, 3), counter-clockwise seen from the painted side.
        painted_faces: whether each face is to be painted (F,).
        cell_mm: the largest cell edge [mm].

    """

    vertices_mm: FloatArray
    faces: IntArray
    painted_faces: BoolArray
    cell_mm: float

    @cached_property
    def _corners(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        v = self.vertices_mm
        return v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]

    @cached_property
    def _cross(self) -> FloatArray:
        a, b, c = self._corners
        return np.cross(b - a, c - a)

    @cached_property
    def face_areas_mm2(self) -> FloatArray:
        """Face areas (F,) [mm^2]."""
        return _frozen(0.5 * np.linalg.norm(self._cross, axis=1))

    @cached_property
    def face_normals(self) -> FloatArray:
        """Unit face normals (F, 3) of the painted side (zero for a face of zero area)."""
        length = 2.0 * self.face_areas_mm2
        safe = np.where(length > 0.0, length, 1.0)
        return _frozen(np.where(length[:, None] > 0.0, self._cross / safe[:, None], 0.0))

    @cached_property
    def _longest_edge_mm(self) -> FloatArray:
        a, b, c = self._corners
        edges = np.stack((b - a, c - b, a - c))
        return np.sqrt(np.einsum("efj,efj->ef", edges, edges)).max(axis=0)

    def _splits(self, cell_mm: float) -> FloatArray:
        """The split k of every face (F,) at ``cell_mm``, as floats (k^2 may overflow integers)."""
        return np.maximum(1.0, np.ceil(self._longest_edge_mm / cell_mm))

    @cached_property
    def cell_count(self) -> int:
        """Number of cells N (counted without building them)."""
        k = self._splits(self.cell_mm)
        return int(np.sum(k * k))

    def least_cell_mm(self, max_cells: int) -> float | None:
        """The finest cell size [mm] (two digits, rounded up) giving at most ``max_cells`` cells.

        None when no cell size does (more faces than ``max_cells``).
        """
        if self.faces.shape[0] > max_cells:
            return None
        low, high = self.cell_mm, max(float(self._longest_edge_mm.max()), self.cell_mm)
        for _ in range(LEAST_CELL_STEPS):
            middle = 0.5 * (low + high)
            k = self._splits(middle)
            low, high = (low, middle) if np.sum(k * k) <= max_cells else (middle, high)
        step = 10.0 ** (math.floor(math.log10(high)) - 1)  # up to two significant digits
        return math.ceil(high / step - 1e-9) * step

    @cached_property
    def subdivisions(self) -> IntArray:
        """The split k of every face (F,): the face is divided into k^2 cells."""
        return _frozen(self._splits(self.cell_mm).astype(np.int64))

    @cached_property
    def cell_offsets(self) -> IntArray:
        """Index of each face's first cell, plus the total count (F + 1,)."""
        k = self.subdivisions
        return _frozen(np.concatenate(([0], np.cumsum(k * k))).astype(np.int64))

    @cached_property
    def _cells(self) -> tuple[FloatArray, IntArray]:
        """Cell centroids (N, 3) [mm] and the face of each cell (N,), built face group by group."""
        a, b, c = self._corners
        count = int(self.cell_offsets[-1])
        centres = np.empty((count, 3))
        k_all = self.subdivisions
        for k in np.unique(k_all).tolist():
            group = np.flatnonzero(k_all == k)
            u, v = _lattice(k)
            rows = (self.cell_offsets[group][:, None] + np.arange(k * k)).ravel()
            ab, ac = (b - a)[group], (c - a)[group]
            centres[rows] = (
                a[group][:, None, :]
                + u[None, :, None] * ab[:, None, :]
                + v[None, :, None] * ac[:, None, :]
            ).reshape(-1, 3)
        cell_face = np.repeat(np.arange(self.faces.shape[0]), k_all * k_all)
        return _frozen(centres), _frozen(cell_face)

    @property
    def centres_mm(self) -> FloatArray:
        """Cell centres (N, 3) [mm]."""
        return self._cells[0]

    @property
    def cell_face(self) -> IntArray:
        """The face of every cell (N,)."""
        return self._cells[1]

    @cached_property
    def normals(self) -> FloatArray:
        """Unit cell normals (N, 3) (their faces')."""
        return _frozen(self.face_normals[self.cell_face])

    @cached_property
    def areas_mm2(self) -> FloatArray:
        """Cell areas (N,) [mm^2]."""
        k = self.subdivisions.astype(np.float64)
        return _frozen(np.repeat(self.face_areas_mm2 / (k * k), self.subdivisions**2))

    @cached_property
    def cell_reach_mm(self) -> FloatArray:
        """Distance from each cell's centre to its farthest corner (N,) [mm]."""
        a, b, c = self._corners
        centroid = (a + b + c) / 3.0
        reach = np.linalg.norm(np.stack((a, b, c)) - centroid, axis=2).max(axis=0)
        return _frozen((reach / self.subdivisions)[self.cell_face])

    @cached_property
    def paint_mask(self) -> BoolArray:
        """Whether each cell is to be painted (N,)."""
        return _frozen(self.painted_faces[self.cell_face])

    @cached_property
    def rays(self) -> EmbreeRays:
        """The mesh's embree scene (built on first use)."""
        return EmbreeRays(self.vertices_mm, self.faces)

    def ray_hits(self, origins_mm: ArrayLike, dirs: ArrayLike) -> BoolArray:
        """Whether each ray (..., 3) first meets a face from its front (painted) side."""
        origins = np.asarray(origins_mm, float)
        directions = np.broadcast_to(np.asarray(dirs, float), origins.shape)
        shape = origins.shape[:-1]
        flat_dirs = directions.reshape(-1, 3)
        face = self.rays.first_faces(origins.reshape(-1, 3), flat_dirs)
        hit = face >= 0
        facing = np.einsum("ij,ij->i", flat_dirs[hit], self.face_normals[face[hit]])
        front = np.zeros(face.shape, dtype=bool)
        front[hit] = facing < 0.0
        return front.reshape(shape)


def _array(values: ArrayLike, name: str, part: str) -> NDArray:
    try:
        return np.array(values)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"mesh {part}: {name} is not an array: {exc}") from None


def mesh_workpiece(
    name: str,
    vertices_mm: ArrayLike,
    faces: ArrayLike,
    *,
    cell_mm: float = DEFAULT_MESH_CELL_MM,
    painted_faces: ArrayLike | None = None,
) -> Workpiece:
    """A workpiece from a triangle mesh [mm, work-object frame], cells of at most ``cell_mm``.

    Args:
        name: the part name (in scores).
        vertices_mm: vertices (V, 3) [mm].
        faces: vertex indices (F, 3), counter-clockwise seen from the painted side.
        cell_mm: the largest cell edge [mm].
        painted_faces: whether each face is to be painted (F,) (None: every face).

    Raises:
        InvalidInputError: wrong shapes or types, a NaN or infinite vertex, an index out of range,
            no face, a cell size that is not a finite number > 0, or more cells than the limit.

    """
    vertices = _array(vertices_mm, "vertices_mm", name)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or vertices.shape[0] == 0:
        raise InvalidInputError(
            f"mesh {name}: vertices_mm has shape {vertices.shape}, expected (V, 3)"
        )
    if not np.issubdtype(vertices.dtype, np.number) or np.issubdtype(
        vertices.dtype, np.complexfloating
    ):
        raise InvalidInputError(
            f"mesh {name}: vertices_mm must be real numbers, not {vertices.dtype}"
        )
    vertices = vertices.astype(np.float64)
    bad = np.flatnonzero(~np.isfinite(vertices).all(axis=1))
    if bad.size:
        raise InvalidInputError(
            f"mesh {name}: vertex {bad[0]} is not finite ({bad.size} such vertices)"
        )
    indices = _array(faces, "faces", name)
    if indices.ndim != 2 or indices.shape[1] != 3 or indices.shape[0] == 0:
        raise InvalidInputError(
            f"mesh {name}: faces has shape {indices.shape}, expected (F, 3), F >= 1"
        )
    if not np.issubdtype(indices.dtype, np.integer):
        raise InvalidInputError(
            f"mesh {name}: faces must be integer vertex indices, not {indices.dtype}"
        )
    out = np.flatnonzero(((indices < 0) | (indices >= vertices.shape[0])).any(axis=1))
    if out.size:
        raise InvalidInputError(
            f"mesh {name}: face {out[0]} uses vertex {indices[out[0]].tolist()}, out of range "
            f"0..{vertices.shape[0] - 1} ({out.size} such faces)"
        )
    count = indices.shape[0]
    if painted_faces is None:
        painted = np.ones(count, dtype=bool)
    else:
        painted = _array(painted_faces, "painted_faces", name)
        if painted.shape != (count,) or painted.dtype != np.bool_:
            raise InvalidInputError(
                f"mesh {name}: painted_faces must be {count} booleans (one per face), got "
                f"shape {painted.shape} of {painted.dtype}"
            )
    if not (isinstance(cell_mm, int | float) and math.isfinite(cell_mm) and cell_mm > 0):
        raise InvalidInputError(
            f"mesh {name}: cell size {cell_mm!r} mm must be a finite number > 0"
        )
    surface = MeshSurface(
        _frozen(vertices),
        _frozen(indices.astype(np.int64)),
        _frozen(painted.copy()),
        float(cell_mm),
    )
    return Workpiece(name, (), concave=True, mesh=surface)
