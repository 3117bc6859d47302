"""EGM codec cost per cycle, and the EGM round trip between two processes over loopback.

``codec_us_per_cycle``: what one EGM cycle costs in the codec: encoding a full ``EgmRobot``
(6 measured + 6 planned joints that differ, two poses, clock, states) plus decoding a joint
``EgmSensor`` reply, with validation on both. Best (minimum) of ``--repeats`` runs of
``--cycles`` each, as ``timeit`` recommends: other load on the machine only ever adds time.

``loopback_rtt_us``: median time from ``RobotEndpoint.send`` of a feedback in this process to
``wait_command`` returning the reply of a ``SensorEndpoint`` echo in a second process (which
answers each feedback with a joint command), over loopback UDP.

``cpu_us`` / ``wall_us``: each codec function on its own, in thread CPU time and in wall time
[us per call], best of ``--repeats`` runs of ``--cycles`` calls: ``encode_robot_feedback`` and
``decode_robot_feedback`` of that ``EgmRobot``, ``encode_sensor_command`` and
``decode_sensor_command`` of the joint reply, and ``*_pose`` of a pose reply (position +
quaternion, what pose guidance sends). ``codec_cpu_us_per_cycle`` is ``codec_us_per_cycle`` in
CPU time. CPU time is the figure to compare on a shared machine: other load inflates wall time.

``in_loop_cpu_us`` (only with ``--in-loop-s S``): the controller side's two calls where the
virtual controller makes them, in an ``S`` s lockstep pose-guidance session of
``benchmarks/controller.py`` (sensor in a second process): thread CPU time per call [us],
including about 0.4 us of the timer itself. Caches are colder there than in the loops above.

Baseline: the 4 ms EGM cycle. ``headroom_vs_4ms`` = 4000 us / ``codec_us_per_cycle`` (how many
times the codec work fits in one cycle). Target: ``codec_us_per_cycle`` <= 20 (exit 1 if not).

Usage: ``python benchmarks/egm_codec.py [--json] [--cycles N] [--repeats R] [--round-trips M]
[--in-loop-s S]``. ``--json`` prints one object with ``codec_us_per_cycle``, ``loopback_rtt_us``,
``headroom_vs_4ms``, ``codec_cpu_us_per_cycle``, ``cpu_us``, ``wall_us`` (and
``in_loop_cpu_us``).
"""

import argparse
import collections
import functools
import importlib.util
import json
import multiprocessing
import statistics
import sys
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import egm_bridge.robot_endpoint
from egm_bridge import (
    CartesianPose,
    MciState,
    RobotEndpoint,
    RobotFeedback,
    SensorCommand,
    SensorEndpoint,
    decode_robot_feedback,
    decode_sensor_command,
    encode_robot_feedback,
    encode_sensor_command,
)

CYCLE_US = 4000.0
TARGET_CODEC_US = 20.0
_WARM_UP = 200
_ECHO_IDLE_S = 2.0


def _feedback(seqno: int) -> RobotFeedback:
    angle = 0.001 * seqno
    return RobotFeedback(
        seqno=seqno,
        tm_ms=4 * seqno,
        joints_deg=(angle, 10.0, -20.0, 30.0, -40.0, 50.0),
        planned_joints_deg=(angle + 0.1, 10.1, -19.9, 30.1, -39.9, 50.1),
        pose=CartesianPose(
            (812.5, -3.25, 955.0), (0.7071067811865476, 0.0, 0.7071067811865476, 0.0)
        ),
        planned_pose=CartesianPose((812.75, -3.0, 955.5), (0.5, 0.5, 0.5, 0.5)),
        unix_time_us=1_765_500_000_000_000 + 4000 * seqno,
        motors_on=True,
        mci_state=MciState.RUNNING,
        rapid_running=True,
        convergence_met=False,
        utilization_pct=21.5,
    )


_JOINT_REPLY = SensorCommand.for_joints((1, 2, 3, 4, 5, 6), seqno=1, tm_ms=4)
_POSE_REPLY = SensorCommand.for_pose(
    CartesianPose((812.5, 96.75, 1011.0), (0.7071067811865476, 0.0, 0.7071067811865476, 0.0)),
    seqno=17,
    tm_ms=68,
)


def _best_us(
    work: Callable[[], Any], cycles: int, repeats: int, clock: Callable[[], float]
) -> float:
    """Best over ``repeats`` of the mean time of one ``work()`` call by ``clock`` [us]."""
    runs = []
    for _ in range(repeats):
        start = clock()
        for _ in range(cycles):
            work()
        runs.append((clock() - start) / cycles * 1e6)
    return min(runs)


def codec_us_per_cycle(cycles: int, repeats: int, clock: Callable[[], float]) -> float:
    """Best over ``repeats`` of the mean encode + decode time of one cycle by ``clock`` [us]."""
    feedback = _feedback(1)
    reply = encode_sensor_command(_JOINT_REPLY)

    def cycle() -> None:
        encode_robot_feedback(feedback)
        decode_sensor_command(reply)

    return _best_us(cycle, cycles, repeats, clock)


def per_function_us(cycles: int, repeats: int, clock: Callable[[], float]) -> dict[str, float]:
    """Each codec function on its own, best over ``repeats`` by ``clock`` [us per call]."""
    feedback = _feedback(1)
    datagrams = {
        "robot": encode_robot_feedback(feedback),
        "joints": encode_sensor_command(_JOINT_REPLY),
        "pose": encode_sensor_command(_POSE_REPLY),
    }
    work: dict[str, Callable[[], Any]] = {
        "encode_robot_feedback": lambda: encode_robot_feedback(feedback),
        "decode_sensor_command": lambda: decode_sensor_command(datagrams["joints"]),
        "decode_sensor_command_pose": lambda: decode_sensor_command(datagrams["pose"]),
        "decode_robot_feedback": lambda: decode_robot_feedback(datagrams["robot"]),
        "encode_sensor_command": lambda: encode_sensor_command(_JOINT_REPLY),
        "encode_sensor_command_pose": lambda: encode_sensor_command(_POSE_REPLY),
    }
    return {name: round(_best_us(func, cycles, repeats, clock), 3) for name, func in work.items()}


