"""``twin part raster``: the flat panel's raster played by the simulated operator and scored."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.part.test_raster import plate_with_window
from twin.commands.part_raster import add_parser, run
from twin.exceptions import InvalidInputError
from twin.paint import load_brush_table
from twin.teach.stroke_script import load_stroke_script


def part_raster(*argv: str) -> int:
    """Run ``twin part raster ARGV`` (the ``twin part`` group's parser for this subcommand)."""
    parser = argparse.ArgumentParser(prog="twin part")
    add_parser(parser.add_subparsers())
    return run(parser.parse_args(["raster", *argv]))


def twin(*argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "twin.cli", *argv],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=cwd,
        check=False,
    )


def test_the_flat_panels_raster_covers_it_with_the_brushs_film(tmp_path, capsys):
    strokes = tmp_path / "strokes.toml"
    assert part_raster("flat_panel", "--brush", "2", "-o", str(strokes), "--json") == 0
    summary = json.loads(capsys.readouterr().out)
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


def test_a_mesh_file_with_a_window_is_rastered_around_it(tmp_path, capsys):
    mesh = tmp_path / "window.stl"
    plate_with_window().export(mesh)
    strokes = tmp_path / "window.toml"
    assert part_raster(str(mesh), "--brush", "1", "--direction", "y", "-o", str(strokes)) == 0
    out = capsys.readouterr().out
    assert "pitch_mm" in out and "60.000" in out  # brush 1's pitch, shown as a table
    script = load_stroke_script(strokes)
    assert script.name == "window raster"
    painted = [s for s in script.segments if s.trigger]
    assert {round(s.to_mm[1] - 0.0, 3) for s in painted} >= {-75.0, 775.0}  # passes along y


def _error(*argv: str) -> str:
    with pytest.raises(InvalidInputError) as caught:
        part_raster(*argv)
    return str(caught.value)


def test_bad_arguments_are_refused_with_the_valid_choices(tmp_path):
    out = str(tmp_path / "s.toml")
    assert "--pitch-mm 0: must be a number > 0" in _error(
        "flat_panel", "--pitch-mm", "0", "-o", out
    )
    assert "--pitch-mm -3: must be a number > 0" in _error(
        "flat_panel", "--pitch-mm", "-3", "-o", out
    )
    parallel = _error("flat_panel", "--direction", "0,0,1", "-o", out)
    assert "main painting normal" in parallel and "x, y or DX,DY,DZ" in parallel
    assert "known brushes: 1, 2, 3, 4" in _error("flat_panel", "--brush", "7", "-o", out)
    assert "flat_panel, box, curved_panel, angle_bracket" in _error("no_such_part", "-o", out)
    (tmp_path / "junk.stl").write_text("not a mesh at all\n")
    assert "junk.stl" in _error(str(tmp_path / "junk.stl"), "-o", out)
    assert not Path(out).exists()  # nothing written on bad input
