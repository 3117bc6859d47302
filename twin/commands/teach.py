"""``twin teach``: record a painting path by demonstration (docs/architecture.md §1).

- ``twin teach offline --tracker sim:SCRIPT|replay:TRACE.csv|openvr --mode continuous|p2p
  [--checker kinematic|box|ellipsoid|all|none] [--part PART] [--wobj X,Y,Z,Q1,Q2,Q3,Q4]
  [--calibration CAL.json] -o REC.csv [--json]``: the SRP-style offline recorder. Exit 0 when a
  recording was written, 1 when the recording was stopped by the reach or tracking guard (what
  was recorded is still written) or nothing was recorded, 2 on bad input.
- ``twin teach online --controller twin://|http://HOST:PORT [--egm-port 6510] --tracker ...
  [--no-load-program] [--egm-log LOG.csv] -o REC.csv [--json]``: online teaching with the
  Online Teaching program; ``twin://`` starts a virtual one in this process (lockstep for
  sim/replay trackers); over ``http://`` the modules are uploaded and loaded over RWS first
  (``loadmod``). ``--egm-log`` also writes the EGM log of the session (EGM log CSV v1, the input
  of ``twin controller identify``).
  The recording holds the robot's feedback with joints. Exit codes as for ``offline`` (1 also
  when the controller stopped EGM or fell silent, and, with a warning, when control was never
  taken: the recording is written but holds no taught motion).
- ``twin teach calibrate --origin X,Y,Z --x-point X,Y,Z --y-point X,Y,Z -o CAL.json``: the
  3-point work object as a calibration file.
"""

import argparse
import contextlib
import functools
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from twin.commands.output import (
    EXIT_CHECK_FAILED,
    EXIT_OK,
    add_json_flag,
    format_table,
    output_file,
    print_json,
    refuse_overwriting_inputs,
)
from twin.commands.part_option import add_part_argument, resolve_part
from twin.commands.pose_option import (
    POINT_METAVAR,
    POSE_EPILOG,
    add_pose_argument,
    parse_point,
    parse_pose,
)
from twin.commands.rws_credentials import add_credential_options, read_credentials
from twin.exceptions import InvalidInputError

if TYPE_CHECKING:
    from twin.controller.rws import VirtualIrc5
    from twin.part import PartDefinition

# The scene's work object in the robot base frame (docs/architecture.md §9).
SCENE_WOBJ = "1200,500,300,0.5,0.5,-0.5,-0.5"
MODE_NAMES = {"continuous": "continuous", "p2p": "point_to_point"}
ONLINE_MODE_NAMES = {"continuous": "online_continuous", "p2p": "online_point_to_point"}
DEFAULT_OPENVR_DURATION_S = 600.0
PREVIEW_POLL_S = 0.1
PREVIEW_MAX_S = 300.0
# Events worth a line on stderr.
NOTABLE_EVENTS = (
    "reach_stop",
    "tracking_stop",
    "point_refused",
    "guard_hold",
    "egm_stop",
    "silence",
)


def _add_session_options(parser: argparse.ArgumentParser, modes: dict[str, str]) -> None:
    """Options shared by ``offline`` and ``online``."""
    parser.add_argument(
        "--tracker",
        required=True,
        help="sim:SCRIPT (a stroke script path or a bundled example name), "
        "replay:TRACE.csv, or openvr",
    )
    parser.add_argument("--mode", default="continuous", choices=sorted(modes))
    parser.add_argument(
        "--checker",
        default="kinematic",
        choices=("kinematic", "box", "ellipsoid", "all", "none"),
        help="reachability checker (default kinematic)",
    )
    add_part_argument(parser, None, "the part taught on (its work object; its booth for twin://)")
    add_pose_argument(
        parser,
        "--wobj",
        "work object in the robot base frame (default: --part's, else the flat-panel scene's)",
    )
    parser.add_argument("--calibration", help="calibration JSON (tracker -> work object)")
    parser.add_argument("--robot", default="irb52_7_145", help="robot variant")
    parser.add_argument("--brush", type=int, default=1, help="brush selected at the start")
    parser.add_argument("--seed", type=int, help="noise seed of a sim tracker (default: script)")
    parser.add_argument(
        "--duration-s",
        type=float,
        help="longest session [s] (default: the whole sim/replay input; 600 s for openvr)",
    )
    parser.add_argument("--trace-out", help="also write what the tracker saw (trace CSV v1)")
    parser.add_argument("-o", "--output", required=True, help="recording CSV v1 to write")
    add_json_flag(parser)


