"""Compare two recordings: path, orientation, brush timing, duration and (optionally) paint score.

What is measured (B against A):

* **Time-aligned position error** (``pos_rms_mm``, ``pos_max_mm``): B's positions linearly
  interpolated onto A's sample times within the common interval of both clocks (``t_s`` as
  recorded, not re-based). Reported, not gating: a constant lag of a few tens of ms (EGM latency,
  a later start) makes it large without any change of the painted path.
* **DTW-aligned position error** (``dtw_pos_rms_mm``, ``dtw_pos_max_mm``): the geometric
  distance between the paths after dynamic time warping (:mod:`twin.compare.dtw`: subsampled,
  Sakoe-Chiba band, refined to point-to-segment distances at full resolution, both directions).
* **Orientation error** ``ori_max_deg``: the largest geodesic angle between the quaternions at
  the DTW-matched points.
* **Brush events** (:mod:`twin.compare.events`): switches matched by brush number and order;
  ``brush_event_dt_max_s`` the largest ``|t_B - t_A|``; unmatched switches are counted.
* **Duration** ``duration_diff_s`` = (last - first sample time) of B minus that of A.
* With a part: both recordings replayed on it with :mod:`twin.paint` and their score keys side
  by side (:mod:`twin.compare.scores`).

**Tolerance rule** (``within_tolerance`` is True only when every check passes):

* ``dtw_pos_max_mm <= tol_mm``: the *maximum* DTW distance gates the path, because "within 2 mm"
  should hold for every point of the path (an RMS hides a local excursion in a long recording);
  DTW, not the time-aligned error, because timing is judged separately below.
* ``ori_max_deg <= tol_deg``.
* every brush switch matched and ``brush_event_dt_max_s <= tol_s``.
* ``|duration_diff_s| <= tol_s``.
* with a part: ``|coverage_pct_B - coverage_pct_A| <= tol_coverage_pct`` (percentage points)
  and ``|dft_mean_um_B - dft_mean_um_A| <= tol_dft_pct`` % of the target DFT.

A speed change that keeps the duration and the brush timing shows only in the score (use
``part``); a shift along the path direction is a timing difference (see
:mod:`twin.compare.dtw`).
"""

from dataclasses import dataclass
from typing import Any

import numpy as np

from twin.compare.dtw import DtwErrors, DtwSettings, dtw_errors
from twin.compare.events import brush_events, match_events
from twin.compare.scores import ScoreDelta, replay_score, score_deltas
from twin.compare.tolerances import (
    DEFAULT_TOL_COVERAGE_PCT,
    DEFAULT_TOL_DEG,
    DEFAULT_TOL_DFT_PCT,
    DEFAULT_TOL_MM,
    DEFAULT_TOL_S,
    Tolerances,
)
from twin.paint import BrushTable, Workpiece, load_brush_table
from twin.paint.coating_spec import spec_for_part
from twin.part import PartDefinition, as_definition
from twin.teach.recording import Recording


