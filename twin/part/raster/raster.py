"""The automatic raster of a part: face groups, passes, turns, routes, and the stroke script.

docs/raster.md describes the result. The script a simulated operator plays
(``twin teach offline --tracker sim:STROKES.toml``): select the brush (d-pad right from the
recorder's brush 1), start the recording (menu) at the first approach point, come in along the
normal, paint the passes of each face group (largest first) joined by half-circle turns, retract
along the normal, route to the next group outside the part's box, and stop the recording (menu).
The hand is ideal (no tremor, drift or tracker noise) and each move's speed ramp is
:data:`RAMP_S`, so the TCP holds the raster's speed through the corners of a pass polyline: the
script is the baseline a taught recording is compared with.
"""

from dataclasses import dataclass, replace

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.part.raster.face_groups import FaceGroup, face_groups
from twin.part.raster.passes import MIN_DIRECTION_DEG, RasterPass, group_passes, pass_frame
from twin.part.raster.script_file import stroke_script_toml
from twin.part.raster.settings import DIRECTION_CHOICES, RasterSettings
from twin.part.raster.travel import group_route, turn_via
from twin.rotations import continuous_quaternion_signs, quat_rotate
from twin.teach.stroke_script import HandModel, Segment, StrokeScript

RAMP_S = 0.01
RATE_HZ = 250.0
DWELL_S = 0.6
IDEAL_HAND = HandModel(
    tremor_mm=0.0, tremor_deg=0.0, drift_mm=0.0, noise_mm=0.0, noise_deg=0.0, dropout_rate_hz=0.0
)


@dataclass(frozen=True, eq=False)
class Raster:
    """A generated raster: its passes and the stroke script that plays them.

    Attributes:
        part: the part's name.
        settings: what it was generated with.
        groups: the face groups painted, in painting order.
        passes: every pass, in painting order.
        script: the stroke script.
        notes: a comment for some of the script's segments (by index).

    """

    part: str
    settings: RasterSettings
    groups: tuple[FaceGroup, ...]
    passes: tuple[RasterPass, ...]
    script: StrokeScript
    notes: dict[int, str]

    def toml(self, header: tuple[str, ...] = ()) -> str:
        """The stroke script as TOML text, ``header`` as its first comment lines."""
        return stroke_script_toml(self.script, header, self.notes)

    def painted_mm(self) -> float:
        """Length of the gun-on moves [mm] (arcs as their two chords)."""
        return sum(p.length_mm(gun_on=True) for p in self.passes)


def _select(groups: tuple[FaceGroup, ...], names: tuple[str, ...] | None) -> tuple[FaceGroup, ...]:
    if names is None:
        return groups
    known = [g.name for g in groups]
    for name in names:
        if name not in known:
            raise InvalidInputError(
                f"--groups: no painted face group {name!r} on this part (its groups: "
                f"{', '.join(known)})"
            )
    return tuple(g for g in groups if g.name in names)


def _check_direction(direction: NDArray[np.float64], main: FaceGroup) -> None:
    angle = float(np.degrees(np.arccos(min(abs(float(direction @ main.normal)), 1.0))))
    if angle < MIN_DIRECTION_DEG:
        normal = ", ".join(f"{v:.3g}" for v in main.normal + 0.0)
        raise InvalidInputError(
            f"--direction {', '.join(f'{v:.3g}' for v in direction + 0.0)}: {angle:.1f} deg from "
            f"the part's main painting normal ({normal}, face group {main.name}); the passes need "
            f"a direction along the part: {DIRECTION_CHOICES} at least {MIN_DIRECTION_DEG:g} deg "
            "from that normal"
        )


def _tuple(values: ArrayLike) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, float))


class _Builder:
    """Collects the script's segments with their comments."""

    def __init__(self) -> None:
        self.segments: list[Segment] = []
        self.notes: dict[int, str] = {}

    def add(self, segment: Segment, note: str | None = None) -> None:
        if note is not None:
            self.notes[len(self.segments)] = note
        self.segments.append(segment)

    def move(
        self,
        to_mm: ArrayLike,
        quat: ArrayLike,
        trigger: bool,
        note: str | None = None,
        via_mm: ArrayLike | None = None,
    ) -> None:
        """A line to ``to_mm`` (an arc through ``via_mm`` when given) turning to ``quat``."""
        if via_mm is None or np.isnan(np.asarray(via_mm, float)).any():
            segment = Segment(
                "line", to_mm=_tuple(to_mm), quat=_tuple(quat), trigger=float(trigger)
            )
        else:
            segment = Segment(
                "arc",
                via_mm=_tuple(via_mm),
                to_mm=_tuple(to_mm),
                quat=_tuple(quat),
                trigger=float(trigger),
            )
        self.add(segment, note)


