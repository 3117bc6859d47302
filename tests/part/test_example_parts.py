"""The example parts of ``assets/parts/``: reproducible, sound meshes, true READMEs, reachable.

Each folder is what ``assets/parts/make_parts.py`` writes (part.toml, mesh.stl, README.md and
face_labels.txt where a mask needs it). The reach check here samples its own points (trimesh's
sampler, its own seed) and builds its own gun frames, so it does not repeat the script's
figure but checks the placement independently: with the TCP at the brushes' 250 mm standoff
along the face normal and the gun spraying square to the surface, at most
MAX_UNREACHABLE_SHARE of the painted surface may be out of reach (the extreme edges: the
chair's rolled top edge is where the arm runs out first).
"""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import trimesh

from twin.pose import Pose
from twin.robot import Kinematic
from twin.rotations import axis_angle_to_quat, matrix_to_quat, quat_multiply, quat_to_matrix

REPO = Path(__file__).resolve().parents[2]
PARTS = REPO / "assets" / "parts"
SCRIPT = PARTS / "make_parts.py"
NAMES = ("cabinet", "car_door", "chair_shell")
STANDOFF_MM = 250.0
SAMPLES = 300
SEED = 20260516
ROLLS = 12
MAX_UNREACHABLE_SHARE = 0.02
MAX_STL_BYTES = 2_000_000


def _readme(name: str) -> str:
    return (PARTS / name / "README.md").read_text(encoding="utf-8")


def _row(name: str, key: str) -> str:
    found = re.search(rf"^\| {re.escape(key)} \| (.+) \|$", _readme(name), re.MULTILINE)
    assert found, f"{name}/README.md has no row {key!r}"
    return found.group(1)


def _toml(name: str) -> dict:
    return tomllib.loads((PARTS / name / "part.toml").read_text(encoding="utf-8"))


def _mesh(name: str) -> trimesh.Trimesh:
    mesh = trimesh.load(PARTS / name / "mesh.stl", file_type="stl", force="mesh")
    assert isinstance(mesh, trimesh.Trimesh)
    return mesh


def _painted(name: str, face_count: int) -> np.ndarray:
    """(F,) True where no mask of part.toml takes the face (the parts use label masks only)."""
    painted = np.ones(face_count, dtype=bool)
    for mask in _toml(name).get("mask", []):
        assert mask["kind"] == "labels", mask
        labels = (PARTS / name / mask["file"]).read_text(encoding="utf-8").splitlines()
        assert len(labels) == face_count
        painted &= ~np.isin(np.array(labels), mask["exclude"])
    return painted


def _wobj(name: str) -> Pose:
    wobj = _toml(name)["wobj"]
    return Pose.from_arrays(wobj["pos_mm"], wobj["quat"], f"{name}/part.toml [wobj]")


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("parts")
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return out


@pytest.mark.slow
def test_the_script_reproduces_the_checked_in_folders_byte_for_byte(regenerated):
    folders = sorted(p.name for p in PARTS.iterdir() if p.is_dir() and p.name != "__pycache__")
    assert folders == sorted(NAMES)
    for name in NAMES:
        checked = sorted(p.name for p in (PARTS / name).iterdir())
        assert sorted(p.name for p in (regenerated / name).iterdir()) == checked, name
        for file in checked:
            fresh = (regenerated / name / file).read_bytes()
            assert fresh == (PARTS / name / file).read_bytes(), f"{name}/{file} differs"


def test_the_script_refuses_an_unknown_part_name(tmp_path):
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "-o", str(tmp_path), "sofa"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2
    assert "unknown parts ['sofa']" in done.stderr
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("name", NAMES)
def test_the_stl_is_binary_small_and_its_header_carries_no_name_or_time(name):
    data = (PARTS / name / "mesh.stl").read_bytes()
    assert data[:80] == bytes(80)
    faces = int.from_bytes(data[80:84], "little")
    assert len(data) == 84 + 50 * faces
    assert len(data) < MAX_STL_BYTES


@pytest.mark.parametrize("name", NAMES)
def test_part_toml_follows_the_part_folder_format(name):
    data = _toml(name)
    assert data["format"] == "paint-twin part v1"
    assert data["name"] == name and re.fullmatch(r"[a-z0-9_]+", name)
    assert data["mesh"] == "mesh.stl" and data["source_units"] == "mm"
    assert data["target_um"] > 0
    assert f"{data['target_um']:g} µm NDFT" in _row(name, "Coating target")
    _wobj(name)  # a finite position and a unit quaternion
    for mask in data.get("mask", []):
        assert (PARTS / name / mask["file"]).is_file()


