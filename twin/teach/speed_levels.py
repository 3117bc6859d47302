"""Paint speeds from the recorded timing, clustered into a few levels.

The film a stroke leaves goes with 1/v (docs/architecture.md §9), so programming a segment
taught at ``v`` with the level ``L`` changes its film by ``v / L - 1``. The levels are chosen
so that this error stays within a tolerance for every painted segment, with as few levels as
possible and at most ``max_levels`` (above that the tolerance is widened until they fit), each
level a multiple of the speed quantum that keeps its group within the tolerance (a lone speed
that none does takes the nearest multiple). The
accelerating and braking segments at the ends of a stroke, and the segments within the
tolerance of the stroke's cruise speed, take the stroke's cruise speed (its length-weighted
median) before the clustering, so a stroke's ramps never get speeds of their own
(docs/architecture.md §10).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SpeedLevels:
    """The clustered paint speeds.

    Attributes:
        speed_mm_s: per segment its level [mm/s] (nan where the segment does not paint).
        levels_mm_s: the distinct levels, ascending [mm/s].
        max_error_pct: the largest film error of a painted segment that kept its taught
            speed against its level [%] (ramps and near-cruise segments took their stroke's).

    """

    speed_mm_s: FloatArray
    levels_mm_s: tuple[float, ...]
    max_error_pct: float


def segment_speeds_mm_s(pos_mm: ArrayLike, t_s: ArrayLike, kept: ArrayLike) -> FloatArray:
    """Recorded speed of each kept segment: chord length / duration [mm/s], shape (K-1,).

    Segments of zero duration get ``nan`` (the caller picks a default speed).
    """
    pos = np.asarray(pos_mm, dtype=np.float64)
    t = np.asarray(t_s, dtype=np.float64)
    idx = np.asarray(kept, dtype=np.int64)
    chords = np.linalg.norm(np.diff(pos[idx], axis=0), axis=1)
    durations = np.diff(t[idx])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(durations > 0, chords / np.where(durations > 0, durations, 1.0), np.nan)


def quantise_speeds(speeds_mm_s: ArrayLike, quantum_mm_s: float, default_mm_s: float) -> FloatArray:
    """Round speeds to multiples of ``quantum_mm_s`` (at least one quantum); nan -> default."""
    v = np.asarray(speeds_mm_s, dtype=np.float64)
    v = np.where(np.isfinite(v), v, default_mm_s)
    return np.maximum(np.round(v / quantum_mm_s), 1.0) * quantum_mm_s


def speed_levels(
    speeds_mm_s: ArrayLike,
    lengths_mm: ArrayLike,
    stroke: ArrayLike,
    max_levels: int = 4,
    tol_pct: float = 5.0,
    quantum_mm_s: float = 10.0,
) -> SpeedLevels:
    """Cluster the taught speeds of painted segments into at most ``max_levels`` levels.

    Args:
        speeds_mm_s: taught speed of each segment [mm/s], shape (M,); nan = unknown (takes
            its stroke's cruise speed; stays nan in a stroke of unknown speeds).
        lengths_mm: length of each segment [mm], shape (M,) (the weights).
        stroke: stroke number of each segment (consecutive painted segments of one brush),
            -1 where the segment does not paint, shape (M,).
        max_levels: most levels (>= 1).
        tol_pct: film error allowed against the taught speed [%] (>= 0).
        quantum_mm_s: levels are rounded to multiples of this [mm/s].

    Raises:
        InvalidInputError: bad shapes or settings.

    """
    v = np.asarray(speeds_mm_s, dtype=np.float64)
    w = np.asarray(lengths_mm, dtype=np.float64)
    s = np.asarray(stroke, dtype=np.int64)
    if not (v.shape == w.shape == s.shape and v.ndim == 1):
        raise InvalidInputError(
            f"speed levels: speeds {v.shape}, lengths {w.shape}, strokes {s.shape} must agree"
        )
    if max_levels < 1:
        raise InvalidInputError(f"max_levels = {max_levels}: must be >= 1")
    if not (math.isfinite(tol_pct) and 0.0 <= tol_pct < 100.0):
        raise InvalidInputError(f"speed tolerance {tol_pct} %: must be in [0, 100)")
    taught = _absorb_ramps(v, w, s, tol_pct / 100.0)
    out = np.full(v.shape, np.nan)
    painted = np.flatnonzero((s >= 0) & np.isfinite(taught))
    if painted.size == 0:
        return SpeedLevels(out, (), 0.0)
    tol = tol_pct / 100.0
    speeds = np.unique(taught[painted])
    groups = _groups(speeds, tol, quantum_mm_s)
    while len(groups) > max_levels:
        tol = tol * 1.25 + 1e-3
        groups = _groups(speeds, tol, quantum_mm_s)
    for lo, hi, level in groups:
        out[painted[(taught[painted] >= lo) & (taught[painted] <= hi)]] = level
    # The film error of the segments the clustering moved (ramps keep their stroke's level).
    own = painted[np.isfinite(v[painted]) & (taught[painted] == v[painted])]
    error = np.abs(v[own] / out[own] - 1.0) if own.size else np.zeros(1)
    levels = tuple(sorted({float(x) for x in out[painted]}))
    return SpeedLevels(out, levels, 100.0 * float(np.max(error)))


def _absorb_ramps(v: FloatArray, w: FloatArray, stroke: FloatArray, tol: float) -> FloatArray:
    """Speeds with each stroke's ramps and near-cruise segments set to its cruise speed."""
    out = v.copy()
    for number in np.unique(stroke[stroke >= 0]):
        members = np.flatnonzero(stroke == number)
        known = members[np.isfinite(v[members])]
        if known.size == 0:
            out[members] = np.nan
            continue
        cruise = _weighted_median(v[known], w[known])
        near = np.abs(v[members] / cruise - 1.0) <= tol
        ends = np.zeros(members.size, dtype=bool)
        ends[[0, -1]] = True
        slower = ~(v[members] > cruise)  # nan (unknown) counts as slower
        out[members[near | (ends & slower)]] = cruise
    return out


def _weighted_median(values: FloatArray, weights: FloatArray) -> float:
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    if cum[-1] <= 0:
        return float(np.median(values))
    return float(values[order][int(np.searchsorted(cum, 0.5 * cum[-1]))])


def _groups(
    sorted_speeds: FloatArray, tol: float, quantum_mm_s: float
) -> list[tuple[float, float, float]]:
    """Fewest consecutive groups, each with one level that covers it within ``tol``.

    Greedy (optimal for covering sorted values with intervals): a group ``[lo, hi]`` grows while
    a multiple of ``quantum_mm_s`` keeps the film error ``|v / L - 1|`` of both its ends within
    ``tol``, i.e. lies in ``[hi / (1 + tol), lo / (1 - tol)]``. Returns ``(lo, hi, level)``.
    """
    groups: list[tuple[float, float, float]] = []
    lo = prev = float(sorted_speeds[0])
    level = _level(lo, lo, tol, quantum_mm_s)
    for x in sorted_speeds[1:].tolist():
        wider = _level(lo, x, tol, quantum_mm_s)
        if wider is None:
            groups.append((lo, prev, level if level is not None else _nearest(lo, quantum_mm_s)))
            lo, wider = x, _level(x, x, tol, quantum_mm_s)
        prev, level = x, wider
    groups.append((lo, prev, level if level is not None else _nearest(lo, quantum_mm_s)))
    return groups


def _level(lo: float, hi: float, tol: float, quantum_mm_s: float) -> float | None:
    """The multiple of ``quantum_mm_s`` nearest ``(lo + hi) / 2`` that keeps both within ``tol``.

    None when there is none (a lone speed then takes :func:`_nearest`).
    """
    least = max(math.ceil(hi / (1.0 + tol) / quantum_mm_s - 1e-9), 1)
    middle = round(0.5 * (lo + hi) / quantum_mm_s)
    if tol >= 1.0:  # any level above hi / (1 + tol) keeps both within tol
        return float(max(middle, least) * quantum_mm_s)
    most = math.floor(lo / (1.0 - tol) / quantum_mm_s + 1e-9)
    if least > most:
        return None
    return float(min(max(middle, least), most) * quantum_mm_s)


def _nearest(speed_mm_s: float, quantum_mm_s: float) -> float:
    return float(max(round(speed_mm_s / quantum_mm_s), 1) * quantum_mm_s)
