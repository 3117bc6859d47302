"""Programmed motion (MoveJ, MoveL, MoveC, MoveAbsJ, PaintL, PaintC) run tick by tick.

A move is planned when the RAPID runner queues it: its joint path ``q(u)`` on a fine grid of
the path parameter ``u`` in [0, 1] (linear moves: straight TCP line with SLERP orientation
through branch-continuous IK; circular moves: the arc through the circle point at constant TCP
speed, the same SLERP over its angle; joint moves: straight in joint space) and its cruise speed,
slowed when a joint would exceed its speed limit. Joint limits, singularities (linear moves
only) and the safe zone are checked on the whole planned path when the move is planned: a path
that would break one is refused before the robot moves.

The robot runs the moves in pieces, each with a trapezoidal speed profile over its effective
length (:mod:`twin.controller.corner_path`). A stop point (``fine``) ends a piece at rest. A
fly-by point is passed on the corner path its zonedata gives, when the next move is planned
in time: the move *decides* before its largest zone starts and before it would have to brake
to stop at its point, or at once when the next move is planned earlier. If the next move is
not planned by then, the fly-by point becomes a stop point and the controller logs 50024
"Corner path failure" (RAPID Reference Manual, Motion and I/O Principles, "Planning time for
fly-by points"). A fly-by move releases the program pointer ``prefetch_s`` before its
decision (a logical instruction after a fly-by point runs before the zone is reached,
"Synchronization with logical instructions"), so a program that goes straight on to its next
move never fails, while a ``WaitTime`` or a wait for a signal longer than that between two
fly-by moves does (docs/architecture.md §10).
"""

import itertools
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from twin.controller.arm_kinematics import fk_pose_mm, ik_nearest_rad
from twin.controller.config import ServoConfig
from twin.controller.corner_path import (
    MIN_LEG_MM,
    Arc,
    Block,
    Corner,
    LegShape,
    Line,
    arc_through,
    cartesian_corner_poses,
    join_blocks,
    joint_corner,
    straight_block,
)
from twin.controller.event_log import CODE_OUTSIDE_REACH, CODE_RAPID_ERROR
from twin.controller.supervision import Violation, first_violation
from twin.controller.trapezoid import Trapezoid, plan_trapezoid
from twin.pose import Pose
from twin.robot.ik_path import ik_path_rad
from twin.robot.tool import Tool
from twin.rotations import quat_angle_rad

FloatArray = NDArray[np.float64]
_GRID_MM = 2.0
_GRID_MAX = 4000
# Relative tolerance of the release and piece-end tests, so that float noise in the controller
# time cannot move either by a tick between batched and single ticks.
_TOLERANCE = 1e-6


class MotionPlanError(Exception):
    """A programmed target cannot be planned; ``code`` is the event code, ``reason`` says why."""

    def __init__(self, code: int, reason: str) -> None:
        super().__init__(reason)
        self.code = code
        self.reason = reason


@dataclass(frozen=True, eq=False)
class MoveRequest:
    """One motion instruction as the RAPID runner queues it.

    Attributes:
        kind: ``"joint"`` (MoveJ, MoveAbsJ), ``"linear"`` (MoveL, PaintL) or ``"circular"``
            (MoveC, PaintC).
        target_q_rad: joint target (MoveAbsJ) or None.
        target_base: TCP target in the base frame (MoveJ/MoveL/PaintL) or None.
        tool: the tool of the instruction.
        wobj: the work object of the instruction in the base frame [mm].
        v_tcp_mm_s: programmed TCP speed [mm/s] (already scaled by the speed ratio).
        v_ori_deg_s: programmed reorientation speed [deg/s].
        fine: the zone is a stop point (``fine``).
        zone_mm: ``pzone_tcp`` of a fly-by point [mm].
        zone_ori_mm: ``pzone_ori`` of a fly-by point [mm].
        brush: the brush a PaintL switches to at its start, else None (unchanged).
        where: file:line of the instruction (for events).
        via_base: the circle point of a circular move in the base frame, else None.
        on_start: called when the robot begins this move (a TriggL's trigger point), or None.

    """

    kind: str
    target_q_rad: FloatArray | None
    target_base: Pose | None
    tool: Tool
    wobj: Pose
    v_tcp_mm_s: float
    v_ori_deg_s: float
    fine: bool
    zone_mm: float
    zone_ori_mm: float
    brush: int | None
    where: str
    via_base: Pose | None = None
    on_start: Callable[[], None] | None = None


