"""``--part`` in every command: a built-in name, a part folder or a mesh file; unknown: exit 2."""

import json

import pytest

from tests.part.part_meshes import grid_sheet, write_mesh
from tests.teach.conftest import script_text
from tests.teach.test_teach_cli import ONLINE_FOLLOW
from tests.viewer.test_png import read_png_rgb
from twin.pose import Pose
from twin.teach import read_recording
from twin.viewer import PART
from twin.viewer.rrd import read_rrd_summary

GOLDEN = "tests/golden/offline_flat_panel/recording.csv"
PART_WOBJ = Pose((1100.0, 400.0, 350.0), (0.5, 0.5, -0.5, -0.5))


def _panel_folder(run_twin, tmp_path) -> str:
    vertices, faces = grid_sheet((1000.0, 700.0), (4, 4))
    write_mesh(tmp_path / "panel.stl", vertices, faces)
    wobj = ",".join(f"{v:g}" for v in (*PART_WOBJ.pos_mm, *PART_WOBJ.quat))
    argv = ("panel.stl", "--name", "panel", "--units", "mm", f"--wobj={wobj}", "-o", "panel")
    result = run_twin("part", "import", *argv)
    assert result.returncode == 0, result.stderr
    return str(tmp_path / "panel")


def _teach_offline(run_twin, folder: str, output: str, *extra: str):
    tracker = ("--tracker", "sim:flat_panel_raster", "--checker", "none", "--duration-s", "10")
    result = run_twin("teach", "offline", *tracker, "--part", folder, *extra, "-o", output)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize(
    "argv",
    [
        ("score", GOLDEN),
        ("view", GOLDEN, "-o", "x.rrd"),
        ("compare", GOLDEN, GOLDEN),
        ("controller", "--program", "egm-joint", "--duration-s", "0.1"),
        ("rehearse", "offline_flat_panel", "--headless"),
        ("teach", "offline", "--tracker", "sim:flat_panel_raster", "-o", "r.csv"),
        ("rapid", "build", GOLDEN, "-o", "p.mod", "--json"),
        ("rapid", "import", "p.mod", "-o", "r.csv"),
    ],
)
def test_an_unknown_part_is_exit_2_with_the_forms(run_twin, tmp_path, request, argv):
    root = request.config.rootpath
    argv = tuple(str(root / a) if a == GOLDEN else a for a in argv)
    result = run_twin(*argv, "--part", "teapot")
    assert result.returncode == 2, result.stderr
    assert "unknown workpiece 'teapot'; known: flat_panel, box, curved_panel, angle_bracket" in (
        result.stderr
    )
    assert "a part folder (a folder with part.toml" in result.stderr
    assert not (tmp_path / "r.csv").exists() and not (tmp_path / "out").exists()


def test_teach_offline_takes_the_part_s_work_object(run_twin, tmp_path):
    folder = _panel_folder(run_twin, tmp_path)
    _teach_offline(run_twin, folder, "rec.csv")
    assert read_recording(tmp_path / "rec.csv").meta.wobj == PART_WOBJ
    _teach_offline(run_twin, folder, "given.csv", "--wobj=1200,500,300,0.5,0.5,-0.5,-0.5")
    assert read_recording(tmp_path / "given.csv").meta.wobj.pos_mm == (1200.0, 500.0, 300.0)


def test_teach_online_runs_in_the_part_s_booth_and_warns_about_its_mesh(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (4, 4))
    faces = faces.copy()
    faces[3] = faces[3][::-1]
    write_mesh(tmp_path / "sheet.stl", vertices, faces)
    script = tmp_path / "follow.toml"
    script.write_text(script_text(ONLINE_FOLLOW, start="[0, 0, 0]"))
    result = run_twin(
        "teach",
        "online",
        "--controller",
        "twin://",
        "--tracker",
        f"sim:{script}",
        "--part",
        "sheet.stl",
        "--brush",
        "2",
        "-o",
        "online.csv",
    )
    assert result.returncode == 0, result.stderr
    assert "twin teach: warning: sheet: inconsistent normals: 3.12 % of the faces" in result.stderr
    recording = read_recording(tmp_path / "online.csv")
    assert recording.meta.wobj.pos_mm == (1200.0, 500.0, 300.0)  # a mesh file: the default
    assert len(recording) > 400


def test_a_program_scored_with_a_seed_runs_in_its_part_s_booth(run_twin, request):
    # --seed made a controller configuration of its own, in the default booth: the box program
    # sprayed beside the box (0 % coverage)
    program = request.config.rootpath / "tests" / "golden" / "rapid" / "box_point_to_point.mod"
    result = run_twin("score", str(program), "--part", "box", "--seed", "3", "--json")
    assert result.returncode == 0, result.stderr
    score = json.loads(result.stdout)
    assert score["workpiece"] == "box" and score["coverage_pct"] > 10.0 and score["seed"] == 3


def test_a_mesh_part_is_viewed_and_rehearsed(run_twin, tmp_path, request):
    folder = _panel_folder(run_twin, tmp_path)
    golden = str(request.config.rootpath / GOLDEN)
    view = ("view", golden, "--part", folder, "-o", "x.rrd", "--png", "dft.png", "--json")
    result = run_twin(*view)
    assert result.returncode == 0, result.stderr
    facts = json.loads(result.stdout)
    assert facts["score"]["workpiece"] == "panel" and facts["score"]["coverage_pct"] > 10.0
    part = read_rrd_summary(tmp_path / "x.rrd").entities["/" + PART]
    assert {"Mesh3D:vertex_positions", "Mesh3D:triangle_indices"} <= part.static
    assert "Mesh3D:vertex_colors" in part.timed and part.timed_rows == facts["keyframes"] + 1
    assert read_png_rgb((tmp_path / "dft.png").read_bytes()).shape[1] > 900
    rehearse = ("rehearse", "offline_flat_panel", "--part", folder, "--headless", "--out", "out")
    result = run_twin(*rehearse, "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["score"]["workpiece"] == "panel"
    part = read_rrd_summary(tmp_path / "out" / "session.rrd").entities["/" + PART]
    assert "Mesh3D:vertex_colors" in part.timed
    assert read_png_rgb((tmp_path / "out" / "dft.png").read_bytes()).shape[1] > 900
