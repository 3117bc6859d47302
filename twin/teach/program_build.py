"""Recording -> RAPID paint program: reduction, strokes, speeds, zones, confdata, modules.

The glue between a :class:`~twin.teach.recording.Recording` and :mod:`rapid.program`:

1. the planned path (:func:`twin.teach.path_plan.plan_path`): the noise floor, pre-filter and
   orientation smoothing, straight segments and circular arcs with forced points (first, last,
   every brush change, every taught point of a point-to-point recording), dwell dropped;
2. strokes: each run of kept segments with the gun on becomes a routine ``StrokeN`` (a comment
   with its brush, length and speed), entered from an approach target and left to a retract
   target ``approach_mm`` back along the tool axis from its first and last points; the gun-off
   samples between strokes are left out (the robot travels from one retract to the next
   approach instead);
3. per stroke segment: the brush of its start sample, a speed (a few levels of the taught
   timing, or ``speed_mm_s``), a circle point for an arc, a zone that fits its corner inside
   the stroke, ``fine`` at its first and last points, and a ``WaitTime`` where the gun stood
   spraying; approach, retract and travel at the one travel speed; a painted straight move on
   which a joint cannot keep the speed is split so that only that piece slows
   (:mod:`twin.teach.joint_speed_split`);
4. travel from one retract to the next approach is a MoveJ where that is safe (see
   :func:`joint_travel_is_safe`), else a MoveL;
5. confdata from the closed-form IK of :mod:`twin.robot` (nearest branch along the path, or
   nearest the recorded joints of an online recording); every sample is checked for
   reachability and the first unreachable one is reported;
6. :func:`rapid.program.generate_program` in the chosen style (``paint``: PaintL/SetBrush;
   ``io``: MoveL and a gun output), then our own lint on the result.

The kinematics is a parameter (:class:`PathKinematics`), so a test or another robot can supply
its own.
"""

import math
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

import rapid
from rapid import (
    DEFAULT_MAX_MODULE_LINES,
    GeneratedModule,
    LintConfig,
    Move,
    ProgramSpec,
    RapidGenerateError,
    Routine,
    Target,
    ToolSpec,
    Trigger,
    WobjSpec,
    generate_program,
    is_identifier,
    lint_sources,
)
from twin import __version__
from twin.exceptions import InvalidInputError, TwinError
from twin.files import write_text_atomic
from twin.paths import asset_path
from twin.pose import Pose
from twin.robot import (
    DEFAULT_ASSESSMENT,
    HOME_Q_DEG,
    AssessmentConfig,
    Kinematic,
    Tool,
    confdata,
    forward_kinematics,
    get_variant,
    ik_path_rad,
    nearest_ik,
)
from twin.robot.variants import RobotVariant
from twin.rotations import quat_multiply, quat_rotate, quat_slerp
from twin.teach.joint_speed_split import sample_move, slow_splits
from twin.teach.path_plan import PlannedPath, PlanSettings, plan_path
from twin.teach.recording import Recording
from twin.teach.reduction import ReductionConfig, circle_through
from twin.teach.zone_fit import STANDARD_ZONES, largest_zone, zone_radius_mm
from twin.text_input import parse_toml, read_text_file
from twin.units import deg_to_rad

FloatArray = NDArray[np.float64]

WITHIN_LIMITS = replace(DEFAULT_ASSESSMENT, joint_limit_warn_deg=0.0, wrist_singular_deg=0.0)
"""Reach thresholds of the build: any configuration inside the joint limits; wrist
singularities are allowed (the program runs with ``SingArea \\Wrist``), elbow and shoulder
singularities are not."""
POINT_TO_POINT_MODES = ("point_to_point", "online_point_to_point")
DEFAULT_TRAVEL_SPEED_MM_S = 800.0
DEFAULT_TOL_MM = 5.0
"""Position tolerance of the build [mm]: a hand-held tracker's absolute accuracy (about 5 mm in
x-y for a Vive controller); below it the recording says nothing about the path meant."""
DEFAULT_MAX_SEGMENT_MM = 2000.0
"""Longest straight move of the build [mm]: a straight stroke stays one move."""
STYLES = ("paint", "io")
JOINT_TRAVEL_SAMPLES = 16
"""Points of a MoveJ's joint interpolation checked by :func:`joint_travel_is_safe`."""
_PREFILTER_RE = re.compile(r"^(none|ma:(\d+))$")


class UnreachableTargetError(TwinError):
    """A target of the path has no IK solution within the joint limits."""


