"""The guard predicts the controller's IK branch (EGM pose mode), not merely any branch.

A virtual controller in EGM pose mode solves the branch nearest its planned joints, every joint
unwrapped to the copy nearest them, and stops when that configuration leaves a joint range or
meets a singularity. A pose another branch reaches comfortably can still stop it.
"""

import math

import numpy as np
import pytest

from tests.controller.controller_harness import lockstep_controller
from tests.teach.conftest import SCENE_WOBJ, script_text
from tests.teach.test_online_session import QUIET
from twin.pose import Pose
from twin.robot import DEFAULT_GUN, TOOL0
from twin.robot.assessment import ReachState, assess_joints
from twin.robot.frames import fk_pose
from twin.robot.reach import AllOf, Kinematic, premade_box
from twin.teach import RecordingMeta, SimulatedOperator, parse_stroke_script
from twin.teach.checkers import ControllerBranch, ReferenceGuard, make_checker
from twin.teach.online_session import EgmFrames, OnlineConfig, OnlineSession

JOINT_LIMIT = ReachState.JOINT_LIMIT.code
SINGULAR = ReachState.SINGULAR.code
OK = ReachState.OK.code


def _rad(*q_deg: float) -> list[float]:
    return [math.radians(v) for v in q_deg]


def test_a_joint_unwound_near_its_limit_fails_on_the_controllers_branch_only():
    # joint 4 at 190 deg: 7 deg more is 3 deg from its 200 deg limit on the controller's branch;
    # the other wrist choice (q4 - 180, -q5, q6 + 180) holds the same pose 163 deg from it
    seed = _rad(0, 0, 0, 190, 30, 0)
    target = fk_pose(_rad(0, 0, 0, 197, 30, 0), tool=TOOL0)
    assert Kinematic(tool=TOOL0).state_code(target.pos_mm, target.quat) == OK
    branch = ControllerBranch(tool=TOOL0)
    assert branch.state_code(target.pos_mm, target.quat, seed) == JOINT_LIMIT
    reach = branch.check(target.pos_mm, target.quat, seed)
    assert reach.state is ReachState.JOINT_LIMIT and not reach.ok
    assert "joint 4" in reach.reason and "upper limit 200" in reach.reason
    assert math.degrees(reach.joints_rad[3]) == pytest.approx(197.0, abs=1e-6)
    # from a seed on the other wrist choice the controller takes that one, which is fine
    other_seed = _rad(0, 0, 0, 10, -30, 180)
    assert branch.state_code(target.pos_mm, target.quat, other_seed) == OK


def test_a_wrist_singularity_of_the_controllers_branch_is_refused_though_another_is_clear():
    # joint 5 at 0.5 deg on this shoulder/elbow choice; another arm branch has the wrist bent
    q = _rad(41.3, 25.2, 24.4, 94.8, 0.5, 107.2)
    seed = _rad(41.0, 25.0, 24.5, 95.0, 4.0, 107.0)
    target = fk_pose(q, tool=TOOL0)
    assert Kinematic(tool=TOOL0).state_code(target.pos_mm, target.quat) == OK
    branch = ControllerBranch(tool=TOOL0)
    assert branch.state_code(target.pos_mm, target.quat, seed) == SINGULAR
    reach = branch.check(target.pos_mm, target.quat, seed)
    assert "wrist singularity" in reach.reason
    np.testing.assert_allclose(reach.joints_rad, q, atol=1e-9)


def test_the_float_state_code_is_the_assessment_of_the_controllers_configuration():
    rng = np.random.default_rng(81)
    branch = ControllerBranch(tool=DEFAULT_GUN)
    seen = set()
    for _ in range(400):
        q = np.radians(rng.uniform(-1, 1, 6) * (170, 100, 150, 210, 120, 420))
        pose = fk_pose(q, tool=DEFAULT_GUN)
        seed = (q + np.radians(rng.normal(0, 3, 6))).tolist()
        solution = branch.solve(pose.pos_mm, pose.quat, seed)
        code = branch.state_code(pose.pos_mm, pose.quat, seed)
        assert code == assess_joints(solution.q_rad).state.code
        assert branch.check(pose.pos_mm, pose.quat, seed).state.code == code
        seen.add(code)
    assert {OK, JOINT_LIMIT} <= seen  # the draw covers both sides


