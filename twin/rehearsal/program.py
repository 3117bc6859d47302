"""Run a generated paint program on the lockstep virtual controller: score, film, executed path.

The run is :func:`twin.controller.run_program_score` with the program's text (its messages name
it ``program.mod``), sampling the joints and gun brush it ran at :data:`SAMPLE_EVERY_TICKS`
(the executed path of ``session.rrd``); besides the score it keeps the controller's film
(``dft.png``) and the event log. When the controller cannot load the program (an instruction
it does not run), the score comes from replaying the recording on the part instead
(:func:`replay_execution`), and says so.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rapid.exceptions import RapidProgramError
from twin.compare.scores import replay_score
from twin.controller import (
    ControllerConfig,
    Event,
    ExecutedPath,
    ModuleText,
    MsgType,
    run_program_score,
)
from twin.paint import PaintScore, Workpiece, load_brush_table
from twin.part import PartDefinition
from twin.pose import Pose
from twin.rehearsal.progress import Progress
from twin.rehearsal.result import SessionEvent
from twin.robot import DEFAULT_VARIANT, Tool, forward_kinematics
from twin.rotations import continuous_quaternion_signs, quat_multiply, quat_rotate
from twin.teach.program_build import BuiltProgram, program_file_names
from twin.teach.recording import Recording, RecordingMeta
from twin.units import m_to_mm, rad_to_deg

SAMPLE_EVERY_TICKS = 5
"""The executed path keeps every 5th controller tick (20 ms, 50 Hz)."""
MAX_RUN_FACTOR = 4.0
"""A program may run this many times the recording's duration (plus a minute) before the
rehearsal gives up on it."""
PROGRAM_FILE = "program.mod"
"""The name the program's messages give (the file a rehearsal writes it to)."""
_LEVELS = {MsgType.INFO: "INFO", MsgType.WARNING: "WARN", MsgType.ERROR: "ERROR"}


@dataclass(frozen=True, eq=False)
class ProgramExecution:
    """What running (or replaying) a program gave.

    Attributes:
        score: the paint score (seeded with the rehearsal's seed).
        source: ``controller`` or ``replay``.
        dft_um: film per cell [um].
        completed: the program ran to its end (always True for a replay).
        error: why the controller stopped or could not run it, else None.
        cycle_time_s: controller time from start to end [s] (replay: recording duration).
        executed: the executed path (TCP in the work object, joints), None for a replay.
        events: the controller's event log as session events.

    """

    score: PaintScore
    source: str
    dft_um: NDArray[np.float64]
    completed: bool
    error: str | None
    cycle_time_s: float
    executed: Recording | None
    events: tuple[SessionEvent, ...]


def _session_events(events: tuple[Event, ...]) -> tuple[SessionEvent, ...]:
    return tuple(
        SessionEvent(e.t_s, f"controller {e.code} {e.title}: {e.desc}", _LEVELS[e.msgtype])
        for e in events
    )


def _executed_recording(
    executed: ExecutedPath, part_frame: Pose, meta: RecordingMeta, tool: Tool
) -> Recording:
    """The sampled ticks as a recording: the gun TCP in the controller's work object."""
    q = executed.q_rad
    pos_m, quat = forward_kinematics(q, DEFAULT_VARIANT, tool)
    inv = part_frame.inverse()
    pos = inv.pos + quat_rotate(inv.q, m_to_mm(pos_m))
    local_q = continuous_quaternion_signs(quat_multiply(inv.q, quat))
    local_q /= np.linalg.norm(local_q, axis=1, keepdims=True)
    return Recording(
        meta=RecordingMeta(
            mode="online_continuous",
            wobj=part_frame,
            tool_name=tool.name,
            tool=tool.tframe,
            robot=meta.robot,
            source="virtual controller run of the generated program",
            seed=meta.seed,
            created=meta.created,
        ),
        t_s=executed.t_s,
        pos_mm=pos,
        quat=local_q,
        brush=executed.brush,
        joints_deg=rad_to_deg(q),
    )


def run_program(
    program: BuiltProgram,
    recording: Recording,
    part: PartDefinition,
    *,
    scene: str,
    target_um: float,
    seed: int,
    progress: bool = False,
) -> ProgramExecution:
    """Run ``program`` on a lockstep controller in ``scene`` painting ``part``.

    Falls back to :func:`replay_execution` when the controller cannot load the program.

    Args:
        program: the generated program (all its modules, named as the files a rehearsal
            writes: ``program.mod`` and the part modules beside it).
        recording: the recording it was built from (metadata; the replay fallback).
        part: the part the controller paints (a mesh part is put in the scene), or the
            replay scores.
        scene: booth scene file under ``assets/irb52``.
        target_um: target DFT [um].
        seed: seed of the controller and of the score.
        progress: report the run on stderr.

    """
    config = ControllerConfig(scene=scene, seed=seed, lockstep=True)
    duration_s = float(recording.t_s[-1] - recording.t_s[0])
    bar = Progress("controller run", duration_s, progress)
    modules = tuple(
        ModuleText(module.text, name)
        for module, name in zip(
            program.modules, program_file_names(PROGRAM_FILE, program), strict=True
        )
    )
    try:
        run = run_program_score(
            modules,
            part,
            target_um,
            config,
            MAX_RUN_FACTOR * duration_s + 60.0,
            sample_every_ticks=SAMPLE_EVERY_TICKS,
            on_sample=bar.update,
        )
    except RapidProgramError as exc:
        return replay_execution(recording, part.workpiece(), target_um, seed, str(exc))
    bar.close()
    assert run.executed is not None
    tool = Tool(name=recording.meta.tool_name, tframe=recording.meta.tool)
    return ProgramExecution(
        score=run.score,
        source="controller",
        dft_um=run.dft_um,
        completed=run.completed,
        error=run.error,
        cycle_time_s=run.cycle_time_s,
        executed=_executed_recording(run.executed, run.part_frame, recording.meta, tool),
        events=_session_events(run.events),
    )


def replay_execution(
    recording: Recording, workpiece: Workpiece, target_um: float, seed: int, why: str
) -> ProgramExecution:
    """Score by replaying ``recording`` on ``workpiece`` (the program was not run: ``why``)."""
    replay = replay_score(recording, workpiece, load_brush_table(), target_um, seed=seed)
    return ProgramExecution(
        score=replay.score,
        source="replay",
        dft_um=replay.dft_um,
        completed=True,
        error=why,
        cycle_time_s=float(recording.t_s[-1] - recording.t_s[0]),
        executed=None,
        events=(SessionEvent(0.0, f"program not run on the controller: {why}", "WARN"),),
    )
