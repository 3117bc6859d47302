"""``twin part raster``: the flat panel's raster played by the simulated operator and scored."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.part.test_raster import plate_with_window
from twin.paint import load_brush_table
from twin.teach.stroke_script import load_stroke_script

REPO = Path(__file__).resolve().parents[2]


def twin(*argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "twin.cli", *argv],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=cwd,
        check=False,
    )


def test_the_flat_panels_raster_covers_it_with_the_brushs_film(tmp_path):
    made = twin(
        "part", "raster", "flat_panel", "--brush", "2", "-o", "s.toml", "--json", cwd=tmp_path
    )
    assert made.returncode == 0, made.stderr
    summary = json.loads(made.stdout)
    strokes = tmp_path / "s.toml"
    assert (summary["pitch_mm"], summary["standoff_mm"], summary["speed_mm_s"]) == (100, 250, 400)
    assert summary["passes"] == 8 and summary["groups"] == ["+z"]
    brush = load_brush_table().get(2)
    estimate_um = 1000.0 * brush.deposit_rate_mm3_s / (400.0 * 100.0)
    assert summary["dft_estimate_um"] == pytest.approx(estimate_um)
    taught = twin("teach", "offline", "--tracker", f"sim:{strokes}", "-o", "rec.csv", cwd=tmp_path)
    assert taught.returncode == 0, taught.stderr
    scored = twin("score", "rec.csv", "--part", "flat_panel", "--json", cwd=tmp_path)
    assert scored.returncode == 0, scored.stderr
    score = json.loads(scored.stdout)
    assert score["coverage_pct"] >= 95.0
    assert score["dft_mean_um"] == pytest.approx(estimate_um, rel=0.15)
    with (tmp_path / "rec.csv").open() as rec:
        rows = [line.rsplit(",", 1)[-1].strip() for line in rec.readlines()[2:]]
    assert set(rows) == {"0", "2"}  # the script selected brush 2 from the recorder's brush 1


@pytest.mark.parametrize(("part", "target_um"), [("curved_panel", 30.0), ("car_door", 40.0)])
def test_the_default_speed_lays_the_parts_target_film(tmp_path, part, target_um):
    spec = str(REPO / "assets" / "parts" / part) if part == "car_door" else part
    made = twin("part", "raster", spec, "-o", "s.toml", "--json", cwd=tmp_path)
    assert made.returncode == 0, made.stderr
    summary = json.loads(made.stdout)
    brush = load_brush_table().get(summary["brush"])
    speed = 1000.0 * brush.deposit_rate_mm3_s / (summary["pitch_mm"] * target_um)
    assert summary["speed_mm_s"] == pytest.approx(speed, abs=0.05)
    assert summary["dft_estimate_um"] == pytest.approx(target_um, rel=1e-3)


def test_a_mesh_file_with_a_window_is_rastered_around_it(tmp_path):
    plate_with_window().export(tmp_path / "window.stl")
    made = twin(
        "part",
        "raster",
        "window.stl",
        "--brush",
        "1",
        "--direction",
        "y",
        "-o",
        "w.toml",
        cwd=tmp_path,
    )
    assert made.returncode == 0, made.stderr
    out = made.stdout
    strokes = tmp_path / "w.toml"
    assert "pitch_mm" in out and "60.000" in out  # brush 1's pitch, shown as a table
    script = load_stroke_script(strokes)
    assert script.name == "window raster"
    painted = [s for s in script.segments if s.trigger]
    assert {round(s.to_mm[1] - 0.0, 3) for s in painted} >= {-75.0, 775.0}  # passes along y


def test_a_part_folders_mask_leaves_its_faces_out(tmp_path):
    folder = REPO / "assets" / "parts" / "car_door"
    made = twin("part", "raster", str(folder), "-o", "door.toml", "--json", cwd=tmp_path)
    assert made.returncode == 0, made.stderr
    summary = json.loads(made.stdout)
    assert summary["part"] == "car_door"
    assert summary["groups"] == ["+z"]  # the hem and the flange (masked) face other ways
    text = (tmp_path / "door.toml").read_text()
    assert f"--part {folder}" in text  # the header's run line names the part


def _refused(tmp_path: Path, *argv: str) -> str:
    done = twin("part", "raster", *argv, "-o", "s.toml", cwd=tmp_path)
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert done.stderr.startswith("twin part: error: ")
    assert not (tmp_path / "s.toml").exists()  # nothing written on bad input
    return done.stderr


def test_bad_arguments_exit_2_with_the_valid_choices(tmp_path):
    assert "--pitch-mm 0: must be a number > 0" in _refused(
        tmp_path, "flat_panel", "--pitch-mm", "0"
    )
    assert "--pitch-mm -3: must be a number > 0" in _refused(
        tmp_path, "flat_panel", "--pitch-mm=-3"
    )
    parallel = _refused(tmp_path, "flat_panel", "--direction", "0,0,1")
    assert "main painting normal" in parallel and "x, y or DX,DY,DZ" in parallel
    assert "--direction" in _refused(tmp_path, "flat_panel", "--direction", "z")
    assert "known brushes: 1, 2, 3, 4" in _refused(tmp_path, "flat_panel", "--brush", "7")
    assert "its groups: +z" in _refused(tmp_path, "flat_panel", "--groups", "+x")
    assert "flat_panel, box, curved_panel, angle_bracket" in _refused(tmp_path, "no_such_part")
    (tmp_path / "junk.stl").write_text("not a mesh at all\n")
    assert "junk.stl" in _refused(tmp_path, "junk.stl")