def test_the_guard_judges_the_egm_pose_in_the_egm_frame_and_tool():
    # the Online Teaching program's frames: the work object and the gun
    seed = _rad(0, 0, 0, 190, 30, 0)
    base = fk_pose(_rad(0, 0, 0, 197, 30, 0), tool=DEFAULT_GUN)
    T_wobj_tcp = SCENE_WOBJ.inverse().compose(base)
    kinematic = make_checker("kinematic", SCENE_WOBJ)
    assert kinematic.check(T_wobj_tcp).state is ReachState.OK  # the any-branch answer
    guard = ReferenceGuard(kinematic, SCENE_WOBJ, DEFAULT_GUN)
    args = (T_wobj_tcp, T_wobj_tcp.pos_mm, T_wobj_tcp.quat, seed)
    assert guard.state_code(*args) == JOINT_LIMIT
    assert "joint 4" in guard.check(*args).reason
    # the same pose sent in the base frame for tool0 is the same configuration
    flange = fk_pose(_rad(0, 0, 0, 197, 30, 0), tool=TOOL0)
    in_base = ReferenceGuard(kinematic, Pose(), TOOL0)
    assert in_base.state_code(T_wobj_tcp, flange.pos_mm, flange.quat, seed) == JOINT_LIMIT
    # inside AllOf the kinematic part is predicted the same way; position-only checkers alone
    # predict no branch
    every = ReferenceGuard(make_checker("all", SCENE_WOBJ), SCENE_WOBJ, DEFAULT_GUN)
    assert every.state_code(*args) == JOINT_LIMIT
    box = premade_box(wobj=SCENE_WOBJ)
    assert ReferenceGuard(box, SCENE_WOBJ, DEFAULT_GUN).state_code(*args) == OK
    nested = ReferenceGuard(AllOf(box, AllOf(kinematic)), SCENE_WOBJ, DEFAULT_GUN)
    assert nested.state_code(*args) == JOINT_LIMIT


def _turn_script(turns_deg: tuple[float, ...], segment_s: float) -> str:
    """Take control, record, turn the device about its own z axis through ``turns_deg``, stop.

    The device starts at (0, 1, 0, 0); turning it by ``a`` about its own z gives
    (0, cos(a/2), -sin(a/2), 0). Each segment turns by less than 180 deg (shortest arc).
    """
    text = (
        '[[segment]]\nkind = "dwell"\nduration_s = 0.3\npress = ["grip"]\n'
        '[[segment]]\nkind = "dwell"\nduration_s = 0.3\npress = ["menu"]\n'
    )
    for angle in turns_deg:
        half = math.radians(angle) / 2
        text += (
            f'[[segment]]\nkind = "line"\nto_mm = [0, 0, 0]\n'
            f"quat = [0, {math.cos(half):.12f}, {-math.sin(half):.12f}, 0]\n"
            f"duration_s = {segment_s}\n"
        )
    return text + (
        '[[segment]]\nkind = "dwell"\nduration_s = 3.0\n'
        '[[segment]]\nkind = "dwell"\nduration_s = 0.3\npress = ["menu"]\n'
    )


def _unwind(guarded: bool):
    """Turn the flange 450 deg about its own axis (joint 6, range +-400 deg) in EGM pose mode.

    Returns the result, the controller's event texts and every EGM reference sent (base frame,
    tool0: the ``egm-pose`` program).
    """
    script = _turn_script((90, 180, 270, 360, 450), 2.0)
    operator = SimulatedOperator(
        parse_stroke_script(script_text(script, start="[0, 0, 0]", extra=QUIET))
    )
    session = OnlineSession(
        operator,
        RecordingMeta(wobj=SCENE_WOBJ, source="test"),
        EgmFrames(),
        checker=make_checker("kinematic", SCENE_WOBJ, TOOL0) if guarded else None,
        config=OnlineConfig(),
        tool=TOOL0,
    )
    controller, sensor = lockstep_controller("egm-pose")
    sent = []
    try:
        for tick in range(3600):
            command = session.step(tick * 0.004, sensor.receive(0.0))
            if command is not None:
                sensor.send(command)
                sent.append(Pose(command.pose.pos_mm, command.pose.quat))
            if session.finished:
                break
            controller.tick()
        events = [f"{e.code} {e.title}: {e.desc}" for e in controller.events.entries()]
    finally:
        controller.shutdown()
        sensor.close()
    return session.finish(), events, sent


def test_unwinding_joint_6_stops_the_controller_unless_the_guard_predicts_its_branch():
    unguarded, events, sent = _unwind(guarded=False)
    assert unguarded.aborted and unguarded.egm_stops == 1
    assert unguarded.events[-1].kind == "egm_stop"
    assert any("joint 6" in e and "outside its range" in e for e in events)
    # an any-branch guard would have sent every one of these references: each pose is OK for
    # the best IK branch (joint 6 on its copy nearest the middle of its range)
    any_branch = Kinematic(tool=TOOL0, wobj=SCENE_WOBJ)
    wobj_inverse = SCENE_WOBJ.inverse()
    assert all(any_branch.check(wobj_inverse.compose(p)).state is ReachState.OK for p in sent)

    guarded, events, _ = _unwind(guarded=True)
    assert not guarded.aborted and guarded.egm_stops == 0
    assert not any("outside its range" in e for e in events)
    holds = [e for e in guarded.events if e.kind == "guard_hold"]
    assert len(holds) == 1 and "joint 6" in holds[0].message
    assert [e.kind for e in guarded.events] == ["control", "start", "guard_hold", "stop"]
    q6_deg = guarded.recording.joints_deg[:, 5]
    assert 380.0 < q6_deg.max() < 398.0  # held near the 5 deg warn margin, short of 400
