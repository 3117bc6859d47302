"""Kinematics of the controlled arm: FK/IK in mm and quaternions for a tool.

Also branch-continuous IK along sampled paths (vectorised over the samples).
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.pose import Pose
from twin.robot.frames import tcp_pose_mm
from twin.robot.ik import ik_branch_angles, nearest_branch, nearest_ik
from twin.robot.kinematics import forward_kinematics
from twin.robot.tool import Tool
from twin.robot.variants import DEFAULT_VARIANT, RobotVariant
from twin.rotations import quat_to_matrix
from twin.units import m_to_mm, mm_to_m

FloatArray = NDArray[np.float64]
_TWO_PI = 2.0 * np.pi
# A joint jump above this between neighbouring path samples means the IK switched branch.
_BRANCH_JUMP_RAD = np.deg2rad(20.0)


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


def ik_path_rad(
    pos_mm: ArrayLike,
    quat: ArrayLike,
    seed_q_rad: ArrayLike,
    tool: Tool,
    variant: RobotVariant = DEFAULT_VARIANT,
) -> tuple[FloatArray, int | None]:
    """Joints [rad] ``(n, 6)`` along a sampled TCP path, continuous from ``seed_q_rad``.

    The branch nearest the seed at the first sample is kept for the whole path; axes are
    unwrapped sample to sample, so the 360-degree copies follow the motion.

    Returns:
        (joints, bad_index): ``bad_index`` is the first sample the branch cannot reach (outside
        the arm's reach, or a branch switch = passing a singularity), else None.

    """
    pos = np.asarray(pos_mm, dtype=np.float64)
    quat_array = np.asarray(quat, dtype=np.float64)
    seed = np.asarray(seed_q_rad, dtype=np.float64)
    n = pos.shape[0]
    # The branch: the one nearest the seed at the first sample (float math, one pose).
    first = nearest_branch(pos[0], quat_array[0], seed, variant, tool)
    if first is None:
        return np.tile(seed, (n, 1)), 0
    if n == 1:  # one pose (an EGM reference): nothing to unwrap along
        return np.array(first.q_rad)[None, :], None
    angles = ik_branch_angles(
        mm_to_m(pos), quat_to_matrix(quat_array), variant, tool, float(seed[3]), first.branch
    )
    q = np.column_stack([a.reshape(n) for a in angles.q_rad])  # each (n, 1, 1, 1)
    valid = angles.exists.reshape(n)
    q[0] = _unwrap_to(q[0], seed)
    steps = np.diff(q, axis=0)
    steps = (steps + np.pi) % _TWO_PI - np.pi
    q = np.concatenate((q[:1], q[:1] + np.cumsum(steps, axis=0)), axis=0)
    bad = np.flatnonzero(~valid)
    jumps = np.flatnonzero(np.max(np.abs(np.diff(q, axis=0)), axis=-1) > _BRANCH_JUMP_RAD) + 1
    worst = np.concatenate((bad, jumps))
    return q, (int(worst.min()) if worst.size else None)


def _unwrap_to(q: FloatArray, seed: FloatArray) -> FloatArray:
    """Shift each joint of ``q`` by whole turns to the copy nearest ``seed``."""
    return q + _TWO_PI * np.round((seed - q) / _TWO_PI)
