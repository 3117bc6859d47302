"""Branch-continuous inverse kinematics along a sampled TCP path (vectorised over the samples).

The controller plans its linear and circular moves with it, and the program builder finds
with it where a programmed move would ask a joint for more than its speed.
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.robot.ik import ik_branch_angles, nearest_branch
from twin.robot.tool import Tool
from twin.robot.variants import DEFAULT_VARIANT, RobotVariant
from twin.rotations import quat_to_matrix
from twin.units import mm_to_m

FloatArray = NDArray[np.float64]
_TWO_PI = 2.0 * np.pi
# A joint jump above this between neighbouring path samples means the IK switched branch.
_BRANCH_JUMP_RAD = np.deg2rad(20.0)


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
