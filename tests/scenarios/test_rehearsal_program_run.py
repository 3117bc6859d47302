"""The program run of a rehearsal: on the controller, or the replay when it cannot run it."""

from dataclasses import replace

import numpy as np

from rapid import GeneratedModule
from tests.golden.scenario_cases import GOLDEN_DIR
from twin.cli import main
from twin.paint import deposit_recording, load_brush_table, load_workpiece
from twin.part import part_definition
from twin.rehearsal import run_program
from twin.teach import BuildConfig, build_program, read_recording

BOX = GOLDEN_DIR / "offline_box_p2p" / "recording.csv"
BOX_PART = part_definition("box")


def _with_unsupported_instruction(program):
    first = program.modules[0]
    text = first.text.replace("PROC main()\n", "PROC main()\n    SprayFlushCycle 3;\n", 1)
    assert text != first.text
    return replace(program, modules=(GeneratedModule(first.name, text), *program.modules[1:]))


def test_the_controller_runs_the_program_and_keeps_the_executed_path():
    recording = read_recording(BOX)
    box = load_workpiece("box")
    program = build_program(recording)
    run = run_program(program, recording, BOX_PART, scene="scene_box.xml", target_um=30.0, seed=2)
    assert run.source == "controller" and run.completed and run.error is None
    assert run.score.seed == 2 and run.score.workpiece == "box"
    executed = run.executed
    assert executed is not None and executed.joints_deg is not None
    # the executed path passes every taught point of a stroke within a few mm
    strokes = recording.pos_mm[program.kept]
    assert len(strokes) >= len(recording) - 2  # the gun-off points between strokes are travel
    gaps = [np.min(np.linalg.norm(executed.pos_mm - p, axis=1)) for p in strokes]
    assert max(gaps) < 5.0
    assert np.array_equal(np.unique(executed.brush), [0, 2])
    assert run.dft_um.shape == (box.cell_count,) and run.dft_um.max() > 30.0


def test_a_program_split_into_part_modules_runs_whole_on_the_controller():
    recording = read_recording(BOX)
    whole = build_program(recording)
    split = build_program(recording, BuildConfig(max_module_lines=30))
    assert len(whole.modules) == 1 and len(split.modules) > 2
    runs = [
        run_program(p, recording, BOX_PART, scene="scene_box.xml", target_um=30.0, seed=2)
        for p in (whole, split)
    ]
    assert all(r.source == "controller" and r.completed for r in runs)
    assert runs[1].score.coverage_pct == runs[0].score.coverage_pct
    assert np.array_equal(runs[1].executed.pos_mm, runs[0].executed.pos_mm)


def test_a_program_the_controller_cannot_load_is_scored_by_replay():
    recording = read_recording(BOX)
    box = load_workpiece("box")
    program = _with_unsupported_instruction(build_program(recording))
    run = run_program(program, recording, BOX_PART, scene="scene_box.xml", target_um=30.0, seed=2)
    assert run.source == "replay" and run.executed is None
    assert "unsupported instruction SprayFlushCycle" in run.error
    assert run.error.startswith("program.mod:")  # no temporary folder in the message
    expected = deposit_recording(recording, box, load_brush_table()).score(30.0, seed=2)
    assert run.score == expected
    assert run.events[0].level == "WARN"


def test_the_report_says_when_the_score_comes_from_a_replay(tmp_path, capsys):
    script = tmp_path / "replayed.py"
    script.write_text(
        f'''"""A scenario whose program the controller cannot run.

Usage: python replayed.py
"""

from twin.paint import load_workpiece
from twin.rehearsal import Rehearsal, replay_execution
from twin.teach import BuildConfig, build_program, read_recording


def rehearse(options):
    recording = read_recording({str(BOX)!r})
    box = load_workpiece("box")
    run = replay_execution(recording, box, 30.0, 2, "not run in this test")
    return Rehearsal(
        name="replayed",
        title="replayed",
        recording=recording,
        program=build_program(recording),
        score=run.score,
        score_source=run.source,
        workpiece=box,
        dft_um=run.dft_um,
        target_um=30.0,
        events=run.events,
    )
'''
    )
    code = main(["rehearse", str(script), "--out", str(tmp_path / "out"), "--headless"])
    out = capsys.readouterr().out
    assert code == 0
    assert "score from the recording replayed on the part" in out
    assert (tmp_path / "out" / "session.rrd").is_file()
