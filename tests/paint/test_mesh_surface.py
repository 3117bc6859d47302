"""Surface cells of triangle meshes: subdivision, areas, normals, masks, ray hits, bad input."""

import numpy as np
import pytest

from twin.exceptions import InvalidInputError
from twin.paint import DEFAULT_MESH_CELL_MM, mesh_workpiece
from twin.paint.mesh_surface import MeshSurface

# A tetrahedron-like open mesh: three faces of different sizes and orientations.
VERTICES = np.array(
    [[0.0, 0.0, 0.0], [40.0, 0.0, 0.0], [0.0, 30.0, 0.0], [0.0, 0.0, 12.0], [3.0, 1.0, 2.0]]
)
FACES = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3], [4, 4, 2]])  # the last has zero area


def _barycentric(points, a, b, c):
    """(u, v) of points p = a + u (b - a) + v (c - a) in the faces' planes."""
    e1, e2, p = b - a, c - a, points - a
    d11, d12, d22 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    p1, p2 = (p * e1).sum(-1), (p * e2).sum(-1)
    det = d11 * d22 - d12 * d12
    return (d22 * p1 - d12 * p2) / det, (d11 * p2 - d12 * p1) / det


@pytest.mark.parametrize("cell_mm", [DEFAULT_MESH_CELL_MM, 3.0, 50.0])
def test_cells_split_every_face_into_similar_triangles_no_larger_than_the_cell(cell_mm):
    part = mesh_workpiece("tetra", VERTICES, FACES, cell_mm=cell_mm)
    mesh = part.mesh
    a, b, c = (VERTICES[FACES[:, j]] for j in range(3))
    longest = np.max(
        [
            np.linalg.norm(b - a, axis=1),
            np.linalg.norm(c - b, axis=1),
            np.linalg.norm(a - c, axis=1),
        ],
        axis=0,
    )
    k = np.maximum(1, np.ceil(longest / cell_mm)).astype(int)
    np.testing.assert_array_equal(mesh.subdivisions, k)
    assert longest.max() / k.max() <= cell_mm
    assert part.cell_count == int((k * k).sum()) == part.centres_mm.shape[0]
    np.testing.assert_array_equal(part.cell_face, np.repeat(np.arange(4), k * k))
    # Areas: a k^2-th of the face each; the face areas add up to the mesh's.
    face_area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    np.testing.assert_allclose(part.areas_mm2, np.repeat(face_area / k**2, k * k))
    # Every centroid lies inside its face, and the centroids of a face average to its centroid.
    live = face_area[part.cell_face] > 0
    f = part.cell_face[live]
    u, v = _barycentric(part.centres_mm[live], a[f], b[f], c[f])
    assert (u > 0).all() and (v > 0).all() and (u + v < 1).all()
    for face in range(3):
        np.testing.assert_allclose(
            part.centres_mm[part.cell_face == face].mean(axis=0), (a[face] + b[face] + c[face]) / 3
        )
    # The centroids are distinct: no sub-triangle is counted twice.
    assert np.unique(np.round(part.centres_mm[live], 9), axis=0).shape[0] == live.sum()