@dataclass(frozen=True)
class BuildConfig:
    """Settings of ``twin rapid build``.

    Attributes:
        tol_mm: position tolerance of the reduction [mm].
        tol_deg: orientation tolerance of the reduction [deg].
        max_segment_mm: longest kept segment [mm].
        speed_mm_s: painting speed [mm/s]; None = the taught timing (a few levels of it).
        travel_speed_mm_s: speed where the gun is off (approach, retreat, between strokes).
        speed_quantum_mm_s: speeds are rounded to multiples of this [mm/s]; the default 5
            moves the film of a paint level by at most 2 % at 125 mm/s and above.
        max_speeds: most paint speed levels.
        speed_tol_pct: film error the speed levels may cause against the taught timing [%].
        zone: the largest fly-by zone (z0 ... z200); each zone fits its corner.
        prefilter: ``"none"`` or ``"ma:N"`` (centred moving average over N samples, N odd).
            The default ``ma:5`` keeps 0.3 mm tracker noise well below a 1 mm tolerance.
        approach_mm: approach/retreat distance back along the tool z axis [mm].
        module_name: name of the first module.
        max_module_lines: split into part modules above this many lines.
        tool_mass_kg: mass of the gun [kg] for the tooldata; its centre of gravity is put
            half-way along the TCP offset (the recording carries no load data) [choice].
        wobj_name: RAPID name of the work object.
        v_ori_deg_s: orientation speed of the generated speeddata [deg/s].
        style: ``"paint"`` (PaintL/SetBrush, RobotWare Paint) or ``"io"`` (MoveL, the gun on
            the digital output ``gun_signal``).
        gun_signal: the ``io`` style's gun output.
        trigger_offset_mm: ``io`` style: open/close the gun this far before the stroke's first
            and last points (``TriggL``/``TriggIO``) [mm]; None: ``SetDO`` at the stop points.
        trigger_offset_s: the same as a time [s] (at most one of the two).
        arcs: fit circular arcs (``PaintC``); a trigger offset turns them off (``TriggL`` is
            linear).

    """

    tol_mm: float = DEFAULT_TOL_MM
    tol_deg: float = 1.0
    max_segment_mm: float = DEFAULT_MAX_SEGMENT_MM
    speed_mm_s: float | None = None
    travel_speed_mm_s: float = DEFAULT_TRAVEL_SPEED_MM_S
    speed_quantum_mm_s: float = 5.0
    max_speeds: int = 4
    speed_tol_pct: float = 5.0
    zone: str = "z200"
    prefilter: str = "ma:5"
    approach_mm: float = 100.0
    module_name: str = "Paint"
    max_module_lines: int = DEFAULT_MAX_MODULE_LINES
    tool_mass_kg: float = 5.0
    wobj_name: str = "wobjPart"
    v_ori_deg_s: float = 500.0
    style: str = "paint"
    gun_signal: str = "doGunOn"
    trigger_offset_mm: float | None = None
    trigger_offset_s: float | None = None
    arcs: bool = True

    def __post_init__(self) -> None:
        for name in ("travel_speed_mm_s", "speed_quantum_mm_s", "v_ori_deg_s", "tool_mass_kg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name} = {value}: must be > 0")
        if self.speed_mm_s is not None and not (
            math.isfinite(self.speed_mm_s) and self.speed_mm_s > 0
        ):
            raise InvalidInputError(f"speed_mm_s = {self.speed_mm_s}: must be > 0")
        if not (math.isfinite(self.approach_mm) and self.approach_mm >= 0):
            raise InvalidInputError(f"approach_mm = {self.approach_mm}: must be >= 0")
        if _PREFILTER_RE.match(self.prefilter) is None:
            raise InvalidInputError(f"prefilter {self.prefilter!r}: expected 'none' or 'ma:N'")
        if self.zone not in STANDARD_ZONES:
            raise InvalidInputError(
                f"zone {self.zone!r}: expected one of {', '.join(STANDARD_ZONES)}"
            )
        if self.max_speeds < 1:
            raise InvalidInputError(f"max_speeds = {self.max_speeds}: must be >= 1")
        if not (math.isfinite(self.speed_tol_pct) and 0 <= self.speed_tol_pct < 100):
            raise InvalidInputError(f"speed_tol_pct = {self.speed_tol_pct}: must be in [0, 100)")
        ReductionConfig(self.tol_mm, self.tol_deg, self.max_segment_mm)
        self._check_style()

    def _check_style(self) -> None:
        if self.style not in STYLES:
            raise InvalidInputError(f"style {self.style!r}: expected paint or io")
        if not is_identifier(self.gun_signal):
            raise InvalidInputError(f"gun signal {self.gun_signal!r}: not a RAPID identifier")
        offsets = [v for v in (self.trigger_offset_mm, self.trigger_offset_s) if v is not None]
        if offsets and self.style != "io":
            raise InvalidInputError("a trigger offset needs style io")
        if len(offsets) > 1:
            raise InvalidInputError("give the trigger offset in mm or in s, not both")
        if offsets and not (math.isfinite(offsets[0]) and offsets[0] >= 0):
            raise InvalidInputError(f"trigger offset {offsets[0]}: must be >= 0")
        if self.trigger_offset_mm is not None and self.trigger_offset_mm > self.approach_mm:
            raise InvalidInputError(
                f"trigger offset {self.trigger_offset_mm:g} mm: at most the approach distance "
                f"({self.approach_mm:g} mm), the gun opens on the approach move"
            )

    @property
    def trigger(self) -> Trigger | None:
        """The ``io`` style's trigger offset, or None."""
        if self.trigger_offset_mm is not None:
            return Trigger(self.trigger_offset_mm)
        if self.trigger_offset_s is not None:
            return Trigger(self.trigger_offset_s, time=True)
        return None

    @property
    def reduction(self) -> ReductionConfig:
        """The tolerances as a :class:`ReductionConfig`."""
        return ReductionConfig(self.tol_mm, self.tol_deg, self.max_segment_mm)


