"""``twin compare A.csv B.csv``: compare two recordings (exit 0 within tolerance, 1 beyond).

See :mod:`twin.compare` for the metrics and the tolerance rule. A recording of a result folder
whose run did not finish writing it (or whose files changed since) is refused, exit 2
(:func:`twin.result_folder.check_result_file`, docs/architecture.md §5).
"""

import argparse
from typing import Any

from twin.commands.output import (
    EXIT_CHECK_FAILED,
    EXIT_OK,
    add_json_flag,
    format_table,
    print_json,
)
from twin.commands.part_option import add_part_argument, resolve_part


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``twin compare``."""
    from twin.compare.tolerances import (  # light: no MuJoCo
        DEFAULT_TOL_COVERAGE_PCT,
        DEFAULT_TOL_DEG,
        DEFAULT_TOL_DFT_PCT,
        DEFAULT_TOL_MM,
        DEFAULT_TOL_S,
    )

    parser = subparsers.add_parser(
        "compare",
        help="compare two recordings (path, orientation, brush timing, duration, score)",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("a", metavar="A.csv", help="reference recording (CSV v1)")
    parser.add_argument("b", metavar="B.csv", help="recording to check against A")
    parser.add_argument(
        "--tol-mm", type=float, default=DEFAULT_TOL_MM, help="DTW position limit [mm]"
    )
    parser.add_argument(
        "--tol-deg", type=float, default=DEFAULT_TOL_DEG, help="orientation limit [deg]"
    )
    parser.add_argument(
        "--tol-s",
        type=float,
        default=DEFAULT_TOL_S,
        help="brush-event timing and duration limit [s]",
    )
    add_part_argument(parser, None, "replay both on this part and compare the scores")
    parser.add_argument(
        "--target-um",
        type=float,
        default=None,
        help="target DFT [um] (default: the part's coating spec NDFT)",
    )
    parser.add_argument(
        "--tol-coverage-pct",
        type=float,
        default=DEFAULT_TOL_COVERAGE_PCT,
        help="coverage difference limit [percentage points] (with --part)",
    )
    parser.add_argument(
        "--tol-dft-pct",
        type=float,
        default=DEFAULT_TOL_DFT_PCT,
        help="mean DFT difference limit [%% of the target] (with --part)",
    )
    add_json_flag(parser)
    parser.set_defaults(handler=_compare)


def _compare(args: argparse.Namespace) -> int:
    from twin.compare import compare_recordings
    from twin.result_folder import check_result_file
    from twin.teach.recording import read_recording

    for path in (args.a, args.b):
        check_result_file(path)  # a result folder's recording only when its run wrote it whole
    a = read_recording(args.a)
    b = read_recording(args.b)
    result = compare_recordings(
        a,
        b,
        tol_mm=args.tol_mm,
        tol_deg=args.tol_deg,
        part=None if args.part is None else resolve_part(args.part, "compare"),
        tol_s=args.tol_s,
        tol_coverage_pct=args.tol_coverage_pct,
        tol_dft_pct=args.tol_dft_pct,
        target_um=args.target_um,
    )
    if args.json:
        print_json({"a": args.a, "b": args.b, **result.to_dict()})
    else:
        print(_report(args.a, args.b, result.to_dict()))
    return EXIT_OK if result.within_tolerance else EXIT_CHECK_FAILED


def _report(path_a: str, path_b: str, data: dict[str, Any]) -> str:
    metrics = [
        ("time-aligned position RMS [mm]", data["pos_rms_mm"]),
        ("time-aligned position max [mm]", data["pos_max_mm"]),
        ("common time interval [s]", data["common_interval_s"]),
        ("DTW position RMS [mm]", data["dtw_pos_rms_mm"]),
        ("DTW position max [mm]", data["dtw_pos_max_mm"]),
        ("orientation max [deg]", data["ori_max_deg"]),
        ("brush events A / B", f"{data['brush_events_a']} / {data['brush_events_b']}"),
        ("brush events unmatched", data["brush_events_unmatched"]),
        ("brush event |dt| max [s]", data["brush_event_dt_max_s"]),
        ("duration A / B [s]", f"{data['duration_a_s']:.3f} / {data['duration_b_s']:.3f}"),
        ("duration B - A [s]", data["duration_diff_s"]),
    ]
    out = [f"A: {path_a}", f"B: {path_b}", ""]
    shown = [(k, "n/a" if v is None else v) for k, v in metrics]
    out.append(format_table(("metric", "value"), shown))
    if data["score_diff"]:
        rows = [(k, d["a"], d["b"], d["diff"]) for k, d in data["score_diff"].items()]
        out += ["", f"score on {data['part']} (target {data['target_dft_um']:g} um)"]
        out.append(format_table(("key", "A", "B", "B - A"), rows))
    checks = [
        (c["name"], c["value"], c["limit"], "ok" if c["ok"] else "BEYOND") for c in data["checks"]
    ]
    out += ["", format_table(("check", "value", "limit", "verdict"), checks), ""]
    verdict = "within tolerance" if data["within_tolerance"] else "BEYOND tolerance"
    out.append(f"B is {verdict} of A")
    return "\n".join(out)