def test_normals_follow_the_counter_clockwise_order_and_zero_area_faces_are_inert():
    part = mesh_workpiece("tetra", VERTICES, FACES)
    normals = part.mesh.face_normals
    np.testing.assert_allclose(normals[0], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(normals[1], [0.0, -1.0, 0.0])
    np.testing.assert_allclose(normals[2], np.array([3.0, 4.0, 10.0]) / np.sqrt(125.0))
    np.testing.assert_allclose(np.linalg.norm(normals[:3], axis=1), 1.0)
    np.testing.assert_array_equal(normals[3], 0.0)
    np.testing.assert_array_equal(part.normals, normals[part.cell_face])
    assert part.areas_mm2[part.cell_face == 3].sum() == 0.0
    assert part.concave and part.patches == ()


def test_paint_mask_comes_from_the_painted_faces():
    painted = np.array([True, False, True, False])
    part = mesh_workpiece("tetra", VERTICES, FACES, painted_faces=painted)
    np.testing.assert_array_equal(part.paint_mask, painted[part.cell_face])
    assert part.painted_area_mm2 == pytest.approx(
        0.5 * 40 * 30
        + 0.5 * np.linalg.norm(np.cross(VERTICES[3] - VERTICES[1], VERTICES[2] - VERTICES[1]))
    )
    assert mesh_workpiece("tetra", VERTICES, FACES).paint_mask.all()


def test_cell_values_and_the_other_workpiece_arrays():
    part = mesh_workpiece("tetra", VERTICES, FACES)
    n = part.cell_count
    assert part.centres_mm.shape == part.normals.shape == (n, 3)
    assert part.areas_mm2.shape == part.paint_mask.shape == (n,)
    np.testing.assert_array_equal(part.cell_values(np.arange(n)), np.arange(n))
    with pytest.raises(InvalidInputError, match="one value per cell"):
        part.cell_values(np.zeros(n + 1))
    with pytest.raises(InvalidInputError, match="mesh part"):
        _ = part.mjcf_path
    assert isinstance(part.mesh, MeshSurface)


def test_ray_hits_the_front_of_the_first_face_only():
    part = mesh_workpiece("tetra", VERTICES, FACES)
    origins = np.array(
        [[5.0, 5.0, 100.0], [5.0, 5.0, -100.0], [100.0, 100.0, 100.0], [10.0, -50.0, 3.0]]
    )
    dirs = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    # From above onto the slanted face; from below onto the base's back; a miss; from -y onto
    # the front of face 1.
    np.testing.assert_array_equal(part.ray_hits(origins, dirs), [True, False, False, True])


@pytest.mark.parametrize(
    ("vertices", "faces", "kwargs", "message"),
    [
        (VERTICES[:, :2], FACES, {}, r"vertices_mm has shape \(5, 2\)"),
        (
            np.where(np.arange(15).reshape(5, 3) == 7, np.nan, VERTICES),
            FACES,
            {},
            "vertex 2 is not finite",
        ),
        (VERTICES, FACES[:, :2], {}, r"faces has shape \(4, 2\)"),
        (VERTICES, np.zeros((0, 3), int), {}, "F >= 1"),
        (VERTICES, FACES.astype(float), {}, "integer vertex indices"),
        (VERTICES, np.array([[0, 1, 5]]), {}, "face 0 uses vertex .* out of range 0..4"),
        (VERTICES, np.array([[0, 1, 2], [-1, 1, 2]]), {}, "face 1 uses vertex"),
        (VERTICES, FACES, {"painted_faces": np.ones(3, bool)}, "4 booleans"),
        (VERTICES, FACES, {"painted_faces": np.ones(4)}, "4 booleans"),
        (VERTICES, FACES, {"cell_mm": 0.0}, "cell size 0.0 mm"),
        (VERTICES, FACES, {"cell_mm": float("nan")}, "cell size nan mm"),
        ([["a", "b", "c"]], FACES, {}, "real numbers"),
    ],
)
def test_malformed_arrays_are_refused(vertices, faces, kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        mesh_workpiece("bad", vertices, faces, **kwargs)


def test_the_cell_limit_is_checked_before_any_cell_is_built(monkeypatch):
    monkeypatch.setattr("twin.paint.workpieces.MAX_CELLS", 1000)
    with pytest.raises(InvalidInputError, match="use a cell size of at least") as caught:
        mesh_workpiece("tetra", VERTICES, FACES, cell_mm=0.5)
    least = float(str(caught.value).rsplit("at least ", 1)[1].split(" mm")[0])
    assert mesh_workpiece("tetra", VERTICES, FACES, cell_mm=least * 1.01).cell_count <= 1000
    monkeypatch.setattr("twin.paint.workpieces.MAX_CELLS", 3)
    with pytest.raises(InvalidInputError, match="the mesh has 4 faces, more than that"):
        mesh_workpiece("tetra", VERTICES, FACES, cell_mm=100.0)
