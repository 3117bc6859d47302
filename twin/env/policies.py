"""Baseline policies for :mod:`twin.env` and an episode runner that measures them.

:class:`RasterPolicy` paints every flat face of the part that the gun can reach at its
reference standoff with the spray normal to it (flat panel: the face; box: the top and the
two long sides; the short side facing the robot is joint-limited and the far one out of
reach): pitch at most 2 sigma of the footprint (2/3 of its support semi-axis), stroke speed
``deposit rate / (target film * pitch)`` (the mean film of a raster, docs/architecture.md §9),
strokes overrunning the face by half the support, gun on along the strokes only, faces joined over
the top of the part. Per face it strokes along the edge whose strokes need the lower peak joint
speed, because the robot follows through EGM, whose ``MaxSpeedDeviation`` (50 deg/s, the thesis
profile) caps the joint speeds: on the box sides vertical strokes need up to ~86 deg/s against ~120
deg/s horizontally, and those films still come out uneven. :class:`RandomPolicy` draws every action
uniformly from the action box with a seeded generator.
"""

import math
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.env.target import DOWN_AXIS, spray_quat
from twin.exceptions import InvalidInputError
from twin.paint import PlanarPatch
from twin.pose import Pose
from twin.robot import HOME_Q_DEG, Kinematic, ReachState, ik_path_rad, nearest_ik
from twin.rotations import axis_angle_to_quat, quat_multiply, quat_rotate
from twin.units import deg_to_rad, rad_to_deg

FloatArray = NDArray[np.float64]
Observation = dict[str, NDArray[np.float32]]
TRAVEL_SPEED_FRACTION = 0.8
"""Moves between strokes and faces run at this fraction of ``max_speed_mm_s``."""
TURN_RATE_FRACTION = 0.8
"""The spray axis turns at this fraction of ``max_rate_deg_s`` between faces."""
CHECK_STEP_MM = 40.0
"""Stroke points are checked for reach this far apart [mm]."""
MAX_EPISODE_STEPS = 100_000
""":func:`run_episode` stops after this many steps whatever the environment says."""


class Policy(Protocol):
    """What :func:`run_episode` drives: an action per observation, reset between episodes."""

    def reset(self) -> None:
        """Forget the last episode."""
        ...

    def __call__(self, observation: Observation) -> FloatArray:
        """The action for an observation."""
        ...


@dataclass(frozen=True)
class RasterPlan:
    """Waypoints of a raster in the work object, each with the spray axis wanted there.

    Attributes:
        waypoints_mm: (n, 3) points [mm]; segment k runs from point k to point k + 1.
        axes: (n, 3) unit spray axes at the points (turned the short way along a segment).
        spray: (n - 1,) gun on along segment k.
        duration_s: (n - 1,) time of segment k [s].
        faces: names of the patches the raster paints.

    """

    waypoints_mm: FloatArray
    axes: FloatArray
    spray: NDArray[np.bool_]
    duration_s: FloatArray
    faces: tuple[str, ...]


Strokes = list[tuple[FloatArray, FloatArray]]


def _face_strokes(
    face: PlanarPatch,
    along: int,
    pitch_max_mm: float,
    overrun_mm: float,
    standoff_mm: float,
    workspace_mm: tuple[tuple[float, ...], tuple[float, ...]],
) -> tuple[Strokes, float]:
    """Strokes along edge ``along`` (0: e1, 1: e2) of a flat face at the standoff.

    Returns (strokes, pitch [mm]); the stroke ends are clipped into the workspace box.
    """
    e1, e2, normal = (np.asarray(v, float) for v in (face.e1, face.e2, face.normal))
    lengths = (face.length1_mm, face.length2_mm)
    u, v = (e1, e2) if along == 0 else (e2, e1)
    length_u, length_v = lengths[along], lengths[1 - along]
    count = max(1, math.ceil(length_v / pitch_max_mm))
    pitch = length_v / count
    base = np.asarray(face.origin_mm, float) + standoff_mm * normal
    low, high = np.array(workspace_mm[0]), np.array(workspace_mm[1])
    strokes = []
    for k in range(count):
        row = base + (k + 0.5) * pitch * v
        ends = (
            np.clip(row - overrun_mm * u, low, high),
            np.clip(row + (length_u + overrun_mm) * u, low, high),
        )
        strokes.append(ends if k % 2 == 0 else ends[::-1])
    return strokes, pitch


