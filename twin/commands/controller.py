"""``twin controller``: run the virtual IRC5 (EGM, RAPID, paint) until its program ends.

``twin controller --sensor 127.0.0.1:6510 --program online-teaching|egm-joint|egm-pose|FILE.mod
[--lockstep|--realtime] [--part flat_panel] [--set-signal NAME=V ...] [--rws HOST:PORT
[--rws-user NAME] [--rws-password-file FILE]] [--out-dir out/controller]`` streams EGM to the
sensor (when given), serves RWS (when asked, also on ``[IPV6]:PORT``; its file service under
``--out-dir``), runs the program until it ends, ``--duration-s`` of controller
time pass, Ctrl-C or SIGTERM, then writes ``score.json`` (with ``--part``) and ``events.json``
into ``--out-dir`` and prints a summary. Nothing is written outside ``--out-dir`` (unless
``--rws-files`` says so). RWS binds beyond loopback only with a password other than RobotWare's
default (``--rws-password-file`` or ``$TWIN_RWS_PASSWORD``; docs/architecture.md §7).

In lockstep with a sensor the sensor, a process of its own, drives the controller's clock
(docs/architecture.md §6): with ``--rws`` the program waits, stopped at its program pointer and
the clock at 0, for the PC to start it over RWS; the first feedback waits for the sensor's first
reply however late it comes. ``--config DIR`` reads the robot's EIO.cfg, SIO.cfg and MOC.cfg
(default ``rapid/config``; docs/architecture.md §12); ``--profile PROFILE.toml`` applies a
motion profile after it. ``--tcp-trace TRACE.csv`` also writes the executed TCP path
(Recording CSV v1).

``twin controller identify LOG.csv [-o PROFILE.toml] [--json]`` fits the twin's motion law to an
EGM log (``twin teach online --egm-log``, ``twin egm listen --log``) and prints the figures
(``dead_time_ms``, ``lp_filter_hz``, ``kp``, ``rms_residual_deg``, per joint group too);
``-o`` writes them as a profile for ``--profile``.
"""

import argparse
import contextlib
import functools
import json
import math
import signal
import sys
import time
from dataclasses import replace
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from twin.commands.output import (
    EXIT_CHECK_FAILED,
    EXIT_OK,
    add_json_flag,
    format_table,
    output_file,
    output_folder,
    print_json,
    refuse_overwriting_inputs,
)
from twin.commands.part_option import add_part_argument, resolve_part
from twin.commands.rws_credentials import HOW_TO_SET, add_credential_options, read_credentials

if TYPE_CHECKING:
    from twin.controller import ControllerConfig, VirtualController
    from twin.controller.rws import DigestCredentials
    from twin.part import PartDefinition

