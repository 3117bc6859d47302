"""`twin rapid build` layout, styles and quality report; `twin rapid import` (as subprocesses)."""

import json
import re
import subprocess

import pytest
from twin_process import PROCESS_TIMEOUT_S, twin_command

from twin.teach import read_recording

GOLDEN_RECORDING = "tests/golden/rapid/flat_panel_continuous.csv"
REPORT_KEYS = {
    "targets",
    "targets_per_stroke",
    "speeds",
    "travel_speeds",
    "zones",
    "arcs",
    "noise_floor_mm",
    "noise_floor_deg",
    "score_delta",
}


def _twin(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        twin_command(*argv), capture_output=True, text=True, timeout=PROCESS_TIMEOUT_S
    )


def test_build_json_reports_the_quality_and_the_score_delta(tmp_path):
    out = tmp_path / "Paint.mod"
    done = _twin("rapid", "build", GOLDEN_RECORDING, "-o", str(out), "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report.keys() >= REPORT_KEYS
    assert report["targets_per_stroke"] == [4, 4, 4, 4, 4]
    assert sum(report["targets_per_stroke"]) == report["targets"]
    # speeds counts the paint levels (--max-speeds bounds them), travel_speeds vTravel
    assert (report["speeds"], report["travel_speeds"]) == (1, 1)
    assert report["speeds"] + report["travel_speeds"] == len(report["speeds_mm_s"])
    assert sum(report["zones"].values()) == report["targets"] and report["arcs"] == 0
    assert 0.0 < report["noise_floor_mm"] < 5.0 and 0.0 < report["noise_floor_deg"] < 1.0
    delta = report["score_delta"]
    assert delta["completed"] and delta["corner_path_warnings"] == 0
    assert abs(delta["coverage_pts"]) <= 1.0 and abs(delta["mean_dft_pct"]) <= 2.0
    text = out.read_text()
    assert text.count("PROC Stroke") == 5 and "    Stroke5;\n" in text
    assert "    ! Stroke1: brush 2, 1100 mm at 400 mm/s;" in text
    unchecked = _twin("rapid", "build", GOLDEN_RECORDING, "-o", str(out), "--json", "--no-check")
    assert json.loads(unchecked.stdout)["score_delta"] is None


@pytest.mark.parametrize(
    "extra",
    [
        (),
        ("--trigger-offset-mm", "10"),
        ("--trigger-offset-s", "0.02"),
    ],
)
def test_io_style_programs_lint_and_run_on_the_virtual_controller(tmp_path, extra):
    out = tmp_path / "Paint.mod"
    args = ["rapid", "build", GOLDEN_RECORDING, "-o", str(out), "--style", "io"]
    done = _twin(*args, "--gun-signal", "doGunOn", *extra)
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert "PaintL" not in text and "SetBrush" not in text
    assert ("TriggL" in text) == bool(extra)
    assert _twin("rapid", "lint", str(out), "--known", "doGunOn").returncode == 0
    score = _twin("score", str(out), "--json")
    assert score.returncode == 0, score.stderr
    moves = len(re.findall(r"^    (?:MoveJ|MoveL|TriggL) ", text, re.M))
    # the twin plans a TriggL as two moves, split at its trigger point
    assert (
        json.loads(score.stdout)["path_points"]
        == moves + text.count("    TriggL ")
        == 20 + (10 if extra else 0)
    )


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--trigger-offset-mm", "5"), "a trigger offset needs style io"),
        (("--style", "io", "--trigger-offset-mm", "150"), "at most the approach distance"),
        (("--style", "io", "--gun-signal", "gun-on"), "gun signal 'gun-on'"),
    ],
)
def test_bad_style_settings_are_bad_input(tmp_path, extra, message):
    out = tmp_path / "Paint.mod"
    done = _twin("rapid", "build", GOLDEN_RECORDING, "-o", str(out), *extra)
    assert done.returncode == 2 and message in done.stderr
    assert not out.exists()


def test_import_runs_a_program_into_a_recording_twin_compare_reads(tmp_path):
    program = tmp_path / "Paint.mod"
    assert _twin("rapid", "build", GOLDEN_RECORDING, "-o", str(program)).returncode == 0
    rec = tmp_path / "imported.csv"
    done = _twin("rapid", "import", str(program), "-o", str(rec), "--part", "flat_panel", "--json")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    imported = read_recording(rec)
    assert summary["samples"] == len(imported) > 1000
    assert summary["brush_events"] == 10  # 5 strokes: on and off
    assert set(imported.brush.tolist()) == {0, 2}
    taught = read_recording(GOLDEN_RECORDING)
    painted = imported.pos_mm[imported.brush == 2]
    assert abs(painted[:, 1].min() - taught.pos_mm[taught.brush == 2][:, 1].min()) < 5.0
    compared = _twin("compare", GOLDEN_RECORDING, str(rec), "--json")
    assert compared.returncode in (0, 1), compared.stderr
    assert json.loads(compared.stdout)


def test_import_of_a_failing_program_exits_1_and_writes_nothing(tmp_path):
    program = tmp_path / "Bad.mod"
    program.write_text(
        "MODULE Bad\n  PROC main()\n    TriggL p1, v100, trOn, fine, tool0;\n  ENDPROC\nENDMODULE\n"
    )
    rec = tmp_path / "imported.csv"
    done = _twin("rapid", "import", str(program), "-o", str(rec))
    assert done.returncode in (1, 2) and "twin rapid" in done.stderr
    assert not rec.exists()