class PathKinematics(Protocol):
    """What the builder needs from a robot; poses are TCP poses in the base frame [mm, quat]."""

    def reachable(self, pos_mm: FloatArray, quat: FloatArray) -> NDArray[np.bool_]:
        """Per pose (N, 3) / (N, 4): True when the robot can work there."""
        ...

    def why_unreachable(self, pos_mm: FloatArray, quat: FloatArray) -> str:
        """Reason for one pose (3,) / (4,) that :meth:`reachable` rejects."""
        ...

    def ik_path(
        self, pos_mm: FloatArray, quat: FloatArray, seeds_deg: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64], int | None]:
        """Joints [deg] (K, 6) and confdata (K, 4) along a continuous joint path through the poses.

        ``seeds_deg`` (K, 6), when given, are the joints the robot had near each pose (online
        recordings): the solution nearest them is used. Returns the joints, the confdata and
        None, or the partial arrays and the first index without a solution.
        """
        ...

    def tcp_mm(self, q_deg: FloatArray) -> FloatArray:
        """TCP positions in the base frame [mm] (n, 3) of joint configurations [deg] (n, 6)."""
        ...

    def speed_limits_mm_s(
        self, pos_mm: FloatArray, quat: FloatArray, seed_deg: FloatArray
    ) -> FloatArray | None:
        """Per step of a sampled path (n, 3) / (n, 4) the highest TCP speed [mm/s] (n-1,).

        The highest speed at which no joint exceeds its speed limit, with the joints
        following the path continuously from ``seed_deg`` (6,); None when they cannot (the
        path leaves the reach or passes a singularity).
        """
        ...


@dataclass(frozen=True)
class RobotKinematics:
    """:class:`PathKinematics` of the IRB 52-like arm (closed-form IK of :mod:`twin.robot`).

    Reachability is :class:`twin.robot.Kinematic` (IK inside the joint limits, not singular);
    ``config`` defaults to accepting every configuration inside the limits.
    """

    variant: RobotVariant
    tool: Tool
    seed_deg: tuple[float, ...] = HOME_Q_DEG
    config: AssessmentConfig = WITHIN_LIMITS

    @property
    def checker(self) -> Kinematic:
        """The reachability checker in the base frame."""
        return Kinematic(self.variant, self.tool, Pose(), self.config)

    def reachable(self, pos_mm: FloatArray, quat: FloatArray) -> NDArray[np.bool_]:
        """Vectorised :meth:`twin.robot.Kinematic.check_many`."""
        return self.checker.check_many(pos_mm, quat).ok

    def why_unreachable(self, pos_mm: FloatArray, quat: FloatArray) -> str:
        """The checker's reason (names the joint, the singularity or the reach)."""
        pose = Pose.from_arrays(pos_mm, quat, "T_base_tcp")
        return self.checker.check(pose).reason

    def ik_path(
        self, pos_mm: FloatArray, quat: FloatArray, seeds_deg: FloatArray | None = None
    ) -> tuple[FloatArray, NDArray[np.int64], int | None]:
        """Nearest-branch IK along the poses, from ``seed_deg`` or the given seeds."""
        seed = deg_to_rad(self.seed_deg)
        q_deg = np.zeros((pos_mm.shape[0], 6))
        out = np.zeros((pos_mm.shape[0], 4), dtype=np.int64)
        for i in range(pos_mm.shape[0]):
            if seeds_deg is not None:
                seed = deg_to_rad(seeds_deg[i])
            pose = Pose(tuple(pos_mm[i].tolist()), tuple(quat[i].tolist()))  # type: ignore[arg-type]
            solution = nearest_ik(pose, seed, self.variant, self.tool)
            if solution is None:
                return q_deg[:i], out[:i], i
            seed = np.array(solution.q_rad)
            q_deg[i] = np.rad2deg(seed)
            out[i] = confdata(seed, self.variant)
        return q_deg, out, None

    def tcp_mm(self, q_deg: FloatArray) -> FloatArray:
        """Forward kinematics of :mod:`twin.robot` with the gun, in mm."""
        pos_m, _ = forward_kinematics(deg_to_rad(q_deg), self.variant, self.tool)
        return 1000.0 * pos_m

    def speed_limits_mm_s(
        self, pos_mm: FloatArray, quat: FloatArray, seed_deg: FloatArray
    ) -> FloatArray | None:
        """The joint speeds of :mod:`twin.robot`'s variant along its branch-continuous IK."""
        q_rad, bad = ik_path_rad(pos_mm, quat, deg_to_rad(seed_deg), self.tool, self.variant)
        if bad is not None:
            return None
        step_mm = np.linalg.norm(np.diff(pos_mm, axis=0), axis=1)
        max_rad_s = deg_to_rad(np.array(self.variant.max_speed_deg_s))
        step_s = np.max(np.abs(np.diff(q_rad, axis=0)) / max_rad_s, axis=1)
        return np.divide(step_mm, step_s, out=np.full(step_mm.shape, np.inf), where=step_s > 0)


@dataclass(frozen=True)
class Stroke:
    """One stroke routine of a built program.

    Attributes:
        name: its RAPID routine (``Stroke1`` ...).
        samples: first and last recording sample it paints (inclusive).
        brushes: the brushes it sprays, in order of first use.
        length_mm: painted path length (the chords between its kept points) [mm].
        speeds_mm_s: its paint speeds, sorted [mm/s].
        targets: its robtargets (approach, painted points and circle points, retract).
        moves: its moves (one per robtarget but the circle points).
        travel: ``"MoveJ"`` or ``"MoveL"``: how the robot gets to its approach target.
        wait_s: the time it stands spraying (its ``WaitTime``) [s].

    """

    name: str
    samples: tuple[int, int]
    brushes: tuple[int, ...]
    length_mm: float
    speeds_mm_s: tuple[float, ...]
    targets: int
    moves: int
    travel: str
    wait_s: float = 0.0


