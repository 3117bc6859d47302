"""Online teaching of a scenario: the robot mirrors a simulated operator over EGM and RWS.

The session (:class:`twin.teach.OnlineSession`) drives a virtual controller running the Online
Teaching program (:mod:`twin.rehearsal.online_rig`) and records the robot's feedback with its
joints; the recording is then built into a paint program, run on a fresh controller and scored
(:func:`twin.rehearsal.pipeline.rehearse_recording`).
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from twin.exceptions import TwinError
from twin.rehearsal.online_rig import LinkFaults, online_rig
from twin.rehearsal.pipeline import Stage, rehearse_recording, teaching_events
from twin.rehearsal.result import Rehearsal, RehearsalOptions
from twin.robot import DEFAULT_GUN, DEFAULT_VARIANT
from twin.teach import (
    EgmFrames,
    OnlineConfig,
    OnlineResult,
    OnlineSession,
    RecordingMeta,
    RwsProgramLink,
    SimulatedOperator,
    StrokeScript,
    load_stroke_script,
)
from twin.teach.checkers import make_checker

SESSION_MARGIN_S = 2.0
"""The session may run this much longer than the operator's script [s]."""


@dataclass(frozen=True)
class OnlineTeaching:
    """An online rehearsal: the operator's script, the guard, the link and the stage.

    Attributes:
        name: scenario name.
        title: one line saying what is rehearsed.
        script: stroke script path, or a parsed script.
        stage: scene, part, target and program settings.
        mode: ``online_continuous`` or ``online_point_to_point``.
        brush: the brush painted while the trigger is held.
        guard: the session's reach guard (``kinematic``, ...), None for no guard.
        faults: faults of the EGM link (None: a clean link).
        seed: default seed (operator noise, controller, link faults).
        short_s: longest session of the short variant (``--short``) [s]; the recording keeps
            what was taught until then.

    """

    name: str
    title: str
    script: Path | StrokeScript
    stage: Stage
    mode: str = "online_continuous"
    brush: int = 2
    guard: str | None = "kinematic"
    faults: LinkFaults | None = None
    seed: int = 3
    short_s: float = 12.0

    def teach(self, options: RehearsalOptions) -> tuple[OnlineResult, dict[str, Any]]:
        """Run the online session; the result and the link figures."""
        seed = options.seed_or(self.seed)
        script = self.script if isinstance(self.script, StrokeScript) else None
        script = script or load_stroke_script(self.script)  # type: ignore[arg-type]
        operator = SimulatedOperator(script, seed)
        stage = self.stage.for_options(options)
        part, wobj = stage.booth()
        meta = RecordingMeta.taught(wobj, f"rehearsal {self.name}: sim:{script.name} online", seed)
        checker = (
            None
            if self.guard is None
            else make_checker(self.guard, wobj, DEFAULT_GUN, DEFAULT_VARIANT)
        )
        faults = self.faults
        if faults is not None and options.seed is not None:
            faults = LinkFaults(faults.to_sensor, faults.to_controller, seed)
        with online_rig(stage.scene, wobj, seed, options.realtime, faults, part.geometry) as rig:
            session = OnlineSession(
                operator,
                meta,
                EgmFrames.teaching(wobj),
                checker=checker,
                config=OnlineConfig(mode=self.mode, brush=self.brush),
                program=RwsProgramLink(rig.rws),
            )
            duration_s = operator.duration_s + SESSION_MARGIN_S
            if options.short:
                duration_s = min(duration_s, self.short_s)
            result = rig.run(session, duration_s, options.progress)
            facts = rig.link_facts()
            facts["controller_events"] = [
                f"{e.t_s:.3f} s {e.code} {e.title}: {e.desc}"
                for e in rig.controller.events.entries()
                if e.msgtype.value > 1
            ]
        return result, facts

    def rehearse(self, options: RehearsalOptions) -> Rehearsal:
        """Teach online, then build, run and score the recording.

        Raises:
            TwinError: nothing was recorded, or the program cannot be built.

        """
        result, link = self.teach(options)
        return self.finish(options, result, link)

    def finish(
        self, options: RehearsalOptions, result: OnlineResult, link: dict[str, Any]
    ) -> Rehearsal:
        """Build, run and score what a session of :meth:`teach` recorded.

        Raises:
            TwinError: nothing was recorded, or the program cannot be built.

        """
        if result.recording is None:
            raise TwinError(f"scenario {self.name}: the online session recorded nothing")
        return rehearse_recording(
            self.name,
            self.title,
            result.recording,
            self.stage.for_options(options),
            options.seed_or(self.seed),
            events=teaching_events(result.events, prefix="online"),
            facts={"teaching": result.summary(), "link": link},
            progress=options.progress,
        )