@dataclass(eq=False)
class Leg:
    """A planned move: its path and speed, and how far the robot has run it.

    Attributes:
        request: the instruction.
        shape: its programmed path.
        v_cruise: cruise speed [mm/s] (the programmed one, or lower where a joint limits it).
        slowed_by_joint: the joint (0-based) that lowered it, else None.
        corner_out: the corner path into the next move, once that is planned (None: none).
        corner_in: the corner path the robot ran into this move (None: it started at rest or
            passed the previous point).
        entry_u: where the robot joins this move's path (``u``).
        decision_u: where it decides on its fly-by point (``u``; its entry: at once).
        started: the robot has begun to run it.
        decided: its last piece is planned (corner path, or a stop at its point).

    """

    request: MoveRequest
    shape: LegShape
    v_cruise: float
    slowed_by_joint: int | None
    corner_out: Corner | None = None
    corner_in: Corner | None = None
    entry_u: float = 0.0
    decision_u: float = 0.0
    started: bool = False
    decided: bool = False

    @property
    def q_end(self) -> FloatArray:
        """Joint configuration at the programmed end [rad]."""
        return self.shape.q_grid[-1]


@dataclass(eq=False)
class Piece:
    """A stretch of a move the robot runs with one speed profile.

    Attributes:
        leg: the move it belongs to.
        path: joints [rad] and their effective length [mm] along which it runs.
        profile: its speed profile along the effective length.
        ends_leg: it ends the move (at its point, or on the next move after the corner path).
        e_start: where on ``path`` it starts [mm] (a piece may run a part of a move's path).
        t_s: time run so far [s].

    """

    leg: Leg
    path: Block
    profile: Trapezoid
    ends_leg: bool
    e_start: float = 0.0
    t_s: float = 0.0

    @property
    def remaining_s(self) -> float:
        """Time left to run [s]."""
        return self.profile.duration_s - self.t_s

    @property
    def q_end(self) -> FloatArray:
        """Joints at its end [rad]."""
        e_end = self.e_start + self.profile.length
        path = self.path
        if e_end >= path.e_mm[-1] - 1e-9:
            return path.q_rad[-1]
        return path.joint_at(e_end)

    def joint_now(self) -> FloatArray:
        """Joints [rad] ``(6,)`` at its time now."""
        return self.path.joint_at(self.e_start + self.profile.distance_at(self.t_s))

    def joints_at(self, t_s: FloatArray) -> FloatArray:
        """Joints [rad] ``(m, 6)`` at its times ``t_s`` ``(m,)`` [s]."""
        return self.path.joints_at(self.e_start + self.profile.distances_at(t_s))