@dataclass(frozen=True, eq=False)
class BuiltProgram:
    """Result of :func:`build_program`.

    Attributes:
        modules: the generated modules (first one holds ``main``).
        kept: indices of the recording samples the program goes through, shape (K,).
        plan: the planned path (noise floor, tolerances used, vias, speeds, zones).
        targets: the end target of every move in program order (per stroke: approach, kept
            samples and split points, retract); circle points are the moves' ``via``.
        moves: the moves handed to the generator, in program order.
        strokes: the stroke routines.
        lint_config: the lint settings the program passed.
        split_points: per target (as ``targets``) whether it splits a segment where a joint
            limits the speed (:mod:`twin.teach.joint_speed_split`): a point on the planned
            path, not a kept sample.

    """

    modules: tuple[GeneratedModule, ...]
    kept: NDArray[np.int64]
    plan: PlannedPath
    targets: tuple[Target, ...]
    moves: tuple[Move, ...]
    strokes: tuple[Stroke, ...]
    lint_config: LintConfig = field(default_factory=LintConfig)
    split_points: tuple[bool, ...] = ()

    @property
    def kept_targets(self) -> tuple[Target, ...]:
        """The targets of the kept samples (``kept``): no approach, retract or split points."""
        split = self.split_points or (False,) * len(self.targets)
        out: list[Target] = []
        first = 0
        for stroke in self.strokes:
            inner = range(first + 1, first + stroke.moves - 1)
            out += [self.targets[i] for i in inner if not split[i]]
            first += stroke.moves
        return tuple(out)


def brush_numbers(table_path: str | os.PathLike[str] | None = None) -> frozenset[int]:
    """Brush numbers of a brush table (``assets/brushes.toml`` by default), plus 0 (off).

    Raises:
        FileFormatError-like TwinError: the table cannot be read or has no ``brushes``.

    """
    path = Path(table_path) if table_path is not None else asset_path("brushes.toml")
    try:
        data = parse_toml(read_text_file(path), str(path))
        numbers = {int(k) for k in data["brushes"]}
    except (KeyError, ValueError, TypeError) as exc:
        raise InvalidInputError(
            f"{path}: not a brush table with [brushes.N] entries ({exc})"
        ) from exc
    return frozenset(numbers | {0})


