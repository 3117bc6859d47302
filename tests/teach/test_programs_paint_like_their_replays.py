"""``twin rapid build --json``: the programs of the taught goldens paint as their replays do."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).resolve().parents[1] / "golden"


@pytest.mark.parametrize(
    ("golden", "part", "written", "dft_pct"),
    [
        # the robot stands 2.6 s spraying at the singularity: the program waits there, gun on
        ("online_curved_singularity", "curved_panel", "WaitTime 2.63;", 5.0),
        # point to point: at the click timing (3.56 s for 800 mm), the long sides split where
        # joint 3 slows them (before: +3.0 coverage points, +9.8 % mean DFT at 300 mm/s)
        ("offline_box_p2p", "box", "CONST speeddata vPaint225 ", 2.0),
    ],
)
def test_the_program_paints_like_the_recordings_replay(tmp_path, golden, part, written, dft_pct):
    out = tmp_path / "Paint.mod"
    recording = GOLDEN / golden / "recording.csv"
    done = subprocess.run(
        [sys.executable, "-m", "twin.cli", "rapid", "build", str(recording), "-o", str(out),
         "--json", "--part", part],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert written in out.read_text()
    delta = json.loads(done.stdout)["score_delta"]
    assert delta["completed"] and delta["corner_path_warnings"] == 0
    assert abs(delta["coverage_pts"]) <= 1.0
    assert abs(delta["mean_dft_pct"]) <= dft_pct