def register(subparsers: Any) -> None:
    """Add ``twin teach`` and its subcommands."""
    parser = subparsers.add_parser("teach", help="record a painting path by demonstration")
    sub = parser.add_subparsers(dest="teach_command", required=True, metavar="SUBCOMMAND")

    offline = sub.add_parser(
        "offline", help="SRP-style offline recording from a tracker", epilog=POSE_EPILOG
    )
    _add_session_options(offline, MODE_NAMES)
    offline.set_defaults(handler=run_offline)

    online = sub.add_parser(
        "online", help="online teaching: the robot mirrors the device", epilog=POSE_EPILOG
    )
    _add_session_options(online, ONLINE_MODE_NAMES)
    online.add_argument(
        "--controller",
        required=True,
        help="twin:// (start a virtual controller here) or http://HOST:PORT (RWS of a "
        "controller running the Online Teaching program)",
    )
    online.add_argument("--egm-port", type=int, default=6510, help="EGM sensor port (http://)")
    online.add_argument(
        "--egm-host",
        default="127.0.0.1",
        help="local address the EGM sensor binds (a real IRC5 needs the PC's LAN address)",
    )
    online.add_argument(
        "--load-program",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="http://: upload the Online Teaching modules and load them over RWS before "
        "starting (default; --no-load-program when they are loaded already)",
    )
    add_credential_options(online)
    online.add_argument("--lock-orientation", action="store_true", help="keep the TCP attitude")
    online.add_argument(
        "--preview", action="store_true", help="afterwards, play the recording on the robot"
    )
    online.add_argument(
        "--lock-plane", action="store_true", help="keep the distance to the work-object plane"
    )
    online.add_argument(
        "--egm-log",
        metavar="LOG.csv",
        help="also write the EGM log (commands and feedback joints) for twin controller identify",
    )
    online.set_defaults(handler=run_online)

    calibrate = sub.add_parser("calibrate", help="3-point work object -> calibration file")
    for option, what in (
        ("--origin", "the work object's origin"),
        ("--x-point", "a point on its +x axis"),
        ("--y-point", "a point toward its +y"),
    ):
        calibrate.add_argument(
            option, required=True, metavar=POINT_METAVAR, help=f"{what} in the tracker frame [mm]"
        )
    calibrate.add_argument("-o", "--output", required=True, help="calibration JSON to write")
    add_json_flag(calibrate)
    calibrate.set_defaults(handler=run_calibrate)


def _tracker(spec: str, seed: int | None, calibration: Any) -> tuple[Any, str, int | None, bool]:
    """(tracker, source, seed, realtime) for a ``--tracker`` value."""
    from twin.teach import (
        OpenVRTracker,
        ReplayTracker,
        SimulatedOperator,
        example_script_path,
        load_stroke_script,
    )

    kind, _, arg = spec.partition(":")
    if kind == "sim" and arg:
        path = Path(arg)
        script = load_stroke_script(path if path.is_file() else example_script_path(arg))
        operator = SimulatedOperator(script, seed, calibration.device_tip)
        return operator, f"sim:{arg}", operator.seed, False
    if kind == "replay" and arg:
        tracker = ReplayTracker(arg)
        return tracker, f"replay:{Path(arg).name}", tracker.meta.seed, False
    if spec == "openvr":
        return OpenVRTracker(), "openvr", None, True
    raise InvalidInputError(f"--tracker {spec!r}: expected sim:SCRIPT, replay:TRACE.csv or openvr")


@dataclass
class _Setup:
    """What ``offline`` and ``online`` build from the shared options."""

    wobj: Any
    part: Any
    variant: Any
    calibration: Any
    checker: Any
    tracker: Any
    traced: Any
    source: str
    seed: int | None
    realtime: bool
    duration_s: float
    meta: Any


def _setup(args: argparse.Namespace) -> _Setup:
    from twin.robot import DEFAULT_GUN, get_variant
    from twin.teach import Calibration, RecordingMeta, TracingTracker, read_calibration
    from twin.teach.checkers import make_checker

    _refuse_overwriting_inputs(args)
    part = resolve_part(args.part, "teach") if args.part else None
    if args.wobj is not None:
        wobj = parse_pose(args.wobj, "--wobj")
    else:
        wobj = parse_pose(SCENE_WOBJ, "--wobj") if part is None else part.wobj
    variant = get_variant(args.robot)
    if args.calibration:
        calibration = read_calibration(args.calibration)
    else:
        calibration = Calibration()
        print(
            "twin teach: warning: no --calibration: the tracker frame is taken as the "
            "work-object frame",
            file=sys.stderr,
        )
    checker = (
        None if args.checker == "none" else make_checker(args.checker, wobj, DEFAULT_GUN, variant)
    )
    tracker, source, seed, realtime = _tracker(args.tracker, args.seed, calibration)
    duration = args.duration_s
    if duration is None:
        duration = DEFAULT_OPENVR_DURATION_S if realtime else tracker.duration_s
    meta = RecordingMeta.taught(wobj, source, seed, robot=args.robot)
    output_file(args.output, "--output")
    if args.trace_out:
        output_file(args.trace_out, "--trace-out")
    return _Setup(
        wobj,
        part,
        variant,
        calibration,
        checker,
        tracker,
        TracingTracker(tracker),
        source,
        seed,
        realtime,
        duration,
        meta,
    )


