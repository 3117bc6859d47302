"""The mesh checks of twin.part: winding agreement, watertightness, degenerate faces, sizes."""

import numpy as np
import pytest

from tests.part.part_meshes import box_mesh, grid_sheet
from twin.exceptions import FileFormatError
from twin.part.mesh_checks import MAX_TRIANGLES, check_mesh, check_triangle_count
from twin.part.mesh_topology import edge_topology, merged_vertices


def test_a_sheet_agrees_with_itself_and_is_open():
    vertices, faces = grid_sheet()
    topology = edge_topology(faces, len(vertices))
    assert not topology.watertight
    assert topology.disagreeing_share == 0.0


def test_a_box_is_watertight_once_its_stl_vertices_are_merged():
    box = box_mesh()
    corners = np.asarray(box.vertices)[np.asarray(box.faces)].reshape(-1, 3)  # STL: 3 per face
    faces = np.arange(len(corners)).reshape(-1, 3)
    assert not edge_topology(faces, len(corners)).watertight
    vertices, merged = merged_vertices(corners, faces)
    topology = edge_topology(merged, len(vertices))
    assert topology.watertight and topology.disagreeing_share == 0.0


def test_one_flipped_face_counts_alone():
    vertices, faces = grid_sheet(cells=(4, 4))
    faces = faces.copy()
    faces[5] = faces[5][::-1]
    topology = edge_topology(faces, len(vertices))
    assert np.flatnonzero(topology.disagreeing).tolist() == [5]
    assert topology.disagreeing_share == pytest.approx(1 / len(faces))


def test_a_flipped_half_counts_as_the_smaller_share_at_the_seam():
    vertices, faces = grid_sheet(cells=(4, 4))
    faces = faces.copy()
    faces[:2] = faces[:2, ::-1]
    topology = edge_topology(faces, len(vertices))
    assert 0 < topology.disagreeing.sum() <= 2


def test_check_mesh_converts_units_and_merges_vertices():
    vertices, faces = grid_sheet((1.0, 0.7), (2, 2))
    checked = check_mesh(vertices, faces, "m", "sheet.stl")
    assert np.ptp(checked.vertices_mm, axis=0)[:2] == pytest.approx((1000.0, 700.0))
    assert checked.warnings == ()


def test_degenerate_faces_are_dropped_with_their_count_and_first_index():
    vertices, faces = grid_sheet(cells=(2, 2))
    faces = np.concatenate((faces, [[0, 0, 1], [0, 1, 2]]))  # a repeated vertex; collinear
    checked = check_mesh(vertices, faces, "mm", "sheet.stl")
    assert len(checked.faces) == len(faces) - 2
    assert any(
        "2 degenerate or zero-area faces dropped (the first: face 8)" in w for w in checked.warnings
    )


def test_inconsistent_normals_warn_with_the_share_and_the_painted_side():
    vertices, faces = grid_sheet(cells=(4, 4))
    faces = faces.copy()
    faces[3] = faces[3][::-1]
    (warning,) = check_mesh(vertices, faces, "mm", "sheet.stl").warnings
    assert "inconsistent normals: 3.12 % of the faces (the first: face 3)" in warning
    assert "the painted side follows each face's own normal" in warning


def test_nan_vertices_name_the_first_vertex():
    vertices, faces = grid_sheet(cells=(2, 2))
    vertices = vertices.copy()
    vertices[4, 1] = np.nan
    with pytest.raises(FileFormatError, match=r"sheet.obj: vertex 4 is \(500, nan, 0\)"):
        check_mesh(vertices, faces, "mm", "sheet.obj")


def test_a_part_too_large_for_the_booth_says_which_units_fit():
    vertices, faces = grid_sheet((1000.0, 700.0))
    with pytest.raises(FileFormatError, match=r"1,000,000 mm across in 'm'.*--units mm"):
        check_mesh(vertices, faces, "m", "door.stl")


def test_a_tiny_part_is_a_warning_naming_the_fitting_units():
    vertices, faces = grid_sheet((1.0, 0.7), (1, 1))
    (warning,) = check_mesh(vertices, faces, "mm", "door.stl").warnings
    assert "only 1 mm across in 'mm'" in warning and "--units m" in warning


def test_no_face_with_an_area_is_an_error():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(FileFormatError, match="no face has an area"):
        check_mesh(vertices, np.array([[0, 1, 2]]), "mm", "line.stl")


def test_triangle_counts_outside_the_limits_are_errors():
    with pytest.raises(FileFormatError, match="empty mesh"):
        check_triangle_count(0, "x.stl")
    with pytest.raises(
        FileFormatError, match="5,000,001 triangles: a part may have at most 5,000,000"
    ):
        check_triangle_count(MAX_TRIANGLES + 1, "x.stl")
    check_triangle_count(MAX_TRIANGLES, "x.stl")