def _sampled(strokes: Strokes) -> list[FloatArray]:
    """Each stroke sampled every ``CHECK_STEP_MM`` or closer, ends included."""
    return [
        np.linspace(a, b, max(2, math.ceil(float(np.linalg.norm(b - a)) / CHECK_STEP_MM) + 1))
        for a, b in strokes
    ]


def _peak_joint_speed_deg_s(
    gun: object, strokes: Strokes, axis: FloatArray, speed_mm_s: float, checker: Kinematic
) -> float:
    """Largest joint speed [deg/s] the strokes need at ``speed_mm_s`` (inf: not paintable).

    Every sample must be clear of singularities and joint limits (``checker``); each stroke
    follows one IK branch from the solution nearest the home pose at its start.
    """
    quat = spray_quat(axis)
    T_base_wobj = gun.T_base_wobj  # type: ignore[attr-defined]
    tool = gun.tool  # type: ignore[attr-defined]
    peak = 0.0
    for points in _sampled(strokes):
        quats = np.tile(quat, (len(points), 1))
        if np.any(checker.check_many(points, quats).state_code != ReachState.OK.code):
            return math.inf
        pos_base = T_base_wobj.apply(points)
        quat_base = np.tile(quat_multiply(T_base_wobj.q, quat), (len(points), 1))
        first = nearest_ik(
            Pose.from_arrays(pos_base[0], quat_base[0]), deg_to_rad(HOME_Q_DEG), tool=tool
        )
        if first is None:
            return math.inf
        q, bad = ik_path_rad(pos_base, quat_base, first.q_rad, tool)
        if bad is not None:
            return math.inf
        dt_s = np.linalg.norm(np.diff(points, axis=0), axis=1) / speed_mm_s
        speeds = np.abs(np.diff(q, axis=0)) / np.maximum(dt_s, 1e-9)[:, None]
        peak = max(peak, float(rad_to_deg(speeds.max())))
    return peak