DEFAULT_OUT_DIR = Path("out") / "controller"
RWS_FILES = "rws_files"
"""The RWS file-service root under ``--out-dir`` unless ``--rws-files`` names another."""
SENSOR_LOST_S = 2.0
"""Lockstep: wall time without the sensor's reply after which it counts as gone [s]."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``twin controller``."""
    parser = subparsers.add_parser(
        "controller",
        help="run the virtual IRC5 controller",
        description=(
            "Run the virtual IRC5: its RAPID program (the Online Teaching modules, an EGM test "
            "program or a .mod file), EGM towards --sensor, RWS on --rws, paint on --part; "
            "events.json (and score.json with a part) go to --out-dir."
        ),
    )
    parser.add_argument(
        "--sensor", metavar="HOST:PORT", help="EGM sensor address (no EGM if absent)"
    )
    parser.add_argument(
        "--program",
        help="online-teaching, egm-joint, egm-pose or a RAPID .mod file (required)",
    )
    clock = parser.add_mutually_exclusive_group()
    clock.add_argument(
        "--lockstep",
        dest="lockstep",
        action="store_true",
        default=True,
        help="simulated time; each EGM tick waits for the sensor (default)",
    )
    clock.add_argument(
        "--realtime", dest="lockstep", action="store_false", help="4 ms ticks on the wall clock"
    )
    add_part_argument(parser, None, "the part to paint and score")
    parser.add_argument(
        "--target-um",
        type=float,
        default=None,
        help="target film thickness [um] (default: the part's coating spec NDFT)",
    )
    parser.add_argument(
        "--set-signal",
        action="append",
        default=[],
        metavar="NAME=V",
        help="set a signal before the program starts (repeatable)",
    )
    parser.add_argument(
        "--duration-s",
        type=float,
        default=math.inf,
        help="stop after this controller time [s] (lockstep: simulated time)",
    )
    parser.add_argument(
        "--out-dir",
        default=str(DEFAULT_OUT_DIR),
        help=f"folder for score.json, events.json and the RWS files (default {DEFAULT_OUT_DIR})",
    )
    parser.add_argument(
        "--rws",
        metavar="HOST:PORT",
        help="serve Robot Web Services here (e.g. 127.0.0.1:8080 or [::1]:8080; an address "
        "beyond loopback needs a password of your own)",
    )
    parser.add_argument(
        "--rws-files",
        metavar="FOLDER",
        help=f"root folder of the RWS file service (default OUT_DIR/{RWS_FILES})",
    )
    add_credential_options(parser)
    parser.add_argument(
        "--config",
        metavar="DIR",
        help="the robot's EIO.cfg, SIO.cfg, MOC.cfg (default rapid/config; an explicit DIR's "
        "UDPUC device is the sensor when --sensor is not given)",
    )
    parser.add_argument(
        "--profile",
        metavar="PROFILE.toml",
        help="motion profile applied after --config, e.g. a robot's identified response "
        "(identify -o)",
    )
    parser.add_argument(
        "--tcp-trace",
        metavar="TRACE.csv",
        help="write the executed TCP path (Recording CSV v1 in the program's work object, "
        "one row per 4 ms tick)",
    )
    add_json_flag(parser)
    parser.set_defaults(handler=functools.partial(_run, parser))
    _register_identify(parser)


def _register_identify(parser: argparse.ArgumentParser) -> None:
    """Add ``twin controller identify``; ``twin controller --program ...`` still runs."""
    actions = parser.add_subparsers(dest="controller_command", metavar="{identify}")
    identify = actions.add_parser(
        "identify",
        help="fit the motion law to an EGM log",
        description=(
            "Fit the twin's EGM motion law (dead time, gain, speed filter; or a first-order "
            "low-pass) per joint group to an EGM log CSV v1 and print the figures; -o writes "
            "them as a motion profile for twin controller --profile."
        ),
    )
    identify.add_argument("log", metavar="LOG.csv", help="EGM log CSV v1")
    identify.add_argument("-o", "--output", metavar="PROFILE.toml", help="profile to write")
    add_json_flag(identify)
    identify.set_defaults(handler=_identify)


