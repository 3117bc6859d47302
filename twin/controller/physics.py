"""The arm in MuJoCo: joint references drive the position actuators; measured state comes back.

The scene's timestep is 2 ms; one EGM tick is two substeps.
"""

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import ArrayLike, NDArray

from twin.controller.config import EGM_TICK_S, PHYSICS_STEP_S
from twin.exceptions import FileFormatError, InvalidInputError
from twin.paths import asset_path
from twin.pose import Pose, compose
from twin.robot.booth import PartGeometry, booth_spec

FloatArray = NDArray[np.float64]
JOINT_NAMES = tuple(f"joint_{i}" for i in range(1, 7))
ACTUATOR_NAMES = tuple(f"actuator_{i}" for i in range(1, 7))
SUBSTEPS_PER_TICK = round(EGM_TICK_S / PHYSICS_STEP_S)
# TCP poses kept per (joints, tool): a tick asks for the same planned pose several times.
_POSE_CACHE_SIZE = 16
_FULL_PHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS
Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def _as_index(addresses: NDArray[np.int64]) -> slice | NDArray[np.int64]:
    """``addresses`` as a slice when they are consecutive (indexing gives views), else as is."""
    first = int(addresses[0])
    if np.array_equal(addresses, np.arange(first, first + addresses.shape[0])):
        return slice(first, first + addresses.shape[0])
    return addresses


