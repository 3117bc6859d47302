"""Offscreen snapshots (twin.viewer.snapshot, ``twin view --snapshot``): real MuJoCo EGL renders.

MuJoCo picks its OpenGL backend when it is first imported, and this test process imported it
long ago, so every render runs in a fresh Python with ``MUJOCO_GL`` set as the case needs.
"""

import ctypes.util
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tests.viewer.test_png import read_png_rgb
from twin.exceptions import InvalidInputError
from twin.paint import load_workpiece
from twin.pose import Pose
from twin.robot import DEFAULT_GUN, fk_pose, get_variant
from twin.teach.recording import write_recording
from twin.viewer.colormap import brush_colors, dft_colors
from twin.viewer.snapshot import (
    SnapshotCamera,
    recording_joints_rad,
    render_snapshot_image,
    snapshot_sample,
)

TARGET_UM = 30.0
WIDTH_PX, HEIGHT_PX = 160, 120
TIMEOUT_S = 60

needs_egl = pytest.mark.skipif(
    not sys.platform.startswith("linux") or ctypes.util.find_library("EGL") is None,
    reason="offscreen rendering needs Linux with libEGL (apt-get install libegl1)",
)

# Left half of the flat panel (x_wobj < 500 mm) at the target, right half at 1.5 x target;
# a camera 500 mm in front of the painted face looking straight at it (world +x; the image's
# right is world -y = work-object +x) and the robot turned away (joint 1 at 90 deg). The second
# picture moves the work object 2 m aside: the scene's own panel must not be drawn there.
RENDER_SCRIPT = """
import sys
import numpy as np
from twin.paint import load_workpiece, mesh_workpiece
from twin.pose import Pose
from twin.viewer.snapshot import SnapshotCamera, render_snapshot
{part}
film = np.where(wp.centres_mm[:, 0] < 500.0, {target}, 1.5 * {target})
common = dict(
    target_um={target}, q_rad=np.deg2rad([90, 0, 0, 0, 30, 0]), width_px={width},
    height_px={height},
    camera=SnapshotCamera(0.0, 0.0, distance_mm=500.0, lookat_mm=(1200.0, 0.0, 650.0)),
)
path = dict(tcp_path_mm=[[100.0, 350.0, 250.0], [900.0, 350.0, 250.0]], tcp_brush=[1, 1])
render_snapshot(sys.argv[1], wp, film, **path, **common)
aside = Pose((1200.0, 2500.0, 300.0), (0.5, 0.5, -0.5, -0.5))
render_snapshot(sys.argv[2], wp, film, wobj=aside, **common)
"""


def _run(args, mujoco_gl, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("MUJOCO_GL", None)
    if mujoco_gl is not None:
        env["MUJOCO_GL"] = mujoco_gl
    return subprocess.run(
        [sys.executable, *args],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
    )


def _cli(args, mujoco_gl, tmp_path):
    return _run(["-m", "twin.cli", *args], mujoco_gl, tmp_path)


@pytest.fixture
def recording_csv(tmp_path, recording):
    path = tmp_path / "rec.csv"
    write_recording(path, recording)
    return path


def _close(region, rgb, rel=0.10, abs_=8.0):
    """Every pixel of ``region`` within rel x colour + abs_ of ``rgb`` (lighting ~1.05 head-on)."""
    diff = np.abs(region.reshape(-1, 3).astype(float) - np.asarray(rgb, float))
    return bool(np.all(diff <= rel * np.asarray(rgb, float) + abs_))


# The flat panel as a mesh of 20 x 14 grid squares (two triangles each), under the flat panel's
# name (its booth): its film is drawn as the mesh's own triangles.
MESH_PANEL = f"""
sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
from tests.paint.meshes import rectangle
wp = mesh_workpiece("flat_panel", *rectangle((0, 0, 0), (1000, 0, 0), (0, 700, 0), 20, 14))
"""


@needs_egl
@pytest.mark.parametrize(
    "part", ['wp = load_workpiece("flat_panel")', MESH_PANEL], ids=["tiles", "mesh"]
)
def test_the_painted_tiles_show_the_colours_of_their_film(tmp_path, part):
    png, aside_png = tmp_path / "snap.png", tmp_path / "aside.png"
    script = textwrap.dedent(RENDER_SCRIPT).format(
        part=part, target=TARGET_UM, width=WIDTH_PX, height=HEIGHT_PX
    )
    done = _run(["-c", script, str(png), str(aside_png)], "egl", tmp_path)
    assert done.returncode == 0, done.stderr
    image = read_png_rgb(png.read_bytes())
    assert image.shape == (HEIGHT_PX, WIDTH_PX, 3)
    at_target, heavy = dft_colors([TARGET_UM, 1.5 * TARGET_UM], TARGET_UM)
    assert _close(image[15:45, 15:65], at_target)  # left half of the view, above the path
    assert _close(image[15:45, 95:145], heavy)  # right half
    assert _close(image[75:105, 15:65], at_target) and _close(image[75:105, 95:145], heavy)
    path_row = image[HEIGHT_PX // 2 - 3 : HEIGHT_PX // 2 + 3]  # the stroke at y_wobj = 350 mm
    blue = brush_colors(1)
    assert np.any(np.all(np.abs(path_row.astype(int) - blue) <= 0.15 * blue + 8, axis=-1))
    assert not list(tmp_path.glob("*.tmp*"))  # written atomically, no temp file left
    aside = read_png_rgb(aside_png.read_bytes())
    assert aside.shape == image.shape
    assert aside[15:45].max() < 40  # the sky behind: neither film nor the scene's panel


@needs_egl
def test_twin_view_snapshot_renders_the_replayed_recording(tmp_path, recording_csv):
    png = tmp_path / "snap.png"
    args = ["view", str(recording_csv), "--part", "flat_panel", "--snapshot", str(png)]
    done = _cli([*args, "--snapshot-size", f"{WIDTH_PX}x{HEIGHT_PX}", "--json"], None, tmp_path)
    assert done.returncode == 0, done.stderr
    facts = json.loads(done.stdout)
    assert facts["snapshot"] == str(png) and facts["snapshot_pose"] == "closed-form IK"
    assert facts["rrd"] == str(recording_csv.with_suffix(".rrd"))  # the .rrd is built as before
    image = read_png_rgb(png.read_bytes())
    assert image.shape == (HEIGHT_PX, WIDTH_PX, 3)
    spread = image.max(axis=-1).astype(int) - image.min(axis=-1)
    assert np.count_nonzero(spread > 80) > 0.005 * image.shape[0] * image.shape[1]  # film, path


def test_an_unknown_backend_is_a_clear_error(tmp_path, recording_csv):
    args = ["view", str(recording_csv), "--part", "flat_panel", "--snapshot", "s.png"]
    done = _cli(args, "no_such_backend", tmp_path)
    assert done.returncode == 2
    assert "MUJOCO_GL='no_such_backend'" in done.stderr and "MUJOCO_GL=egl" in done.stderr
    assert "libegl1 libgl1-mesa-dri" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "s.png").exists()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="GLFW needs X11 on Linux")