@dataclass
class PathExecutor:
    """The motion queue of the programmed moves and the piece of path in progress."""

    joint_max_speed_rad_s: FloatArray
    accel_mm_s2: float
    safe_min_mm: tuple[float, float, float] | None = None
    safe_max_mm: tuple[float, float, float] | None = None
    prefetch_s: float = ServoConfig.prefetch_s
    legs: deque[Leg] = field(default_factory=deque)
    piece: Piece | None = None
    exit_speed_mm_s: float = 0.0
    corner_failures: list[str] = field(default_factory=list)

    def idle(self) -> bool:
        """True when nothing is queued or moving."""
        return not self.legs

    def end_q(self, current_q_rad: FloatArray) -> FloatArray:
        """Where the queued motion ends [rad] (``current_q_rad`` when idle)."""
        return self.legs[-1].q_end if self.legs else current_q_rad

    # ------------------------------------------------------------------ planning

    def plan(self, request: MoveRequest, current_q_rad: FloatArray) -> Leg:
        """Plan ``request`` from the end of the queued motion and append it.

        A fly-by move before it that has not decided yet gets its corner path into it: a
        Cartesian one between two linear moves with the same tool (solved with the new move's
        IK), else one in joint space. A corner path that breaks a limit is left out (the
        robot passes the point). A running move decides at the next :meth:`step`, when the
        program has planned what it plans in this tick.

        Raises:
            MotionPlanError: the target is outside reach or the path crosses a singularity.

        """
        start = self.end_q(current_q_rad)
        previous = self.legs[-1] if self.legs else None
        if previous is not None and (previous.request.fine or previous.decided):
            previous = None
        # Cartesian corner paths join two lines; an arc takes part in joint space.
        cartesian = (
            previous is not None
            and previous.request.kind == "linear"
            and request.kind == "linear"
            and previous.request.tool == request.tool
        )
        if request.kind != "joint":
            leg, corner = self._plan_linear(request, start, previous if cartesian else None)
        else:
            leg, corner = self._plan_joint(request, start), None
        if previous is not None:
            if not cartesian:
                corner = joint_corner(previous.shape, leg.shape, previous.request.zone_mm)
                if corner is not None and self._violation(corner.head.q_rad, request.tool, False):
                    corner = None
            previous.corner_out = corner
        self.legs.append(leg)
        return leg

    def _plan_linear(
        self, request: MoveRequest, start_q: FloatArray, previous: Leg | None
    ) -> tuple[Leg, Corner | None]:
        """The linear move, and the Cartesian corner path from ``previous`` into it."""
        assert request.target_base is not None
        p0, q0 = fk_pose_mm(start_q, request.tool)
        p1, q1 = request.target_base.pos, request.target_base.q
        line: Line | Arc = Line(p0, p1, q0, q1, float(np.linalg.norm(p1 - p0)))
        if request.via_base is not None:
            arc = arc_through(p0, request.via_base.pos, p1, q0, q1)
            if arc is None:
                raise MotionPlanError(
                    CODE_RAPID_ERROR,
                    f"circle point {np.round(request.via_base.pos, 1).tolist()} mm does not lie "
                    "between the start and the end on a circle",
                )
            line = arc
        angle_deg = float(np.rad2deg(quat_angle_rad(q0, q1)))
        n = int(min(_GRID_MAX, max(2, np.ceil(max(line.length_mm, angle_deg) / _GRID_MM) + 1)))
        u = np.linspace(0.0, 1.0, n)
        pos = line.pos_at(u)
        quat = line.quat_at(u)
        ori_scale = request.v_tcp_mm_s / max(request.v_ori_deg_s, 1e-9)
        poses = None
        if previous is not None:
            request_a = previous.request
            poses = cartesian_corner_poses(
                previous.shape, line, ori_scale, request_a.zone_mm, request_a.zone_ori_mm
            )
        corner_q = None
        if poses is not None:
            # One IK along the corner path, back along this move to its start, and the move.
            m = poses.pos.shape[0]
            back = np.linspace(poses.span.tail_u, 0.0, math.ceil(poses.span.tail_u * n) + 2)[1:-1]
            skip = m + back.size
            q_all, bad = ik_path_rad(
                np.concatenate((poses.pos, line.pos_at(back), pos)),
                np.concatenate((poses.quat, line.quat_at(back), quat)),
                poses.seed_q_rad,
                request.tool,
            )
            if bad is None or bad >= skip:
                q_grid, corner_q = q_all[skip:], q_all[:m]
                bad = None if bad is None else bad - skip
        if corner_q is None:
            q_grid, bad = ik_path_rad(pos, quat, start_q, request.tool)
        if bad is not None:
            where = np.round(pos[bad], 1).tolist()
            raise MotionPlanError(
                CODE_OUTSIDE_REACH,
                f"the linear path cannot reach {where} mm on its arm configuration "
                "(outside reach or through a singularity)",
            )
        eff = max(line.length_mm, angle_deg * ori_scale)
        shape = LegShape(True, line, q_grid, eff, ori_scale)
        leg, corner_passes = self._finish(request, u, shape, corner_q)
        if corner_q is None or not corner_passes:
            return leg, None
        assert poses is not None
        return leg, poses.corner(corner_q)

    def _plan_joint(self, request: MoveRequest, start_q: FloatArray) -> Leg:
        if request.target_q_rad is not None:
            end = np.asarray(request.target_q_rad, dtype=np.float64)
        else:
            assert request.target_base is not None
            found = ik_nearest_rad(
                request.target_base.pos, request.target_base.q, start_q, request.tool
            )
            if found is None:
                raise MotionPlanError(
                    CODE_OUTSIDE_REACH,
                    f"target {np.round(request.target_base.pos, 1).tolist()} mm is outside reach",
                )
            end = found
        u = np.linspace(0.0, 1.0, 64)
        q_grid = start_q + (end - start_q) * u[:, None]
        p0, q0 = fk_pose_mm(start_q, request.tool)
        p1, q1 = fk_pose_mm(end, request.tool)
        line = Line(p0, p1, q0, q1, float(np.linalg.norm(p1 - p0)))
        joint_time = float(np.max(np.abs(end - start_q) / self.joint_max_speed_rad_s))
        eff = max(line.length_mm, request.v_tcp_mm_s * joint_time)
        ori_scale = request.v_tcp_mm_s / max(request.v_ori_deg_s, 1e-9)
        return self._finish(request, u, LegShape(False, line, q_grid, eff, ori_scale), None)[0]

    def _violation(self, q_rad: FloatArray, tool: Tool, cartesian: bool) -> Violation | None:
        """The first joints of ``q_rad`` the supervision refuses (None: all pass)."""
        tcp = fk_pose_mm(q_rad, tool)[0] if self.safe_min_mm is not None else None
        return first_violation(
            q_rad,
            tcp,
            safe_min_mm=self.safe_min_mm,
            safe_max_mm=self.safe_max_mm,
            cartesian=cartesian,
        )

    def _finish(
        self, request: MoveRequest, u: FloatArray, shape: LegShape, corner_q: FloatArray | None
    ) -> tuple[Leg, bool]:
        """The checked move, and whether ``corner_q`` (the corner path into it) passes too.

        Both are checked together; only the move's own path can refuse the move.
        """
        cartesian = request.kind != "joint"
        corner_passes = corner_q is not None
        if corner_q is None:
            violation = self._violation(shape.q_grid, request.tool, cartesian)
        else:
            both = np.concatenate((corner_q, shape.q_grid))
            violation = self._violation(both, request.tool, cartesian)
            if violation is not None and violation.index < corner_q.shape[0]:
                corner_passes = False
                violation = self._violation(shape.q_grid, request.tool, cartesian)
        if violation is not None:
            raise MotionPlanError(violation.code, violation.reason)
        v, slowed = self._joint_limited(u, shape.q_grid, shape.eff_length, request.v_tcp_mm_s)
        return Leg(request, shape, v, slowed), corner_passes

    def _joint_limited(
        self, u: FloatArray, q_grid: FloatArray, eff: float, v: float
    ) -> tuple[float, int | None]:
        """Speed ``v`` [mm/s] along ``q_grid`` within every joint's limit, and the joint.

        ``q_grid`` lies on ``u`` (in [0, 1]) over ``eff`` [mm]; the joint is the one that
        lowered the speed (None: none did).
        """
        if eff <= 1e-9:
            return v, None
        dq_du = np.max(np.abs(np.diff(q_grid, axis=0)) / np.diff(u)[:, None], axis=0)
        ratio = dq_du * v / eff / self.joint_max_speed_rad_s  # at cruise
        worst = int(np.argmax(ratio))
        if ratio[worst] > 1.0:
            return v / float(ratio[worst]), worst
        return v, None

    # ------------------------------------------------------------------ pieces

    def _decision_u(self, leg: Leg) -> float:
        """Where a fly-by move decides (``u``): before its largest zone, before it must brake.

        Its entry when that comes first (it decides as it starts).
        """
        shape, request = leg.shape, leg.request
        zone = 0.0
        if shape.length_mm >= MIN_LEG_MM:
            zone = min(max(request.zone_mm, request.zone_ori_mm), 0.5 * shape.length_mm)
            zone /= shape.length_mm
        stop = leg.v_cruise**2 / (2.0 * self.accel_mm_s2)
        brake = stop / shape.eff_length if shape.eff_length > 1e-9 else 1.0
        u = 1.0 - max(zone, brake)
        first = leg.corner_in.span.tail_u if leg.corner_in is not None else leg.entry_u
        return u if u > first + 1e-9 else leg.entry_u

    def _start_piece(self, started: list[Leg]) -> Piece:
        """The next piece of the head move (its first, or its last after its decision)."""
        leg = self.legs[0]
        v_in = self.exit_speed_mm_s
        if leg.started:  # it ran up to its decision with no next move: it stops
            lead = None if leg.corner_in is None else []
            return self._last_piece(leg, v_in, lead, leg.decision_u)
        leg.started = True
        started.append(leg)
        lead = None  # on the move's own path
        u0 = leg.entry_u
        if leg.corner_in is not None:
            lead, u0 = [leg.corner_in.tail], leg.corner_in.span.tail_u
        if leg.request.fine or len(self.legs) > 1:
            return self._last_piece(leg, v_in, lead, u0)
        leg.decision_u = self._decision_u(leg)
        if leg.decision_u <= leg.entry_u:
            return self._last_piece(leg, v_in, lead, u0)
        shape = leg.shape
        if lead is None:
            e_end = shape.eff_length * leg.decision_u
            return self._piece(leg, shape.path, v_in, leg.v_cruise, False, e_end=e_end)
        path = join_blocks([*lead, straight_block(shape, u0, leg.decision_u)])
        return self._piece(leg, path, v_in, leg.v_cruise, False)

    def _deciding_now(self) -> bool:
        """True when the head move runs towards its decision and its next move is planned."""
        piece = self.piece
        return piece is not None and not piece.leg.decided and len(self.legs) > 1

    def _decide_now(self, leg: Leg) -> None:
        """The next move came while ``leg`` runs towards its decision: it decides at once.

        The running piece is replaced by the rest of it and the last piece of ``leg``, from
        the robot's place and speed now.
        """
        piece = self.piece
        assert piece is not None and piece.leg is leg
        e_now = piece.e_start + piece.profile.distance_at(piece.t_s)
        v_now = piece.profile.speed_at(piece.t_s)
        shape = leg.shape
        if piece.path is shape.path:  # still on the move's own path
            u_now = e_now / shape.eff_length
            self.piece = self._last_piece(leg, v_now, None, u_now)
        else:
            self.piece = self._last_piece(leg, v_now, [piece.path.after(e_now)], leg.decision_u)

    def _last_piece(self, leg: Leg, v_in: float, lead: list[Block] | None, u0: float) -> Piece:
        """The rest of ``leg``: ``lead``, then from ``u0`` on to its point.

        A stop at its point, its corner path into the next move, or passing its point.
        ``lead`` None: the robot is on the move's own path at ``u0``.
        """
        leg.decided = True
        nxt = self.legs[1] if len(self.legs) > 1 else None
        shape = leg.shape
        corner = None if nxt is None or leg.request.fine else leg.corner_out
        if corner is not None:
            assert nxt is not None
            nxt.corner_in, nxt.entry_u = corner, corner.span.out_u
            blocks = [*(lead or []), straight_block(shape, u0, corner.span.head_u), corner.head]
            path = join_blocks(blocks)
            v = self._joint_limited_along(path, leg.v_cruise)
            v_out = self._entry_speed(nxt, min(leg.v_cruise, nxt.v_cruise))
            return self._piece(leg, path, v_in, v_out, True, v)
        if nxt is None or leg.request.fine:
            if not leg.request.fine:
                self.corner_failures.append(leg.request.where)
            v_out = 0.0
        else:  # no corner path: it passes its point
            v_out = self._entry_speed(nxt, min(leg.v_cruise, nxt.v_cruise))
        if lead is None:
            return self._piece(leg, shape.path, v_in, v_out, True, e_start=shape.eff_length * u0)
        path = join_blocks([*lead, straight_block(shape, u0, 1.0)])
        return self._piece(leg, path, v_in, v_out, True)

    def _entry_speed(self, nxt: Leg, v: float) -> float:
        """``v`` [mm/s], or less where ``nxt`` may have to stop at its point from it."""
        if not nxt.request.fine and len(self.legs) > 2:
            return v
        room = nxt.shape.eff_length * (1.0 - nxt.entry_u)
        return min(v, math.sqrt(2.0 * self.accel_mm_s2 * room))

    def _piece(
        self,
        leg: Leg,
        path: Block,
        v_in: float,
        v_out: float,
        ends_leg: bool,
        v_cruise: float | None = None,
        e_start: float = 0.0,
        e_end: float | None = None,
    ) -> Piece:
        """A piece of ``leg`` along ``path`` from ``v_in`` [mm/s], ending at most at ``v_out``.

        It runs ``path`` from ``e_start`` to ``e_end`` [mm] (default: its end) and cruises at
        ``v_cruise`` (default: the move's cruise speed).
        """
        v = leg.v_cruise if v_cruise is None else v_cruise
        end = float(path.e_mm[-1]) if e_end is None else e_end
        eff = max(end - e_start, 0.0)
        v_end = min(v_out, v, math.sqrt(v_in * v_in + 2.0 * self.accel_mm_s2 * eff))
        profile = plan_trapezoid(eff, v_in, v, v_end, self.accel_mm_s2)
        return Piece(leg, path, profile, ends_leg, e_start)

    def _joint_limited_along(self, path: Block, v: float) -> float:
        """Speed ``v`` [mm/s] along ``path`` within every joint's limit.

        A corner path may ask more of a joint than its moves do.
        """
        if path.e_mm[-1] <= 1e-9:
            return v
        dq_de = np.max(np.abs(np.diff(path.q_rad, axis=0)) / np.diff(path.e_mm)[:, None], axis=0)
        worst = float(np.max(dq_de * v / self.joint_max_speed_rad_s))
        return v / worst if worst > 1.0 else v

    # ------------------------------------------------------------------ the program pointer

    def released(self, request: MoveRequest) -> bool:
        """Whether the program may go on after the fly-by move ``request``.

        Once the move has decided (or is done, or was dropped), or ``prefetch_s`` before its
        decision: a program that goes straight on plans its next move in time.
        """
        index = next((i for i, leg in enumerate(self.legs) if leg.request is request), None)
        if index is None or self.legs[index].decided:
            return True
        return self._time_to_decision_s(index) <= self._release_s

    @property
    def _release_s(self) -> float:
        """The time to its decision [s] at which a fly-by move releases the program."""
        return self.prefetch_s * (1.0 + _TOLERANCE)

    def _time_to_decision_s(self, index: int) -> float:
        """Time [s] until move ``index`` of the queue decides.

        Exact for the head move on its way to its decision; the moves still to run, and the
        head's rest after its decision, are estimated at their cruise speeds.
        """
        legs, piece = self.legs, self.piece
        head = legs[0]
        if index == 0:
            if head.started and piece is not None:  # its piece up to its decision
                return piece.remaining_s
            return self._first_stretch_s(head, self._decision_u(head))
        if not head.started or piece is None:
            wait = self._first_stretch_s(head, 1.0)
        else:
            wait = piece.remaining_s
            if not head.decided:
                wait += self._run_s(head, head.decision_u, 1.0)
        for leg in itertools.islice(legs, 1, index):
            wait += self._first_stretch_s(leg, 1.0)
        leg = legs[index]
        return wait + self._first_stretch_s(leg, self._decision_u(leg))

    def _run_s(self, leg: Leg, u0: float, u1: float) -> float:
        """Time [s] to run ``leg`` from ``u0`` to ``u1`` at its cruise speed."""
        return max(u1 - u0, 0.0) * leg.shape.eff_length / max(leg.v_cruise, 1e-9)

    def _first_stretch_s(self, leg: Leg, u1: float) -> float:
        """Time [s] from where the robot joins ``leg`` to ``u1``, at its cruise speed.

        The tail of the corner path into it counts with its own effective length, so this is
        the least time the robot can take: it never runs faster than the cruise speed.
        """
        corner = leg.corner_in
        if corner is None:
            return self._run_s(leg, leg.entry_u, u1)
        tail_s = float(corner.tail.e_mm[-1]) / max(leg.v_cruise, 1e-9)
        return tail_s + self._run_s(leg, corner.span.tail_u, u1)

    # ------------------------------------------------------------------ running

    def step(self, dt_s: float) -> tuple[FloatArray | None, Leg | None, list[Leg]]:
        """Advance ``dt_s`` [s] along the queue.

        Returns:
            (joints [rad] at the new time or None when idle, the move now running, moves that
            started during this step).

        """
        started: list[Leg] = []
        if self._deciding_now():
            self._decide_now(self.legs[0])
        remaining = dt_s
        while self.legs:
            piece = self.piece
            if piece is None:
                piece = self.piece = self._start_piece(started)
            piece.t_s += remaining
            if piece.t_s < piece.profile.duration_s - 1e-12:
                return piece.joint_now(), piece.leg, started
            remaining = piece.t_s - piece.profile.duration_s
            self._end_piece(piece)
            if not self.legs:
                return piece.q_end.copy(), None, started
            if remaining <= 1e-12:
                return piece.q_end.copy(), self.legs[0], started
        return None, None, started

    def _end_piece(self, piece: Piece) -> None:
        """The running ``piece`` has ended: its exit speed carries on, its move may be done."""
        self.exit_speed_mm_s = piece.profile.v1
        self.piece = None
        if piece.ends_leg:
            self.legs.popleft()

    def _quiet_next_piece_s(self) -> float | None:
        """The least time [s] of the next move's first piece, when a batch may run into it.

        It may when nothing but the robot's place changes there: the running piece ends its
        move, the next move (the last queued, the one the program waits for) switches no
        brush, and its first piece runs to its decision or its stop point (a first piece that
        decides at once with no next move would be a corner path failure). None: it may not.
        """
        piece, legs = self.piece, self.legs
        if piece is None or not piece.ends_leg or len(legs) != 2:
            return None
        nxt = legs[1]
        if nxt.request.brush is not None or nxt.request.on_start is not None:
            return None
        if nxt.request.fine:
            return self._first_stretch_s(nxt, 1.0)
        decision = self._decision_u(nxt)
        if decision <= nxt.entry_u:
            return None
        return self._first_stretch_s(nxt, decision)

    def ticks_until_event(self, dt_s: float) -> int:
        """Whole ticks that change nothing but the robot's place (0: none).

        The ticks before the one in which a piece of path ends (the running one, or the next
        move's first one when the batch may run into it) or a fly-by move releases the
        program; :meth:`advance_head` may run them in one batch.
        """
        piece = self.piece
        if piece is None or self._deciding_now():
            return 0
        horizon = piece.remaining_s
        quiet = self._quiet_next_piece_s()
        if quiet is not None:
            horizon += quiet
        ticks = int(horizon / dt_s - _TOLERANCE)
        last = len(self.legs) - 1  # the move the program may wait for
        if not self.legs[last].decided and not self.legs[last].request.fine:
            wait = self._time_to_decision_s(last)
            if wait > self._release_s:
                ticks = min(ticks, math.ceil((wait - self._release_s) / dt_s - _TOLERANCE))
        return max(ticks, 0)

    def advance_head(self, dt_s: float, ticks: int) -> FloatArray:
        """Joints [rad] ``(ticks, 6)`` of the running piece over the next ``ticks`` ticks.

        Only for ``ticks <= ticks_until_event(dt_s)``: the running piece ends inside only where
        the next move's first piece may follow it in the batch, and that one does not end.
        """
        piece = self.piece
        assert piece is not None
        times = piece.t_s + dt_s * np.arange(1, ticks + 1)
        end = piece.profile.duration_s
        if times[-1] < end - 1e-12:
            piece.t_s = float(times[-1])
            return piece.joints_at(times)
        inside = int(np.searchsorted(times, end - 1e-12))
        before = piece.joints_at(times[:inside])
        carried = times[inside:] - end
        self._end_piece(piece)
        nxt = self.piece = self._start_piece([])
        nxt.t_s = float(carried[-1])
        return np.concatenate((before, nxt.joints_at(carried)))

    def take_corner_failures(self) -> list[str]:
        """Where (file:line) fly-by points became stop points since the last call."""
        failures, self.corner_failures = self.corner_failures, []
        return failures

    def clear(self) -> None:
        """Drop every queued move and the running piece (program stop, motion error)."""
        self.legs.clear()
        self.piece = None
        self.exit_speed_mm_s = 0.0
