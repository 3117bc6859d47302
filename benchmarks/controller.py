"""The virtual controller's speed: lockstep EGM, an in-process paint program, real-time ticks.

``lockstep_egm_rt_factor``: simulated seconds per wall second of a ``--egm-s`` (60) s
pose-guidance session (program ``egm-pose``) in lockstep, the sensor in a second process over
loopback UDP answering every feedback with the next point of a circle (target >= 25).

``program_rt_factor``: simulated seconds per wall second of a generated raster paint program of
about 60 s on the flat panel, run in-process in lockstep, paint and score included (>= 200):
the median of 5 runs after a first one, which ``program_rt_factor_first_run`` reports (it also
pays one-time costs: the physics worker's thread, FFT set-up).

``realtime_p99_ms``, ``realtime_max_ms``, ``realtime_missed_ticks``: tick periods over
``--realtime-s`` (60) s of ``egm-joint`` on the wall clock with the sensor process holding the
joints (target p99 within 1 ms of 4 ms, 0 missed). ``realtime_late_ticks`` counts ticks that
started more than a period late and were caught up; ``realtime_start_late_p99_ms`` is how late
after its deadline a tick starts (p99). ``--rt-priority N`` (default 10) asks for SCHED_FIFO
priority N for the tick thread (``ControllerConfig.realtime_priority``; 0 = off); where the OS
refuses it the thread runs with normal scheduling, and ``realtime_scheduler`` says which ran.
``platform_p99_ms``, ``platform_max_ms``, ``platform_late_ticks``: the same clock over
``--platform-s`` (10) s with no controller work, at the same priority: the jitter the machine
itself imposes (on a shared VM the tick thread can be held off for tens of ms whatever its
priority), so the controller's share of the real-time figures can be read off.

Baselines: the targets above; each figure is printed with its ratio to its target. The script
runs with ``OPENBLAS_NUM_THREADS=1`` unless the variable is set (see the import block).
Usage: ``python benchmarks/controller.py [--json] [--egm-s S] [--realtime-s S] [--rt-priority N]``.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

# The runs' matrices are small; OpenBLAS's idle threads would spin on the core the physics
# worker of a program run needs. Set before numpy loads OpenBLAS (an explicit value wins).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

# benchmarks/rapid.py would shadow the rapid package: drop this folder from the import path.
_HERE = Path(__file__).resolve().parent
sys.path = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

TARGET_LOCKSTEP = 25.0
TARGET_PROGRAM = 200.0
TICK_MS = 4.0
# The lockstep sensor polls this long for the next feedback before sleeping, as the lockstep
# controller does for the reply (ControllerConfig.lockstep_spin_s).
SENSOR_SPIN_S = 0.0005


def sensor_process(port: int, mode: str, seconds: float) -> None:
    """Second process: answer every feedback (pose circle or joint hold) for ``seconds``.

    Plain float math, so the sensor's own cost per message stays small (tens of us) next to
    the controller's.
    """
    from egm_bridge import CartesianPose, SensorCommand, SensorEndpoint

    sensor = SensorEndpoint("127.0.0.1", port)
    print("ready", flush=True)
    centre = anchor_q = None
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        feedback = sensor.receive(0.5, SENSOR_SPIN_S if mode == "pose" else 0.0)
        if feedback is None:
            continue
        if mode == "joint":
            anchor_q = anchor_q or feedback.planned_joints_deg
            sensor.send(SensorCommand.for_joints(anchor_q))
            continue
        if centre is None:
            centre = feedback.planned_pose.pos_mm
            quat = feedback.planned_pose.quat
        phase = 2.0 * math.pi * feedback.tm_ms / 1000.0 / 8.0  # one circle per 8 s
        pos = (
            centre[0],
            centre[1] + 100.0 * math.sin(phase),
            centre[2] + 100.0 * (1.0 - math.cos(phase)),
        )
        sensor.send(SensorCommand.for_pose(CartesianPose(pos, quat)))
    sensor.close()


def _start_sensor(port: int, mode: str, seconds: float) -> subprocess.Popen:
    cmd = [sys.executable, __file__, "--sensor-process", str(port), mode, str(seconds)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    proc.stdout.readline()  # "ready"
    return proc


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def lockstep_egm(seconds: float) -> float:
    from twin.controller import ControllerConfig, VirtualController

    port = _free_port()
    proc = _start_sensor(port, "pose", seconds * 10 + 30)
    controller = VirtualController(
        ControllerConfig(lockstep=True), program="egm-pose", sensor_address=("127.0.0.1", port)
    )
    try:
        controller.start()
        start = time.perf_counter()
        controller.run(seconds, until_program_end=False)
        wall = time.perf_counter() - start
        if controller.runner is not None and controller.runner.error is not None:
            raise SystemExit(f"lockstep EGM session failed: {controller.runner.error}")
    finally:
        controller.shutdown()
        proc.kill()
        proc.wait()
    return seconds / wall


def raster_program(path: Path) -> None:
    from rapid.program import Move, ProgramSpec, Target, ToolSpec, WobjSpec, generate_program
    from twin.pose import Pose
    from twin.robot import DEFAULT_GUN, confdata, nearest_ik

    wobj = Pose((1200.0, 500.0, 300.0), (0.5, 0.5, -0.5, -0.5))
    down = (0.0, 1.0, 0.0, 0.0)
    seed = np.deg2rad([0.0, 0.0, 0.0, 0.0, 30.0, 0.0])

    def target(x: float, y: float) -> Target:
        solution = nearest_ik(wobj.compose(Pose((x, y, 250.0), down)), seed, tool=DEFAULT_GUN)
        assert solution is not None
        return Target((x, y, 250.0), down, confdata(np.array(solution.q_rad)))

    rows = np.arange(50.0, 651.0, 25.0)  # 25 strokes of 900 mm at 400 mm/s: about 60 s
    moves = [Move("MoveJ", target(50, rows[0]), 500, "fine")]
    for i, y in enumerate(rows):
        xs = np.linspace(50, 950, 10) if i % 2 == 0 else np.linspace(950, 50, 10)
        for k, x in enumerate(xs[1:]):
            zone = "fine" if k == len(xs) - 2 else "z5"
            moves.append(Move("PaintL", target(x, y), 400, zone, 2))
        if i + 1 < len(rows):
            moves.append(Move("PaintL", target(xs[-1], rows[i + 1]), 500, "fine", 0))
    tool = ToolSpec("tGun", DEFAULT_GUN.tframe.pos_mm, DEFAULT_GUN.tframe.quat, 5.0, (0, 0, 100))
    spec = ProgramSpec(
        "BenchPaint",
        ("benchmark raster",),
        tool,
        WobjSpec("wobjPanel", wobj.pos_mm, wobj.quat),
        tuple(moves),
    )
    (module,) = generate_program(spec)
    path.write_text(module.text)


def program_run(tmp: Path, repeats: int = 5) -> tuple[float, float, float]:
    """(median, first) simulated s per wall s of the raster program, and its cycle time [s].

    Paint and score included. The paint modules are imported before the clock starts (module
    import is not a run); the first run also pays one-time costs (thread start, FFT set-up),
    so it is reported apart and the figure is the median of ``repeats`` runs after it.
    """
    import statistics

    import twin.paint.deposition  # noqa: F401
    from twin.controller import run_program_score

    path = tmp / "BenchPaint.mod"
    raster_program(path)
    factors = []
    cycle_s = 0.0
    for _ in range(repeats + 1):
        start = time.perf_counter()
        run = run_program_score(path, part="flat_panel")
        wall = time.perf_counter() - start
        if not run.completed:
            raise SystemExit(f"benchmark program did not complete: {run.error}")
        cycle_s = run.cycle_time_s
        factors.append(cycle_s / wall)
    return statistics.median(factors[1:]), factors[0], cycle_s


def realtime(seconds: float, priority: int) -> dict[str, float | str]:
    from twin.controller import ControllerConfig, VirtualController

    port = _free_port()
    proc = _start_sensor(port, "joint", seconds + 30)
    controller = VirtualController(
        ControllerConfig(lockstep=False, realtime_priority=priority),
        program="egm-joint",
        sensor_address=("127.0.0.1", port),
    )
    try:
        controller.start()
        controller.serve(seconds).join(timeout=seconds + 30)
        stats = controller.tick_stats()
    finally:
        controller.shutdown()
        proc.kill()
        proc.wait()
    return {
        "realtime_p50_ms": stats.period_p50_ms,
        "realtime_p99_ms": stats.period_p99_ms,
        "realtime_max_ms": stats.period_max_ms,
        "realtime_missed_ticks": stats.missed_ticks,
        "realtime_late_ticks": stats.late_ticks,
        "realtime_start_late_p99_ms": stats.start_late_p99_ms,
        "realtime_scheduler": stats.scheduler,
    }


def platform_jitter(seconds: float, priority: int) -> dict[str, float | str]:
    """The same real-time clock ticking with no controller work (what the machine allows).

    Runs in its own thread with the priority the controller's tick thread asks for, so the
    controller's figures can be told apart from the scheduling noise of a shared machine.
    """
    import os
    import threading

    from twin.controller import RealtimeClock

    clock = RealtimeClock()
    ticks = round(seconds / clock.tick_s)

    def loop() -> None:
        if priority > 0 and hasattr(os, "sched_setscheduler"):
            try:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
                clock.scheduler = f"SCHED_FIFO {priority}"
            except OSError:
                pass
        for _ in range(ticks):
            clock.wait_next_tick()

    thread = threading.Thread(target=loop, name="platform-jitter", daemon=True)
    thread.start()
    thread.join(timeout=seconds + 30)
    stats = clock.stats()
    return {
        "platform_p99_ms": stats.period_p99_ms,
        "platform_max_ms": stats.period_max_ms,
        "platform_late_ticks": stats.late_ticks,
        "platform_scheduler": stats.scheduler,
    }


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--sensor-process":
        sensor_process(int(sys.argv[2]), sys.argv[3], float(sys.argv[4]))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--egm-s", type=float, default=60.0, help="lockstep session length [s]")
    parser.add_argument("--realtime-s", type=float, default=60.0, help="real-time run [s]")
    parser.add_argument(
        "--platform-s", type=float, default=10.0, help="bare clock run, no controller [s]"
    )
    parser.add_argument(
        "--rt-priority",
        type=int,
        default=10,
        help="SCHED_FIFO priority of the tick thread (0: off; refused = normal scheduling)",
    )
    args = parser.parse_args()
    import tempfile

    lockstep = lockstep_egm(args.egm_s)
    with tempfile.TemporaryDirectory() as tmp:
        program, program_first, program_s = program_run(Path(tmp))
    rt = realtime(args.realtime_s, args.rt_priority)
    platform = platform_jitter(args.platform_s, args.rt_priority)
    result = {
        "lockstep_egm_rt_factor": round(lockstep, 2),
        "program_rt_factor": round(program, 1),
        "program_rt_factor_first_run": round(program_first, 1),
        "realtime_p99_ms": round(rt["realtime_p99_ms"], 3),
        "realtime_max_ms": round(rt["realtime_max_ms"], 3),
        "realtime_missed_ticks": int(rt["realtime_missed_ticks"]),
        "realtime_late_ticks": int(rt["realtime_late_ticks"]),
        "realtime_p50_ms": round(rt["realtime_p50_ms"], 3),
        "realtime_start_late_p99_ms": round(rt["realtime_start_late_p99_ms"], 3),
        "realtime_scheduler": rt["realtime_scheduler"],
        "program_s": round(program_s, 1),
        "platform_p99_ms": round(platform["platform_p99_ms"], 3),  # type: ignore[arg-type]
        "platform_max_ms": round(platform["platform_max_ms"], 3),  # type: ignore[arg-type]
        "platform_late_ticks": platform["platform_late_ticks"],
    }
    if args.json:
        print(json.dumps(result))
    else:
        lock_ratio = lockstep / TARGET_LOCKSTEP
        prog_ratio = program / TARGET_PROGRAM
        print(
            f"lockstep EGM:  {lockstep:8.1f} x real time ({lock_ratio:.2f} x {TARGET_LOCKSTEP:g})"
        )
        print(f"paint program: {program:8.1f} x real time ({prog_ratio:.2f} x {TARGET_PROGRAM:g})")
        print(
            f"real time:     p50 {rt['realtime_p50_ms']:.3f} ms, p99 {rt['realtime_p99_ms']:.3f}"
            f" ms (target <= {TICK_MS + 1:g}), max {rt['realtime_max_ms']:.3f} ms, "
            f"missed {rt['realtime_missed_ticks']}, late {rt['realtime_late_ticks']} "
            f"({rt['realtime_scheduler']})"
        )
        print(
            f"bare clock:    p99 {platform['platform_p99_ms']:.3f} ms, max "
            f"{platform['platform_max_ms']:.3f} ms, late {platform['platform_late_ticks']} "
            f"(no controller work: the machine's own scheduling noise)"
        )
    ok = lockstep >= TARGET_LOCKSTEP and program >= TARGET_PROGRAM
    ok = ok and rt["realtime_p99_ms"] <= TICK_MS + 1 and rt["realtime_missed_ticks"] == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
