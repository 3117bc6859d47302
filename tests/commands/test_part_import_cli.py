"""``twin part import`` and ``twin part info`` as processes: formats, units, folders, bad input."""

import json
import struct
import tomllib
from pathlib import Path

import numpy as np
import pytest
import trimesh

from tests.part.part_meshes import box_mesh, grid_sheet, write_mesh


def _info(run_twin, part: str, cwd: Path) -> dict:
    result = run_twin("part", "info", part, "--json", cwd=cwd)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.parametrize("file_type", ["stl", "stl_ascii", "obj", "ply", "glb"])
def test_every_format_imports_to_the_same_part(run_twin, tmp_path, file_type):
    box = box_mesh((600.0, 400.0, 300.0))
    suffix = "stl" if file_type.startswith("stl") else file_type
    source = write_mesh(tmp_path / f"box.{suffix}", box.vertices, box.faces, file_type)
    result = run_twin(
        "part", "import", source.name, "--name", "crate", "--units", "mm", "-o", "crate"
    )
    assert result.returncode == 0, result.stderr
    assert "triangles" in result.stdout and "watertight" in result.stdout
    info = _info(run_twin, "crate", tmp_path)
    assert info["triangles"] == 12 and info["watertight"] is True
    assert info["area_mm2"] == pytest.approx(2 * (600 * 400 + 600 * 300 + 400 * 300))
    assert info["bounds_mm"] == [[-300.0, -200.0, -150.0], [300.0, 200.0, 150.0]]
    assert info["inconsistent_normals_pct"] == 0.0
    part = tomllib.loads((tmp_path / "crate" / "part.toml").read_text())
    assert part["source"] == source.name and part["source_units"] == "mm"
    assert sorted(p.name for p in (tmp_path / "crate").iterdir()) == ["mesh.stl", "part.toml"]


def test_a_gltf_scene_is_flattened_with_its_transforms(run_twin, tmp_path):
    scene = trimesh.Scene()
    scene.add_geometry(box_mesh((100.0, 100.0, 100.0)), node_name="a")
    scene.add_geometry(
        box_mesh((100.0, 100.0, 100.0)),
        node_name="b",
        transform=trimesh.transformations.translation_matrix([500.0, 0.0, 0.0]),
    )
    (tmp_path / "pair.glb").write_bytes(scene.export(file_type="glb"))
    assert (
        run_twin(
            "part", "import", "pair.glb", "--name", "pair", "--units", "mm", "-o", "pair"
        ).returncode
        == 0
    )
    info = _info(run_twin, "pair", tmp_path)
    assert info["triangles"] == 24
    assert info["bounds_mm"] == [[-50.0, -50.0, -50.0], [550.0, 50.0, 50.0]]


@pytest.mark.parametrize(("units", "scale"), [("m", 1000.0), ("in", 25.4), ("mm", 1.0)])
def test_units_convert_to_mm(run_twin, tmp_path, units, scale):
    vertices, faces = grid_sheet((2.0, 1.0), (2, 1))
    write_mesh(tmp_path / "sheet.stl", vertices * 100.0 if units == "mm" else vertices, faces)
    result = run_twin("part", "import", "sheet.stl", "--name", "sheet", "--units", units, "-o", "p")
    assert result.returncode == 0, result.stderr
    size = 100.0 if units == "mm" else scale
    assert _info(run_twin, "p", tmp_path)["bounds_mm"][1][:2] == pytest.approx([2 * size, size])


