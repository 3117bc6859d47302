"""Offline teaching of a scenario: a simulated operator plays a stroke script to the recorder.

The SRP-style offline recorder (:class:`twin.teach.OfflineRecorder`) with the robot's
reachability checker as its guard; the recording is then built, run and scored by
:func:`twin.rehearsal.pipeline.rehearse_recording`.
"""

from dataclasses import dataclass
from pathlib import Path

from twin.exceptions import TwinError
from twin.rehearsal.pipeline import Stage, rehearse_recording, teaching_events
from twin.rehearsal.result import Rehearsal, RehearsalOptions
from twin.robot import DEFAULT_GUN, DEFAULT_VARIANT
from twin.teach import (
    OfflineRecorder,
    OfflineResult,
    RecorderConfig,
    RecordingMeta,
    SimulatedOperator,
    StrokeScript,
    load_stroke_script,
)
from twin.teach.checkers import make_checker


@dataclass(frozen=True)
class OfflineTeaching:
    """An offline rehearsal: who teaches what, and where it is painted.

    Attributes:
        name: scenario name.
        title: one line saying what is rehearsed.
        script: the stroke script the simulated operator plays (a TOML path or parsed).
        mode: ``continuous`` or ``point_to_point``.
        stage: scene, part, target and program settings.
        brush: brush selected at the start (the script may change it with the d-pad).
        checker: reachability guard of the recorder (``kinematic``, ``box``, ``ellipsoid``,
            ``all``).
        seed: default seed of the operator's hand and tracker noise.

    """

    name: str
    title: str
    script: Path | StrokeScript
    mode: str
    stage: Stage
    brush: int = 1
    checker: str = "kinematic"
    seed: int = 1

    def teach(self, options: RehearsalOptions) -> OfflineResult:
        """Run the teaching session (lockstep, or paced by the wall clock with ``realtime``)."""
        seed = options.seed_or(self.seed)
        _, wobj = self.stage.for_options(options).booth()
        script = (
            self.script
            if isinstance(self.script, StrokeScript)
            else load_stroke_script(self.script)
        )
        operator = SimulatedOperator(script, seed)
        meta = RecordingMeta.taught(wobj, f"rehearsal {self.name}: sim:{script.name}", seed)
        recorder = OfflineRecorder(
            meta,
            checker=make_checker(self.checker, wobj, DEFAULT_GUN, DEFAULT_VARIANT),
            config=RecorderConfig(mode=self.mode, brush=self.brush, rate_hz=operator.rate_hz),
        )
        return recorder.run(operator, operator.duration_s, realtime=options.realtime)

    def rehearse(self, options: RehearsalOptions) -> Rehearsal:
        """Teach, build, run and score.

        Raises:
            TwinError: nothing was recorded, or the program cannot be built.

        """
        result = self.teach(options)
        if result.recording is None:
            raise TwinError(f"scenario {self.name}: the teaching session recorded nothing")
        return rehearse_recording(
            self.name,
            self.title,
            result.recording,
            self.stage.for_options(options),
            options.seed_or(self.seed),
            events=teaching_events(result.events),
            facts={"teaching": result.summary()},
            progress=options.progress,
        )
