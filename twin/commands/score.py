"""``twin score``: score the dry film a recording or a RAPID program leaves on a workpiece.

A recording (``.csv``) is replayed pose by pose; a program (``.mod``) runs on an in-process
lockstep virtual controller, which paints from the measured joints. The film is scored and
inspected against the part's coating spec (``--target-um`` overrides its NDFT); a rejected
inspection exits 1 with ``--fail-on-reject`` or when the spec says so. ``--measured`` compares the
film with a gauge export at its measuring points; ``--cells-out`` writes the film per surface cell
(:mod:`twin.paint.cells_csv`).
"""

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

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

if TYPE_CHECKING:
    from twin.compare.scores import ReplayScore
    from twin.controller.program_run import ProgramRun
    from twin.paint import Workpiece
    from twin.paint.measured import MeasuredComparison
    from twin.paint.measured_file import MeasuredFile
    from twin.part import PartDefinition


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``score`` subcommand."""
    parser = subparsers.add_parser(
        "score",
        help="score the paint of a recording (replayed) or a program (run on the controller)",
        description=(
            "Replay RECORDING.csv (TCP poses in the work object, brush per sample) onto a "
            "workpiece, or run PROGRAM.mod on the lockstep virtual controller painting it, and "
            "score the dry film (the score.json keys of docs/architecture.md §5)."
        ),
    )
    parser.add_argument(
        "recording", metavar="RECORDING.csv|PROGRAM.mod", help="Recording CSV v1 or RAPID module"
    )
    add_part_argument(parser, "flat_panel", "the part painted")
    parser.add_argument(
        "--target-um",
        type=float,
        default=None,
        help="target dry-film thickness [um] (default: the part's coating spec NDFT)",
    )
    parser.add_argument("--brushes", default=None, help="brush table TOML (default: bundled)")
    parser.add_argument(
        "--cell-mm",
        type=float,
        default=None,
        help="cell size [mm] (default 2; a mesh part's 5)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the score's random draws (the inspection's reading places): default the "
        "recording's, or the controller's (0) for a program; a rehearsal's program: its seed",
    )
    parser.add_argument("--out", default=None, help="write score.json here (atomically)")
    parser.add_argument(
        "--fail-on-reject",
        action="store_true",
        help="exit 1 when the inspection rejects the film (default: as the part's spec says)",
    )
    parser.add_argument(
        "--measured",
        metavar="MEAS.csv",
        default=None,
        help="gauge export (x_mm,y_mm,z_mm,dft_um or u_mm,v_mm,dft_um): compare the film there",
    )
    parser.add_argument(
        "--measured-png",
        metavar="PATH",
        default=None,
        help="write the measured-film picture here (default with --out: measured.png beside it)",
    )
    parser.add_argument(
        "--cells-out",
        metavar="CELLS.csv",
        default=None,
        help="write the film per surface cell here (x_mm,y_mm,z_mm,nx,ny,nz,area_mm2,dft_um in "
        "the work-object frame, atomically)",
    )
    add_json_flag(parser)
    parser.set_defaults(handler=run_score)


def run_score(args: argparse.Namespace) -> int:
    """Handler of ``twin score``."""
    from twin.compare.scores import replay_score
    from twin.files import write_text_atomic
    from twin.paint import load_brush_table, score_table_rows
    from twin.paint.cells_csv import write_cells_csv
    from twin.paint.inspection import inspect_film
    from twin.paint.measured import measured_table_rows
    from twin.teach.recording import read_recording

    inputs = {"input": args.recording, "--brushes": args.brushes, "--measured": args.measured}
    refuse_overwriting_inputs(args.out, "--out", inputs)
    refuse_overwriting_inputs(args.measured_png, "--measured-png", inputs)
    refuse_overwriting_inputs(args.cells_out, "--cells-out", inputs)
    measured = _read_measured(args)
    part = resolve_part(args.part, "score")
    spec = part.coating_spec(args.target_um)
    if args.recording.lower().endswith(".mod"):
        result: ReplayScore | ProgramRun = _run_program(args, part)
        workpiece = part.workpiece()  # meshed as the controller meshes it
    else:
        recording = read_recording(args.recording)
        workpiece = part.workpiece(args.cell_mm)
        brushes = load_brush_table(args.brushes)
        result = replay_score(recording, workpiece, brushes, spec.ndft_um, args.seed)
    score = result.score
    inspection = inspect_film(workpiece, result.dft_um, spec, score.seed)
    data = {**score.to_dict(), "inspection": inspection.to_dict()}
    rows = score_table_rows(score)
    written = []
    if measured is not None:
        comparison, png = _compare_measured(args, measured, workpiece, result)
        data["measured"] = comparison.to_dict()
        rows += measured_table_rows(comparison)
        written += [] if png is None else [png]
    if args.out is not None:
        write_text_atomic(output_file(args.out, "--out"), json.dumps(data, indent=2) + "\n")
        written.append(args.out)
    if args.cells_out is not None:
        cells = output_file(args.cells_out, "--cells-out")
        write_cells_csv(cells, workpiece, result.dft_um, score.target_dft_um, args.recording)
        written.append(args.cells_out)
    if args.json:
        print_json(data)
    else:
        print(format_table(("metric", "value"), rows))
        print("\n".join(["", *inspection.summary_lines()]))
        if written:
            print(f"wrote {', '.join(str(w) for w in written)}")
    rejected = not inspection.passed and (args.fail_on_reject or spec.fail_on_reject)
    return EXIT_CHECK_FAILED if rejected else EXIT_OK


def _read_measured(args: argparse.Namespace) -> "MeasuredFile | None":
    """The ``--measured`` gauge export (its warnings on stderr), or None.

    Raises:
        TwinError: ``--measured-png`` without ``--measured``; a malformed file (file:line).
        OSError: the file cannot be read.

    """
    from twin.exceptions import TwinError
    from twin.paint.measured_file import read_measured_file

    if args.measured is None:
        if args.measured_png is not None:
            raise TwinError("--measured-png needs --measured MEAS.csv")
        return None
    measured = read_measured_file(args.measured)
    for warning in measured.warnings:
        print(f"twin score: warning: {warning}", file=sys.stderr)
    return measured


def _compare_measured(
    args: argparse.Namespace,
    measured: "MeasuredFile",
    workpiece: "Workpiece",
    result: "ReplayScore | ProgramRun",
) -> "tuple[MeasuredComparison, Path | None]":
    """Compare the film with the gauge export and write the picture (where asked).

    The picture goes to ``--measured-png``, else ``measured.png`` beside ``--out``'s file, else
    nowhere.

    Raises:
        TwinError: a measuring point off the part, u/v on a part that is not flat (file:line).

    """
    from twin.paint.measured import compare_measured
    from twin.viewer.measured_plot import write_measured_png

    comparison = compare_measured(workpiece, result.dft_um, measured)
    if args.measured_png is not None:
        png = output_file(args.measured_png, "--measured-png")
    elif args.out is not None:
        png = output_file(args.out, "--out").with_name("measured.png")
    else:
        return comparison, None
    target_um = result.score.target_dft_um
    write_measured_png(png, workpiece, result.dft_um, target_um, comparison)
    return comparison, png


def _run_program(args: argparse.Namespace, part: "PartDefinition") -> "ProgramRun":
    """Run a RAPID module on the lockstep virtual controller: its paint score and film.

    Raises:
        TwinError: the program stopped with an error (the message says where and why).
    """
    from twin.controller import ControllerConfig, run_program_score
    from twin.exceptions import TwinError

    if args.brushes is not None or args.cell_mm is not None:
        raise TwinError("--brushes and --cell-mm apply to recordings; a program uses the scene's")
    config = None if args.seed is None else ControllerConfig(seed=args.seed, scene=part.scene)
    run = run_program_score(args.recording, part=part, target_um=args.target_um, config=config)
    if not run.completed:
        raise TwinError(f"{args.recording}: program stopped: {run.error}")
    return run