def test_no_opengl_context_is_a_clear_error(tmp_path, recording_csv):
    # GLFW without a display: MuJoCo imports, but no OpenGL context can be made.
    args = ["view", str(recording_csv), "--part", "flat_panel", "--snapshot", "s.png"]
    done = _cli(args, "glfw", tmp_path)
    assert done.returncode == 2
    assert "no OpenGL context with MUJOCO_GL='glfw'" in done.stderr
    assert "libegl1 libgl1-mesa-dri" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "s.png").exists()
    assert not recording_csv.with_suffix(".rrd").exists()  # checked before the replay


def test_snapshot_of_an_rrd_is_refused(tmp_path):
    done = _cli(["view", str(tmp_path / "s.rrd"), "--snapshot", "s.png"], None, tmp_path)
    assert done.returncode == 2 and "--snapshot renders a recording" in done.stderr


def test_bad_inputs_are_named_before_anything_renders():
    wp = load_workpiece("flat_panel")
    film = np.zeros(wp.cell_count)
    with pytest.raises(InvalidInputError, match="dft_um: shape"):
        render_snapshot_image(wp, film[:-1], target_um=TARGET_UM)
    with pytest.raises(InvalidInputError, match="dft_um: every value"):
        render_snapshot_image(wp, np.full(wp.cell_count, np.nan), target_um=TARGET_UM)
    with pytest.raises(InvalidInputError, match="tcp_path_mm"):
        render_snapshot_image(wp, film, target_um=TARGET_UM, tcp_path_mm=[[0.0, 1.0]])
    with pytest.raises(InvalidInputError, match="tcp_brush"):
        render_snapshot_image(
            wp, film, target_um=TARGET_UM, tcp_path_mm=np.zeros((3, 3)), tcp_brush=[1, 1]
        )
    with pytest.raises(InvalidInputError, match="width_px"):
        render_snapshot_image(wp, film, target_um=TARGET_UM, width_px=0)
    with pytest.raises(InvalidInputError, match=r"camera\.distance_mm"):
        SnapshotCamera(distance_mm=-1.0)
    with pytest.raises(InvalidInputError, match=r"camera\.azimuth_deg"):
        SnapshotCamera(azimuth_deg=float("nan"))


def test_the_robot_is_posed_at_the_last_painted_sample(recording):
    assert snapshot_sample([0, 1, 2, 2, 0, 0]) == 3
    assert snapshot_sample([0, 0, 0, 0, 0]) == 2  # never painted: the middle sample
    with pytest.raises(InvalidInputError, match="no samples"):
        snapshot_sample([])
    index = snapshot_sample(recording.brush)
    assert recording.brush[index] != 0 and np.all(recording.brush[index + 1 :] == 0)
    q_rad = recording_joints_rad(recording, index)
    tcp = fk_pose(q_rad, get_variant(recording.meta.robot), DEFAULT_GUN)
    wanted = recording.meta.wobj.compose(
        Pose.from_arrays(recording.pos_mm[index], recording.quat[index])
    )
    assert np.allclose(tcp.pos, wanted.pos, atol=1e-3)
    assert min(np.abs(tcp.q - wanted.q).max(), np.abs(tcp.q + wanted.q).max()) < 1e-6
    with pytest.raises(InvalidInputError, match="outside"):
        recording_joints_rad(recording, len(recording))
