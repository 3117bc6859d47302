"""The README's "Paint your own part" commands, run as written (a flat door panel as the mesh)."""

import json
import shlex
import shutil
from pathlib import Path

from tests.part.part_meshes import grid_sheet, write_mesh

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden" / "offline_flat_panel" / "recording.csv"


def readme_commands(section: str) -> list[list[str]]:
    """The ``twin`` lines of the first code block under the README heading ``section``."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    block = text.split(f"## {section}\n", 1)[1].split("```\n", 2)[1]
    return [shlex.split(line) for line in block.splitlines() if line.startswith("twin ")]


def test_the_readme_imports_reports_and_scores_a_part(run_twin, tmp_path):
    vertices, faces = grid_sheet((1000.0, 700.0), (20, 14))  # a door as flat as the panel
    write_mesh(tmp_path / "door.stl", vertices, faces)
    (tmp_path / "out" / "demo").mkdir(parents=True)
    shutil.copy(GOLDEN, tmp_path / "out" / "demo" / "recording.csv")
    commands = readme_commands("Paint your own part")
    assert [c[:3] for c in commands] == [
        ["twin", "part", "import"],
        ["twin", "part", "info"],
        ["twin", "score", "out/demo/recording.csv"],
    ]
    outputs = []
    for command in commands:
        result = run_twin(*command[1:])
        assert result.returncode == 0, f"{command}: {result.stderr}"
        outputs.append(result.stdout)
    assert "triangles" in outputs[1] and "560" in outputs[1]
    assert "coverage_pct" in outputs[2]
    info = json.loads(run_twin("part", "info", "parts/door", "--json").stdout)
    assert info["name"] == "door" and info["area_mm2"] == 700000.0
    score = json.loads((tmp_path / "out" / "door" / "score.json").read_text())
    assert score["workpiece"] == "door" and score["coverage_pct"] > 50.0


def test_the_readme_rasters_and_views_the_example_door(run_twin, tmp_path):
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Paint your own part\n", 1)[1]
    block = section.split("```\n", 4)[3]  # the second code block of the section
    commands = [shlex.split(line) for line in block.splitlines() if line.startswith("twin ")]
    assert [c[:3] for c in commands] == [
        ["twin", "part", "raster"],
        ["twin", "teach", "offline"],
        ["twin", "view", "door.csv"],
    ]
    (tmp_path / "assets").symlink_to(REPO / "assets")
    outputs = []
    for command in commands:
        result = run_twin(*command[1:])
        assert result.returncode == 0, f"{command}: {result.stderr}"
        outputs.append(result.stdout)
    score = dict(line.split(None, 1) for line in outputs[2].splitlines() if line[:1].isalpha())
    assert float(score["coverage_pct"]) > 80.0
    assert abs(float(score["dft_mean_um"]) - 40.0) < 4.0
    assert (tmp_path / "door.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "door.rrd").stat().st_size > 0
