"""The MuJoCo model of a booth scene with name-based accessors (no magic indices).

Variants: the MJCF files describe IRB 52-7/1.45. :func:`load_robot` rebuilds the kinematic
numbers of the chosen :class:`RobotVariant` into the model through ``mujoco.MjSpec`` (body
positions of link_1..link_6, the upper-arm capsule, the joint ranges), so the variant
dataclass is the single source of the kinematics and both variants load from one file.
"""

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import AssetNotFoundError, FileFormatError, InvalidInputError
from twin.paths import asset_path
from twin.pose import Pose
from twin.robot.booth import PartGeometry, booth_spec
from twin.robot.kinematics import joint_array
from twin.robot.tool import DEFAULT_GUN, Tool
from twin.robot.variants import ACTUATOR_NAMES, DEFAULT_VARIANT, JOINT_NAMES, RobotVariant
from twin.rotations import quat_conjugate, quat_multiply, quat_rotate
from twin.units import m_to_mm

SCENES: tuple[str, ...] = ("scene.xml", "scene_box.xml", "scene_curved.xml")
DEFAULT_SCENE = "scene.xml"
BOOTH_SCENES: dict[str, str] = {
    "flat_panel": "scene.xml",
    "box": "scene_box.xml",
    "curved_panel": "scene_curved.xml",
}
"""The booth scene that holds each built-in part (its work object is the part's placement)."""


def booth_scene(part: str | None) -> str:
    """The booth scene of ``part`` (:data:`BOOTH_SCENES`); the default scene for other parts.

    ``part`` is any ``--part`` string: a mesh part (a part folder or a mesh file) is put in the
    default scene in place of its flat panel (:mod:`twin.robot.booth`).
    """
    return BOOTH_SCENES.get(part or "", DEFAULT_SCENE)


ROBOT_FILE = "irb52.xml"
HOME_KEY = "home"
SITE_TOOL0, SITE_TCP, SITE_WOBJ, SITE_BASE = "tool0", "tcp", "wobj", "base"


