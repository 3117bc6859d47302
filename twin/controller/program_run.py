"""Run a RAPID program on an in-process lockstep controller and score the paint it leaves.

The one program-run path: ``twin score PROGRAM.mod``, a rehearsal's run of its generated
program and the benchmarks call :func:`run_program_score` and get a :class:`ProgramRun`.
"""

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from twin.controller.config import EGM_TICK_S, ControllerConfig
from twin.controller.controller import VirtualController
from twin.controller.event_log import Event
from twin.controller.programs import ProgramSource
from twin.paint.score import PaintScore
from twin.part import PartDefinition, as_definition
from twin.pose import Pose
from twin.teach.recording import Recording

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ExecutedPath:
    """The joints and gun brush of a run, sampled every few controller ticks.

    Attributes:
        t_s: controller time of each sample (n,) [s].
        q_rad: measured joints (n, 6) [rad].
        brush: brush spraying (n,) (0 = off).

    """

    t_s: FloatArray
    q_rad: FloatArray
    brush: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class ProgramRun:
    """Outcome of :func:`run_program_score`.

    Attributes:
        score: the paint score (the score.json keys of docs/architecture.md §5).
        dft_um: film per cell of the part [um].
        completed: the program ran to its end.
        error: why it did not (its run-time error, file:line: reason, or the time limit),
            else None.
        cycle_time_s: controller time from start to end [s].
        events: the controller's event log.
        part_frame: the painted part's frame in the robot base (``T_base_part``, mm).
        executed: the sampled joints and brush (when asked for), else None.
        trace: the TCP trace of the run (when asked for), else None.

    """

    score: PaintScore
    dft_um: FloatArray
    completed: bool
    error: str | None
    cycle_time_s: float
    events: tuple[Event, ...]
    part_frame: Pose
    executed: ExecutedPath | None
    trace: Recording | None = None


def run_program_score(
    program: ProgramSource | Path,
    part: "str | PartDefinition" = "flat_panel",
    target_um: float | None = None,
    config: ControllerConfig | None = None,
    max_s: float = 3600.0,
    *,
    sample_every_ticks: int | None = None,
    on_sample: Callable[[float], None] | None = None,
    tcp_trace: str | None = None,
) -> ProgramRun:
    """Run ``program`` in lockstep until it ends (at most ``max_s`` [s]) and score ``part``.

    Without sampling the run fast-forwards through programmed motion; with
    ``sample_every_ticks`` it ticks one by one and keeps the measured joints and brush of
    every that-many ticks (and of the end), calling ``on_sample(t_s)`` at each sample.

    Args:
        program: module file, ``online-teaching``/``egm-joint``/``egm-pose`` or module texts.
        part: the part: a built-in name (``flat_panel``, ``box``, ``curved_panel``), a part
            folder or a mesh file (``twin.part``), or its definition; the run is in its booth.
        target_um: target dry-film thickness [um] (None: the part's coating spec NDFT).
        config: controller configuration (lockstep is forced on).
        max_s: longest controller time to run [s].
        sample_every_ticks: keep the executed path at this many ticks (None: do not).
        on_sample: called with the controller time [s] of each sample.
        tcp_trace: keep the TCP trace of the run, a recording with this source (None: do not).

    Raises:
        RapidError: the program does not parse (file:line:col).
        RapidProgramError: an unsupported instruction (file:line:col).
        InvalidInputError: unknown program name or part.
        FileFormatError: a bad part folder or mesh file.

    """
    definition = as_definition(part)
    settings = replace(config or ControllerConfig(scene=definition.scene), lockstep=True)
    source = str(program) if isinstance(program, Path) else program
    controller = VirtualController(settings, program=source, part=definition)
    max_ticks = round(max_s / EGM_TICK_S)
    try:
        controller.start()
        if tcp_trace is not None:
            controller.start_tcp_trace()
        executed = None
        if sample_every_ticks is None:
            controller.run(max_s)
        else:
            executed = _run_sampled(controller, max_ticks, sample_every_ticks, on_sample)
        runner = controller.runner
        assert runner is not None
        error = None if runner.error is None else str(runner.error)
        if error is None and not controller.program_ended():
            error = f"the program did not end within {max_ticks * EGM_TICK_S:.0f} s"
        score = controller.score(target_um)
        assert controller.deposition is not None
        return ProgramRun(
            score=score,
            dft_um=controller.deposition.dft_um,
            completed=error is None,
            error=error,
            cycle_time_s=controller.clock.now_s(),
            events=tuple(controller.events.entries()),
            part_frame=controller.gun.T_base_part,
            executed=executed,
            trace=None if tcp_trace is None else controller.tcp_trace(tcp_trace),
        )
    finally:
        controller.shutdown()


def _run_sampled(
    controller: VirtualController,
    max_ticks: int,
    every_ticks: int,
    on_sample: Callable[[float], None] | None,
) -> ExecutedPath:
    """Tick until the program ends (at most ``max_ticks``), sampling every ``every_ticks``."""
    t_s: list[float] = []
    q_rad: list[FloatArray] = []
    brush: list[int] = []

    def sample() -> None:
        t_s.append(controller.clock.now_s())
        q_rad.append(controller.q_measured.copy())
        brush.append(int(controller.gun.brush))

    for tick in range(max_ticks):
        if controller.program_ended():
            break
        if tick % every_ticks == 0:
            sample()
            if on_sample is not None:
                on_sample(t_s[-1])
        controller.tick()
    sample()
    return ExecutedPath(np.array(t_s), np.array(q_rad), np.array(brush, np.int64))