def raster_plan(env: object) -> RasterPlan:
    """The raster over every flat face of ``env``'s part the gun can reach at its standoff.

    For each face (in patch order) both stroke directions are tried (strokes along e1 or e2,
    ends clipped into the workspace); a direction counts when every stroke point (every
    ``CHECK_STEP_MM``, spray normal to the face) is clear of singularities and joint limits for
    :class:`twin.robot.Kinematic` and its stroke speed is within the action's limit, and the
    raster takes the one whose strokes need the lowest peak joint speed (EGM's
    ``MaxSpeedDeviation`` caps what the robot follows). Faces with no such direction are
    skipped. Between faces the gun rises to the standoff above the part's top with the spray
    straight down, travels there, and turns and descends onto the next face.

    Raises:
        InvalidInputError: no face can be painted.

    """
    config = env.config  # type: ignore[attr-defined]
    paint = env.paint  # type: ignore[attr-defined]
    gun = env.gun  # type: ignore[attr-defined]
    brush = paint.brushes.get(config.brush)
    support = brush.support_min_semi_axis_mm
    checker = Kinematic(tool=gun.tool, wobj=gun.T_base_wobj)
    travel = TRAVEL_SPEED_FRACTION * config.max_speed_mm_s
    safe_z = float(paint.workpiece.centres_mm[:, 2].max()) + brush.standoff_mm
    points: list[FloatArray] = []
    axes: list[FloatArray] = []
    spray: list[bool] = []
    speeds: list[float] = []
    faces: list[str] = []

    def go(point: ArrayLike, axis: FloatArray, on: bool, speed: float) -> None:
        if points:
            spray.append(on)
            speeds.append(speed)
        points.append(np.asarray(point, float))
        axes.append(np.asarray(axis, float))

    for face in paint.workpiece.patches:
        if not (isinstance(face, PlanarPatch) and face.painted):
            continue
        axis = -np.asarray(face.normal, float)
        options = []
        for along in (0, 1):
            strokes, pitch = _face_strokes(
                face,
                along,
                2.0 * support / 3.0,
                0.5 * support,
                brush.standoff_mm,
                config.workspace_mm,
            )
            speed = brush.deposit_rate_mm3_s / (paint.target_mm * pitch)
            if speed <= config.max_speed_mm_s:
                peak = _peak_joint_speed_deg_s(gun, strokes, axis, speed, checker)
                if math.isfinite(peak):
                    options.append((peak, along, strokes, speed))
        if not options:
            continue
        _, _, strokes, speed = min(options, key=lambda o: (o[0], o[1]))
        if points:
            last = points[-1]
            go((last[0], last[1], safe_z), DOWN_AXIS, False, travel)
            go((strokes[0][0][0], strokes[0][0][1], safe_z), DOWN_AXIS, False, travel)
        for begin, end in strokes:
            go(begin, axis, False, travel)
            go(end, axis, True, speed)
        faces.append(face.name)
    if not faces:
        raise InvalidInputError(f"{config.part}: no flat face can be painted at the standoff")
    pts, axs = np.array(points), np.array(axes)
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    angles = np.arccos(np.clip(np.sum(axs[:-1] * axs[1:], axis=1), -1.0, 1.0))
    turn = TURN_RATE_FRACTION * float(deg_to_rad(config.max_rate_deg_s))
    duration = np.maximum(lengths / np.array(speeds), angles / turn)
    keep = np.r_[True, duration > 0]
    return RasterPlan(
        pts[keep], axs[keep], np.array(spray)[keep[1:]], duration[keep[1:]], tuple(faces)
    )


def _turn_towards(axis: FloatArray, goal: FloatArray, fraction: float) -> FloatArray:
    """``axis`` turned the short way towards ``goal`` by ``fraction`` of the angle between them."""
    cross = np.cross(axis, goal)
    sin_angle = float(np.linalg.norm(cross))
    angle = math.atan2(sin_angle, float(np.dot(axis, goal)))
    if sin_angle < 1e-12:
        return axis.copy()
    turned = quat_rotate(axis_angle_to_quat(cross / sin_angle, fraction * angle), axis)
    return turned / np.linalg.norm(turned)