def _signal_setting(text: str) -> tuple[str, float]:
    from twin.exceptions import InvalidInputError

    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or math.isnan(number):
        raise InvalidInputError(f"--set-signal {text!r}: expected NAME=VALUE with a number")
    return name, number


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from egm_bridge.udp import parse_address
    from twin.controller import ControllerConfig
    from twin.controller.cfg import DEFAULT_CONFIG_DIR, read_config_dir
    from twin.exceptions import InvalidInputError
    from twin.files import write_text_atomic
    from twin.result_folder import result_folder, writable_manifest
    from twin.robot import DEFAULT_SCENE
    from twin.teach import write_recording

    if args.program is None:
        parser.error("the following arguments are required: --program")
    if not args.duration_s > 0:
        raise InvalidInputError(f"--duration-s {args.duration_s}: must be > 0")
    settings = [_signal_setting(s) for s in args.set_signal]
    robot = read_config_dir(args.config or DEFAULT_CONFIG_DIR)
    part = resolve_part(args.part, "controller") if args.part else None
    scene = DEFAULT_SCENE if part is None else part.scene
    config = robot.apply(ControllerConfig(lockstep=args.lockstep, scene=scene))
    sensor = parse_address(args.sensor) if args.sensor else None
    if sensor is None and args.config and robot.udpuc is not None:
        sensor = robot.udpuc.address
    rws_address = parse_address(args.rws) if args.rws else None
    credentials = _rws_credentials(args, rws_address)
    out_dir = output_folder(args.out_dir, "--out-dir")
    writable_manifest(out_dir)
    trace_path = output_file(args.tcp_trace, "--tcp-trace") if args.tcp_trace else None
    if args.profile:
        from twin.controller.profile_file import read_profile

        config = replace(config, egm=read_profile(args.profile).apply(config.egm))
    if args.lockstep and sensor is not None:
        config = replace(config, lockstep_sensor_lost_s=SENSOR_LOST_S)
    interrupted = False
    with _RunSignals() as signals:
        with contextlib.ExitStack() as stack:
            controller = _controller(
                stack, args, config, part, (sensor, rws_address), credentials, out_dir
            )
            if trace_path is not None:
                controller.start_tcp_trace()
            wall_start = time.perf_counter()
            try:
                for name, value in settings:
                    controller.set_signal(name, value)
                if config.lockstep_sensor_lost_s is not None and rws_address is not None:
                    print(
                        "twin controller: lockstep: RAPID waits for the PC to start it over RWS",
                        file=sys.stderr,
                    )
                else:
                    controller.start()
                if args.lockstep:
                    controller.run(args.duration_s)
                else:
                    thread = controller.serve(args.duration_s)
                    while thread.is_alive() and not controller.program_ended():
                        thread.join(timeout=0.1)
            except KeyboardInterrupt:
                interrupted = True
            signals.run_ended()
        wall_s = time.perf_counter() - wall_start
        summary = _summary(controller, args, interrupted, wall_s)
        source = f"twin controller --program {args.program}"
        names = ("events.json", "score.json") if args.part else ("events.json",)
        with result_folder(out_dir, names, source):
            write_text_atomic(
                out_dir / "events.json", json.dumps(controller.events.to_dicts(), indent=1) + "\n"
            )
            if trace_path is not None:
                write_recording(trace_path, controller.tcp_trace(source))
            if args.part:
                score = controller.score(args.target_um)
                text = json.dumps(score.to_dict(), indent=1) + "\n"
                write_text_atomic(out_dir / "score.json", text)
                summary["score"] = score.to_dict()
    if args.json:
        print_json(summary)
    else:
        rows = [(k, v) for k, v in summary.items() if k != "score"]
        rows += [(f"score.{k}", v) for k, v in summary.get("score", {}).items()]
        print(format_table(("item", "value"), rows))
    return EXIT_CHECK_FAILED if summary["error"] else EXIT_OK


def _rws_credentials(
    args: argparse.Namespace, rws_address: tuple[str, int] | None
) -> "DigestCredentials":
    """The RWS user and password; refused with the default password beyond loopback.

    Raises:
        InvalidInputError: see :func:`read_credentials`; or ``--rws`` is not loopback and the
            password is RobotWare's default (the message says how to set one).

    """
    from twin.controller.rws import DigestCredentials
    from twin.controller.rws.server import RwsExposedError, check_exposure
    from twin.exceptions import InvalidInputError

    credentials = DigestCredentials(*read_credentials(args))
    if rws_address is not None:
        try:
            check_exposure(rws_address[0], credentials)
        except RwsExposedError as exc:
            raise InvalidInputError(f"--rws {args.rws}: {exc}: {HOW_TO_SET}") from None
    return credentials


