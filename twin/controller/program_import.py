"""Program import: run an existing paint program and keep the path it executed as a recording.

``twin rapid import PROGRAM.mod [MORE.mod ...] -o REC.csv`` loads the modules into a lockstep
controller painting a part, runs the program to its end with the TCP trace on
(:mod:`twin.controller.tcp_trace`: every 4 ms tick's measured TCP in the program's work
object, and the gun's brush), and writes the trace as a Recording CSV v1 (mode
``continuous``), so a hand-written program can be held against a taught one with
``twin compare``.
"""

import os
from collections.abc import Sequence
from pathlib import Path

from twin.controller.config import ControllerConfig
from twin.controller.program_run import ProgramRun, run_program_score
from twin.controller.programs import ModuleText
from twin.exceptions import TwinError
from twin.part import PartDefinition
from twin.text_input import read_text_file

DEFAULT_IMPORT_MAX_S = 3600.0
"""Longest controller time an imported program may run [s]."""


class ProgramImportError(TwinError):
    """The imported program did not run to its end (its run-time error or the time limit)."""


def import_program(
    paths: Sequence[str | os.PathLike[str]],
    part: "str | PartDefinition" = "flat_panel",
    config: ControllerConfig | None = None,
    max_s: float = DEFAULT_IMPORT_MAX_S,
) -> ProgramRun:
    """Run the modules ``paths`` (one task) painting ``part``; the run with its TCP trace.

    The trace's source names the first module file.

    Raises:
        FileFormatError: a file cannot be read as text.
        RapidError: a module does not parse (file:line:col).
        RapidProgramError: an instruction the controller does not run (file:line:col).
        InvalidInputError: unknown part (a built-in name, part folder or mesh file).
        ProgramImportError: the program stopped with an error or did not end within ``max_s``.

    """
    modules = tuple(ModuleText(read_text_file(p), str(p)) for p in paths)
    run = run_program_score(
        modules, part, config=config, max_s=max_s, tcp_trace=Path(paths[0]).name
    )
    if not run.completed:
        raise ProgramImportError(f"the program did not run to its end: {run.error}")
    return run
