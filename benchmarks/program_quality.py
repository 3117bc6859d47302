"""Benchmark of the programs ``twin rapid build`` writes: targets, speeds, score, build time.

Cases, each built with the default settings and checked on the virtual controller in its
scene and part (:func:`twin.rehearsal.program_check.check_program`):

- ``raster``: the taught recording of the scenario golden ``offline_flat_panel`` (the default
  raster of ``make demo``);
- ``box_point_to_point``: that of ``offline_box_p2p`` (the box, taught point by point);
- ``curved_panel``: a 7-pass raster of straight passes over the curved panel, taught offline by
  the simulated operator from ``scenarios/strokes/curved_raster.toml`` (seed 6) in this run;
- ``curved_stand``: the recording of ``online_curved_singularity``, whose robot stands 2.6 s
  spraying at the wrist singularity (the gun-on stand the program keeps as a ``WaitTime``);
  its one stroke accelerates and curves, so the straight-stroke target does not apply to it.

Figures (``--json`` prints exactly these keys), per case under ``cases``:

- ``targets``, ``targets_per_stroke`` (robtargets of each stroke routine, approach and retract
  included), ``speeds`` (paint speed levels, ``vPaint<v>``: what ``--max-speeds`` bounds),
  ``travel_speeds`` (``vTravel``: one), ``arcs`` (PaintC/MoveC);
- ``delta_coverage_pts``, ``delta_mean_dft_pct``: the program's score on the controller
  against the recording's replay; ``corner_path_warnings``: 50024 events of that run;
- ``baseline_targets`` and ``targets_ratio``: the targets the builder of ``--baseline-tree``
  (a checkout of the commit to compare with) makes of the same recording, and ours over it;
  without ``--baseline-tree`` the counts :data:`START_TARGETS` measured that way at commit
  890de1b (before stroke routines) are used, and ``baseline_source`` says which;

and ``build_s_15000_samples``: seconds of ``build_program`` (check off) for the 60 s
continuous flat-panel recording of ``tests/golden/rapid/make_recordings.py`` at 250 Hz, best
of ``--repeat``. Targets of the issue: at most 6 targets on a straight stroke, at most 4 paint
speeds, ``|delta_coverage_pts|`` <= 1.0, ``|delta_mean_dft_pct|`` <= 2.0, no 50024, build
under 1.0 s.

Usage: ``python benchmarks/program_quality.py [--json] [--repeat N] [--baseline-tree DIR]``.
"""

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# benchmarks/rapid.py is beside this script: keep the folder off sys.path for "import rapid".
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from twin.controller import ControllerConfig  # noqa: E402
from twin.rehearsal import OfflineTeaching, RehearsalOptions, Stage  # noqa: E402
from twin.rehearsal.program_check import check_program  # noqa: E402
from twin.teach import Recording, read_recording, write_recording  # noqa: E402
from twin.teach.program_build import BuildConfig, build_program  # noqa: E402
from twin.teach.program_quality import program_quality  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "raster": ("offline_flat_panel", "scene.xml", "flat_panel", 25.0),
    "box_point_to_point": ("offline_box_p2p", "scene_box.xml", "box", 30.0),
    "curved_panel": ("curved_raster.toml", "scene_curved.xml", "curved_panel", 30.0),
    "curved_stand": ("online_curved_singularity", "scene_curved.xml", "curved_panel", 30.0),
}
"""Case -> (scenario golden or stroke script, scene, part, target DFT [um])."""
CURVED_SEED = 6
"""Seed of the simulated operator that teaches the curved-panel raster."""
START_TARGETS = {"raster": 417, "box_point_to_point": 15, "curved_panel": 371, "curved_stand": 19}
"""Targets of the builder at commit 890de1b for each case (``--baseline-tree`` measures)."""
_COUNT_TARGETS = (
    "import sys; from twin.teach import read_recording; "
    "from twin.teach.program_build import build_program; "
    "print(len(build_program(read_recording(sys.argv[1])).targets))"
)


def case_recording(name: str) -> Recording:
    """The recording of case ``name``: its scenario golden's, or taught from its stroke script."""
    source, scene, part, _ = CASES[name]
    if not source.endswith(".toml"):
        return read_recording(ROOT / "tests" / "golden" / source / "recording.csv")
    teaching = OfflineTeaching(
        name=name,
        title=f"benchmark case {name}",
        script=ROOT / "scenarios" / "strokes" / source,
        mode="continuous",
        stage=Stage(scene=scene, part=part),
        seed=CURVED_SEED,
    )
    recording = teaching.teach(RehearsalOptions()).recording
    assert recording is not None, f"{source}: the simulated operator recorded nothing"
    return recording


def baseline_targets(tree: Path, recording: Recording) -> int:
    """Targets the builder in source tree ``tree`` makes of ``recording`` (a subprocess)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "recording.csv"
        write_recording(path, recording)
        env = dict(os.environ, PYTHONPATH=str(tree))
        done = subprocess.run(
            [sys.executable, "-c", _COUNT_TARGETS, str(path)],
            cwd=tree,
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
    return int(done.stdout.strip())


def measure_case(name: str, tree: Path | None) -> dict[str, object]:
    """The figures of one case."""
    _, scene, part, target_um = CASES[name]
    recording = case_recording(name)
    built = build_program(recording, BuildConfig(), source=f"{name}.csv")
    quality = program_quality(built)
    check = check_program(built, recording, part, target_um, ControllerConfig(scene=scene))
    base = START_TARGETS[name] if tree is None else baseline_targets(tree, recording)
    return {
        "targets": quality.targets,
        "targets_per_stroke": list(quality.targets_per_stroke),
        "speeds": quality.speeds,
        "travel_speeds": quality.travel_speeds,
        "arcs": quality.arcs,
        "delta_coverage_pts": check.coverage_pts,
        "delta_mean_dft_pct": check.mean_dft_pct,
        "corner_path_warnings": check.corner_path_warnings,
        "completed": check.completed,
        "baseline_targets": base,
        "targets_ratio": quality.targets / base,
    }


def build_seconds(repeat: int) -> float:
    """Best of ``repeat`` builds of the 60 s flat-panel recording [s] (check off)."""
    spec = importlib.util.spec_from_file_location(
        "make_recordings", ROOT / "tests" / "golden" / "rapid" / "make_recordings.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    recording = module.flat_panel_recording(seconds=60)
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        build_program(recording, BuildConfig())
        best = min(best, time.perf_counter() - start)
    return best


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--repeat", type=int, default=3, help="builds timed (best of)")
    parser.add_argument(
        "--baseline-tree",
        type=Path,
        default=None,
        help="source tree of the builder to compare with (e.g. a git archive of a commit)",
    )
    args = parser.parse_args(argv)
    figures: dict[str, object] = {
        "cases": {name: measure_case(name, args.baseline_tree) for name in CASES},
        "baseline_source": str(args.baseline_tree) if args.baseline_tree else "890de1b counts",
        "build_s_15000_samples": build_seconds(args.repeat),
    }
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for name, case in figures["cases"].items():  # type: ignore[union-attr]
            print(f"{name}: " + ", ".join(f"{k} {v}" for k, v in case.items()))
        print(f"build_s_15000_samples {figures['build_s_15000_samples']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