@dataclass(frozen=True)
class Check:
    """One gate of the tolerance rule: measured value, limit and verdict."""

    name: str
    value: float
    limit: float
    ok: bool


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare_recordings` (B against A).

    Attributes:
        pos_rms_mm, pos_max_mm: time-aligned position error [mm]; None without a common interval.
        common_interval_s: length of the time interval both recordings cover [s].
        dtw_pos_rms_mm, dtw_pos_max_mm: DTW-aligned position error [mm].
        ori_max_deg: largest orientation error at DTW-matched points [deg].
        brush_event_dt_max_s: largest timing difference of matched brush switches [s].
        brush_events_a, brush_events_b: number of brush switches in A and B.
        brush_events_unmatched: switches without a partner.
        duration_a_s, duration_b_s, duration_diff_s: durations [s] and ``b - a``.
        part: the workpiece the scores were computed on, or None.
        target_dft_um: the target DFT of the scores [um], or None.
        scores: score keys of A and B (empty without a part).
        dtw: the DTW details (strides, band).
        tolerances: the limits applied.
        checks: every gate of the tolerance rule.
        within_tolerance: all checks passed.

    """

    pos_rms_mm: float | None
    pos_max_mm: float | None
    common_interval_s: float
    dtw_pos_rms_mm: float
    dtw_pos_max_mm: float
    ori_max_deg: float
    brush_event_dt_max_s: float
    brush_events_a: int
    brush_events_b: int
    brush_events_unmatched: int
    duration_a_s: float
    duration_b_s: float
    duration_diff_s: float
    part: str | None
    target_dft_um: float | None
    scores: tuple[ScoreDelta, ...]
    dtw: DtwErrors
    tolerances: Tolerances
    checks: tuple[Check, ...]
    within_tolerance: bool

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready object (the keys of ``twin compare --json``)."""
        return {
            "within_tolerance": self.within_tolerance,
            "pos_rms_mm": self.pos_rms_mm,
            "pos_max_mm": self.pos_max_mm,
            "common_interval_s": self.common_interval_s,
            "dtw_pos_rms_mm": self.dtw_pos_rms_mm,
            "dtw_pos_max_mm": self.dtw_pos_max_mm,
            "ori_max_deg": self.ori_max_deg,
            "brush_event_dt_max_s": self.brush_event_dt_max_s,
            "brush_events_a": self.brush_events_a,
            "brush_events_b": self.brush_events_b,
            "brush_events_unmatched": self.brush_events_unmatched,
            "duration_a_s": self.duration_a_s,
            "duration_b_s": self.duration_b_s,
            "duration_diff_s": self.duration_diff_s,
            "part": self.part,
            "target_dft_um": self.target_dft_um,
            "score_diff": {s.key: {"a": s.a, "b": s.b, "diff": s.diff} for s in self.scores},
            "dtw": {
                "stride_a": self.dtw.stride_a,
                "stride_b": self.dtw.stride_b,
                "band": self.dtw.band,
            },
            "tolerances": {
                "pos_mm": self.tolerances.pos_mm,
                "ori_deg": self.tolerances.ori_deg,
                "time_s": self.tolerances.time_s,
                "coverage_pct": self.tolerances.coverage_pct,
                "dft_pct": self.tolerances.dft_pct,
            },
            "checks": [
                {"name": c.name, "value": c.value, "limit": c.limit, "ok": c.ok}
                for c in self.checks
            ],
        }


def time_aligned_errors(a: Recording, b: Recording) -> tuple[float | None, float | None, float]:
    """RMS and max [mm] of B interpolated onto A's times, and the common interval [s].

    Returns (None, None, 0.0) when no sample of A lies within B's time span.
    """
    lo = max(float(a.t_s[0]), float(b.t_s[0]))
    hi = min(float(a.t_s[-1]), float(b.t_s[-1]))
    inside = (a.t_s >= lo) & (a.t_s <= hi)
    if hi < lo or not np.any(inside):
        return None, None, 0.0
    t = a.t_s[inside]
    # np.interp needs increasing x: equal times (allowed in a recording) keep their first value.
    tb, first = np.unique(b.t_s, return_index=True)
    b_at = np.stack([np.interp(t, tb, b.pos_mm[first, k]) for k in range(3)], axis=1)
    err = np.linalg.norm(a.pos_mm[inside] - b_at, axis=1)
    return float(np.sqrt(np.mean(err**2))), float(err.max()), hi - lo


def _duration_s(recording: Recording) -> float:
    return float(recording.t_s[-1] - recording.t_s[0])


def compare_recordings(
    a: Recording,
    b: Recording,
    tol_mm: float = DEFAULT_TOL_MM,
    tol_deg: float = DEFAULT_TOL_DEG,
    part: "str | PartDefinition | Workpiece | None" = None,
    *,
    tol_s: float = DEFAULT_TOL_S,
    tol_coverage_pct: float = DEFAULT_TOL_COVERAGE_PCT,
    tol_dft_pct: float = DEFAULT_TOL_DFT_PCT,
    target_um: float | None = None,
    brushes: BrushTable | None = None,
    dtw: DtwSettings | None = None,
) -> Comparison:
    """Compare recording B against A (see the module docstring for metrics and the rule).

    Args:
        a: the reference recording.
        b: the recording checked against it.
        tol_mm: DTW position limit [mm].
        tol_deg: orientation limit [deg].
        part: the part to replay both on and compare scores (a built-in name, a part folder
            or mesh file, its definition, or a workpiece); None skips it.
        tol_s: brush-event timing and duration limit [s].
        tol_coverage_pct: coverage difference limit [percentage points].
        tol_dft_pct: mean-DFT difference limit [% of ``target_um``].
        target_um: target DFT of the scores [um] (None: the part's coating spec NDFT).
        brushes: brush table for the replay (default: ``assets/brushes.toml``).
        dtw: DTW subsampling and band settings.

    Raises:
        InvalidInputError: a negative or non-finite tolerance, an unknown part, or a brush
            outside the table during the replay.

    """
    tol = Tolerances(tol_mm, tol_deg, tol_s, tol_coverage_pct, tol_dft_pct)
    pos_rms, pos_max, common = time_aligned_errors(a, b)
    errors = dtw_errors(a.pos_mm, a.quat, b.pos_mm, b.quat, dtw)
    events_a, events_b = brush_events(a.t_s, a.brush), brush_events(b.t_s, b.brush)
    events = match_events(events_a, events_b)
    duration_a, duration_b = _duration_s(a), _duration_s(b)
    checks = [
        Check("dtw_pos_max_mm", errors.pos_max_mm, tol.pos_mm, errors.pos_max_mm <= tol.pos_mm),
        Check("ori_max_deg", errors.ori_max_deg, tol.ori_deg, errors.ori_max_deg <= tol.ori_deg),
        Check("brush_events_unmatched", float(events.unmatched), 0.0, events.unmatched == 0),
        Check("brush_event_dt_max_s", events.dt_max_s, tol.time_s, events.dt_max_s <= tol.time_s),
        Check(
            "duration_diff_s",
            abs(duration_b - duration_a),
            tol.time_s,
            abs(duration_b - duration_a) <= tol.time_s,
        ),
    ]
    scores: tuple[ScoreDelta, ...] = ()
    part_name = target_dft_um = None
    if part is not None:
        if isinstance(part, Workpiece):
            workpiece, target_dft_um = part, spec_for_part(part.name, target_um).ndft_um
        else:
            definition = as_definition(part)
            workpiece = definition.workpiece()
            target_dft_um = definition.resolved_target_um(target_um)
        table = brushes or load_brush_table()
        scores = score_deltas(
            replay_score(a, workpiece, table, target_dft_um).score,
            replay_score(b, workpiece, table, target_dft_um).score,
        )
        by_key = {s.key: s for s in scores}
        coverage = abs(by_key["coverage_pct"].diff)
        dft = abs(by_key["dft_mean_um"].diff)
        dft_limit = tol.dft_pct / 100.0 * target_dft_um
        checks += [
            Check("coverage_pct_diff", coverage, tol.coverage_pct, coverage <= tol.coverage_pct),
            Check("dft_mean_um_diff", dft, dft_limit, dft <= dft_limit),
        ]
        part_name = workpiece.name
    return Comparison(
        pos_rms_mm=pos_rms,
        pos_max_mm=pos_max,
        common_interval_s=common,
        dtw_pos_rms_mm=errors.pos_rms_mm,
        dtw_pos_max_mm=errors.pos_max_mm,
        ori_max_deg=errors.ori_max_deg,
        brush_event_dt_max_s=events.dt_max_s,
        brush_events_a=len(events_a),
        brush_events_b=len(events_b),
        brush_events_unmatched=events.unmatched,
        duration_a_s=duration_a,
        duration_b_s=duration_b,
        duration_diff_s=duration_b - duration_a,
        part=part_name,
        target_dft_um=target_dft_um,
        scores=scores,
        dtw=errors,
        tolerances=tol,
        checks=tuple(checks),
        within_tolerance=all(c.ok for c in checks),
    )