def _echo(conn: Connection) -> None:
    """The sensor process: answer every feedback with a joint command until idle."""
    with SensorEndpoint(port=0) as sensor:
        conn.send(sensor.address)
        while (feedback := sensor.receive(timeout_s=_ECHO_IDLE_S)) is not None:
            sensor.send(SensorCommand.for_joints(feedback.joints_deg, seqno=feedback.seqno))


def loopback_rtt_us(round_trips: int) -> float:
    """Median feedback-to-reply round trip between two processes over loopback [us]."""
    context = multiprocessing.get_context("spawn")
    parent, child = context.Pipe()
    echo = context.Process(target=_echo, args=(child,), daemon=True)
    echo.start()
    try:
        if not parent.poll(30.0):
            raise RuntimeError("the echo process did not start")
        sensor_address = parent.recv()
        samples = []
        with RobotEndpoint(sensor_address) as robot:
            for k in range(_WARM_UP + round_trips):
                feedback = _feedback(k)
                start = time.perf_counter()
                robot.send(feedback)
                command = robot.wait_command(timeout_s=1.0)
                elapsed = time.perf_counter() - start
                if command is None or command.seqno != k:
                    raise RuntimeError(f"round trip {k}: no reply within 1 s")
                if k >= _WARM_UP:
                    samples.append(elapsed * 1e6)
        return statistics.median(samples)
    finally:
        echo.join(timeout=_ECHO_IDLE_S + 5.0)
        if echo.is_alive():
            echo.terminate()


def in_loop_cpu_us(seconds: float) -> dict[str, float]:
    """The controller's codec calls in a lockstep pose-guidance session [us CPU per call]."""
    spec = importlib.util.spec_from_file_location(
        "controller_benchmark", Path(__file__).with_name("controller.py")
    )
    assert spec is not None and spec.loader is not None
    controller_benchmark = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(controller_benchmark)
    module = egm_bridge.robot_endpoint
    names = ("encode_robot_feedback", "decode_sensor_command")
    originals = {name: getattr(module, name) for name in names}
    cpu_s: collections.Counter[str] = collections.Counter()
    calls: collections.Counter[str] = collections.Counter()

    def timed(name: str, func: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.thread_time()
            try:
                return func(*args, **kwargs)
            finally:
                cpu_s[name] += time.thread_time() - start
                calls[name] += 1

        return wrapper

    for name, func in originals.items():
        setattr(module, name, timed(name, func))
    try:
        controller_benchmark.lockstep_egm(seconds)
    finally:
        for name, func in originals.items():
            setattr(module, name, func)
    return {name: round(cpu_s[name] / max(1, calls[name]) * 1e6, 2) for name in names}


def format_table(cpu_us: dict[str, float], wall_us: dict[str, float]) -> str:
    """The per-function figures as a text table [us per call]."""
    lines = [f"{'function':28s} {'CPU us':>8s} {'wall us':>8s}"]
    lines += [f"{name:28s} {cpu_us[name]:8.2f} {wall_us[name]:8.2f}" for name in cpu_us]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--cycles", type=int, default=2_000, help="codec cycles per repeat")
    parser.add_argument("--repeats", type=int, default=25, help="codec repeats")
    parser.add_argument("--round-trips", type=int, default=2_000, help="loopback round trips")
    parser.add_argument(
        "--in-loop-s", type=float, default=0.0, help="lockstep session to time the calls in [s]"
    )
    args = parser.parse_args()
    codec_us = codec_us_per_cycle(args.cycles, args.repeats, time.perf_counter)
    codec_cpu_us = codec_us_per_cycle(args.cycles, args.repeats, time.thread_time)
    cpu_us = per_function_us(args.cycles, args.repeats, time.thread_time)
    wall_us = per_function_us(args.cycles, args.repeats, time.perf_counter)
    rtt_us = loopback_rtt_us(args.round_trips)
    figures = {
        "codec_us_per_cycle": round(codec_us, 3),
        "loopback_rtt_us": round(rtt_us, 1),
        "headroom_vs_4ms": round(CYCLE_US / codec_us, 1),
        "codec_cpu_us_per_cycle": round(codec_cpu_us, 3),
        "cpu_us": cpu_us,
        "wall_us": wall_us,
    }
    if args.in_loop_s > 0.0:
        figures["in_loop_cpu_us"] = in_loop_cpu_us(args.in_loop_s)
    if args.json:
        print(json.dumps(figures))
    else:
        print(f"codec per cycle   {codec_us:8.2f} us  (target <= {TARGET_CODEC_US:g} us)")
        print(f"  in CPU time     {codec_cpu_us:8.2f} us")
        print(f"loopback RTT      {rtt_us:8.1f} us  ({rtt_us / CYCLE_US:.1%} of the 4 ms cycle)")
        print(f"headroom vs 4 ms  {CYCLE_US / codec_us:8.1f} x  (4000 us / codec per cycle)")
        print(format_table(cpu_us, wall_us))
        for name, value in figures.get("in_loop_cpu_us", {}).items():
            print(f"in the controller loop: {name} {value:.2f} us CPU per call")
    return 0 if codec_us <= TARGET_CODEC_US else 1


if __name__ == "__main__":
    sys.exit(main())
