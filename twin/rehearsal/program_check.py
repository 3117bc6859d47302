"""The score check of a built program: run it on the virtual controller, replay the recording.

``twin rapid build --json`` (unless ``--no-check``) and ``benchmarks/program_quality.py``
report how far the program's paint is from the recording's: the program runs on a lockstep
:func:`~twin.controller.run_program_score` painting the part, the recording is replayed on
the same part (:func:`~twin.compare.scores.replay_score`), and the differences are the
``score_delta`` keys of docs/architecture.md §5.
"""

from dataclasses import dataclass

from twin.compare.scores import replay_score
from twin.controller import ControllerConfig, ModuleText, run_program_score
from twin.controller.event_log import CODE_CORNER_PATH_FAILURE
from twin.paint import load_brush_table
from twin.part import PartDefinition, as_definition
from twin.teach.program_build import BuiltProgram, program_file_names
from twin.teach.recording import Recording

MAX_RUN_FACTOR = 4.0
"""The program may run this many times the recording's duration (plus a minute)."""


@dataclass(frozen=True)
class ScoreCheck:
    """The program's score against the recording's.

    Attributes:
        coverage_pts: program coverage minus recording coverage [percentage points].
        mean_dft_pct: program mean DFT against the recording's, (p - r) / r [%].
        corner_path_warnings: 50024 "Corner path failure" events of the run.
        completed: the program ran to its end.
        error: why it did not, else None.

    """

    coverage_pts: float
    mean_dft_pct: float
    corner_path_warnings: int
    completed: bool
    error: str | None

    def to_dict(self) -> dict[str, object]:
        """The ``score_delta`` object of docs/architecture.md §5."""
        return {
            "coverage_pts": self.coverage_pts,
            "mean_dft_pct": self.mean_dft_pct,
            "corner_path_warnings": self.corner_path_warnings,
            "completed": self.completed,
            "error": self.error,
        }


def check_program(
    built: BuiltProgram,
    recording: Recording,
    part: "str | PartDefinition" = "flat_panel",
    target_um: float | None = None,
    config: ControllerConfig | None = None,
) -> ScoreCheck:
    """Run ``built`` painting ``part`` and compare its score with ``recording``'s replay.

    ``target_um`` [um] defaults to the part's coating spec NDFT; ``config`` is the
    controller's (its scene; lockstep is forced on); default the default.

    Raises:
        InvalidInputError: unknown part, or the recording uses a brush the table lacks.
        RapidProgramError: the controller cannot run an instruction of the program.

    """
    modules = tuple(
        ModuleText(module.text, name)
        for module, name in zip(
            built.modules, program_file_names("program.mod", built), strict=True
        )
    )
    duration_s = float(recording.t_s[-1] - recording.t_s[0])
    definition = as_definition(part)
    run = run_program_score(
        modules, definition, target_um, config, max_s=MAX_RUN_FACTOR * duration_s + 60.0
    )
    target = definition.resolved_target_um(target_um)
    replay = replay_score(recording, definition.workpiece(), load_brush_table(), target).score
    ran, taught = run.score, replay
    mean_pct = (
        100.0 * (ran.dft_mean_um - taught.dft_mean_um) / taught.dft_mean_um
        if taught.dft_mean_um > 0
        else 0.0
    )
    corners = sum(event.code == CODE_CORNER_PATH_FAILURE for event in run.events)
    return ScoreCheck(
        coverage_pts=ran.coverage_pct - taught.coverage_pct,
        mean_dft_pct=mean_pct,
        corner_path_warnings=corners,
        completed=run.completed,
        error=run.error,
    )