class ArmPhysics:
    """One MuJoCo model and data of the booth; name-based access to the six robot joints."""

    def __init__(self, scene: str = "scene.xml", part: PartGeometry | None = None) -> None:
        """Load ``assets/irb52/<scene>``, with the mesh ``part`` in place of its own (if given).

        Raises:
            AssetNotFoundError: the scene does not exist.
            InvalidInputError: the scene's timestep is not 2 ms or a robot joint is missing.
            FileFormatError: MuJoCo cannot load the scene (with a part: or has no ``wobj``
                frame or ``workpiece`` body).

        """
        path: Path = asset_path("irb52", scene)
        try:
            self.model = booth_spec(path, part).compile()
        except ValueError as exc:  # MuJoCo reports compile errors as ValueError
            raise FileFormatError(str(path), None, f"MuJoCo could not compile it: {exc}") from exc
        self.data = mujoco.MjData(self.model)
        if abs(self.model.opt.timestep - PHYSICS_STEP_S) > 1e-12:
            raise InvalidInputError(f"{path}: timestep {self.model.opt.timestep} s, expected 0.002")
        self._qadr = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_JOINT, n, "jnt_qposadr") for n in JOINT_NAMES]
        )
        self._dadr = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_JOINT, n, "jnt_dofadr") for n in JOINT_NAMES]
        )
        self._act = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, n, None) for n in ACTUATOR_NAMES]
        )
        self._probe = mujoco.MjData(self.model)
        self._tool0 = self._id(mujoco.mjtObj.mjOBJ_SITE, "tool0", None)
        kp = self.model.actuator_gainprm[self._act, 0]
        kv = -self.model.actuator_biasprm[self._act, 2]
        self._lead_s = kv / kp
        # Views into the simulated state (slices where the addresses are contiguous, as in
        # the booth scenes): the per-tick path writes and reads them without fancy indexing.
        act, qadr = _as_index(self._act), _as_index(self._qadr)
        self._views = isinstance(act, slice) and isinstance(qadr, slice)
        self._ctrl = self.data.ctrl[act] if self._views else np.zeros(6)
        self._qpos = self.data.qpos[qadr]
        self._state = np.empty(mujoco.mj_stateSize(self.model, _FULL_PHYSICS))
        # The joints' columns in a FULLPHYSICS state row: time first, then qpos.
        self._state_qpos = mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_TIME) + (
            self._qadr
        )
        self._poses: dict[tuple, tuple[Pose, Vec3, Quat]] = {}

    def _id(self, obj: mujoco.mjtObj, name: str, address: str | None) -> int:
        idx = mujoco.mj_name2id(self.model, obj, name)
        if idx < 0:
            raise InvalidInputError(
                f"scene has no {obj.name.removeprefix('mjOBJ_').lower()} {name!r}"
            )
        return int(getattr(self.model, address)[idx]) if address else idx

    def reset(self, q_rad: ArrayLike) -> None:
        """Put the arm at rest at ``q_rad`` [rad] with the actuators holding it there."""
        q = np.asarray(q_rad, dtype=np.float64)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = q
        self.data.ctrl[self._act] = q
        mujoco.mj_forward(self.model, self.data)

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def q_rad(self) -> FloatArray:
        """Measured joint positions [rad]."""
        return self.data.qpos[self._qadr].copy()

    def qvel_rad_s(self) -> FloatArray:
        """Measured joint speeds [rad/s]."""
        return self.data.qvel[self._dadr].copy()

    def site_pose(self, name: str) -> tuple[FloatArray, FloatArray]:
        """Pose of site ``name`` in the world (= robot base) frame: (pos [m], quat (w, x, y, z)).

        Raises:
            InvalidInputError: no such site.

        """
        idx = self._id(mujoco.mjtObj.mjOBJ_SITE, name, None)
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[idx].copy(), self.data.site_xquat[idx].copy()

    def tool_pose_mm(
        self, q_rad: ArrayLike, tool: Pose, frame_inv: Pose | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """TCP of ``tool`` (``tframe``) at joints ``q_rad`` [rad] from MuJoCo's kinematics.

        Returns (position [mm], quaternion with ``w >= 0``) in the base frame, or in the frame
        whose inverse ``frame_inv`` (``T_frame_base``) is given. Uses a separate MjData, so the
        simulated state is untouched.
        """
        pos, quat = self.tcp_floats(np.asarray(q_rad, dtype=np.float64).tolist(), tool, frame_inv)
        return np.array(pos), np.array(quat)

    def tcp_floats(
        self, q_rad: Sequence[float], tool: Pose, frame_inv: Pose | None = None
    ) -> tuple[Vec3, Quat]:
        """:meth:`tool_pose_mm` of 6 plain floats [rad], as float tuples (the per-tick path).

        The base-frame pose of the last few (joints, tool) pairs is kept, so the planned pose
        that feedback, the pose reference check and the convergence test all need is computed
        once per tick.
        """
        if isinstance(q_rad, np.ndarray):
            q_rad = q_rad.tolist()
        key = (*q_rad, id(tool))
        hit = self._poses.get(key)
        if hit is None or hit[0] is not tool:
            self._probe.qpos[self._qadr] = q_rad
            mujoco.mj_kinematics(self.model, self._probe)
            flange_m = self._probe.site_xpos[self._tool0].tolist()
            flange_quat = self._probe.site_xquat[self._tool0].tolist()
            flange_mm = (flange_m[0] * 1000.0, flange_m[1] * 1000.0, flange_m[2] * 1000.0)
            pos, quat = compose(flange_mm, flange_quat, tool.pos_mm, tool.quat)
            if len(self._poses) >= _POSE_CACHE_SIZE:
                self._poses.clear()
            hit = (tool, pos, quat)  # type: ignore[assignment]
            self._poses[key] = hit  # type: ignore[assignment]
        _, pos, quat = hit  # type: ignore[misc]
        if frame_inv is not None:
            pos, quat = compose(frame_inv.pos_mm, frame_inv.quat, pos, quat)  # type: ignore[assignment]
        if quat[0] < 0.0:
            quat = (-quat[0], -quat[1], -quat[2], -quat[3])
        return pos, quat  # type: ignore[return-value]

    def step_tick(
        self, q_ref_rad: ArrayLike, speed_ref_rad_s: ArrayLike | None = None
    ) -> FloatArray:
        """Drive the actuators to ``q_ref_rad`` [rad] for one EGM tick; return measured q [rad].

        ``speed_ref_rad_s`` adds the servo's velocity feed-forward (the set-point leads by
        ``kv/kp * speed`` so the PD actuator tracks a moving reference without lag).
        """
        ctrl = self._ctrl
        if speed_ref_rad_s is None:
            ctrl[:] = q_ref_rad
        else:
            np.multiply(self._lead_s, speed_ref_rad_s, out=ctrl)
            ctrl += q_ref_rad
        if not self._views:  # scattered addresses: ``ctrl`` is a copy, write it back
            self.data.ctrl[self._act] = ctrl
        mujoco.mj_step(self.model, self.data, SUBSTEPS_PER_TICK)
        return self._qpos.copy() if self._views else self.data.qpos[self._qadr]

    def step_ticks(self, q_ref_rad: FloatArray, speed_ref_rad_s: FloatArray) -> FloatArray:
        """:meth:`step_tick` of ``(n, 6)`` references [rad], speeds [rad/s]; measured q ``(n, 6)``.

        The actuator set-points of all ticks are computed at once and MuJoCo's rollout steps
        them in C without the interpreter lock (another thread may run Python meanwhile); the
        result and the state left behind are bit for bit those of :meth:`step_tick` per tick.
        """
        ctrl = np.asarray(q_ref_rad, dtype=np.float64) + self._lead_s * speed_ref_rad_s
        n = ctrl.shape[0]
        control = np.empty((1, n * SUBSTEPS_PER_TICK, self.model.nu))
        control[0] = self.data.ctrl
        control[0][:, self._act] = np.repeat(ctrl, SUBSTEPS_PER_TICK, axis=0)
        mujoco.mj_getState(self.model, self.data, self._state, _FULL_PHYSICS)
        states, _ = rollout.rollout(
            self.model,
            self.data,
            self._state[None],
            control,
            initial_warmstart=self.data.qacc_warmstart[None].copy(),
        )
        return states[0, SUBSTEPS_PER_TICK - 1 :: SUBSTEPS_PER_TICK][:, self._state_qpos]
