"""``twin rehearse SCENARIO``: teach, build, run on the virtual controller, score, write files.

``twin rehearse SCENARIO [--part PART] [--out DIR] [--seed N] [--realtime] [--headless] [--short]
[--json]`` runs a scenario (a name in ``scenarios/`` or a script path; see
:mod:`twin.rehearsal.scenarios`), painting ``--part`` instead of its own part (in that part's
booth) when given, and writes ``recording.csv``, ``program.mod``, ``score.json``,
``session.rrd`` and ``dft.png`` into the result folder ``DIR`` (default ``out/SCENARIO``;
``manifest.json`` says when they are all written, docs/architecture.md §5), then prints the
score table (which says whether the score comes from the controller run or a replay) and the
scenario's own tables; ``--json`` prints one JSON object instead. Long stages report their
progress on stderr. Without ``--headless``, rerun's viewer is started on ``session.rrd`` when
a display is available. Exit 0 when the scenario's check passed, 1 when it did not (e.g. the
program stopped on an error), 2 on bad input.
"""

import argparse
import subprocess
import sys
from pathlib import Path
from typing import Any

from twin.commands.output import (
    EXIT_CHECK_FAILED,
    EXIT_OK,
    add_json_flag,
    format_table,
    output_folder,
    print_json,
)
from twin.commands.part_option import add_part_argument, resolve_part


def register(subparsers: Any) -> None:
    """Add ``twin rehearse``."""
    from twin.rehearsal.scenarios import scenario_names  # light: no numpy, no MuJoCo

    names = scenario_names()
    parser = subparsers.add_parser(
        "rehearse",
        help="run a rehearsal scenario and write its recording, program, score and views",
        description="Run a rehearsal scenario: teach, build the RAPID program, run it on the "
        "virtual controller, score the paint, write recording.csv, program.mod, score.json, "
        "session.rrd and dft.png.",
        epilog=f"scenarios: {', '.join(names)}" if names else "no scenarios folder found",
    )
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        help="a scenario name in scenarios/ (e.g. offline_flat_panel) or a script path",
    )
    add_part_argument(parser, None, "paint this part instead of the scenario's")
    parser.add_argument("--out", help="folder for the five files (default out/SCENARIO)")
    parser.add_argument("--seed", type=int, help="seed of every random draw (default: scenario)")
    parser.add_argument(
        "--realtime",
        action="store_true",
        help="run the teaching session (and an online scenario's controller) on the wall clock "
        "at 250 Hz (default: lockstep, simulated time, as fast as possible)",
    )
    parser.add_argument("--headless", action="store_true", help="never start a viewer (CI, tests)")
    parser.add_argument(
        "--short", action="store_true", help="the scenario's shorter variant (used by the tests)"
    )
    add_json_flag(parser)
    parser.set_defaults(handler=run_rehearse)


def summary(rehearsal: Any, files: Any) -> dict[str, Any]:
    """The JSON object of ``twin rehearse --json``."""
    return {
        "scenario": rehearsal.name,
        "title": rehearsal.title,
        "ok": rehearsal.ok,
        "score_source": rehearsal.score_source,
        "score": rehearsal.score.to_dict(),
        "files": files.to_dict(),
        "facts": rehearsal.facts,
        "tables": [t.to_dict() for t in rehearsal.tables],
    }


def _print_report(rehearsal: Any, files: Any) -> None:
    from twin.paint import score_table_rows

    source = {
        "controller": "the generated program run on the virtual controller",
        "replay": "the recording replayed on the part (the controller did not run the program)",
    }[rehearsal.score_source]
    print(f"{rehearsal.name}: {rehearsal.title}")
    print(f"score from {source}")
    error = rehearsal.facts.get("program_error")
    if error:
        print(f"program: {error}")
    print()
    print(format_table(("metric", "value"), score_table_rows(rehearsal.score)))
    for table in rehearsal.tables:
        print(f"\n{table.title}")
        print(format_table(table.headers, table.rows))
    written = (files.recording, files.program[0], files.score, files.session, files.dft)
    print(f"\nwrote {', '.join(p.name for p in written)} to {files.session.parent}")
    print(f"view it with: twin view {files.session}")


def _open_viewer(session: Path) -> None:
    from twin.commands.view import has_display, rerun_binary

    binary = rerun_binary()
    if has_display() and binary is not None:
        subprocess.Popen([binary, str(session)], start_new_session=True)


def run_rehearse(args: argparse.Namespace) -> int:
    """Handler of ``twin rehearse``."""
    from twin.rehearsal import RehearsalOptions, load_scenario, write_rehearsal
    from twin.result_folder import writable_manifest

    if args.part is not None:
        resolve_part(args.part, "rehearse")  # a bad part is refused before the run
    name, rehearse, _ = load_scenario(args.scenario)
    out = output_folder(args.out or Path("out") / name, "--out")
    writable_manifest(out)  # a folder the twin may not write is refused before the run
    options = RehearsalOptions(
        seed=args.seed, realtime=args.realtime, short=args.short, progress=True, part=args.part
    )
    print(f"twin rehearse: running {name} ...", file=sys.stderr)
    rehearsal = rehearse(options)
    files = write_rehearsal(rehearsal, out)
    if args.json:
        print_json(summary(rehearsal, files))
    else:
        _print_report(rehearsal, files)
    if not args.headless:
        _open_viewer(files.session)
    return EXIT_OK if rehearsal.ok else EXIT_CHECK_FAILED
