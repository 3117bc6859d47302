"""The display mesh of a mesh part: its own triangles, refined or decimated, and per-vertex values.

A mesh part (:func:`twin.paint.mesh_workpiece`) is shown as its source mesh (mm, work-object
frame), within a budget of :data:`MAX_DISPLAY_VERTICES` vertices (about 150 kB of colours per
keyframe of a session log):

* **refined** when the mesh fits the budget: a face longer than the display size (10 mm by
  default, the analytic parts' block size) is split into ``m^2`` similar triangles,
  ``m = ceil(longest edge / display size)``, so that a coarse CAD mesh (a flat panel of two
  triangles) still shows its film. A face split ``k`` ways into paint cells is split into its
  cells (``m = k``) where ``m`` would reach ``k``, and otherwise at most ``k / 2`` ways, so that
  every display triangle holds the centroid of at least one cell. Split points on an edge are
  shared by the two faces along it when both split it alike. The display size grows in steps of
  :data:`GROWTH` until the vertices fit the budget.
* **decimated** by vertex clustering when the source mesh alone has more vertices than the
  budget: the vertices in one cube of a grid share one display vertex (their mean), the cube
  edge growing in steps of :data:`GROWTH` from ``sqrt(area / budget)`` until the clusters fit;
  faces whose corners fall into fewer than three clusters are dropped, duplicates kept once.

The cells are grouped into *elements*: the display triangles of a refined mesh (a cell belongs
to the triangle holding its centroid) or the source faces of a decimated one. A vertex's value
is the area-weighted mean of the cells of the elements around it; when some of those elements
are to be painted, of theirs only (a vertex on the edge of a masked region shows the painted
side's film). A vertex is painted when one of its elements is. Both are two ``bincount`` sums
per call.
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint import MeshSurface, Workpiece

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

MAX_DISPLAY_VERTICES = 50_000
"""Vertex budget of a mesh part's display mesh (refinement stops, decimation starts, here)."""
PICTURE_MAX_VERTICES = 15_000
"""Vertex budget of a mesh part in the pictures (``dft.png``'s views, the snapshot's film)."""
GROWTH = 1.25
"""Factor by which the display size or the cluster cube grows until the budget is met."""
_CORNER, _EDGE, _INTERIOR = 0, 1, 2


@dataclass(frozen=True, eq=False)
class MeshPartDisplay:
    """The display mesh of a mesh part and the map from its cells to the display.

    Attributes:
        workpiece: the part.
        vertices_mm: display vertices (V, 3) in the work object [mm].
        normals: unit vertex normals (V, 3) (area-weighted means of the elements' normals).
        triangles: display triangles (T, 3), counter-clockwise seen from the painted side.
        painted: whether each vertex touches an element to be painted (V,).
        triangle_element: the element of each display triangle (T,).
        cell_element: the element of each cell (N,).
        element_corners: the display vertices at the corners of each element (E, 3).
        element_normals: unit normals of the elements (E, 3) (zero for a face of zero area).
        element_painted: whether each element is to be painted (E,).
        decimated: whether the source mesh was decimated to fit the budget.

    """

    workpiece: Workpiece
    vertices_mm: FloatArray
    normals: FloatArray
    triangles: IntArray
    painted: BoolArray
    triangle_element: IntArray
    cell_element: IntArray
    element_corners: IntArray
    element_normals: FloatArray
    element_painted: BoolArray
    decimated: bool

    @cached_property
    def element_areas_mm2(self) -> FloatArray:
        """Area of the cells of each element (E,) [mm^2]."""
        count = self.element_corners.shape[0]
        return np.bincount(self.cell_element, self.workpiece.areas_mm2, minlength=count)

    @cached_property
    def _vertex_weights(self) -> tuple[FloatArray, FloatArray]:
        """Weights of the element corners (3E,) (an area; 0: left out) and their sums (V,)."""
        corners = self.element_corners.ravel()
        count = self.vertices_mm.shape[0]
        areas = np.repeat(self.element_areas_mm2, 3)
        painted = np.repeat(self.element_painted, 3)
        painted_area = np.bincount(corners, np.where(painted, areas, 0.0), minlength=count)
        keep = painted | (painted_area <= 0)[corners]  # a painted vertex: painted elements only
        weights = np.where(keep, areas, 0.0)
        return weights, np.bincount(corners, weights, minlength=count)

    def element_values(self, cell_values: ArrayLike) -> FloatArray:
        """Area-weighted mean of per-cell values (N,) per element (E,) (NaN: no area).

        Raises:
            InvalidInputError: not one value per cell.

        """
        wp = self.workpiece
        values = wp.cell_values(cell_values, "cell values", finite=False)
        areas = self.element_areas_mm2
        sums = np.bincount(self.cell_element, wp.areas_mm2 * values, minlength=areas.size)
        return np.divide(sums, areas, out=np.full(areas.shape, np.nan), where=areas > 0)

    def triangle_values(self, cell_values: ArrayLike) -> FloatArray:
        """Per-triangle values (T,) of per-cell values (N,): their elements' means.

        Raises:
            InvalidInputError: not one value per cell.

        """
        return self.element_values(cell_values)[self.triangle_element]

    def vertex_values(self, cell_values: ArrayLike) -> FloatArray:
        """Per-vertex values (V,) of per-cell values (N,) (see the module docstring).

        Raises:
            InvalidInputError: not one value per cell.

        """
        weights, total = self._vertex_weights
        means = np.where(weights > 0, np.repeat(self.element_values(cell_values), 3), 0.0)
        count = self.vertices_mm.shape[0]
        sums = np.bincount(self.element_corners.ravel(), weights * means, minlength=count)
        return np.divide(sums, total, out=np.full(count, np.nan), where=total > 0)