def _apply_variant(spec: "mujoco.MjSpec", variant: RobotVariant, path: Path) -> None:
    """Write the variant's lengths [m] and joint limits [rad] into the spec."""
    placements = {
        "link_1": (0.0, 0.0, variant.c1_m),
        "link_2": (variant.a1_m, 0.0, 0.0),
        "link_3": (0.0, 0.0, variant.c2_m),
        "link_5": (variant.c3_m, 0.0, 0.0),
        "link_6": (variant.c4_m, 0.0, 0.0),
    }
    for name, pos in placements.items():
        body = spec.body(name)
        if body is None:
            raise FileFormatError(str(path), None, f"robot body {name!r} is missing")
        body.pos = pos
    spec.body("link_2").ipos = (0.0, 0.0, variant.c2_m / 2)
    upper_arm = spec.geom("upper_arm")
    if upper_arm is None:
        raise FileFormatError(str(path), None, "geom 'upper_arm' is missing")
    upper_arm.fromto = (0.0, 0.0, 0.0, 0.0, 0.0, variant.c2_m)
    for name, lo, hi in zip(JOINT_NAMES, variant.lower_rad, variant.upper_rad, strict=True):
        joint = spec.joint(name)
        if joint is None:
            raise FileFormatError(str(path), None, f"joint {name!r} is missing")
        joint.range = (lo, hi)


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A compiled booth scene and the addresses of the robot in it, found by name.

    Attributes:
        model: the compiled ``mujoco.MjModel``.
        variant: the robot variant compiled in.
        tool: the tool whose TCP is site ``tcp`` (the default paint gun).
        path: the scene file.
        qpos_adr, dof_adr: per joint (joint_1..joint_6) its qpos / dof address.
        actuator_ids: per joint the id of its position actuator.
        home_q_rad: the ``home`` keyframe [rad].

    """

    model: mujoco.MjModel
    variant: RobotVariant
    tool: Tool
    path: Path
    qpos_adr: tuple[int, ...]
    dof_adr: tuple[int, ...]
    actuator_ids: tuple[int, ...]
    home_q_rad: tuple[float, ...]

    def make_data(self) -> mujoco.MjData:
        """New ``MjData`` at the ``home`` keyframe, kinematics computed."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key(HOME_KEY).id)
        mujoco.mj_forward(self.model, data)
        return data

    def joint_positions(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Joint positions [rad] of joint_1..joint_6."""
        return data.qpos[list(self.qpos_adr)].copy()

    def joint_velocities(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """Joint velocities [rad/s] of joint_1..joint_6."""
        return data.qvel[list(self.dof_adr)].copy()

    def set_joint_positions(self, data: mujoco.MjData, q_rad: ArrayLike) -> None:
        """Set joint positions [rad] (and zero velocities) and recompute kinematics.

        Raises:
            InvalidInputError: not 6 finite values.

        """
        q = self._six(q_rad, "q_rad")
        data.qpos[list(self.qpos_adr)] = q
        data.qvel[list(self.dof_adr)] = 0.0
        mujoco.mj_kinematics(self.model, data)

    def set_joint_targets(self, data: mujoco.MjData, q_rad: ArrayLike) -> None:
        """Set the position-actuator targets [rad], clipped to the joint limits.

        Raises:
            InvalidInputError: not 6 finite values.

        """
        q = self._six(q_rad, "q_rad")
        data.ctrl[list(self.actuator_ids)] = np.clip(
            q, self.variant.lower_rad, self.variant.upper_rad
        )

    def site_pose_m(self, data: mujoco.MjData, name: str) -> tuple[NDArray, NDArray]:
        """World pose of a site: (position [m] (3,), quaternion (4,)) from site_xpos/xquat.

        Raises:
            InvalidInputError: no site of that name.

        """
        try:
            site = data.site(name)
        except KeyError:
            raise InvalidInputError(f"site: the model has no site named {name!r}") from None
        return site.xpos.copy(), site.xquat.copy()

    def base_pose(self, data: mujoco.MjData, name: str) -> Pose:
        """Pose of a site in the robot base frame (mm + quaternion)."""
        base_pos, base_quat = self.site_pose_m(data, SITE_BASE)
        pos, quat = self.site_pose_m(data, name)
        inv = quat_conjugate(base_quat)
        rel_pos = quat_rotate(inv, pos - base_pos)
        rel_quat = quat_multiply(inv, quat)
        rel_quat = rel_quat / np.linalg.norm(rel_quat)
        if rel_quat[0] < 0:
            rel_quat = -rel_quat
        return Pose(tuple(m_to_mm(rel_pos).tolist()), tuple(rel_quat.tolist()))  # type: ignore[arg-type]

    def T_base_wobj(self) -> Pose:
        """The work object (site ``wobj``) in the robot base frame (mm + quaternion).

        Raises:
            InvalidInputError: the scene has no ``wobj`` site.

        """
        data = mujoco.MjData(self.model)
        mujoco.mj_kinematics(self.model, data)
        return self.base_pose(data, SITE_WOBJ)

    @staticmethod
    def _six(q_rad: ArrayLike, name: str) -> NDArray[np.float64]:
        q = joint_array(q_rad, name)
        if q.shape != (6,):
            raise InvalidInputError(f"{name}: expected 6 joint values, got shape {q.shape}")
        return q


def scene_path(scene: str) -> Path:
    """The file of ``scene``: a name under ``assets/irb52``, or a path with a directory part.

    Raises:
        AssetNotFoundError: the scene file does not exist.

    """
    given = Path(scene)
    path = given if given.is_absolute() or len(given.parts) > 1 else asset_path("irb52", scene)
    if not path.is_file():
        raise AssetNotFoundError(f"scene {path} not found")
    return path


def load_robot(
    scene: str = "scene.xml",
    variant: RobotVariant = DEFAULT_VARIANT,
    part: PartGeometry | None = None,
) -> RobotModel:
    """Load a booth scene (or the robot-only ``irb52.xml``) from ``assets/irb52``.

    Args:
        scene: file name under ``assets/irb52`` (see :data:`SCENES`), or a path (absolute or
            with a directory part) to an MJCF file that uses the robot's names.
        variant: robot variant to compile in.
        part: a mesh part in place of the scene's own, at its work object (None: the scene's
            part; :func:`twin.robot.booth.booth_spec`).

    Raises:
        AssetNotFoundError: the scene file does not exist.
        FileFormatError: MuJoCo cannot compile it, a robot name is missing, or (with a part)
            the scene has no ``wobj`` frame or ``workpiece`` body.

    """
    path = scene_path(scene)
    spec = booth_spec(path, part)
    try:
        _apply_variant(spec, variant, path)
        model = spec.compile()
    except ValueError as exc:  # MuJoCo reports parse and compile errors as ValueError
        raise FileFormatError(str(path), None, f"MuJoCo could not load the model: {exc}") from exc
    try:
        joints = [model.joint(name) for name in JOINT_NAMES]
        actuators = [model.actuator(name) for name in ACTUATOR_NAMES]
        for site in (SITE_TOOL0, SITE_TCP, SITE_BASE):
            model.site(site)
        key = model.key(HOME_KEY)
    except KeyError as exc:
        raise FileFormatError(str(path), None, f"robot element missing: {exc}") from exc
    qpos_adr = tuple(int(j.qposadr[0]) for j in joints)
    return RobotModel(
        model=model,
        variant=variant,
        tool=DEFAULT_GUN,
        path=path,
        qpos_adr=qpos_adr,
        dof_adr=tuple(int(j.dofadr[0]) for j in joints),
        actuator_ids=tuple(int(a.id) for a in actuators),
        home_q_rad=tuple(float(key.qpos[a]) for a in qpos_adr),
    )
