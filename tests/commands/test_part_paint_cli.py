"""Mesh parts painted end to end: twin score and twin controller with twin teach online as
processes, the gymnasium env's ``part=``."""

import json
import socket
import subprocess
from pathlib import Path

import pytest

from tests.commands.test_part_readme_cli import GOLDEN
from tests.commands.twin_process import (
    PROCESS_TIMEOUT_S,
    interrupt,
    running_twin,
    served_rws,
    twin_command,
)
from tests.part.part_meshes import grid_sheet, write_mesh

REPO = Path(__file__).resolve().parents[2]
ONLINE_SCRIPT = REPO / "scenarios" / "strokes" / "online_flat_panel.toml"


def _meshed_panel(run_twin, tmp_path: Path, name: str = "panel") -> str:
    """The flat panel as a mesh (1000 x 700 mm, +z), imported where the flat panel stands."""
    vertices, faces = grid_sheet((1000.0, 700.0), (20, 14))
    write_mesh(tmp_path / f"{name}.stl", vertices, faces)
    result = run_twin(
        "part", "import", f"{name}.stl", "--name", name, "--units", "mm", "--target-um", "25",
        "-o", name,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    return str(tmp_path / name)


def _score(run_twin, *argv: str) -> dict:
    result = run_twin("score", *argv, "--json")
    assert result.returncode in (0, 1), result.stderr
    return json.loads(result.stdout)


def test_score_paints_a_mesh_part_as_the_analytic_panel(run_twin, tmp_path):
    folder = _meshed_panel(run_twin, tmp_path)
    mesh = _score(run_twin, str(GOLDEN), "--part", folder)
    flat = _score(run_twin, str(GOLDEN), "--part", "flat_panel")
    assert mesh["workpiece"] == "panel" and mesh["target_dft_um"] == 25.0
    assert mesh["coverage_pct"] == pytest.approx(flat["coverage_pct"], abs=2.0)
    assert mesh["dft_mean_um"] == pytest.approx(flat["dft_mean_um"], rel=0.03)
    direct = _score(run_twin, str(GOLDEN), "--part", str(tmp_path / "panel.stl"))
    assert direct["workpiece"] == "panel" and direct["target_dft_um"] == 30.0  # a mesh file
    assert direct["dft_mean_um"] == mesh["dft_mean_um"]  # the same film, another target


def _free_port(kind: socket.SocketKind) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_the_controller_of_its_own_process_paints_a_part_folder(run_twin, tmp_path):
    folder = _meshed_panel(run_twin, tmp_path)
    egm_port, rws_port = _free_port(socket.SOCK_DGRAM), _free_port(socket.SOCK_STREAM)
    with running_twin(
        "controller", "--program", "online-teaching", "--sensor", f"127.0.0.1:{egm_port}",
        "--rws", f"127.0.0.1:{rws_port}", "--part", folder, "--out-dir", "run", "--json",
        cwd=tmp_path,
    ) as controller:  # fmt: skip
        served_rws(controller)
        pc = subprocess.run(
            twin_command(
                "teach", "online", "--controller", f"http://127.0.0.1:{rws_port}",
                "--egm-port", str(egm_port), "--egm-host", "127.0.0.1", "--part", folder,
                "--tracker", f"sim:{ONLINE_SCRIPT}", "-o", "h.csv", "--json",
            ),
            cwd=tmp_path, capture_output=True, text=True, timeout=PROCESS_TIMEOUT_S,
        )  # fmt: skip
        assert pc.returncode == 0, pc.stderr
        out, err = interrupt(controller)
    assert controller.returncode == 0, err
    score = json.loads((tmp_path / "run" / "score.json").read_text())
    assert score["workpiece"] == "panel" and score["target_dft_um"] == 25.0
    assert score["coverage_pct"] > 10.0 and score["dft_mean_um"] > 10.0 and score["triggers"] > 0
    assert json.loads(out)["score"]["coverage_pct"] == score["coverage_pct"]


def test_the_env_paints_a_part_folder(run_twin, tmp_path):
    import gymnasium

    import twin.env  # noqa: F401  (registers the ids)

    folder = _meshed_panel(run_twin, tmp_path)
    env = gymnasium.make("PaintTwin/FlatPanel-v0", part=folder, cell_mm=20.0)
    try:
        obs, _ = env.reset(seed=0, options={"start_pos_mm": (500.0, 350.0, 250.0)})
        assert obs["dft"].shape == (1, 16, 12)
        for _ in range(20):
            obs, *_ = env.step([1.0, 0.0, 0.0, 0.0, 0.0, 1.0])
        assert obs["dft"].max() > 0.0
        assert env.unwrapped.paint.workpiece.name == "panel"
    finally:
        env.close()
