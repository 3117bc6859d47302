"""``twin rapid lint``, ``build``, ``import``: check modules, build programs, import a program."""

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from twin.commands.output import (
    EXIT_BAD_INPUT,
    EXIT_CHECK_FAILED,
    EXIT_OK,
    add_json_flag,
    format_table,
    output_file,
    print_json,
    refuse_overwriting_inputs,
)
from twin.commands.part_option import add_part_argument, resolve_part
from twin.text_input import read_text_file

if TYPE_CHECKING:
    from twin.teach.program_build import BuildConfig, BuiltProgram
    from twin.teach.recording import Recording


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``rapid`` command group."""
    parser = subparsers.add_parser("rapid", help="lint RAPID modules, build paint programs")
    sub = parser.add_subparsers(dest="rapid_command", required=True, metavar="SUBCOMMAND")

    lint = sub.add_parser(
        "lint",
        help="check RAPID modules (one task) against the docs/architecture.md §10 rules",
        description=(
            "One line per problem (file:line:col: rule: message); exit 1 on any problem, "
            "2 when a file does not parse (syntax errors go to stderr)."
        ),
    )
    lint.add_argument("files", nargs="+", type=Path, metavar="FILE")
    lint.add_argument("--brush-min", type=int, default=0, help="lowest SetBrush number (0)")
    lint.add_argument(
        "--brush-max", type=int, default=15, help="highest SetBrush number (15; the brush table's)"
    )
    lint.add_argument(
        "--eio", type=Path, action="append", default=[], help="EIO.cfg whose signals exist"
    )
    lint.add_argument(
        "--known", action="append", default=[], metavar="NAME", help="a name that exists"
    )
    add_json_flag(lint)
    lint.set_defaults(handler=run_lint)

    build = sub.add_parser(
        "build",
        help="generate a RAPID paint program from a recording (Recording CSV v1)",
        description="Writes OUTPUT (and OUTPUT-stem2.mod, ... above the line limit) atomically.",
    )
    build.add_argument("recording", type=Path, metavar="RECORDING.csv")
    build.add_argument("-o", "--output", type=Path, required=True, metavar="Paint.mod")
    build.add_argument(
        "--tol-mm",
        type=float,
        default=5.0,
        help="position tolerance [mm] (5; raised to the recording's noise floor)",
    )
    build.add_argument(
        "--tol-deg",
        type=float,
        default=1.0,
        help="orientation tolerance [deg] (1; raised to the recording's noise floor)",
    )
    build.add_argument("--max-segment-mm", type=float, default=2000.0, help="longest move [mm]")
    build.add_argument(
        "--speed-mm-s",
        type=float,
        default=None,
        help="paint speed [mm/s] (default: recorded timing; 300 for point-to-point)",
    )
    build.add_argument(
        "--travel-speed-mm-s", type=float, default=800.0, help="speed with the gun off [mm/s]"
    )
    build.add_argument(
        "--zone",
        default="z200",
        help="largest fly-by zone (z200); each zone fits its corner, fine where the gun stands",
    )
    build.add_argument("--max-speeds", type=int, default=4, help="most paint speed levels (4)")
    build.add_argument(
        "--speed-tol-pct",
        type=float,
        default=5.0,
        help="film error the speed levels may cause against the taught timing [%%] (5)",
    )
    build.add_argument(
        "--prefilter", default="ma:5", help="none or ma:N (centred moving average, N odd)"
    )
    build.add_argument(
        "--approach-mm", type=float, default=100.0, help="approach/retreat along the tool axis"
    )
    build.add_argument("--max-module-lines", type=int, default=5000, help="split above this")
    build.add_argument("--tool-mass-kg", type=float, default=5.0, help="gun mass for tooldata")
    build.add_argument("--brush-table", type=Path, default=None, help="brushes.toml to accept")
    build.add_argument(
        "--style",
        choices=("paint", "io"),
        default="paint",
        help="paint: PaintL/SetBrush (RobotWare Paint); io: MoveL and a gun output (paint)",
    )
    build.add_argument(
        "--gun-signal", default="doGunOn", help="the io style's gun output (doGunOn)"
    )
    trigger = build.add_mutually_exclusive_group()
    trigger.add_argument(
        "--trigger-offset-mm",
        type=float,
        default=None,
        help="io style: switch the gun this far before the stroke's ends (TriggL/TriggIO)",
    )
    trigger.add_argument(
        "--trigger-offset-s",
        type=float,
        default=None,
        help="io style: switch the gun this long before the stroke's ends (TriggIO \\Time)",
    )
    add_part_argument(build, "flat_panel", "the part of the --json score check")
    build.add_argument(
        "--no-check",
        action="store_true",
        help="--json without score_delta (do not run the program on the virtual controller)",
    )
    add_json_flag(build)
    build.set_defaults(handler=run_build)

    imp = sub.add_parser(
        "import",
        help="run a paint program on the virtual controller, write its path as a recording",
        description=(
            "Runs PROGRAM.mod (and the other modules of its task) on a lockstep virtual "
            "controller painting --part and writes the executed TCP path and brush events as "
            "a Recording CSV v1 (atomically); exit 1 when the program stops with an error."
        ),
    )
    imp.add_argument("files", nargs="+", type=Path, metavar="PROGRAM.mod")
    imp.add_argument("-o", "--output", type=Path, required=True, metavar="REC.csv")
    add_part_argument(imp, "flat_panel", "the part painted")
    add_json_flag(imp)
    imp.set_defaults(handler=run_import)


def run_lint(args: argparse.Namespace) -> int:
    """Lint the files; print the problems; 1 when any."""
    from rapid import LintConfig, lint_sources, read_eio_signal_names

    known: set[str] = set(args.known)
    for eio in args.eio:
        known |= read_eio_signal_names(read_text_file(eio))
    config = LintConfig(
        brush_min=args.brush_min, brush_max=args.brush_max, known_names=frozenset(known)
    )
    problems = lint_sources([(str(f), read_text_file(f)) for f in args.files], config)
    syntax = [p for p in problems if p.rule in ("syntax", "identifier-charset")]
    if args.json:
        print_json(
            {
                "ok": not problems,
                "files": [str(f) for f in args.files],
                "problems": [p.to_dict() for p in problems],
            }
        )
    else:
        for problem in problems:
            print(problem, file=sys.stderr if problem in syntax else sys.stdout)
        if not problems:
            print(f"{len(args.files)} file(s): no problems")
    if syntax:
        return EXIT_BAD_INPUT
    return EXIT_CHECK_FAILED if problems else EXIT_OK


def run_build(args: argparse.Namespace) -> int:
    """Build the program and write its modules."""
    from rapid import is_identifier
    from twin.teach.program_build import (
        BuildConfig,
        brush_numbers,
        build_program,
        write_program,
    )
    from twin.teach.program_quality import program_quality
    from twin.teach.recording import read_recording

    refuse_overwriting_inputs(
        args.output,
        "--output",
        {"recording": args.recording, "--brush-table": args.brush_table},
    )
    stem = args.output.stem
    config = BuildConfig(
        tol_mm=args.tol_mm,
        tol_deg=args.tol_deg,
        max_segment_mm=args.max_segment_mm,
        speed_mm_s=args.speed_mm_s,
        travel_speed_mm_s=args.travel_speed_mm_s,
        zone=args.zone,
        max_speeds=args.max_speeds,
        speed_tol_pct=args.speed_tol_pct,
        prefilter=args.prefilter,
        approach_mm=args.approach_mm,
        module_name=stem if is_identifier(stem) and len(stem) <= 24 else "Paint",
        max_module_lines=args.max_module_lines,
        tool_mass_kg=args.tool_mass_kg,
        style=args.style,
        gun_signal=args.gun_signal,
        trigger_offset_mm=args.trigger_offset_mm,
        trigger_offset_s=args.trigger_offset_s,
    )
    recording = read_recording(args.recording)
    brushes = brush_numbers(args.brush_table)
    built = build_program(recording, config, brushes=brushes, source=args.recording.name)
    paths = write_program(output_file(args.output, "--output"), built)
    speeds = sorted({m.speed_mm_s for m in built.moves})
    quality = program_quality(built)
    summary = {
        "output": [str(p) for p in paths],
        "modules": [m.name for m in built.modules],
        "lines": sum(m.text.count("\n") for m in built.modules),
        "samples": len(recording),
        "kept_points": int(built.kept.size),
        "targets": quality.targets,
        "speeds_mm_s": speeds,
    }
    if args.json:
        summary |= quality.to_dict()
        summary["score_delta"] = (
            None if args.no_check else _score_delta(built, recording, config, brushes, args)
        )
        print_json(summary)
    else:
        rows = [
            [k, ", ".join(map(str, v)) if isinstance(v, list) else v] for k, v in summary.items()
        ]
        print(format_table(["figure", "value"], rows))
    return EXIT_OK


def _score_delta(
    built: "BuiltProgram",
    recording: "Recording",
    config: "BuildConfig",
    brushes: frozenset[int],
    args: argparse.Namespace,
) -> dict[str, object]:
    """The score check; an ``io`` program is checked as its ``paint`` twin (same moves)."""
    from dataclasses import replace

    from twin.rehearsal.program_check import check_program
    from twin.teach.program_build import build_program

    if config.style != "paint":
        paint = replace(
            config,
            style="paint",
            trigger_offset_mm=None,
            trigger_offset_s=None,
            arcs=config.arcs and config.trigger is None,
        )
        built = build_program(recording, paint, brushes=brushes, source=args.recording.name)
    return check_program(built, recording, resolve_part(args.part, "rapid")).to_dict()


def run_import(args: argparse.Namespace) -> int:
    """Run the program with the TCP trace on; write the trace as a recording."""
    from twin.controller.program_import import ProgramImportError, import_program
    from twin.teach.recording import write_recording

    refuse_overwriting_inputs(
        args.output, "--output", {f"PROGRAM {i + 1}": f for i, f in enumerate(args.files)}
    )
    try:
        run = import_program(args.files, resolve_part(args.part, "rapid"))
    except ProgramImportError as exc:
        print(f"twin rapid import: {exc}", file=sys.stderr)
        return EXIT_CHECK_FAILED
    assert run.trace is not None
    path = write_recording(output_file(args.output, "--output"), run.trace)
    trace = run.trace
    summary = {
        "output": str(path),
        "samples": len(trace),
        "duration_s": float(trace.t_s[-1] - trace.t_s[0]),
        "brush_events": int((trace.brush[1:] != trace.brush[:-1]).sum()),
        "path_points": run.score.path_points,
        "coverage_pct": run.score.coverage_pct,
    }
    if args.json:
        print_json(summary)
    else:
        print(format_table(["figure", "value"], [[k, v] for k, v in summary.items()]))
    return EXIT_OK