def _refuse_overwriting_inputs(args: argparse.Namespace) -> None:
    """Refuse ``-o``, ``--trace-out`` or ``--egm-log`` naming an input file of the session.

    Raises:
        InvalidInputError: an output is the replayed trace, the stroke script or the calibration.
    """
    kind, _, arg = args.tracker.partition(":")
    inputs = {
        "--tracker trace" if kind == "replay" else "--tracker script": arg or None,
        "--calibration": args.calibration,
    }
    for option in ("--output", "--trace-out", "--egm-log"):
        attribute = option.lstrip("-").replace("-", "_")
        refuse_overwriting_inputs(getattr(args, attribute, None), option, inputs)


def _report(
    args: argparse.Namespace, setup: _Setup, result: Any, extra: dict[str, Any] | None = None
) -> int:
    """Write the trace and the recording, print the summary (plus ``extra``); the exit code."""
    from twin.teach import OpenVRTracker, TraceMeta, write_recording, write_trace

    if isinstance(setup.tracker, OpenVRTracker):
        setup.tracker.close()
    if args.trace_out:
        trace_meta = TraceMeta(device=setup.source, rate_hz=setup.tracker.rate_hz, seed=setup.seed)
        write_trace(args.trace_out, trace_meta, setup.traced.samples())
    for event in result.events:
        if event.kind in NOTABLE_EVENTS:
            print(f"twin teach: t = {event.t_s:.3f} s: {event.message}", file=sys.stderr)
    summary = {**result.summary(), **(extra or {})}
    summary["output"] = None
    if result.recording is not None:
        summary["output"] = str(write_recording(args.output, result.recording))
    else:
        print("twin teach: nothing was recorded; no file written", file=sys.stderr)
    if args.json:
        print_json(summary)
    else:
        print(format_table(("figure", "value"), [(k, v) for k, v in summary.items()]))
    failed = result.aborted or result.recording is None or summary.get("preview_done") is False
    return EXIT_CHECK_FAILED if failed else EXIT_OK


def run_offline(args: argparse.Namespace) -> int:
    """Handler of ``twin teach offline``."""
    from twin.teach import OfflineRecorder, RecorderConfig

    setup = _setup(args)
    config = RecorderConfig(
        mode=MODE_NAMES[args.mode], brush=args.brush, rate_hz=setup.tracker.rate_hz
    )
    recorder = OfflineRecorder(setup.meta, setup.calibration, setup.checker, config)
    try:
        result = recorder.run(setup.traced, setup.duration_s, realtime=setup.realtime)
    except KeyboardInterrupt:
        print("twin teach: interrupted; keeping what was recorded", file=sys.stderr)
        result = recorder.finish()
    return _report(args, setup, result)


