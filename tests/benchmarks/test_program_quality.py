"""``benchmarks/program_quality.py``: the curved-panel case paints and meets the issue's targets."""

import importlib.util
import sys
from pathlib import Path

BENCHMARK = Path(__file__).resolve().parents[2] / "benchmarks" / "program_quality.py"


def _benchmark():
    spec = importlib.util.spec_from_file_location("program_quality_benchmark", BENCHMARK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    saved = sys.path[:]
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path[:] = saved
    return module


def test_the_curved_panel_case_is_a_raster_that_paints_and_meets_the_targets():
    benchmark = _benchmark()
    recording = benchmark.case_recording("curved_panel")
    assert recording.meta.mode == "continuous" and recording.meta.seed == benchmark.CURVED_SEED
    case = benchmark.measure_case("curved_panel", None)
    assert case["targets_per_stroke"] and max(case["targets_per_stroke"]) <= 6
    assert len(case["targets_per_stroke"]) == 7 and case["arcs"] == 0
    assert case["speeds"] <= 4 and case["travel_speeds"] == 1
    assert case["completed"] and case["corner_path_warnings"] == 0
    assert abs(case["delta_coverage_pts"]) <= 1.0
    assert abs(case["delta_mean_dft_pct"]) <= 2.0
    assert case["targets_ratio"] < 0.1  # of the 371 targets the builder of 890de1b made
