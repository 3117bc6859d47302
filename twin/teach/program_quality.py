"""The quality report of a built paint program: targets, strokes, speeds, zones, arcs, noise.

What ``twin rapid build --json`` adds to its summary (docs/architecture.md §5), from the moves
and targets of a :class:`~twin.teach.program_build.BuiltProgram` and the noise floor of its
planned path. The score against the recording (``score_delta``) needs the virtual controller
and is added by the caller (:mod:`twin.rehearsal.program_check`).
"""

from collections import Counter
from dataclasses import dataclass

from twin.teach.program_build import BuiltProgram


@dataclass(frozen=True)
class ProgramQuality:
    """The figures of one program.

    Attributes:
        targets: robtargets of the program (circle points included).
        targets_per_stroke: robtargets of each stroke routine (approach, retract and circle
            points included).
        speeds: distinct paint speeds (``vPaint<v>``: the levels ``--max-speeds`` bounds).
        travel_speeds: distinct travel speeds (``vTravel``: one, ``--travel-speed-mm-s``).
        zones: moves per zonedata name (``fine``, ``z5``, ...).
        arcs: circular moves (PaintC/MoveC: the moves with a circle point).
        noise_floor_mm: position noise of the recording the reduction respected [mm].
        noise_floor_deg: orientation noise [deg].

    """

    targets: int
    targets_per_stroke: tuple[int, ...]
    speeds: int
    travel_speeds: int
    zones: dict[str, int]
    arcs: int
    noise_floor_mm: float
    noise_floor_deg: float

    def to_dict(self) -> dict[str, object]:
        """The report keys of docs/architecture.md §5 (JSON-ready)."""
        return {
            "targets": self.targets,
            "targets_per_stroke": list(self.targets_per_stroke),
            "speeds": self.speeds,
            "travel_speeds": self.travel_speeds,
            "zones": dict(self.zones),
            "arcs": self.arcs,
            "noise_floor_mm": self.noise_floor_mm,
            "noise_floor_deg": self.noise_floor_deg,
        }


def program_quality(built: BuiltProgram) -> ProgramQuality:
    """The quality figures of ``built`` (no controller run)."""
    zones = Counter(move.zone for move in built.moves)
    arcs = sum(move.via is not None for move in built.moves)
    return ProgramQuality(
        targets=len(built.targets) + arcs,
        targets_per_stroke=tuple(stroke.targets for stroke in built.strokes),
        speeds=len({move.speed_mm_s for move in built.moves if move.paints}),
        travel_speeds=len({move.speed_mm_s for move in built.moves if not move.paints}),
        zones=dict(sorted(zones.items())),
        arcs=arcs,
        noise_floor_mm=round(float(built.plan.noise_floor.pos_mm), 3),
        noise_floor_deg=round(float(built.plan.noise_floor.ori_deg), 3),
    )
