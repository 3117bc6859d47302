"""Resolving --part: built-in names, part folders (part.toml, masks), mesh files; the specs."""

import numpy as np
import pytest

from tests.part.part_meshes import grid_sheet, write_mesh
from twin.exceptions import FileFormatError, InvalidInputError
from twin.paint.coating_spec import CoatingSpec, spec_for_part
from twin.part import DEFAULT_WOBJ, PART_FILE, import_part, part_definition
from twin.part.part_import import ImportRequest
from twin.pose import Pose
from twin.robot import load_robot

PART_TOML = """format = "paint-twin part v1"
name = "panel"
mesh = "mesh.stl"
source = "panel.stl"
source_units = "mm"
target_um = 40.0

[wobj]
pos_mm = [1000.0, 0.0, 500.0]
quat = [1.0, 0.0, 0.0, 0.0]
"""


@pytest.fixture
def panel_folder(tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (10, 7))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    import_part(ImportRequest(tmp_path / "panel.stl", "panel", "mm", tmp_path / "panel"))
    return tmp_path / "panel"


def test_built_in_parts_keep_their_scene_spec_and_work_object():
    box = part_definition("box")
    assert (box.mesh, box.geometry, box.scene, box.target_um) == (None, None, "scene_box.xml", 30.0)
    assert box.wobj == load_robot("scene_box.xml").T_base_wobj()
    assert box.coating_spec() is spec_for_part("box")
    assert part_definition("angle_bracket").scene == "scene.xml"


def test_the_default_work_object_is_the_flat_panel_scene_s():
    scene = load_robot("scene.xml").T_base_wobj()
    np.testing.assert_allclose(DEFAULT_WOBJ.pos_mm, scene.pos_mm, atol=1e-9)
    np.testing.assert_allclose(DEFAULT_WOBJ.quat, scene.quat, atol=1e-9)


def test_a_folder_gives_its_mesh_placement_target_and_spec(panel_folder):
    (panel_folder / PART_FILE).write_text(PART_TOML)
    part = part_definition(str(panel_folder))
    assert part.name == "panel" and part.folder == panel_folder and part.scene == "scene.xml"
    assert part.wobj == Pose((1000.0, 0.0, 500.0), (1.0, 0.0, 0.0, 0.0))
    assert part.geometry is not None and part.geometry.wobj == part.wobj
    assert len(part.mesh.faces) == 140 and part.painted_faces is None
    assert part.coating_spec() == CoatingSpec(ndft_um=40.0)
    assert part.resolved_target_um(55.0) == 55.0


def test_a_mesh_file_is_in_mm_at_the_default_work_object(tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "Car Door.obj", vertices, faces)
    part = part_definition(str(tmp_path / "Car Door.obj"))
    assert part.name == "car_door" and part.wobj == DEFAULT_WOBJ and part.target_um == 30.0
    write_mesh(tmp_path / "box.stl", vertices, faces)
    assert part_definition(str(tmp_path / "box.stl")).name == "box_mesh"  # never a built-in's


def test_masks_leave_faces_unpainted(panel_folder):
    labels = ["flange" if k % 7 == 0 else "skin" for k in range(140)]
    (panel_folder / "labels.txt").write_text("\n".join(labels) + "\n")
    masks = """
[[mask]]
kind = "box"
min_mm = [0.0, 0.0, -1.0]
max_mm = [100.0, 700.0, 1.0]

[[mask]]
kind = "labels"
file = "labels.txt"
exclude = ["flange"]
"""
    (panel_folder / PART_FILE).write_text(PART_TOML + masks)
    part = part_definition(str(panel_folder))
    centroids = part.mesh.triangles_center
    expected = ~(centroids[:, 0] <= 100.0) & ~np.array([label == "flange" for label in labels])
    np.testing.assert_array_equal(part.painted_faces, expected)
    cone = '\n[[mask]]\nkind = "normal_cone"\naxis = [0.0, 0.0, 2.0]\nhalf_angle_deg = 10.0\n'
    (panel_folder / PART_FILE).write_text(PART_TOML + cone)
    assert not part_definition(str(panel_folder)).painted_faces.any()  # all face +z


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (PART_TOML.replace("v1", "v9"), "format = 'paint-twin part v9'"),
        (PART_TOML.replace('name = "panel"\n', ""), "missing name"),
        ("colour = 1\n" + PART_TOML, "unknown colour"),
        (PART_TOML + "colour = 1\n", "[wobj]: expected exactly pos_mm and quat"),
        (PART_TOML.replace('"panel"', '"Panel"', 1), "a part name is lower-case"),
        (PART_TOML.replace('"panel"', '"box"', 1), "name 'box' is a built-in part's"),
        (PART_TOML.replace("40.0", "0.0"), "target_um = 0.0: must be a finite number > 0"),
        (PART_TOML.replace('"mm"', '"ft"'), "source_units = 'ft'"),
        (PART_TOML.replace('"mesh.stl"', '"../mesh.stl"'), "a file name in the folder"),
        (PART_TOML.replace("[1.0, 0.0, 0.0, 0.0]", "[2.0, 0.0, 0.0, 0.0]"), "wobj.quat"),
        (PART_TOML + '[[mask]]\nkind = "sphere"\n', "mask 1: kind 'sphere'"),
        (PART_TOML + '[[mask]]\nkind = "box"\nmin_mm = [0.0, 0.0, 0.0]\n', "missing max_mm"),
        (
            PART_TOML
            + '[[mask]]\nkind = "normal_cone"\naxis = [0.0, 0.0, 0.0]\nhalf_angle_deg = 5\n',
            "mask 1.axis: must not be zero",
        ),
        (PART_TOML + "name = [", "not valid TOML"),
    ],
)
def test_bad_part_files_name_the_file_and_the_key(panel_folder, text, message):
    (panel_folder / PART_FILE).write_text(text)
    with pytest.raises((FileFormatError, InvalidInputError), match=r"part\.toml") as info:
        part_definition(str(panel_folder))
    assert message in str(info.value)


def test_a_label_file_of_the_wrong_length_is_named(panel_folder):
    (panel_folder / "labels.txt").write_text("skin\n" * 3)
    mask = '[[mask]]\nkind = "labels"\nfile = "labels.txt"\nexclude = ["x"]\n'
    (panel_folder / PART_FILE).write_text(PART_TOML + mask)
    with pytest.raises(FileFormatError, match=r"labels.txt: 3 labels for 140 faces"):
        part_definition(str(panel_folder))


def test_unknown_parts_list_the_built_in_ones_and_the_forms(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt").write_text("x\n")
    for spec in ("teapot", str(tmp_path / "empty"), str(tmp_path / "notes.txt")):
        with pytest.raises(InvalidInputError, match="unknown workpiece") as info:
            part_definition(spec)
        assert "flat_panel, box, curved_panel, angle_bracket" in str(info.value)
        assert "part.toml" in str(info.value) and ".glb" in str(info.value)


def test_a_part_of_ones_own_has_the_default_spec_around_its_target():
    assert spec_for_part("car_door", 35.0) == CoatingSpec(ndft_um=35.0)
    with pytest.raises(InvalidInputError, match="unknown workpiece 'car_door'"):
        spec_for_part("car_door")
    with pytest.raises(InvalidInputError, match="target_um"):
        spec_for_part("car_door", -1.0)