def test_wobj_and_target_go_into_part_toml_and_the_cell_count_follows_the_faces(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    result = run_twin(
        "part",
        "import",
        "panel.stl",
        "--name",
        "panel",
        "--units",
        "mm",
        "--wobj=-100,900,400,0,1,0,0",
        "--target-um",
        "42",
        "-o",
        "panel",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["wobj"] == {"pos_mm": [-100.0, 900.0, 400.0], "quat": [0.0, 1.0, 0.0, 0.0]}
    assert data["target_um"] == 42.0
    # 4 faces, each 500 x 700 / 2: longest edge sqrt(500^2 + 700^2) = 860 mm -> k = 173 at 5 mm
    assert data["cells"] == 4 * 173**2
    assert _info(run_twin, "panel", tmp_path)["cells"] == data["cells"]
    coarse = run_twin("part", "info", "panel", "--cell-mm", "100", "--json")
    assert json.loads(coarse.stdout)["cells"] == 4 * 9**2


def test_info_prints_a_table_and_takes_a_mesh_file(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "panel.obj", vertices, faces)
    result = run_twin("part", "info", "panel.obj")
    assert result.returncode == 0, result.stderr
    for row in (
        "triangles",
        "area_mm2",
        "bounds_mm",
        "watertight",
        "inconsistent_normals_pct",
        "cells",
    ):
        assert row in result.stdout
    assert "(0, 0, 0) .. (1000, 700, 0)" in result.stdout


def test_an_existing_folder_is_kept_unless_forced(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    args = ("part", "import", "panel.stl", "--name", "panel", "--units", "mm", "-o", "out/panel")
    assert run_twin(*args).returncode == 0
    before = (tmp_path / "out" / "panel" / "part.toml").read_text()
    again = run_twin(*args, "--target-um", "50")
    assert again.returncode == 2 and "exists; --force replaces a part folder" in again.stderr
    assert (tmp_path / "out" / "panel" / "part.toml").read_text() == before
    forced = run_twin(*args, "--target-um", "50", "--force")
    assert forced.returncode == 0, forced.stderr
    assert "target_um = 50.0" in (tmp_path / "out" / "panel" / "part.toml").read_text()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["panel"]  # nothing aside


def test_force_never_replaces_a_folder_that_is_not_a_part(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "notes.txt").write_text("keep me\n")
    result = run_twin(
        "part", "import", "panel.stl", "--name", "panel", "--units", "mm", "-o", "docs", "--force"
    )
    assert result.returncode == 2 and "not a part folder" in result.stderr
    assert (tmp_path / "docs" / "notes.txt").read_text() == "keep me\n"


def _bad(run_twin, tmp_path, name: str, *extra: str):
    result = run_twin("part", "import", name, "--name", "bad", "--units", "mm", "-o", "bad", *extra)
    assert result.returncode == 2, result.stderr
    assert not (tmp_path / "bad").exists(), "nothing may be left behind"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    return result.stderr


def test_not_a_mesh_is_exit_2_naming_the_file(run_twin, tmp_path):
    (tmp_path / "junk.stl").write_bytes(bytes(range(256)) * 8)
    assert "junk.stl: not a mesh" in _bad(run_twin, tmp_path, "junk.stl")
    (tmp_path / "junk.glb").write_bytes(b"not a glb at all" * 10)
    assert "junk.glb: not a mesh trimesh can read" in _bad(run_twin, tmp_path, "junk.glb")
    (tmp_path / "model.step").write_text("ISO-10303-21;\n")
    assert "model.step: not a mesh file: .step" in _bad(run_twin, tmp_path, "model.step")
    assert "No such file" in _bad(run_twin, tmp_path, "missing.stl")


def test_an_empty_mesh_is_exit_2(run_twin, tmp_path):
    (tmp_path / "empty.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 0))
    assert "empty.stl: empty mesh: it holds no triangles" in _bad(run_twin, tmp_path, "empty.stl")
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    assert "points.obj: empty mesh" in _bad(run_twin, tmp_path, "points.obj")


def test_nan_vertices_are_exit_2_naming_the_vertex(run_twin, tmp_path):
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 10 0 0\nv nan 10 0\nf 1 2 3\n")
    assert "nan.obj: vertex 2 is (nan, 10, 0)" in _bad(run_twin, tmp_path, "nan.obj")


def test_wrong_units_are_exit_2_saying_which_units_fit(run_twin, tmp_path):
    vertices, faces = grid_sheet((1200.0, 800.0), (2, 1))
    write_mesh(tmp_path / "door.stl", vertices, faces)
    stderr = _bad(run_twin, tmp_path, "door.stl", "--units", "m")
    assert "1,200,000 mm across in 'm', larger than the booth (8,000 mm)" in stderr
    assert "import it with --units mm" in stderr


def test_too_many_triangles_is_exit_2(run_twin, tmp_path):
    # a binary STL header claiming 5,000,001 triangles with their records
    count = 5_000_001
    record = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    with open(tmp_path / "huge.stl", "wb") as handle:
        handle.write(b"\0" * 80 + struct.pack("<I", count))
        handle.write(record * count)
    assert "5,000,001 triangles: a part may have at most 5,000,000" in _bad(
        run_twin, tmp_path, "huge.stl"
    )


def test_degenerate_faces_are_dropped_with_a_warning(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    faces = np.concatenate((faces, [[0, 0, 1], [0, 2, 4]]))  # a repeated vertex; collinear
    (tmp_path / "sheet.obj").write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)
    )
    result = run_twin("part", "import", "sheet.obj", "--name", "sheet", "--units", "mm", "-o", "s")
    assert result.returncode == 0, result.stderr
    assert (
        "warning: sheet.obj: 2 degenerate or zero-area faces dropped (the first: face 4)"
        in result.stderr
    )
    assert _info(run_twin, "s", tmp_path)["triangles"] == 4


def test_inconsistent_normals_are_a_warning_with_the_share(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (4, 4))
    faces = faces.copy()
    faces[3] = faces[3][::-1]
    write_mesh(tmp_path / "sheet.ply", vertices, faces)
    result = run_twin("part", "import", "sheet.ply", "--name", "sheet", "--units", "mm", "-o", "s")
    assert result.returncode == 0, result.stderr
    assert "inconsistent normals: 3.12 % of the faces (the first: face 3)" in result.stderr
    assert "the painted side follows each face's own normal" in result.stderr
    assert _info(run_twin, "s", tmp_path)["inconsistent_normals_pct"] == pytest.approx(3.125)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--name", "Car Door"), "--name 'Car Door': a part name is lower-case"),
        (("--name", "box"), "--name 'box': that is a built-in part's name"),
        (("--target-um", "-3"), "--target-um = -3.0: must be a finite number > 0"),
        (("--wobj", "1,2,3"), "--wobj '1,2,3': expected 7 comma-separated numbers"),
    ],
)
def test_bad_options_are_exit_2(run_twin, tmp_path, args, message):
    vertices, faces = grid_sheet((1000.0, 700.0), (2, 1))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    base = {"--name": "panel", "--units": "mm", "-o": "out"}
    base.update(dict(zip(args[::2], args[1::2], strict=True)))
    result = run_twin("part", "import", "panel.stl", *[x for kv in base.items() for x in kv])
    assert result.returncode == 2 and message in result.stderr
    assert not (tmp_path / "out").exists()


def test_info_of_a_built_in_part_or_an_unknown_one_is_exit_2(run_twin):
    built_in = run_twin("part", "info", "box")
    assert built_in.returncode == 2 and "built-in analytic part" in built_in.stderr
    unknown = run_twin("part", "info", "teapot")
    assert unknown.returncode == 2
    assert (
        "unknown workpiece 'teapot'; known: flat_panel, box, curved_panel, angle_bracket"
        in unknown.stderr
    )
    assert "a part folder (a folder with part.toml" in unknown.stderr and ".stl" in unknown.stderr