def _vertex_normals(
    corners: IntArray, normals: FloatArray, weights: FloatArray, count: int
) -> FloatArray:
    """Weighted means of element normals at their corners, unit ((0, 0, 1) where they cancel)."""
    flat = corners.ravel()
    summed = np.column_stack(
        [
            np.bincount(flat, np.repeat(weights * normals[:, k], 3), minlength=count)
            for k in range(3)
        ]
    )
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    return np.where(length > 1e-12, summed / np.where(length > 0, length, 1.0), [0.0, 0.0, 1.0])


def _used_vertices(mesh: MeshSurface) -> BoolArray:
    """Whether each source vertex (V,) is a corner of some face."""
    used = np.zeros(mesh.vertices_mm.shape[0], dtype=bool)
    used[mesh.faces] = True
    return used


def _dense_ids(keys: IntArray) -> tuple[IntArray, IntArray]:
    """Number the distinct rows of ``keys`` (R, K) in lexicographic order.

    Returns:
        the number of every row (R,) and the first row of every number (D,).

    """
    order = np.lexsort(keys.T[::-1])
    ordered = keys[order]
    new = np.r_[True, np.any(ordered[1:] != ordered[:-1], axis=1)]
    ids = np.empty(keys.shape[0], dtype=np.int64)
    ids[order] = np.cumsum(new) - 1
    return ids, order[new]


def _lattice_points(m: int) -> tuple[IntArray, IntArray]:
    """Lattice coordinates (i, j), i + j <= m, of a face split m ways (i towards b, j towards c)."""
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    keep = (i + j) <= m
    return i[keep], j[keep]


def _lattice_triangles(m: int) -> tuple[IntArray, IntArray, IntArray]:
    """The m^2 sub-triangles as lattice point numbers (m^2, 3), and the upright/inverted index.

    Returns:
        triangles (m^2, 3) (point numbers of :func:`_lattice_points`), ``up`` (m, m) and
        ``down`` (m, m): the triangle at lattice cell (i, j) (-1 where there is none).

    """
    i, j = _lattice_points(m)
    number = np.full((m + 2, m + 2), -1, dtype=np.int64)
    number[i, j] = np.arange(i.size)
    ui, uj = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    up_mask, down_mask = (ui + uj) <= m - 1, (ui + uj) <= m - 2
    a, b = ui[up_mask], uj[up_mask]
    c, d = ui[down_mask], uj[down_mask]
    triangles = np.concatenate(
        (
            np.column_stack((number[a, b], number[a + 1, b], number[a, b + 1])),
            np.column_stack((number[c + 1, d], number[c + 1, d + 1], number[c, d + 1])),
        )
    )
    up = np.full((m, m), -1, dtype=np.int64)
    down = np.full((m, m), -1, dtype=np.int64)
    up[a, b] = np.arange(a.size)
    down[c, d] = a.size + np.arange(c.size)
    return triangles, up, down


def _point_keys(faces: IntArray, group: IntArray, m: int) -> tuple[IntArray, FloatArray]:
    """Keys (P, 5) naming every lattice point of the faces ``group`` (split m ways), and (u, v).

    A corner is its source vertex; an edge point its edge (lower, higher vertex), m and its step
    from the lower vertex; an interior point its face and lattice coordinates.
    """
    i, j = _lattice_points(m)
    f = faces[group]
    count, points = group.size, i.size
    keys = np.zeros((count, points, 5), dtype=np.int64)
    keys[:, :, 0] = _INTERIOR
    keys[:, :, 1] = group[:, None]
    keys[:, :, 2] = i
    keys[:, :, 3] = j

    def edge(mask: BoolArray, start: IntArray, stop: IntArray, step: IntArray) -> None:
        lo, hi = np.minimum(start, stop), np.maximum(start, stop)
        forward = (start <= stop)[:, None]
        steps = np.where(forward, step[mask][None, :], m - step[mask][None, :])
        keys[:, mask] = np.stack(
            np.broadcast_arrays(_EDGE, lo[:, None], hi[:, None], m, steps), axis=-1
        )

    edge((j == 0) & (i > 0) & (i < m), f[:, 0], f[:, 1], i)
    edge((i == 0) & (j > 0) & (j < m), f[:, 0], f[:, 2], j)
    edge((i + j == m) & (i > 0) & (i < m), f[:, 2], f[:, 1], i)
    for corner, (ci, cj) in enumerate(((0, 0), (m, 0), (0, m))):
        at = np.flatnonzero((i == ci) & (j == cj))[0]
        keys[:, at] = 0
        keys[:, at, 0] = _CORNER
        keys[:, at, 1] = f[:, corner]
    return keys.reshape(-1, 5), np.column_stack((i, j)).astype(np.float64) / m