def _controller(
    stack: contextlib.ExitStack,
    args: argparse.Namespace,
    config: "ControllerConfig",
    part: "PartDefinition | None",
    addresses: tuple[tuple[str, int] | None, tuple[str, int] | None],
    credentials: "DigestCredentials",
    out_dir: Path,
) -> "VirtualController":
    """The controller painting ``part``, its program not started, shut down with ``stack``.

    ``addresses`` are the EGM sensor's and RWS's (None: none). With ``--rws`` it is a virtual
    IRC5 whose RWS server already serves.
    """
    from twin.controller import VirtualController
    from twin.controller.rws import VirtualIrc5

    sensor, rws_address = addresses
    if rws_address is None:
        controller = VirtualController(
            config, program=args.program, sensor_address=sensor, part=part
        )
        stack.callback(controller.shutdown)
        return controller
    host, port = rws_address
    file_root = Path(args.rws_files) if args.rws_files else out_dir / RWS_FILES
    irc5 = VirtualIrc5(
        config,
        program=args.program,
        part=part,
        sensor_address=sensor,
        rws_host=host,
        rws_port=port,
        rws_credentials=credentials,
        file_root=file_root,
        start_program=False,
    )
    stack.enter_context(irc5)
    print(f"RWS on {irc5.base_url} (files under {file_root})", file=sys.stderr)
    return irc5.controller


class _RunSignals:
    """SIGTERM ends the run as Ctrl-C does; once the run ended, both wait for the files.

    While the controller runs, SIGTERM raises KeyboardInterrupt like SIGINT, so the command
    stops, writes ``events.json`` (and ``score.json``) and prints its summary; from
    :meth:`run_ended` on, both are ignored until that is done.
    """

    _SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __enter__(self) -> "_RunSignals":
        self._previous = {number: signal.getsignal(number) for number in self._SIGNALS}
        signal.signal(signal.SIGTERM, self._interrupt)
        return self

    @staticmethod
    def _interrupt(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    def run_ended(self) -> None:
        """From now on SIGINT and SIGTERM wait until the files are written."""
        for number in self._SIGNALS:
            signal.signal(number, signal.SIG_IGN)

    def __exit__(self, *exc_info: object) -> None:
        for number, handler in self._previous.items():
            signal.signal(number, handler)


def _summary(controller: Any, args: argparse.Namespace, interrupted: bool, wall_s: float) -> dict:
    """The printed summary; a task left without a linked program (RWS) has no error.

    ``rejected_datagrams``: the EGM datagrams refused, by reason (every reason of the closed
    set, docs/architecture.md §6; all 0 without ``--sensor``).
    """
    from twin.controller.egm_rejections import rejected_datagrams

    runner = controller.runner
    error = None if runner is None else runner.error
    stats = controller.tick_stats()
    return {
        "program": args.program,
        "mode": "lockstep" if args.lockstep else "realtime",
        "controller_time_s": round(controller.clock.now_s(), 3),
        "wall_s": round(wall_s, 3),
        "completed": bool(runner is not None and runner.ended and error is None),
        "interrupted": interrupted,
        "error": None if error is None else str(error),
        "events": len(controller.events.entries()),
        "rejected_datagrams": rejected_datagrams(controller.link),
        "tick_p99_ms": round(stats.period_p99_ms, 3),
        "missed_ticks": stats.missed_ticks,
        "out_dir": str(Path(args.out_dir)),
    }


def _identify(args: argparse.Namespace) -> int:
    """Handler of ``twin controller identify``."""
    from twin.controller.identification import identify
    from twin.controller.profile_file import write_profile
    from twin.teach.egm_log import read_egm_log

    refuse_overwriting_inputs(args.output, "--output", {"log": args.log})
    output = output_file(args.output, "--output") if args.output else None
    fit = identify(read_egm_log(args.log))
    summary = fit.to_dict()
    summary["output"] = None
    if output is not None:
        summary["output"] = str(write_profile(output, fit.profile(Path(args.log).name)))
    if args.json:
        print_json(summary)
        return EXIT_OK
    keys = ("model", "dead_time_ms", "lp_filter_hz", "kp", "rms_residual_deg", "samples")
    rows = [(g["name"], *(g[k] for k in keys)) for g in summary["groups"]]
    print(format_table(("group", *keys), rows))
    for name, reason in summary["skipped"].items():
        print(f"{name}: not identified: {reason}")
    if output is not None:
        print(f"profile: {output}")
    return EXIT_OK
