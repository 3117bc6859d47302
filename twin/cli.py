"""The ``twin`` console script: one subcommand group per capability.

Exit codes (docs/architecture.md §5): 0 success, 1 a check or comparison failed, 2 bad input or
usage, 3 an internal error (a bug: any other exception, reported as one line that asks for a
report).
"""

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence

from egm_bridge.exceptions import EgmError
from rapid.exceptions import RapidError
from twin.commands.output import EXIT_BAD_INPUT, EXIT_INTERNAL_ERROR
from twin.exceptions import TwinError

# Modules under twin.commands, each with ``register(subparsers)``. They keep heavy imports
# (MuJoCo, rerun) inside their handlers, so building the parser stays fast.
COMMAND_MODULES: tuple[str, ...] = (
    "egm",
    "score",
    "rapid",
    "teach",
    "robot",
    "reach",
    "compare",
    "view",
    "controller",
    "rehearse",
    "paint",
    "part",
)

# Errors whose message is shown to the user as bad input (exit 2).
USER_ERRORS: tuple[type[BaseException], ...] = (TwinError, EgmError, RapidError, OSError)
REPORT_TO = "the paint-twin maintainers"
EPILOG = (
    "Exit codes: 0 success, 1 a check or comparison failed, 2 bad input or usage, "
    f"3 internal error (a bug; please report it to {REPORT_TO})."
)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="twin",
        description="paint-twin: teach, simulate and score ABB paint robots.",
        epilog=EPILOG,
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"twin.commands.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``twin`` command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except USER_ERRORS as exc:
        print(f"twin {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"twin {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # the guard: anything else is a bug, reported in one line
        print(internal_error_line(args.command, exc), file=sys.stderr)
        return EXIT_INTERNAL_ERROR


def internal_error_line(command: str, exc: BaseException) -> str:
    """The one line ``twin CMD: internal error: ...`` for an unexpected exception.

    It names the exception, its message (on one line) and the innermost place it was raised.
    """
    message = " ".join(str(exc).split())
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" at {frames[-1].filename}:{frames[-1].lineno}" if frames else ""
    detail = f"{type(exc).__name__}: {message}" if message else type(exc).__name__
    return f"twin {command}: internal error: {detail}{where} (please report it to {REPORT_TO})"


def scenario_main(script: str, argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python scenarios/NAME.py [options]``: ``twin rehearse SCRIPT [options]``.

    Returns:
        the exit code of ``twin rehearse``.

    """
    return main(["rehearse", script, *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
