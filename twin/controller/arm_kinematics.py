"""Kinematics of the controlled arm: FK/IK in mm and quaternions for a tool.

Branch-continuous IK along sampled paths is :func:`twin.robot.ik_path_rad`.
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.pose import Pose
from twin.robot.frames import tcp_pose_mm
from twin.robot.ik import nearest_ik
from twin.robot.kinematics import forward_kinematics
from twin.robot.tool import Tool
from twin.robot.variants import DEFAULT_VARIANT, RobotVariant
from twin.units import m_to_mm

FloatArray = NDArray[np.float64]


def fk_pose_mm(q_rad: ArrayLike, tool: Tool, variant: RobotVariant = DEFAULT_VARIANT) -> tuple:
    """TCP of ``tool`` in the base frame for joints ``(..., 6)`` [rad]: (pos [mm], quat).

    One configuration goes through twin.robot.tcp_pose_mm (float math, the same
    operations, without the fixed cost of numpy on one pose).

    Raises:
        InvalidInputError: ``q_rad`` is not ``(..., 6)`` finite values.

    """
    q = np.asarray(q_rad, dtype=np.float64)
    if q.shape == (6,):
        pos_mm, quat = tcp_pose_mm(q.tolist(), variant, tool)
        return np.array(pos_mm), np.array(quat)
    pos_m, quat = forward_kinematics(q, variant, tool)
    return m_to_mm(pos_m), quat


def ik_nearest_rad(
    pos_mm: ArrayLike,
    quat: ArrayLike,
    seed_q_rad: ArrayLike,
    tool: Tool,
    variant: RobotVariant = DEFAULT_VARIANT,
) -> FloatArray | None:
    """The joint solution [rad] inside the limits nearest ``seed_q_rad``, or None (no solution)."""
    p = np.asarray(pos_mm, dtype=np.float64)
    q = np.asarray(quat, dtype=np.float64)
    pose = Pose(tuple(p.tolist()), tuple((q / np.linalg.norm(q)).tolist()))  # type: ignore[arg-type]
    solution = nearest_ik(pose, seed_q_rad, variant, tool)
    return None if solution is None else np.array(solution.q_rad)