def generate_raster(
    part: str, mesh: trimesh.Trimesh, painted_faces: ArrayLike, settings: RasterSettings
) -> Raster:
    """Generate the raster of a part (a mesh in mm in its work-object frame).

    Raises:
        InvalidInputError: no painted face, an unknown face group, a direction within
            :data:`MIN_DIRECTION_DEG` of the main painting normal, or no pass cuts the part.

    """
    groups = _select(face_groups(mesh, painted_faces), settings.groups)
    main = groups[0]
    direction = np.asarray(settings.direction, float)
    _check_direction(direction, main)
    painted: list[tuple[FaceGroup, list[RasterPass]]] = []
    for group in groups:
        along, across = pass_frame(group, direction, main.normal)
        passes = group_passes(mesh, group, along, across, settings)
        if passes:
            painted.append((group, passes))
    if not painted:
        raise InvalidInputError(f"part {part}: no pass cuts a painted face")
    # One orientation sequence without sign jumps over the whole script.
    every = continuous_quaternion_signs(np.concatenate([p.quat for _, ps in painted for p in ps]))
    at = 0
    for _, passes in painted:
        for i, p in enumerate(passes):
            passes[i] = replace(p, quat=every[at : at + len(p.quat)])
            at += len(p.quat)
    build = _Builder()
    for _ in range(settings.brush - 1):
        build.add(
            Segment("dwell", duration_s=DWELL_S, press=("dpad_right",)), "select the next brush"
        )
    build.add(Segment("dwell", duration_s=DWELL_S, press=("menu",)), "start recording")
    first = painted[0][1][0]
    start = _approach(first, 0, settings.approach_mm)
    bounds = np.asarray(mesh.bounds, float)
    previous: tuple[FaceGroup, NDArray[np.float64], NDArray[np.float64]] | None = None
    for group, passes in painted:
        head = passes[0]
        if previous is not None:
            last_group, retract, quat = previous
            route = group_route(
                retract,
                last_group.axis,
                _approach(head, 0, settings.approach_mm),
                group.axis,
                main.axis,
                bounds,
                settings.approach_mm,
            )
            for k, point in enumerate(route):
                build.move(
                    point,
                    head.quat[0] if k else quat,
                    False,
                    f"to face group {group.name}" if k == 0 else None,
                )
        build.move(head.pos_mm[0], head.quat[0], False, f"face group {group.name}: approach")
        for number, p in enumerate(passes):
            if number:
                _turn(build, passes[number - 1], p)
            for k in range(1, len(p.pos_mm)):
                note = (
                    f"pass {number + 1} of {group.name} (plane {p.offset_mm:.1f} mm across)"
                    if k == 1
                    else None
                )
                build.move(p.pos_mm[k], p.quat[k], bool(p.gun_on[k - 1]), note, p.via_mm[k - 1])
        tail = passes[-1]
        retract = _approach(tail, -1, settings.approach_mm)
        build.move(retract, tail.quat[-1], False, "retract")
        previous = (group, retract, tail.quat[-1])
    build.add(Segment("dwell", duration_s=DWELL_S, press=("menu",)), "stop recording")
    script = StrokeScript(
        name=f"{part} raster",
        segments=tuple(build.segments),
        start_mm=_tuple(start),  # type: ignore[arg-type]
        start_quat=_tuple(first.quat[0]),  # type: ignore[arg-type]
        rate_hz=RATE_HZ,
        seed=0,
        speed_mm_s=settings.speed_mm_s,
        ramp_s=RAMP_S,
        hand=IDEAL_HAND,
    )
    return Raster(
        part,
        settings,
        tuple(g for g, _ in painted),
        tuple(p for _, ps in painted for p in ps),
        script,
        build.notes,
    )


def _approach(p: RasterPass, index: int, distance_mm: float) -> NDArray[np.float64]:
    """The point ``distance_mm`` back along the gun axis from pass point ``index`` [mm]."""
    axis = quat_rotate(p.quat[index], np.array([0.0, 0.0, 1.0]))
    return p.pos_mm[index] - distance_mm * axis


def _turn(build: _Builder, done: RasterPass, following: RasterPass) -> None:
    """The half-circle turn (gun off) from the end of ``done`` to the start of ``following``."""
    outward = done.pos_mm[-1] - done.pos_mm[-2]
    via = turn_via(done.pos_mm[-1], following.pos_mm[0], outward)
    build.move(following.pos_mm[0], following.quat[0], False, "turn", via)