def _barycentric(mesh: MeshSurface, cell_face: IntArray, centres: FloatArray) -> FloatArray:
    """(u, v) of each cell centre in its face, ``centre = a + u (b - a) + v (c - a)`` (N, 2)."""
    v = mesh.vertices_mm
    f = mesh.faces[cell_face]
    a = v[f[:, 0]]
    ab, ac, ap = v[f[:, 1]] - a, v[f[:, 2]] - a, centres - a
    g11, g12, g22 = (np.einsum("ij,ij->i", x, y) for x, y in ((ab, ab), (ab, ac), (ac, ac)))
    r1, r2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    det = g11 * g22 - g12 * g12
    safe = np.where(det > 0, det, 1.0)
    u = np.where(det > 0, (g22 * r1 - g12 * r2) / safe, 0.0)
    w = np.where(det > 0, (g11 * r2 - g12 * r1) / safe, 0.0)
    return np.column_stack((u, w))


def _display_splits(mesh: MeshSurface, display_cell_mm: float, max_vertices: int) -> IntArray:
    """The split m of every face (F,) at the first display size whose vertices fit the budget."""
    a, b, c = (mesh.vertices_mm[mesh.faces[:, k]] for k in range(3))
    longest = np.max([np.linalg.norm(e, axis=1) for e in (b - a, c - b, a - c)], axis=0)
    used = int(_used_vertices(mesh).sum())
    k = mesh.subdivisions
    size_mm = display_cell_mm
    while True:
        wanted = np.ceil(longest / size_mm)
        # the cells themselves, or display triangles at least two cells across (each then holds
        # a cell centroid: no triangle without a value)
        m = np.where(wanted >= k, k, np.clip(wanted, 1, np.maximum(k // 2, 1))).astype(np.int64)
        bound = used + int(np.sum((m + 1) * (m + 2) // 2 - 3))  # no edge point shared
        if bound <= max_vertices or m.max() == 1:
            return m
        size_mm *= GROWTH


def _refined(workpiece: Workpiece, mesh: MeshSurface, splits: IntArray) -> MeshPartDisplay:
    """The display of a mesh whose faces are split ``splits`` ways (elements: the triangles)."""
    faces = mesh.faces
    verts = mesh.vertices_mm
    cell_face = mesh.cell_face
    uv = _barycentric(mesh, cell_face, mesh.centres_mm)
    tri_offset = np.concatenate(([0], np.cumsum(splits * splits)))
    cell_element = np.empty(cell_face.size, dtype=np.int64)
    keys, positions, corner_rows, element_rows = [], [], [], []
    point_count = 0
    for m in np.unique(splits).tolist():
        group = np.flatnonzero(splits == m)
        group_keys, lattice = _point_keys(faces, group, m)
        a = verts[faces[group, 0]]
        ab, ac = verts[faces[group, 1]] - a, verts[faces[group, 2]] - a
        pos = a[:, None] + lattice[None, :, :1] * ab[:, None] + lattice[None, :, 1:] * ac[:, None]
        keys.append(group_keys)
        positions.append(pos.reshape(-1, 3))
        local, up, down = _lattice_triangles(m)
        points = lattice.shape[0]
        corner_rows.append(
            (point_count + points * np.arange(group.size)[:, None, None] + local).reshape(-1, 3)
        )
        element_rows.append((tri_offset[group][:, None] + np.arange(m * m)).ravel())
        point_count += group.size * points
        # the display triangle of every cell of these faces: its centroid's lattice cell
        rows = np.flatnonzero(splits[cell_face] == m)
        s, t = uv[rows, 0] * m, uv[rows, 1] * m
        i = np.clip(np.floor(s), 0, m - 1).astype(np.int64)
        j = np.clip(np.floor(t), 0, m - 1 - i).astype(np.int64)
        inverted = ((s - i) + (t - j) > 1.0) & (i + j <= m - 2)
        cell_element[rows] = tri_offset[cell_face[rows]] + np.where(inverted, down[i, j], up[i, j])
    ids, first = _dense_ids(np.concatenate(keys))
    vertices = np.concatenate(positions)[first]
    order = np.argsort(np.concatenate(element_rows), kind="stable")
    element_corners = ids[np.concatenate(corner_rows)][order]
    element_face = np.repeat(np.arange(faces.shape[0]), splits * splits)
    return _display(
        workpiece,
        mesh,
        vertices,
        element_corners,
        np.arange(element_corners.shape[0]),
        cell_element,
        element_face,
        decimated=False,
    )


def _clusters(mesh: MeshSurface, max_vertices: int) -> tuple[IntArray, FloatArray]:
    """Cluster of every source vertex (V,) and the cluster means (C, 3) [mm] within the budget."""
    used = _used_vertices(mesh)
    points = mesh.vertices_mm[used]
    area = float(mesh.face_areas_mm2.sum())
    extent = float(np.ptp(points, axis=0).max())
    size_mm = max(math.sqrt(area / max_vertices), extent * 1e-9, 1e-9)
    low = points.min(axis=0)
    while True:
        cubes = np.floor((points - low) / size_mm).astype(np.int64)
        inverse, first = _dense_ids(cubes)
        count = first.size
        if count <= max_vertices:
            break
        size_mm *= GROWTH
    cluster = np.full(used.size, -1, dtype=np.int64)
    cluster[used] = inverse
    sums = np.column_stack([np.bincount(inverse, points[:, k], minlength=count) for k in range(3)])
    return cluster, sums / np.bincount(inverse, minlength=count)[:, None]


def _decimated(workpiece: Workpiece, mesh: MeshSurface, max_vertices: int) -> MeshPartDisplay:
    """The display of a mesh over the budget: clustered vertices (elements: the source faces)."""
    cluster, vertices = _clusters(mesh, max_vertices)
    corners = cluster[mesh.faces]
    distinct = (
        (corners[:, 0] != corners[:, 1])
        & (corners[:, 1] != corners[:, 2])
        & (corners[:, 0] != corners[:, 2])
    )
    kept = np.flatnonzero(distinct)
    _, first = _dense_ids(np.sort(corners[kept], axis=1))
    triangle_face = kept[np.sort(first)]
    return _display(
        workpiece,
        mesh,
        vertices,
        corners,
        triangle_face,
        mesh.cell_face,
        np.arange(mesh.faces.shape[0]),
        decimated=True,
    )


def _display(
    workpiece: Workpiece,
    mesh: MeshSurface,
    vertices: FloatArray,
    element_corners: IntArray,
    triangle_element: IntArray,
    cell_element: IntArray,
    element_face: IntArray,
    *,
    decimated: bool,
) -> MeshPartDisplay:
    count = vertices.shape[0]
    element_normals = mesh.face_normals[element_face]
    element_painted = mesh.painted_faces[element_face]
    area = np.bincount(cell_element, weights=mesh.areas_mm2, minlength=element_face.size)
    painted = np.zeros(count, dtype=bool)
    painted[element_corners[element_painted].ravel()] = True
    return MeshPartDisplay(
        workpiece=workpiece,
        vertices_mm=vertices,
        normals=_vertex_normals(element_corners, element_normals, area, count),
        triangles=element_corners[triangle_element],
        painted=painted,
        triangle_element=triangle_element,
        cell_element=cell_element,
        element_corners=element_corners,
        element_normals=element_normals,
        element_painted=element_painted,
        decimated=decimated,
    )


def mesh_part_display(
    workpiece: Workpiece,
    display_cell_mm: float,
    max_vertices: int = MAX_DISPLAY_VERTICES,
) -> MeshPartDisplay:
    """Build the display mesh of a mesh part (see the module docstring).

    Args:
        workpiece: a mesh part (``workpiece.mesh`` set).
        display_cell_mm: the longest display edge a face is refined to [mm].
        max_vertices: the vertex budget.

    Raises:
        InvalidInputError: not a mesh part, ``display_cell_mm`` not a finite number > 0 or
            ``max_vertices`` below 3.

    """
    mesh = workpiece.mesh
    if mesh is None:
        raise InvalidInputError(f"workpiece {workpiece.name} is not a mesh part")
    if not (np.isfinite(display_cell_mm) and display_cell_mm > 0):
        raise InvalidInputError(f"display_cell_mm = {display_cell_mm!r}: must be > 0")
    if max_vertices < 3:
        raise InvalidInputError(f"max_vertices = {max_vertices}: must be at least 3")
    if _used_vertices(mesh).sum() > max_vertices:
        return _decimated(workpiece, mesh, max_vertices)
    return _refined(workpiece, mesh, _display_splits(mesh, display_cell_mm, max_vertices))
