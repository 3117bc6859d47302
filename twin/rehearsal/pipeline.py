"""From a taught recording to a :class:`Rehearsal`: build the program, run it, score it.

The steps every scenario shares after its teaching session: :func:`twin.teach.build_program`
(reduction, speeds, brush events, confdata, lint), the run on the virtual controller
(:mod:`twin.rehearsal.program`; the replay of the recording when the controller cannot run it),
and the events of both stages for the session log.
"""

from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from twin.part import PartDefinition, part_definition
from twin.pose import Pose
from twin.rehearsal.program import run_program
from twin.rehearsal.result import Rehearsal, RehearsalOptions, SessionEvent, Table
from twin.robot import booth_scene, load_robot
from twin.teach.program_build import BuildConfig, build_program
from twin.teach.recording import Recording
from twin.teach.recording_events import RecorderEvent

WARNING_KINDS = frozenset(
    ("reach_stop", "tracking_stop", "point_refused", "guard_hold", "egm_stop", "silence")
)
"""Teaching events logged as warnings (the rest are information)."""


@dataclass(frozen=True)
class Stage:
    """Where a scenario paints: booth scene, workpiece, target film and program settings.

    ``target_um`` [um] overrides the part's coating spec NDFT (None: the spec's).
    """

    scene: str = "scene.xml"
    part: str = "flat_panel"
    target_um: float | None = None
    build: BuildConfig = field(default_factory=BuildConfig)

    def for_options(self, options: RehearsalOptions) -> "Stage":
        """The stage itself, or with ``options.part`` painted instead, in that part's booth.

        The scenario's target was its own part's: the other part is painted to its own NDFT.
        """
        if options.part is None or options.part == self.part:
            return self
        scene = booth_scene(options.part)
        return replace(self, part=options.part, scene=scene, target_um=None)

    def booth(self) -> tuple[PartDefinition, Pose]:
        """The part's definition and the work object of the booth (robot base frame).

        Raises:
            InvalidInputError, FileFormatError, OSError: an unknown or bad part.

        """
        part = part_definition(self.part)
        return part, load_robot(self.scene, part=part.geometry).T_base_wobj()


def teaching_events(
    events: Iterable[RecorderEvent], prefix: str = "teach"
) -> tuple[SessionEvent, ...]:
    """Recorder or online-session events as session events (warnings for the guards)."""
    return tuple(
        SessionEvent(
            e.t_s,
            f"{prefix} {e.kind}: {e.message}" if e.message else f"{prefix} {e.kind}",
            "WARN" if e.kind in WARNING_KINDS else "INFO",
        )
        for e in events
    )


def rehearse_recording(
    name: str,
    title: str,
    recording: Recording,
    stage: Stage,
    seed: int,
    *,
    events: tuple[SessionEvent, ...] = (),
    tables: tuple[Table, ...] = (),
    facts: dict[str, Any] | None = None,
    progress: bool = False,
) -> Rehearsal:
    """Build the program of ``recording``, run it in ``stage`` and assemble the rehearsal.

    ``ok`` is True when the controller ran the program to its end (or the replay scored it).

    Raises:
        UnreachableTargetError: a target of the path is not reachable.
        InvalidInputError: a brush outside the table, an unknown part or scene.

    """
    program = build_program(recording, stage.build, source=name)
    part = part_definition(stage.part)
    workpiece = part.workpiece()
    target_um = part.resolved_target_um(stage.target_um)
    run = run_program(
        program,
        recording,
        part,
        scene=stage.scene,
        target_um=target_um,
        seed=seed,
        progress=progress,
    )
    run_facts = {
        "score_source": run.source,
        "program_completed": run.completed,
        "program_error": run.error,
        "program_cycle_time_s": run.cycle_time_s,
        "program_targets": len(program.targets),
        "recording_samples": len(recording),
        "recording_duration_s": float(recording.t_s[-1] - recording.t_s[0]),
    }
    return Rehearsal(
        name=name,
        title=title,
        recording=recording,
        program=program,
        score=run.score,
        score_source=run.source,
        workpiece=workpiece,
        dft_um=run.dft_um,
        target_um=target_um,
        executed=run.executed,
        events=tuple(sorted(events + run.events, key=lambda e: e.t_s)),
        tables=tables,
        facts={**run_facts, **(facts or {})},
        ok=run.completed,
    )
