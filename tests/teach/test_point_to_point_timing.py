"""Point-to-point programs paint at the taught timing, and slow down only where a joint must."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from twin.robot import Tool, get_variant
from twin.teach import read_recording
from twin.teach.joint_speed_split import MIN_PIECE_MM, SPLIT_MARGIN_MM, sample_move, slow_splits
from twin.teach.program_build import BuildConfig, RobotKinematics, build_program
from twin.teach.speed_levels import speed_levels
from twin.teach.zone_fit import largest_zone

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
BRUSHES = frozenset({0, 1, 2, 3, 4})


def test_slow_splits_cut_the_slow_stretch_off_with_a_margin():
    limit = np.full(400, 1000.0)  # 800 mm in 2 mm steps
    assert slow_splits(limit, 300.0, 800.0) == ()
    limit[396:] = 120.0  # the last 8 mm: a joint cannot keep 300 mm/s
    (cut,) = slow_splits(limit, 300.0, 800.0)
    assert cut == pytest.approx(1.0 - (8.0 + SPLIT_MARGIN_MM) / 800.0)
    limit[:5] = 120.0  # and the first 10 mm
    assert slow_splits(limit, 300.0, 800.0) == pytest.approx(
        ((10.0 + SPLIT_MARGIN_MM) / 800.0, 1.0 - (8.0 + SPLIT_MARGIN_MM) / 800.0)
    )
    middle = np.full(400, 1000.0)
    middle[200:210] = 50.0
    lo, hi = slow_splits(middle, 300.0, 800.0)
    assert lo == pytest.approx((400.0 - SPLIT_MARGIN_MM) / 800.0)
    assert hi == pytest.approx((420.0 + SPLIT_MARGIN_MM) / 800.0)
    # no piece at the move's own speed shorter than MIN_PIECE_MM is cut off
    near_end = np.full(100, 1000.0)
    near_end[:95] = 10.0  # slow all along but its last 10 mm
    assert MIN_PIECE_MM > 10.0 + 0.0 and slow_splits(near_end, 300.0, 200.0) == ()
    pos, quat = sample_move(
        np.zeros(3), np.array([1.0, 0, 0, 0]), np.array([0, 0, 801.0]), np.array([0, 1.0, 0, 0])
    )
    assert pos.shape == (402, 3) and quat.shape == (402, 4)
    assert np.all(np.diff(pos[:, 2]) <= 2.0)


@dataclass(frozen=True)
class _SlowNear(RobotKinematics):
    """The robot's kinematics, with the joints allowing at most 50 mm/s near ``y_mm`` (base)."""

    y_mm: float = 0.0

    def speed_limits_mm_s(self, pos_mm, quat, seed_deg):
        limit = super().speed_limits_mm_s(pos_mm, quat, seed_deg)
        return np.where(np.abs(pos_mm[:-1, 1] - self.y_mm) < 30.0, 50.0, limit)


def test_a_stroke_is_split_only_around_where_a_joint_limits_its_speed():
    panel = read_recording(GOLDEN / "rapid" / "flat_panel_continuous.csv")
    meta = panel.meta
    robot = RobotKinematics(
        get_variant(meta.robot), Tool(name=meta.tool_name, tframe=meta.tool, mass_kg=5.0)
    )
    plain = build_program(panel, BuildConfig(), kinematics=robot, brushes=BRUSHES)
    # the passes run along x of the work object, -y of the base: slow them at its middle
    slow = _SlowNear(robot.variant, robot.tool, y_mm=meta.wobj.pos_mm[1] - 500.0)
    built = build_program(panel, BuildConfig(), kinematics=slow, brushes=BRUSHES)
    assert [s.targets for s in built.strokes] == [s.targets + 2 for s in plain.strokes]
    first = 0
    for stroke in built.strokes:
        moves = built.moves[first + 2 : first + stroke.moves - 1]  # the paint moves
        first += stroke.moves
        x = sorted(m.target.pos_mm[0] for m in moves[:-1])  # the two cuts
        assert x == pytest.approx([500.0 - 30.0 - 10.0, 500.0 + 30.0 + 10.0], abs=2.0)
        assert {m.speed_mm_s for m in moves} == {400.0}
        # each cut's zone: the largest within half its shorter piece (the slow one, ~80 mm)
        assert [m.zone for m in moves[:-1]] == [largest_zone(0.5 * (x[1] - x[0]))] * 2


def test_the_box_sides_are_split_where_the_stretched_arm_slows_joint_3():
    box = read_recording(GOLDEN / "offline_box_p2p" / "recording.csv")
    built = build_program(box, BuildConfig(), brushes=BRUSHES)
    # top strokes: 4 targets; the side strokes: one split point near their far (+x) end
    assert [s.targets for s in built.strokes] == [4, 4, 4, 4, 5, 5]
    for stroke in (4, 5):
        first = sum(s.moves for s in built.strokes[:stroke])
        x = [m.target.pos_mm[0] for m in built.moves[first + 1 : first + 4]]  # first, cut, end
        assert 660.0 < x[1] < 700.0 and abs(x[0] - x[2]) > 790.0
    taught = [m.speed_mm_s for m in built.moves if m.brush]
    assert set(taught) == {225.0}  # 800 mm between clicks 3.56 s apart


def test_a_level_keeps_its_group_within_the_tolerance_after_rounding():
    # 246 and 268 mm/s fit one level within 5 % (257), but no multiple of 5 mm/s does
    levels = speed_levels([246.2, 268.2], [1.0, 1.0], [0, 1], 4, 5.0, quantum_mm_s=5.0)
    assert levels.levels_mm_s == (245.0, 270.0)
    assert levels.max_error_pct <= 5.0
    one = speed_levels([246.2, 262.0], [1.0, 1.0], [0, 1], 4, 5.0, quantum_mm_s=5.0)
    assert one.levels_mm_s == (255.0,) and one.max_error_pct <= 5.0