def rapid_identifier(text: str, prefix: str) -> str:
    """Turn a free-form name into a RAPID identifier (invalid characters -> ``_``)."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    if not name or not name[0].isalpha():
        name = prefix + name
    name = name[:32]
    if not is_identifier(name) or rapid.predefined_type(name) is not None:
        name = (prefix + name)[:32]
    return name


def build_program(
    recording: Recording,
    config: BuildConfig = BuildConfig(),
    kinematics: PathKinematics | None = None,
    brushes: frozenset[int] | None = None,
    source: str = "",
) -> BuiltProgram:
    """Build the RAPID paint program of a recording.

    Args:
        recording: the path in the work object.
        config: build settings.
        kinematics: robot kinematics; default :class:`RobotKinematics` of the recording's robot
            variant and tool.
        brushes: valid brush numbers (0 = off included); default the bundled brush table.
        source: name of the recording for the header comment.

    Raises:
        InvalidInputError: an unknown brush (naming the sample and time) or bad settings.
        UnreachableTargetError: a sample, approach or retreat the robot cannot reach.
        RapidGenerateError: the generator rejected the program (an internal inconsistency).

    """
    meta = recording.meta
    tool = Tool(name=meta.tool_name, tframe=meta.tool, mass_kg=config.tool_mass_kg)
    kin = kinematics or RobotKinematics(get_variant(meta.robot), tool)
    valid_brushes = brushes if brushes is not None else brush_numbers()
    _check_brushes(recording, valid_brushes)
    _check_reach(recording, kin)
    p2p = meta.mode in POINT_TO_POINT_MODES
    plan = plan_path(
        recording.t_s, recording.pos_mm, recording.quat, recording.brush, _settings(config, p2p)
    )
    runs = stroke_runs(recording.brush, plan.kept)
    kept = np.concatenate([plan.kept[lo : hi + 1] for lo, hi in runs])
    rows = _program_rows(plan, runs, {})
    path = _path_targets(recording, plan, rows, kin, config)
    splits = _joint_speed_splits(plan, runs, rows, path, kin)
    if splits:
        rows = _program_rows(plan, runs, splits)
        path = _path_targets(recording, plan, rows, kin, config)
    targets = tuple(t for t, v in zip(path.targets, rows.circle, strict=True) if not v)
    circle_points = tuple(t for t, v in zip(path.targets, rows.circle, strict=True) if v)
    travel = ["MoveJ"]
    back = np.array([0.0, 0.0, -1.0])
    base_pos, base_quat, q_deg, back_mm = path.base_pos, path.base_quat, path.q_deg, path.back_mm
    for k in range(1, len(runs)):
        a, b = int(rows.ends[k - 1]) - 1, int(rows.starts[k])
        planes = (
            (base_pos[a - 1], quat_rotate(base_quat[a - 1], back)),
            (base_pos[b + 1], quat_rotate(base_quat[b + 1], back)),
        )
        clearance = 0.5 * min(back_mm[a], back_mm[b])
        safe = clearance > 0 and joint_travel_is_safe(kin, q_deg[a], q_deg[b], planes, clearance)
        travel.append("MoveJ" if safe else "MoveL")
    routines, strokes = _routines(
        recording,
        plan,
        runs,
        splits,
        targets,
        circle_points,
        back_mm[~np.array(rows.circle, dtype=bool)],
        travel,
        config,
    )
    moves = tuple(m for r in routines for m in r.moves)
    tool_name = rapid_identifier(meta.tool_name, "t")
    spec = ProgramSpec(
        module_name=config.module_name,
        header=_header(recording, plan, kept, config, source),
        tool=ToolSpec(
            tool_name,
            meta.tool.pos_mm,
            meta.tool.quat,
            config.tool_mass_kg,
            tuple(0.5 * v for v in meta.tool.pos_mm),  # type: ignore[arg-type]
        ),
        wobj=WobjSpec(config.wobj_name, meta.wobj.pos_mm, meta.wobj.quat),
        moves=(),
        v_ori_deg_s=config.v_ori_deg_s,
        max_module_lines=config.max_module_lines,
        routines=routines,
        style=config.style,
        gun_signal=config.gun_signal,
        trigger=config.trigger,
    )
    modules = generate_program(spec)
    known = frozenset([config.gun_signal]) if config.style == "io" else frozenset()
    lint_config = LintConfig(brush_min=0, brush_max=max(valid_brushes), known_names=known)
    problems = lint_sources([(f"{m.name}.mod", m.text) for m in modules], lint_config)
    if problems:
        raise RapidGenerateError(
            "generated program fails lint (a generator bug): " + "; ".join(map(str, problems[:3]))
        )
    split_points = tuple(
        f > 0 for f, circle in zip(rows.fraction, rows.circle, strict=True) if not circle
    )
    return BuiltProgram(modules, kept, plan, targets, moves, strokes, lint_config, split_points)


@dataclass(frozen=True)
class _ProgramRows:
    """The robtargets of a program in order, each a pose on the planned path.

    Attributes:
        start: per robtarget the sample it lies at (or the segment it lies on starts at).
        end: the sample its segment ends at (``start`` for a point on the path).
        fraction: how far along that segment it lies (0: at ``start``).
        circle: whether it is a circle point.
        point_row: per planned point (position in ``plan.kept``) its robtarget.
        starts: per stroke its first robtarget (the approach).
        ends: per stroke one past its last robtarget (the retract).

    """

    start: list[int]
    end: list[int]
    fraction: list[float]
    circle: list[bool]
    point_row: dict[int, int]
    starts: NDArray[np.int64]
    ends: NDArray[np.int64]


def _program_rows(
    plan: PlannedPath, runs: list[tuple[int, int]], splits: dict[int, tuple[float, ...]]
) -> _ProgramRows:
    """The robtargets of the strokes ``runs`` of ``plan``.

    Per stroke: its approach, its first point, per segment (its circle point,) its split points
    and its end, its retract. ``splits`` gives the split fractions of a segment, keyed by its
    end's position in ``plan.kept``.
    """
    start: list[int] = []
    end: list[int] = []
    fraction: list[float] = []
    circle: list[bool] = []
    point_row: dict[int, int] = {}
    stroke_rows: list[int] = []

    def add(a: int, b: int = -1, f: float = 0.0, is_circle: bool = False) -> None:
        start.append(a)
        end.append(a if b < 0 else b)
        fraction.append(f)
        circle.append(is_circle)

    for lo, hi in runs:
        first = len(start)
        add(int(plan.kept[lo]))  # the approach
        point_row[lo] = len(start)
        add(int(plan.kept[lo]))
        for j in range(lo + 1, hi + 1):
            if plan.via[j - 1] >= 0:
                add(int(plan.via[j - 1]), is_circle=True)
            for f in splits.get(j, ()):
                add(int(plan.kept[j - 1]), int(plan.kept[j]), f)
            point_row[j] = len(start)
            add(int(plan.kept[j]))
        add(int(plan.kept[hi]))  # the retract
        stroke_rows.append(len(start) - first)
    ends = np.cumsum(stroke_rows).astype(np.int64)
    starts = np.concatenate(([0], ends[:-1])).astype(np.int64)
    return _ProgramRows(start, end, fraction, circle, point_row, starts, ends)


@dataclass(frozen=True, eq=False)
class _PathTargets:
    """The robtargets of :class:`_ProgramRows`: poses, joints and confdata.

    Attributes:
        targets: every robtarget in program order (circle points included).
        base_pos: their positions in the robot base frame [mm], shape (R, 3).
        base_quat: their orientations there, shape (R, 4).
        q_deg: the joints the builder's IK gives them [deg], shape (R, 6).
        back_mm: the approach/retract distance of each (0 inside the strokes) [mm], (R,).

    """

    targets: tuple[Target, ...]
    base_pos: FloatArray
    base_quat: FloatArray
    q_deg: FloatArray
    back_mm: FloatArray


def _path_targets(
    recording: Recording,
    plan: PlannedPath,
    rows: _ProgramRows,
    kin: PathKinematics,
    config: BuildConfig,
) -> _PathTargets:
    """The targets of ``rows``: on the planned path, approach and retract backed off.

    Raises:
        UnreachableTargetError: a target without an IK solution (named by its stroke).

    """
    meta = recording.meta
    start, end = np.array(rows.start), np.array(rows.end)
    fraction = np.array(rows.fraction)
    pos, quat = plan.pos_mm, plan.quat
    all_pos = pos[start] + fraction[:, None] * (pos[end] - pos[start])
    all_quat = quat[start].copy()
    on_segment = fraction > 0
    all_quat[on_segment] = quat_slerp(
        quat[start[on_segment]], quat[end[on_segment]], fraction[on_segment]
    )
    ends_of_strokes = np.concatenate((rows.starts, rows.ends - 1))
    backs = _back_off_distances(
        meta.wobj,
        all_pos[ends_of_strokes],
        all_quat[ends_of_strokes],
        kin,
        config.approach_mm,
    )
    back_mm = np.zeros(start.size)
    back_mm[ends_of_strokes] = backs
    for i in ends_of_strokes:
        all_pos[i] = _backed_off(all_pos[i], all_quat[i], float(back_mm[i]))
    base_pos, base_quat = _to_base(meta.wobj, all_pos, all_quat)
    seeds = None
    if recording.joints_deg is not None:  # online recording: stay on the robot's own branch
        seeds = recording.joints_deg[start]
    q_deg, conf, failed = kin.ik_path(base_pos, base_quat, seeds)
    if failed is not None:
        raise UnreachableTargetError(
            _target_name(recording, start, rows.starts, rows.ends, failed, config)
            + " is not reachable"
        )
    targets = tuple(
        Target(
            tuple(all_pos[i].tolist()),  # type: ignore[arg-type]
            tuple(all_quat[i].tolist()),  # type: ignore[arg-type]
            tuple(int(c) for c in conf[i]),  # type: ignore[arg-type]
        )
        for i in range(all_pos.shape[0])
    )
    return _PathTargets(targets, base_pos, base_quat, q_deg, back_mm)


def _joint_speed_splits(
    plan: PlannedPath,
    runs: list[tuple[int, int]],
    rows: _ProgramRows,
    path: _PathTargets,
    kin: PathKinematics,
) -> dict[int, tuple[float, ...]]:
    """Per painted straight segment whose joints cannot keep its speed: where to split it.

    Keyed by the segment's end (its position in ``plan.kept``); see
    :mod:`twin.teach.joint_speed_split`.
    """
    splits: dict[int, tuple[float, ...]] = {}
    for lo, hi in runs:
        for j in range(lo + 1, hi + 1):
            if plan.via[j - 1] >= 0 or not plan.paint[j - 1]:
                continue
            a, b = rows.point_row[j - 1], rows.point_row[j]
            pos, quat = sample_move(
                path.base_pos[a], path.base_quat[a], path.base_pos[b], path.base_quat[b]
            )
            limit = kin.speed_limits_mm_s(pos, quat, path.q_deg[a])
            if limit is None:  # the branch cannot follow the line: the controller will say
                continue
            length = float(np.linalg.norm(path.base_pos[b] - path.base_pos[a]))
            found = slow_splits(limit, float(plan.speed_mm_s[j - 1]), length)
            if found:
                splits[j] = found
    return splits


def program_file_names(first: str, built: BuiltProgram) -> tuple[str, ...]:
    """The file name of each module: ``first`` for the first, ``NAME.mod`` for the others."""
    return (first, *(f"{module.name}.mod" for module in built.modules[1:]))


def write_program(path: str | os.PathLike[str], built: BuiltProgram) -> tuple[Path, ...]:
    """Write the modules: the first to ``path``, the others beside it (:func:`program_file_names`).

    Each file is written atomically; if one write fails, the files already written are removed.

    Raises:
        OSError: a file cannot be written (no output file is left behind).

    """
    first = Path(path)
    paths = [first.with_name(name) for name in program_file_names(first.name, built)]
    written: list[Path] = []
    try:
        for target, module in zip(paths, built.modules, strict=True):
            written.append(write_text_atomic(target, module.text))
    except BaseException:
        for done in written:
            done.unlink(missing_ok=True)
        raise
    return tuple(written)


def _prefilter_window(prefilter: str) -> int:
    match = _PREFILTER_RE.match(prefilter)
    if match is None:
        raise InvalidInputError(f"prefilter {prefilter!r}: expected 'none' or 'ma:N'")
    return int(match.group(2)) if match.group(2) else 1


def _check_brushes(recording: Recording, valid: frozenset[int]) -> None:
    unknown = ~np.isin(recording.brush, np.array(sorted(valid)))
    if np.any(unknown):
        i = int(np.argmax(unknown))
        raise InvalidInputError(
            f"sample {i} (t = {recording.t_s[i]:.3f} s): unknown brush {int(recording.brush[i])}; "
            f"the brush table has {', '.join(map(str, sorted(valid)))}"
        )


def _to_base(wobj: Pose, pos_mm: FloatArray, quat: FloatArray) -> tuple[FloatArray, FloatArray]:
    base_pos = wobj.pos + quat_rotate(wobj.q, pos_mm)
    base_quat = quat_multiply(wobj.q, quat)
    return base_pos, base_quat / np.linalg.norm(base_quat, axis=1, keepdims=True)


def _check_reach(recording: Recording, kin: PathKinematics) -> None:
    pos = recording.pos_mm
    base_pos, base_quat = _to_base(recording.meta.wobj, pos, recording.quat)
    ok = kin.reachable(base_pos, base_quat)
    if not np.all(ok):
        i = int(np.argmin(ok))
        raise UnreachableTargetError(
            f"sample {i} (t = {recording.t_s[i]:.3f} s, pos_mm = "
            f"{tuple(round(v, 1) for v in pos[i].tolist())} in the work object) "
            f"is not reachable by {recording.meta.robot} with tool {recording.meta.tool_name}: "
            f"{kin.why_unreachable(base_pos[i], base_quat[i])}"
        )


BACK_OFF_FRACTIONS = (1.0, 0.75, 0.5, 0.25, 0.1, 0.0)
"""Approach/retract distances tried, as fractions of ``approach_mm``: the first reachable is
used (0: the stroke's own end, which the reach check of the samples has accepted)."""


def _back_off_distances(
    wobj: Pose, pos_mm: FloatArray, quat: FloatArray, kin: PathKinematics, approach_mm: float
) -> FloatArray:
    """Per stroke end: the largest of :data:`BACK_OFF_FRACTIONS` x ``approach_mm`` it reaches.

    Where none is reachable the full distance is kept (the IK path then names the target).
    Near the edge of the reach a stroke is so entered or left at a shorter distance.
    """
    out = np.full(pos_mm.shape[0], approach_mm)
    pending = np.ones(pos_mm.shape[0], dtype=bool)
    for fraction in BACK_OFF_FRACTIONS:
        candidate = approach_mm * fraction
        base_pos, base_quat = _to_base(wobj, _backed_off(pos_mm, quat, candidate), quat)
        ok = pending & kin.reachable(base_pos, base_quat)
        out[ok] = candidate
        pending &= ~ok
    return out


def _backed_off(pos_mm: FloatArray, quat: FloatArray, distance_mm: float) -> FloatArray:
    """The point ``distance_mm`` back along the tool's z axis (away from the spray target)."""
    return pos_mm - distance_mm * quat_rotate(quat, np.array([0.0, 0.0, 1.0]))


def stroke_runs(brush: NDArray[np.int64], kept: NDArray[np.int64]) -> list[tuple[int, int]]:
    """The strokes of a reduced path: ``(lo, hi)`` positions in ``kept`` (inclusive).

    A stroke is a run of kept segments whose start sample has the gun on (brush != 0); it ends
    at the kept sample where the gun goes off (or the last one). A path that never sprays is
    one stroke with the gun off.
    """
    on = brush[kept[:-1]] != 0
    runs: list[tuple[int, int]] = []
    j = 0
    while j < on.size:
        if not on[j]:
            j += 1
            continue
        lo = j
        while j < on.size and on[j]:
            j += 1
        runs.append((lo, j))
    return runs or [(0, int(kept.size) - 1)]


def joint_travel_is_safe(
    kin: PathKinematics,
    q_from_deg: FloatArray,
    q_to_deg: FloatArray,
    planes: tuple[tuple[FloatArray, FloatArray], ...],
    clearance_mm: float,
) -> bool:
    """True when a MoveJ from ``q_from_deg`` to ``q_to_deg`` keeps its TCP off the part.

    "Off the part": :data:`JOINT_TRAVEL_SAMPLES` points of the joint interpolation (the path a
    MoveJ takes), through the forward kinematics, all lie at least ``clearance_mm`` in front of
    each plane ``(point_mm, normal)`` (base frame; the normal points away from the part: the
    painted stroke ends and the back of the tool axis there).
    """
    u = np.linspace(0.0, 1.0, JOINT_TRAVEL_SAMPLES)[:, None]
    tcp = kin.tcp_mm(q_from_deg + u * (q_to_deg - q_from_deg))
    return all(float(np.min((tcp - point) @ normal)) >= clearance_mm for point, normal in planes)


def _target_name(
    recording: Recording,
    index: NDArray[np.int64],
    starts: NDArray[np.int64],
    ends: NDArray[np.int64],
    failed: int,
    config: BuildConfig,
) -> str:
    stroke = int(np.searchsorted(ends, failed, side="right"))
    sample = int(index[failed])
    if failed == starts[stroke]:
        return (
            f"the approach point of stroke {stroke + 1} ({config.approach_mm:g} mm before "
            f"sample {sample})"
        )
    if failed == ends[stroke] - 1:
        return (
            f"the retract point of stroke {stroke + 1} ({config.approach_mm:g} mm after "
            f"sample {sample})"
        )
    return f"sample {sample} (t = {recording.t_s[sample]:.3f} s)"


def _settings(config: BuildConfig, p2p: bool) -> PlanSettings:
    return PlanSettings(
        reduction=config.reduction,
        prefilter_window=_prefilter_window(config.prefilter),
        point_to_point=p2p,
        paint_speed_mm_s=config.speed_mm_s,
        travel_speed_mm_s=config.travel_speed_mm_s,
        speed_quantum_mm_s=config.speed_quantum_mm_s,
        max_speeds=config.max_speeds,
        speed_tol_pct=config.speed_tol_pct,
        max_zone=config.zone,
        arcs=config.arcs and config.trigger is None,
    )


def _routines(
    recording: Recording,
    plan: PlannedPath,
    runs: list[tuple[int, int]],
    splits: dict[int, tuple[float, ...]],
    targets: tuple[Target, ...],
    circle_points: tuple[Target, ...],
    back_mm: FloatArray,
    travel_moves: list[str],
    config: BuildConfig,
) -> tuple[tuple[Routine, ...], tuple[Stroke, ...]]:
    """The stroke routines: travel to the approach, in, the stroke, the retract.

    ``targets`` are the moves' end targets and ``back_mm`` their approach/retract distances
    (0 inside the strokes); ``circle_points`` the vias of the arcs, in program order;
    ``splits`` the split points of the segments (see :func:`_program_rows`).
    """
    brush = recording.brush
    kept = plan.kept
    travel = _travel(config)
    vias = iter(circle_points)
    routines: list[Routine] = []
    strokes: list[Stroke] = []
    t = 0
    for k, (lo, hi) in enumerate(runs):
        last_stroke = k == len(runs) - 1
        moves = [
            Move(travel_moves[k], targets[t], travel, largest_zone(0.5 * back_mm[t], config.zone)),
            Move("MoveL", targets[t + 1], travel, "fine"),
        ]
        n = t + 2
        used: list[int] = []
        speeds: set[float] = set()
        length = 0.0
        for j in range(lo + 1, hi + 1):
            via = next(vias) if plan.via[j - 1] >= 0 else None
            on = int(brush[kept[j - 1]])
            speed = float(plan.speed_mm_s[j - 1])
            if on and on not in used:
                used.append(on)
            speeds.add(speed)
            segment_mm = _segment_length_mm(plan, j - 1)
            zone = "fine" if j == hi else plan.zone[j]
            cuts = splits.get(j, ())
            if cuts:  # the pieces of a split move: each zone within half its shorter piece
                pieces = segment_mm * np.diff([0.0, *cuts, 1.0])
                fits = [
                    largest_zone(0.5 * float(m), config.zone)
                    for m in np.minimum(pieces[:-1], pieces[1:])
                ]
                moves[-1] = replace(
                    moves[-1],
                    zone=_smaller_zone(
                        moves[-1].zone, largest_zone(0.5 * float(pieces[0]), config.zone)
                    ),
                )
                for fit in fits:
                    moves.append(Move("PaintL", targets[n], speed, fit, on))
                    n += 1
                zone = _smaller_zone(zone, largest_zone(0.5 * float(pieces[-1]), config.zone))
            instruction = "PaintL" if via is None else "PaintC"
            wait = float(plan.wait_s[j])
            moves.append(Move(instruction, targets[n], speed, zone, on, via, wait))
            n += 1
            length += segment_mm
        retract_zone = "fine" if last_stroke else largest_zone(0.5 * back_mm[n], config.zone)
        moves.append(Move("PaintL", targets[n], travel, retract_zone, 0))
        name = f"Stroke{k + 1}"
        stroke = Stroke(
            name,
            (int(kept[lo]), int(kept[hi])),
            tuple(used),
            length,
            tuple(sorted(speeds)),
            len(moves) + sum(m.via is not None for m in moves),
            len(moves),
            travel_moves[k],
            sum(m.wait_s for m in moves),
        )
        routines.append(Routine(name, (_stroke_comment(stroke),), tuple(moves)))
        strokes.append(stroke)
        t = n + 1
    return tuple(routines), tuple(strokes)


def _smaller_zone(a: str, b: str) -> str:
    """The zone of ``a`` and ``b`` with the smaller radius (``fine`` the smallest)."""
    return a if zone_radius_mm(a) <= zone_radius_mm(b) else b


def _segment_length_mm(plan: PlannedPath, j: int) -> float:
    """Length of the planned segment ``j`` [mm]: its arc through the circle point, or its chord."""
    a, b = plan.pos_mm[plan.kept[j]], plan.pos_mm[plan.kept[j + 1]]
    if plan.via[j] >= 0:
        circle = circle_through(a, plan.pos_mm[plan.via[j]], b)
        if circle is not None:
            return float(circle.length_mm)
    return float(np.linalg.norm(b - a))


def _stroke_comment(stroke: Stroke) -> str:
    brushes = ", ".join(map(str, stroke.brushes)) or "0 (gun off)"
    low, high = stroke.speeds_mm_s[0], stroke.speeds_mm_s[-1]
    speed = f"{low:g} mm/s" if low == high else f"{low:g}-{high:g} mm/s"
    stands = f", standing {stroke.wait_s:.2f} s with the gun on" if stroke.wait_s > 0 else ""
    return (
        f"{stroke.name}: brush {brushes}, {stroke.length_mm:.0f} mm at {speed}{stands}; "
        f"samples {stroke.samples[0]}-{stroke.samples[1]}; travel {stroke.travel}"
    )


def _travel(config: BuildConfig) -> float:
    quantum = config.speed_quantum_mm_s
    return max(round(config.travel_speed_mm_s / quantum), 1) * quantum


def _header(
    recording: Recording,
    plan: PlannedPath,
    kept: NDArray[np.int64],
    config: BuildConfig,
    source: str,
) -> tuple[str, ...]:
    meta = recording.meta
    p2p = meta.mode in POINT_TO_POINT_MODES
    speed = "recorded timing" if config.speed_mm_s is None else f"{config.speed_mm_s:g} mm/s"
    prefilter = "none (point-to-point)" if p2p else config.prefilter
    return (
        f"paint-twin {__version__}: twin rapid build",
        f"source: {source or meta.source or 'recording'} (mode {meta.mode}, robot {meta.robot}, "
        f"{len(recording)} samples, {kept.size} kept)",
        f"tolerances: {config.tol_mm:g} mm, {config.tol_deg:g} deg; max segment "
        f"{config.max_segment_mm:g} mm; prefilter {prefilter}",
        f"noise floor: {plan.noise_floor.pos_mm:.2f} mm, {plan.noise_floor.ori_deg:.2f} deg; "
        f"reduced with {plan.tol_mm:.3g} mm, {plan.tol_deg:.3g} deg",
        f"paint speed: {speed} (at most {config.max_speeds} levels within "
        f"{config.speed_tol_pct:g} % film error); travel {config.travel_speed_mm_s:g} mm/s; "
        f"zones fitted up to {config.zone}",
        *_style_line(config),
    )


def _style_line(config: BuildConfig) -> tuple[str, ...]:
    if config.style != "io":
        return ()
    trigger = "SetDO at the stop points"
    if config.trigger_offset_mm is not None:
        trigger = f"TriggL {config.trigger_offset_mm:g} mm before the switch point"
    if config.trigger_offset_s is not None:
        trigger = f"TriggL {config.trigger_offset_s:g} s before the switch point"
    return (f"style io: gun on {config.gun_signal}, {trigger}",)
