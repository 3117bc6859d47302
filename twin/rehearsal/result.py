"""What a rehearsal produced, and the options every scenario is run with."""

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from twin.paint import PaintScore, Workpiece
from twin.teach.program_build import BuiltProgram
from twin.teach.recording import Recording

SCORE_SOURCES = ("controller", "replay")
"""Where a rehearsal's score comes from: the generated program run on the virtual controller,
or the recording replayed on the part with :mod:`twin.paint` (when the controller cannot run
the program)."""
EVENT_LEVELS = ("INFO", "WARN", "ERROR")


@dataclass(frozen=True)
class RehearsalOptions:
    """How a scenario is run.

    Attributes:
        seed: seed of every random draw (None = the scenario's default).
        realtime: pace the teaching session by the wall clock (250 Hz), as with a person at
            a real tracker; otherwise lockstep (simulated time, as fast as the machine allows).
        short: the scenario's shorter variant (fewer passes or settings; used by the tests).
        progress: report long stages on stderr.
        part: paint this part instead of the scenario's (a built-in name, a part folder or a
            mesh file; ``twin rehearse --part``), in its booth; None: the scenario's.

    """

    seed: int | None = None
    realtime: bool = False
    short: bool = False
    progress: bool = False
    part: str | None = None

    def seed_or(self, default: int) -> int:
        """The seed to use: the option, else the scenario's ``default``."""
        return default if self.seed is None else int(self.seed)


@dataclass(frozen=True)
class SessionEvent:
    """Something worth a line in the session log, at ``t_s`` [s] of the rehearsal."""

    t_s: float
    text: str
    level: str = "INFO"


@dataclass(frozen=True)
class Table:
    """A table a scenario prints besides the score (title, column headers, rows)."""

    title: str
    headers: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: title, headers and rows (lists of values)."""
        return {
            "title": self.title,
            "headers": list(self.headers),
            "rows": [list(r) for r in self.rows],
        }


@dataclass(frozen=True, eq=False)
class Rehearsal:
    """The outcome of one scenario.

    Attributes:
        name: the scenario's name (its file stem).
        title: one line saying what was rehearsed.
        recording: the taught recording (what ``recording.csv`` holds).
        program: the RAPID program built from it.
        score: the paint score (score.json).
        score_source: ``controller`` or ``replay`` (:data:`SCORE_SOURCES`).
        workpiece: the painted part.
        dft_um: final film thickness per cell [um] (what ``dft.png`` shows).
        target_um: target DFT [um].
        executed: the path the controller ran (TCP in the work object, joints), if it ran.
        events: teaching and controller events for the session log.
        tables: extra tables of the scenario (sweeps, checker disagreements).
        facts: extra figures of the scenario (JSON-ready).
        ok: the scenario's own verdict (False: exit 1).

    """

    name: str
    title: str
    recording: Recording
    program: BuiltProgram
    score: PaintScore
    score_source: str
    workpiece: Workpiece
    dft_um: NDArray[np.float64]
    target_um: float
    executed: Recording | None = None
    events: tuple[SessionEvent, ...] = ()
    tables: tuple[Table, ...] = ()
    facts: dict[str, Any] = field(default_factory=dict)
    ok: bool = True