class RasterPolicy:
    """The scripted raster: the TCP target walks the waypoints on the planned timing.

    Each step it reads the environment's TCP target from the observation (``target_pos``,
    ``target_axis``), works out where the plan is at this time (position interpolated along the
    segment, axis turned the short way) and asks for the velocity and tilt rates that take the
    target there (clipped to the action box); the robot follows with the controller's lag.
    """

    def __init__(self, env: object) -> None:
        """Plan the raster for ``env`` (a :class:`twin.env.PaintTwinEnv`, unwrapped).

        Raises:
            InvalidInputError: see :func:`raster_plan`.

        """
        self.env = env
        self.plan = raster_plan(env)
        config = env.config  # type: ignore[attr-defined]
        self._dt_s = env.step_s  # type: ignore[attr-defined]
        self._step_mm = config.max_speed_mm_s * self._dt_s
        self._rate_rad_s = float(deg_to_rad(config.max_rate_deg_s))
        self.reset()

    def reset(self) -> None:
        """Start again (call after every env reset); the approach starts at the next target."""
        self._ends_s: FloatArray | None = None
        self._t_s = 0.0

    def _start(self, pos_mm: FloatArray, axis: FloatArray) -> None:
        """Prepend the approach from the start to the first stroke (gun off)."""
        plan = self.plan
        self._points = np.vstack((pos_mm, plan.waypoints_mm))
        self._axes = np.vstack((axis, plan.axes))
        self._spray = np.r_[False, plan.spray]
        travel = TRAVEL_SPEED_FRACTION * self._step_mm / self._dt_s
        approach = float(np.linalg.norm(plan.waypoints_mm[0] - pos_mm)) / travel
        self._ends_s = np.cumsum(np.r_[approach, plan.duration_s])

    def __call__(self, observation: Observation) -> FloatArray:
        """The action ``[vx, vy, vz, wx, wy, brush]`` for an observation."""
        pos = self.env.target_pos_mm(observation)  # type: ignore[attr-defined]
        axis = np.asarray(observation["target_axis"], np.float64)
        axis = axis / np.linalg.norm(axis)
        if self._ends_s is None:
            self._start(pos, axis)
        ends = self._ends_s
        assert ends is not None
        self._t_s = min(float(ends[-1]), self._t_s + self._dt_s)
        k = min(int(np.searchsorted(ends, self._t_s)), len(ends) - 1)
        begin = ends[k - 1] if k > 0 else 0.0
        fraction = 1.0 if ends[k] <= begin else min(1.0, (self._t_s - begin) / (ends[k] - begin))
        goal_pos = self._points[k] + fraction * (self._points[k + 1] - self._points[k])
        goal_axis = _turn_towards(self._axes[k], self._axes[k + 1], fraction)
        action = np.zeros(6)
        action[:3] = np.clip((goal_pos - pos) / self._step_mm, -1.0, 1.0)
        turn = np.cross(axis, goal_axis)
        size = float(np.linalg.norm(turn))
        if size > 1e-12:
            angle = math.atan2(size, float(np.dot(axis, goal_axis)))
            rate = turn / size * angle / self._dt_s
            action[3:5] = np.clip(rate[:2] / self._rate_rad_s, -1.0, 1.0)
        done = self._t_s >= ends[-1]
        action[5] = 1.0 if (bool(self._spray[k]) and not done) else -1.0
        return action


class RandomPolicy:
    """Uniform random actions in [-1, 1]^6 from a seeded generator."""

    def __init__(self, rng: np.random.Generator) -> None:
        """Draw every action from ``rng``."""
        self.rng = rng

    def reset(self) -> None:
        """Nothing to reset (the generator continues)."""

    def __call__(self, observation: Observation) -> FloatArray:
        """A random action (the observation is ignored)."""
        return self.rng.uniform(-1.0, 1.0, 6)


@dataclass(frozen=True)
class EpisodeResult:
    """One measured episode.

    Attributes:
        episode_return: sum of the rewards.
        steps: steps taken.
        in_band_pct: share of the part in band at the end [%].
        coverage_pct: share of the part at >= 80 % of the target at the end [%].
        missed_ml: solids that missed the part [ml].
        terminated: the episode ended by the goal or a controller error.
        controller_error: the error that ended it, else "".
        holds: steps whose target was held.
        wall_s: wall-clock time of the steps [s].

    """

    episode_return: float
    steps: int
    in_band_pct: float
    coverage_pct: float
    missed_ml: float
    terminated: bool
    controller_error: str
    holds: int
    wall_s: float


def run_episode(
    env: object, policy: Policy, seed: int, max_steps: int = MAX_EPISODE_STEPS
) -> EpisodeResult:
    """Reset ``env`` with ``seed`` and run ``policy`` until the episode ends (or ``max_steps``)."""
    observation, info = env.reset(seed=seed)  # type: ignore[attr-defined]
    policy.reset()
    total, steps, holds = 0.0, 0, 0
    terminated = truncated = False
    start = time.perf_counter()
    while not (terminated or truncated) and steps < max_steps:
        observation, reward, terminated, truncated, info = env.step(policy(observation))  # type: ignore[attr-defined]
        total += reward
        steps += 1
        holds += bool(info["hold"])
    wall = time.perf_counter() - start
    return EpisodeResult(
        episode_return=total,
        steps=steps,
        in_band_pct=info["in_band_pct"],
        coverage_pct=info["coverage_pct"],
        missed_ml=info["missed_ml"],
        terminated=terminated,
        controller_error=info["controller_error"],
        holds=holds,
        wall_s=wall,
    )
