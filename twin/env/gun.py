"""The paint gun of the environment, moved by EGM pose guidance on a lockstep virtual controller.

A :class:`ControllerGun` starts a :class:`twin.controller.VirtualController` in lockstep with
the ``egm-pose`` program (pose guidance of tool0 in the base frame, ``EGMRunPose``) and plays
the EGM sensor in-process: each environment step it sends one pose reference (the gun's TCP
target in the work object, converted to the flange in the base frame), which the controller
keeps for the step's ticks (EGM uses the newest message), and switches the brush with
``SetBrush`` semantics (the gun's set-point lag applies). The controller does the rest: IK to
the nearest configuration, EGM's motion law, supervision (joint limits, singularities stop the
robot with an error) and MuJoCo physics. The measured joints of every tick give the TCP
samples that are painted.

Before a reference is sent, :meth:`ControllerGun.check_target` judges it with the controller's
own IK path (same branch as the controller would take from its planned joints) and the
assessment thresholds of :mod:`twin.robot` (warn bands of the singularities and joint limits),
so a sensible caller holds the target instead of driving the controller into an error.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from egm_bridge.messages import CartesianPose, SensorCommand
from twin.controller import ControllerConfig, MsgType, VirtualController
from twin.controller.arm_kinematics import ik_path_rad
from twin.exceptions import TwinError
from twin.pose import Pose
from twin.robot import (
    DEFAULT_GUN,
    HOME_Q_DEG,
    PartGeometry,
    ReachState,
    Tool,
    assess_joints,
    base_from_wobj,
    classify,
    forward_kinematics,
    joint_limit_margins_deg,
    load_robot,
    nearest_ik,
    singularity_factors,
)
from twin.rotations import quat_to_matrix
from twin.units import deg_to_rad, m_to_mm

FloatArray = NDArray[np.float64]
START_TICKS_MAX = 50
"""Ticks the ``egm-pose`` program may take to reach ``EGMRunPose`` after the start."""


@dataclass(frozen=True)
class GunStep:
    """What the gun did during one step: one row per controller tick.

    Attributes:
        t_s: controller time at the end of each tick (n,) [s].
        pos_mm: measured TCP position in the work object (n, 3) [mm].
        quat: measured TCP orientation in the work object (n, 4) (w, x, y, z).
        brush: brush spraying during each tick (n,) (0 = off).
        error: "" while pose guidance runs; once it has stopped, the controller's last error
            (title: description) or "pose guidance ended".

    """

    t_s: FloatArray
    pos_mm: FloatArray
    quat: FloatArray
    brush: NDArray[np.int64]
    error: str


class ControllerGun:
    """The default paint gun on ROB_1 of a lockstep virtual controller, guided in pose mode."""

    def __init__(
        self, scene: str, tool: Tool = DEFAULT_GUN, part: PartGeometry | None = None
    ) -> None:
        """Read the work object of ``scene`` (``assets/irb52``); no controller runs yet.

        ``part`` (a mesh part) is put in the scene at its work object.

        Raises:
            AssetNotFoundError: the scene does not exist.

        """
        self.scene = scene
        self.part = part
        self.tool = tool
        self.T_base_wobj = load_robot(scene, part=part).T_base_wobj()
        T_wobj_base = self.T_base_wobj.inverse()
        self._rot_wobj_base = quat_to_matrix(T_wobj_base.q)
        self._pos_wobj_base = T_wobj_base.pos
        self._left_wobj_base = _left_product_matrix(T_wobj_base.q)
        self._rot_base_wobj = quat_to_matrix(self.T_base_wobj.q)
        self._left_base_wobj = _left_product_matrix(self.T_base_wobj.q)
        tcp_tool0 = tool.tframe.inverse()
        self._tool0_in_tcp_mm = tcp_tool0.pos
        self._right_tcp_tool0 = _right_product_matrix(tcp_tool0.q)
        self.controller: VirtualController | None = None
        self._brush = 0

    def start_joints_deg(self, pos_mm: ArrayLike, quat: ArrayLike) -> tuple[FloatArray, str]:
        """Joints [deg] nearest the home pose that put the TCP at a work-object pose, and a reason.

        The reason is "" when the configuration is clear of singularities and joint limits.
        """
        T_base_tcp = base_from_wobj(self.T_base_wobj, Pose.from_arrays(pos_mm, quat, "start"))
        solution = nearest_ik(T_base_tcp, deg_to_rad(HOME_Q_DEG), tool=self.tool)
        if solution is None:
            return np.array(HOME_Q_DEG, dtype=np.float64), "outside reach (no IK solution)"
        assessment = assess_joints(solution.q_rad)
        reason = "" if assessment.state is ReachState.OK else assessment.reason
        return np.array(solution.q_deg), reason

    def start(self, q_deg: ArrayLike) -> None:
        """Build a fresh controller resting at ``q_deg`` [deg] and start pose guidance there.

        Raises:
            TwinError: the program did not reach ``EGMRunPose``.

        """
        self.close()
        config = ControllerConfig(scene=self.scene, part=self.part, lockstep=True)
        q = tuple(float(v) for v in np.asarray(q_deg, dtype=np.float64))
        controller = VirtualController(config, program="egm-pose", home_deg=q)
        self.controller = controller
        self._brush = 0
        controller.start()
        for _ in range(START_TICKS_MAX):
            if controller.egm.running:
                break
            controller.tick()
        if not controller.egm.running:
            raise TwinError(f"egm-pose did not start pose guidance in {START_TICKS_MAX} ticks")

    def _require(self) -> VirtualController:
        if self.controller is None:
            raise TwinError("the gun's controller is not started: call start() first")
        return self.controller

    def check_target(self, pos_mm: ArrayLike, quat: ArrayLike) -> str:
        """Why the TCP target (work object, mm + quat) should be held, or "" when it is fine.

        Raises:
            TwinError: no controller runs.

        """
        controller = self._require()
        pos_base, quat_base = self._to_base(np.asarray(pos_mm, float), np.asarray(quat, float))
        path, bad = ik_path_rad(
            pos_base[None, :], quat_base[None, :], controller.q_planned, self.tool
        )
        if bad is not None:
            return "outside reach: no IK solution on the current branch"
        q = path[0]
        wrist, elbow, shoulder = singularity_factors(q)
        code = classify(wrist, elbow, shoulder, joint_limit_margins_deg(q).min())
        if int(code) == ReachState.OK.code:
            return ""
        assessment = assess_joints(q)
        return f"{assessment.state}: {assessment.reason}"

    def step(self, pos_mm: ArrayLike, quat: ArrayLike, brush: int, ticks: int) -> GunStep:
        """Send the TCP target, select ``brush`` (0 = off), run ``ticks`` controller ticks.

        Raises:
            TwinError: no controller runs.

        """
        controller = self._require()
        if controller.egm.running:
            self._send(pos_mm, quat)
        if brush != self._brush:
            controller.select_brush(brush)
            self._brush = brush
        t = np.empty(ticks)
        q = np.empty((ticks, 6))
        sprayed = np.empty(ticks, dtype=np.int64)
        for k in range(ticks):
            controller.tick()
            t[k] = controller.clock.now_s()
            q[k] = controller.q_measured
            sprayed[k] = controller.gun.brush
        error = ""
        if not controller.egm.running:
            errors = [e for e in controller.events.entries() if e.msgtype is MsgType.ERROR]
            error = f"{errors[-1].title}: {errors[-1].desc}" if errors else "pose guidance ended"
        return self._samples(t, q, sprayed, error)

    def _samples(
        self, t_s: FloatArray, q_rad: FloatArray, brush: NDArray[np.int64], error: str
    ) -> GunStep:
        """TCP samples in the work object from measured joints ``(n, 6)`` [rad]."""
        pos_m, quat_base = forward_kinematics(q_rad, self._require().variant, self.tool)
        pos_wobj = m_to_mm(pos_m) @ self._rot_wobj_base.T + self._pos_wobj_base
        quat_wobj = quat_base @ self._left_wobj_base.T
        return GunStep(t_s, pos_wobj, quat_wobj, brush, error)

    def _send(self, pos_mm: ArrayLike, quat: ArrayLike) -> None:
        """One EGM sensor message with the flange pose of the TCP target (base frame)."""
        controller = self._require()
        pos_tcp, quat_tcp = self._to_base(np.asarray(pos_mm, float), np.asarray(quat, float))
        flange_pos = pos_tcp + quat_to_matrix(quat_tcp) @ self._tool0_in_tcp_mm
        flange_quat = self._right_tcp_tool0 @ quat_tcp
        command = SensorCommand.for_pose(CartesianPose.from_quat(flange_pos, flange_quat))
        controller.apply_sensor_command(command)

    def _to_base(self, pos_mm: FloatArray, quat: FloatArray) -> tuple[FloatArray, FloatArray]:
        """A TCP pose in the work object as ``T_base_tcp`` (position [mm], unit quaternion)."""
        q = self._left_base_wobj @ quat
        return self._rot_base_wobj @ pos_mm + self.T_base_wobj.pos, q / np.linalg.norm(q)

    def measure(self) -> GunStep:
        """The measured TCP now (one row, no tick), with the brush spraying now.

        Raises:
            TwinError: no controller runs.

        """
        controller = self._require()
        return self._samples(
            np.array([controller.clock.now_s()]),
            controller.q_measured[None, :],
            np.array([controller.gun.brush], dtype=np.int64),
            "",
        )

    def close(self) -> None:
        """Shut the controller down (if one runs)."""
        if self.controller is not None:
            self.controller.shutdown()
            self.controller = None


def _left_product_matrix(q: FloatArray) -> FloatArray:
    """The 4 x 4 matrix ``L`` with ``q * p = L @ p`` for quaternions (w, x, y, z)."""
    w, x, y, z = q
    return np.array([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


def _right_product_matrix(q: FloatArray) -> FloatArray:
    """The 4 x 4 matrix ``R`` with ``p * q = R @ p`` for quaternions (w, x, y, z)."""
    w, x, y, z = q
    return np.array([[w, -x, -y, -z], [x, w, z, -y], [y, -z, w, x], [z, y, -x, w]])
