"""``ik_branch_angles(..., branch=b)`` equals branch b of the 8 (what a path keeps)."""

import numpy as np
import pytest

from twin.exceptions import InvalidInputError
from twin.robot.ik import BRANCH_COUNT, ik_branch_angles
from twin.robot.kinematics import forward_kinematics
from twin.robot.tool import DEFAULT_GUN
from twin.robot.variants import DEFAULT_VARIANT
from twin.rotations import quat_to_matrix


def _poses(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = DEFAULT_VARIANT.lower_rad, DEFAULT_VARIANT.upper_rad
    q = rng.uniform(lo * 0.9, hi * 0.9, size=(n, 6))
    pos_m, quat = forward_kinematics(q, DEFAULT_VARIANT, DEFAULT_GUN)
    return pos_m, quat_to_matrix(quat)


@pytest.mark.parametrize("branch", range(BRANCH_COUNT))
def test_one_branch_equals_its_slice_of_all(branch: int) -> None:
    pos_m, rot = _poses(np.random.default_rng(7), 200)
    hint = np.full(200, 0.3)
    every = ik_branch_angles(pos_m, rot, DEFAULT_VARIANT, DEFAULT_GUN, hint)
    one = ik_branch_angles(pos_m, rot, DEFAULT_VARIANT, DEFAULT_GUN, hint, branch)
    s, e, w = branch >> 2, (branch >> 1) & 1, branch & 1
    for joint, (a, b) in enumerate(zip(every.q_rad, one.q_rad, strict=True)):
        full = np.broadcast_to(a, (200, 2, 2, 2))[:, s, e, w]
        assert np.array_equal(np.broadcast_to(b, (200, 1, 1, 1)).reshape(200), full), joint
    exists = np.broadcast_to(every.exists, (200, 2, 2, 2))[:, s, e, w]
    assert np.array_equal(np.broadcast_to(one.exists, (200, 1, 1, 1)).reshape(200), exists)
    assert np.array_equal(one.wrist_distance_m, every.wrist_distance_m)
    assert np.array_equal(one.reach_excess_m, every.reach_excess_m)


@pytest.mark.parametrize("bad", [-1, 8, 1.5, "2", True])
def test_bad_branch_is_refused(bad: object) -> None:
    pos_m, rot = _poses(np.random.default_rng(1), 3)
    with pytest.raises(InvalidInputError, match="branch"):
        ik_branch_angles(pos_m, rot, branch=bad)  # type: ignore[arg-type]
