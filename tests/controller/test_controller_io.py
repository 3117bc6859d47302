import time

import pytest

from twin.controller.clocks import LockstepClock, RealtimeClock
from twin.controller.event_log import CODE_EGM_NO_DATA, EventLog, MsgType
from twin.controller.signals import EDGE_BOTH, EDGE_RISING, SignalTable
from twin.exceptions import InvalidInputError


def test_rising_edge_subscription_fires_once_per_edge():
    table = SignalTable()
    seen = []
    table.subscribe("gripbutton", EDGE_RISING, lambda name, value: seen.append((name, value)))
    table.set("GripButton", 1)
    table.set("GripButton", 1)  # no change, no edge
    table.set("GripButton", 0)
    table.set("GripButton", 1)
    assert seen == [("GripButton", 1.0), ("GripButton", 1.0)]


def test_both_edges_and_unsubscribe():
    table = SignalTable()
    seen = []
    sub = table.subscribe("TriggerButton", EDGE_BOTH, lambda _n, v: seen.append(v))
    table.set("TriggerButton", 1)
    table.set("TriggerButton", 0)
    table.unsubscribe(sub)
    table.set("TriggerButton", 1)
    assert seen == [1.0, 0.0]
    assert table.get("triggerbutton") == 1.0


def test_bad_signal_values_name_the_signal():
    table = SignalTable()
    with pytest.raises(InvalidInputError, match="DpadButton"):
        table.set("DpadButton", 2)
    with pytest.raises(InvalidInputError, match="NoSuch"):
        table.get("NoSuch")
    with pytest.raises(InvalidInputError, match="edge"):
        table.subscribe("MenuButton", 5, lambda _n, _v: None)


def test_event_log_keeps_code_type_title_and_is_bounded():
    log = EventLog(capacity=3)
    for i in range(5):
        log.add(CODE_EGM_NO_DATA, f"silence {i}", t_s=float(i))
    events = log.entries()
    assert [e.seqnum for e in events] == [3, 4, 5]
    assert events[-1].title == "No data from the UdpUc device"
    assert events[-1].msgtype is MsgType.ERROR
    assert log.to_dicts()[0]["code"] == 41822


def test_lockstep_clock_is_exact():
    clock = LockstepClock()
    for _ in range(250):
        clock.wait_next_tick()
    assert clock.now_s() == pytest.approx(1.0)
    assert clock.stats().missed_ticks == 0


def test_realtime_clock_keeps_4ms_ticks():
    clock = RealtimeClock()
    t0 = time.perf_counter()
    for _ in range(51):
        clock.wait_next_tick()
    elapsed = time.perf_counter() - t0
    stats = clock.stats()
    # On schedule, give or take what the clock itself reports: ticks a stall made it drop,
    # and how late a tick started (this VM stalls a process for up to ~100 ms at times).
    on_schedule_s = 0.2 + 0.004 * stats.missed_ticks
    assert on_schedule_s - 0.002 <= elapsed <= on_schedule_s + stats.start_late_max_ms / 1e3 + 0.03
    assert stats.period_p50_ms == pytest.approx(4.0, abs=0.3)
    assert stats.ticks == 51