def run_online(args: argparse.Namespace) -> int:
    """Handler of ``twin teach online``."""
    from egm_bridge import RwsClient, SensorEndpoint
    from twin.teach import (
        EgmFrames,
        EgmLogger,
        OnlineConfig,
        OnlineSession,
        RwsProgramLink,
        play_recording,
        write_egm_log,
    )

    setup = _setup(args)
    frames = EgmFrames.teaching(setup.wobj)
    egm_log = None
    if args.egm_log:
        output_file(args.egm_log, "--egm-log")
        egm_log = EgmLogger(frames.frame, frames.tool, setup.variant)
    config = OnlineConfig(
        mode=ONLINE_MODE_NAMES[args.mode],
        brush=args.brush,
        lock_orientation=args.lock_orientation,
        lock_plane_distance=args.lock_plane,
    )
    virtual = args.controller.rstrip("/") == "twin:"
    if not virtual and not args.controller.startswith("http://"):
        raise InvalidInputError(
            f"--controller {args.controller!r}: expected twin:// or http://HOST:PORT"
        )
    credentials = () if virtual else read_credentials(args)  # twin:// is on loopback
    port = 0 if virtual else args.egm_port
    with SensorEndpoint(args.egm_host, port) as sensor, contextlib.ExitStack() as stack:
        if virtual:
            irc5 = _virtual_irc5(stack, sensor.address, setup.realtime, setup.part)
            url = irc5.base_url
        else:
            url = args.controller
        rws = stack.enter_context(RwsClient(url, *credentials))
        program = RwsProgramLink(rws)
        if not virtual and args.load_program:
            from twin.controller.programs import program_files

            program.load_program(program_files("online-teaching"))  # stops, loads, resets PP
        program.set_work_object(setup.wobj)
        session = OnlineSession(
            setup.traced,
            setup.meta,
            frames,
            setup.calibration,
            setup.checker,
            config,
            program=program,
            egm_log=egm_log,
        )
        if not virtual:
            session.begin()  # the program's first cycle sees the teaching mode
            rws.start()
        lockstep = virtual and not setup.realtime
        try:
            if lockstep:
                result = _lockstep(irc5.controller, session, sensor, setup.duration_s)
            else:
                result = session.run(sensor, setup.duration_s)
        except KeyboardInterrupt:
            print("twin teach: interrupted; keeping what was recorded", file=sys.stderr)
            result = session.finish(sensor)
        extra: dict[str, Any] = {}
        if args.preview and result.recording is not None:
            extra["preview_points"] = play_recording(program, result.recording)
            advance = (
                functools.partial(_advance, irc5.controller, PREVIEW_POLL_S)
                if lockstep
                else _sleep_poll
            )
            extra["preview_done"] = _wait_for_idle(rws, advance)
    if egm_log is not None:
        log = egm_log.log(f"twin teach online --controller {args.controller}")
        extra["egm_log"] = str(write_egm_log(args.egm_log, log))
        extra["egm_log_rows"] = len(log)
    code = _report(args, setup, result, extra)
    if result.control_taken:
        return code
    kept = ""
    if result.recording is not None:
        kept = f"; {args.output} is kept but holds no taught motion"
    print(
        "twin teach: warning: control was never taken (grip never pressed, or the controller "
        f"never started EGM guidance): the robot did not follow the device{kept}",
        file=sys.stderr,
    )
    return EXIT_CHECK_FAILED


def _sleep_poll() -> None:
    time.sleep(PREVIEW_POLL_S)


def _wait_for_idle(rws: Any, advance: Callable[[], None]) -> bool:
    """Advance until the program is back in ``nTeachMode`` 0 (bounded by PREVIEW_MAX_S)."""
    for _ in range(int(PREVIEW_MAX_S / PREVIEW_POLL_S)):
        if rws.get_variable("nTeachMode", module="EGM") == "0":
            return True
        advance()
    return False


def _virtual_irc5(
    stack: contextlib.ExitStack,
    sensor_address: tuple[str, int],
    realtime: bool,
    part: "PartDefinition | None",
) -> "VirtualIrc5":
    """Start a virtual IRC5 with the Online Teaching program (closed with ``stack``).

    The teaching pipeline (twin.teach) never imports the simulator; this command does, to play
    the controller at ``twin://``, in the booth of ``part`` (None: the flat panel's). Lockstep
    unless ``realtime`` (a live tracker): then its real-time loop runs.
    """
    from twin.controller import ControllerConfig
    from twin.controller.rws import VirtualIrc5

    config = ControllerConfig(lockstep=not realtime)
    if part is not None:
        config = ControllerConfig(lockstep=not realtime, scene=part.scene, part=part.geometry)
    irc5 = VirtualIrc5(
        config,
        program="online-teaching",
        sensor_address=sensor_address,
    )
    stack.enter_context(irc5)
    if realtime:
        irc5.controller.serve()
    return irc5


def _lockstep(controller: Any, session: Any, sensor: Any, duration_s: float) -> Any:
    """Run ``session`` against ``controller`` in simulated time, one tick per cycle."""
    from twin.controller import EGM_TICK_S

    for tick in range(int(duration_s / EGM_TICK_S) + 1):
        command = session.step(tick * EGM_TICK_S, sensor.receive(0.0))
        if command is not None:
            sensor.send(command)
        if session.finished:
            break
        controller.tick()
    return session.finish(sensor)


def _advance(controller: Any, duration_s: float) -> None:
    """Run ``controller`` on its own for ``duration_s`` of simulated time."""
    from twin.controller import EGM_TICK_S

    for _ in range(round(duration_s / EGM_TICK_S)):
        controller.tick()


def run_calibrate(args: argparse.Namespace) -> int:
    """Handler of ``twin teach calibrate``."""
    from twin.teach import Calibration, work_object_from_points, write_calibration

    wobj = work_object_from_points(
        parse_point(args.origin, "--origin"),
        parse_point(args.x_point, "--x-point"),
        parse_point(args.y_point, "--y-point"),
    )
    path = write_calibration(output_file(args.output, "--output"), Calibration(tracker_wobj=wobj))
    summary = {"output": str(path), "tracker_wobj": wobj.to_dict()}
    if args.json:
        print_json(summary)
    else:
        print(f"work object in the tracker frame: {wobj.to_dict()} -> {path}")
    return EXIT_OK