@pytest.mark.parametrize("name", NAMES)
def test_the_mesh_is_sound_and_its_readme_figures_are_true(name):
    mesh = _mesh(name)
    painted = _painted(name, len(mesh.faces))
    assert mesh.is_winding_consistent
    assert mesh.area_faces.min() > 0.01  # no degenerate faces
    assert int(_row(name, "Triangles")) == len(mesh.faces) < 40_000
    assert int(_row(name, "Vertices")) == len(mesh.vertices)
    assert _row(name, "Closed (watertight)") == ("yes" if mesh.is_watertight else "no")
    area = re.fullmatch(r"(\d+) mm² \(.*, (\d+) faces\)", _row(name, "Painted area"))
    assert area, _row(name, "Painted area")
    assert abs(float(mesh.area_faces[painted].sum()) - int(area.group(1))) <= 0.5
    assert int(area.group(2)) == int(painted.sum())
    lengths = mesh.edges_unique_length
    assert lengths.min() > 0.5 and 20.0 < lengths.max() < 60.0  # a CAD export's range


def test_the_cabinet_is_a_closed_solid_with_an_inside_corner():
    mesh = _mesh("cabinet")
    assert mesh.is_watertight and mesh.volume > 0  # outward normals: the cavity is the outside
    labels = np.array((PARTS / "cabinet" / "face_labels.txt").read_text().splitlines())
    inside = mesh.face_normals[labels == "inside"]
    # Back, sides, top and bottom: five inner faces, normals into the cavity, meeting at 90 deg.
    directions = {tuple(np.round(n).astype(int).tolist()) for n in inside}
    assert directions == {(0, 0, 1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)}
    assert np.abs(np.abs(inside).max(axis=1) - 1.0).max() < 1e-6
    centres = mesh.triangles_center[labels == "inside"]
    assert np.all(centres[:, 2] > 0.0)  # and none on the outside
    assert _painted("cabinet", len(mesh.faces))[labels == "outside"].sum() == 0


@pytest.mark.parametrize("name", NAMES)
def test_the_painted_side_faces_the_robot(name):
    mesh = _mesh(name)
    painted = _painted(name, len(mesh.faces))
    weights = mesh.area_faces[painted, None]
    mean_normal = np.sum(mesh.face_normals[painted] * weights, axis=0) / weights.sum()
    in_base = quat_to_matrix(_wobj(name).quat) @ mean_normal
    assert in_base[0] < -0.25, in_base  # the robot stands at the base origin, the part at +x


def _gun_frames(normals: np.ndarray) -> np.ndarray:
    """Quaternions (N, ROLLS, 4): TCP z against the normal, ROLLS rolls about it."""
    spray = -normals
    up = np.where(np.abs(spray[:, 1:2]) > 0.9, [[0.0, 0.0, 1.0]], [[0.0, 1.0, 0.0]])
    x_axis = np.cross(up, spray)
    x_axis /= np.linalg.norm(x_axis, axis=1, keepdims=True)
    frames = matrix_to_quat(np.stack((x_axis, np.cross(spray, x_axis), spray), axis=-1))
    rolls = axis_angle_to_quat((0.0, 0.0, 1.0), np.linspace(0.0, 2.0 * np.pi, ROLLS, False))
    rolled = quat_multiply(frames[:, None, :], rolls[None, :, :])
    return rolled / np.linalg.norm(rolled, axis=-1, keepdims=True)


@pytest.mark.parametrize("name", NAMES)
def test_the_arm_paints_the_part_square_at_the_standoff(name):
    mesh = _mesh(name)
    painted = _painted(name, len(mesh.faces))
    points, faces = trimesh.sample.sample_surface(
        mesh, SAMPLES, face_weight=mesh.area_faces * painted, seed=SEED
    )
    assert painted[faces].all()
    normals = mesh.face_normals[faces]
    quat = _gun_frames(normals).reshape(-1, 4)
    pos = np.repeat(points + STANDOFF_MM * normals, ROLLS, axis=0)
    ok = Kinematic(wobj=_wobj(name)).check_many(pos, quat).ok.reshape(SAMPLES, ROLLS)
    reached = ok.any(axis=1)
    missed = points[~reached]
    assert reached.mean() >= 1.0 - MAX_UNREACHABLE_SHARE, missed
    claim = re.search(r"Reach: (\d+) of (\d+) points", _readme(name))
    assert claim and int(claim.group(1)) >= (1.0 - MAX_UNREACHABLE_SHARE) * int(claim.group(2))
