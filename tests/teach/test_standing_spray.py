"""Standing with the gun on keeps its paint: a wait at the stop point where the gun stood."""

import numpy as np
import pytest

from rapid import (
    Move,
    ProgramSpec,
    RapidGenerateError,
    Target,
    ToolSpec,
    Trigger,
    WobjSpec,
    generate_program,
)
from twin.teach.path_plan import PlanSettings, plan_path
from twin.teach.reduction import ReductionConfig
from twin.teach.standing_spray import MIN_STAND_S, gun_stands

RATE_HZ = 250.0


def _path(pieces: list[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Samples along x at 250 Hz: per piece ``(duration [s], speed [mm/s])``, the speed going
    linearly from the previous piece's to this one's over the piece (0 at the start)."""
    t, x, v = [0.0], [0.0], 0.0
    for duration, speed in pieces:
        steps = round(duration * RATE_HZ)
        for k in range(1, steps + 1):
            t.append(t[-1] + 1.0 / RATE_HZ)
            x.append(x[-1] + (v + (speed - v) * (k - 0.5) / steps) / RATE_HZ)
        v = speed
    pos = np.zeros((len(t), 3))
    pos[:, 0] = x
    return np.array(t), pos


def _standing(t: np.ndarray, pos: np.ndarray) -> np.ndarray:
    return np.gradient(pos[:, 0], t) < 20.0


def test_a_stand_becomes_one_wait_a_crawl_several_a_hesitation_none():
    t, pos = _path(
        [(0.2, 400.0), (0.8, 400.0), (0.1, 0.0), (0.6, 0.0), (0.1, 400.0), (0.8, 400.0),
         (0.02, 0.0), (0.05, 0.0), (0.02, 400.0), (0.5, 400.0)]
    )  # fmt: skip
    brush = np.full(t.size, 2, dtype=np.int64)
    forced = np.zeros(t.size, dtype=bool)
    (stand,) = gun_stands(t, pos, brush, _standing(t, pos), forced, tol_mm=5.0)
    assert stand.wait_s == pytest.approx(0.6, abs=0.02)
    assert 275 < stand.sample < 425  # inside the stand, not at its first sample
    assert MIN_STAND_S > 0.05  # the hesitation is a ramp's worth
    # a crawl at 10 mm/s for 2 s (20 mm): a wait every tolerance along it, 2 s in all
    t, pos = _path([(0.2, 300.0), (0.3, 300.0), (0.05, 10.0), (2.0, 10.0), (0.05, 300.0)])
    brush = np.full(t.size, 1, dtype=np.int64)
    stands = gun_stands(t, pos, brush, _standing(t, pos), forced[: t.size], tol_mm=5.0)
    assert len(stands) == 4
    assert sum(s.wait_s for s in stands) == pytest.approx(2.0, abs=0.05)
    # with the gun off nothing stands spraying
    assert gun_stands(t, pos, 0 * brush, _standing(t, pos), forced[: t.size], 5.0) == ()


def test_the_wait_is_at_the_brush_switch_that_ends_the_stand():
    t, pos = _path([(0.2, 400.0), (0.8, 400.0), (0.01, 0.0), (1.0, 0.0)])
    brush = np.full(t.size, 2, dtype=np.int64)
    brush[303:] = 0  # the gun goes off 0.2 s into the stand
    standing = _standing(t, pos)
    forced = brush != np.concatenate(([0], brush[:-1]))
    (stand,) = gun_stands(t, pos, brush, standing, forced, tol_mm=5.0)
    assert stand.sample == 303 and stand.wait_s == pytest.approx(0.2, abs=0.01)


def test_the_planned_path_stops_and_waits_where_the_gun_stood():
    # a stroke at 400 mm/s that brakes, stands 0.5 s spraying and goes on
    t, pos = _path([(0.3, 400.0), (0.5, 400.0), (0.2, 0.0), (0.5, 0.0), (0.2, 400.0), (0.5, 400.0)])
    quat = np.tile([0.0, 1.0, 0.0, 0.0], (t.size, 1))
    brush = np.full(t.size, 2, dtype=np.int64)
    brush[-1] = 0
    settings = PlanSettings(
        reduction=ReductionConfig(5.0, 1.0, 2000.0),
        prefilter_window=1,
        point_to_point=False,
        paint_speed_mm_s=None,
        travel_speed_mm_s=800.0,
        speed_quantum_mm_s=10.0,
        max_speeds=4,
        speed_tol_pct=5.0,
        max_zone="z200",
    )
    plan = plan_path(t, pos, quat, brush, settings)
    (at,) = np.flatnonzero(plan.wait_s)
    assert plan.wait_s[at] == pytest.approx(0.5, abs=0.02)
    assert plan.zone[at] == "fine"
    assert abs(pos[plan.kept[at], 0] - 300.0) <= 5.0
    assert plan.speed_mm_s.tolist() == [400.0, 400.0]


def test_a_wait_follows_a_stop_point_only():
    target = Target((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0, 0, 0, 0))
    with pytest.raises(RapidGenerateError, match="wait after a fly-by point"):
        _generate(
            [Move("MoveL", target, 100.0, "fine"), Move("PaintL", target, 100, "z5", 1, None, 1.0)]
        )
    text = _generate(
        [Move("MoveL", target, 100.0, "fine"), Move("PaintL", target, 100.0, "fine", 1, None, 1.5)]
    )
    assert "PaintL p2, vPaint100, fine, tGun \\WObj:=wobjPart;\n    WaitTime 1.5;\n" in text


def test_the_io_styles_gun_stays_open_through_the_wait():
    target = Target((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0, 0, 0, 0))
    moves = [
        Move("MoveL", target, 800.0, "fine"),
        Move("PaintL", target, 100.0, "fine", 1, None, 1.5),
        Move("PaintL", target, 800.0, "fine", 0),
    ]
    for trigger in (None, Trigger(10.0)):  # a trigger would close the gun before the wait
        text = _generate(moves, style="io", trigger=trigger)
        assert "MoveL p2, vPaint100, fine, tGun \\WObj:=wobjPart;\n    WaitTime 1.5;\n" in text
        assert "WaitTime 1.5;\n    SetDO doGunOn, 0;\n    MoveL p3, vTravel, fine" in text
        assert "trGunOff, fine" not in text


def _generate(moves: list[Move], **style: object) -> str:
    spec = ProgramSpec(
        module_name="Paint",
        header=(),
        tool=ToolSpec("tGun", (0.0, 0.0, 200.0), (1.0, 0.0, 0.0, 0.0), 5.0, (0.0, 0.0, 100.0)),
        wobj=WobjSpec("wobjPart", (1000.0, 0.0, 500.0), (1.0, 0.0, 0.0, 0.0)),
        moves=tuple(moves),
        **style,  # type: ignore[arg-type]
    )
    return generate_program(spec)[0].text
