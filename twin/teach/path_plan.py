"""The planned path of a paint program: which samples become targets, how each move runs.

:func:`plan_path` turns a recording into a :class:`PlannedPath` (docs/architecture.md §10):

1. the noise floor of the recording (:mod:`twin.teach.reduction.noise`); the reduction runs with
   the larger of the user's tolerances and that floor;
2. positions pre-filtered (centred moving average), orientations smoothed over
   :data:`ORIENTATION_WINDOW_S`, so the wrist does not wobble from one target to the next;
3. straight segments and circular arcs within the tolerances, every brush switch (and every
   taught point of a point-to-point recording) kept in place; dwell jitter dropped, but where
   the gun stood spraying a stop point with the time it stood (:mod:`twin.teach.standing_spray`);
4. per segment its role (paint where its start sample's brush is on, else travel) and speed:
   the taught speed over most of its length (ramps absorbed), clustered into a few levels
   (:mod:`twin.teach.speed_levels`), one travel speed;
5. per point its zone (:mod:`twin.teach.zone_fit`): ``fine`` where the gun stood.

Point-to-point recordings keep every taught point and get no arcs; each painted segment's
taught speed is its length over the time between its two points (the replay of a recording
moves the gun between the taught points at the operator's click timing).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from twin.teach.recording_events import brush_switches
from twin.teach.reduction import (
    NoiseFloor,
    ReducedPath,
    ReductionConfig,
    circle_through,
    drop_dwell,
    estimate_noise_floor,
    prefilter_moving_average,
    reduce_path,
    smooth_orientation,
)
from twin.teach.speed_levels import quantise_speeds, segment_speeds_mm_s, speed_levels
from twin.teach.standing_spray import gun_stands
from twin.teach.zone_fit import fit_zones

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.int64]

ORIENTATION_WINDOW_S = 0.2
"""Window of the orientation smoothing of continuous recordings [s]."""
STANDING_MM_S = 20.0
"""Below this recorded speed the gun stands [mm/s] (measured over :data:`SPEED_WINDOW_S`)."""
SPEED_WINDOW_S = 0.1
"""Span of the centred chord a sample's recorded speed is measured over [s]."""


@dataclass(frozen=True)
class PlanSettings:
    """What :func:`plan_path` needs to know.

    Attributes:
        reduction: the user's tolerances and the segment cap.
        prefilter_window: samples of the position pre-filter (odd; 1 = none).
        point_to_point: every sample is a taught point (kept, no arcs, no smoothing).
        paint_speed_mm_s: a fixed paint speed [mm/s], or None for the taught timing.
        travel_speed_mm_s: the one travel speed [mm/s].
        speed_quantum_mm_s: speeds are rounded to multiples of this [mm/s].
        max_speeds: most paint speed levels.
        speed_tol_pct: film error allowed against the taught speed [%].
        max_zone: the largest fly-by zone.
        arcs: fit circular arcs (else straight segments only).

    """

    reduction: ReductionConfig
    prefilter_window: int
    point_to_point: bool
    paint_speed_mm_s: float | None
    travel_speed_mm_s: float
    speed_quantum_mm_s: float
    max_speeds: int
    speed_tol_pct: float
    max_zone: str
    arcs: bool = True


@dataclass(frozen=True, eq=False)
class PlannedPath:
    """The path a program runs, over the K kept samples of a recording.

    Attributes:
        kept: indices of the kept samples, shape (K,).
        via: per segment ``kept[j] -> kept[j+1]`` the sample of its circle point, or -1 for a
            straight segment, shape (K-1,).
        speed_mm_s: per segment its programmed speed [mm/s], shape (K-1,).
        paint: per segment whether it paints (its start sample's brush is on), shape (K-1,).
        zone: per kept point the zone of the move ending there, K names.
        wait_s: per kept point how long the program waits there with the gun on [s] (0: it
            goes on), shape (K,).
        pos_mm: the smoothed positions [mm] the targets take, shape (N, 3).
        quat: the smoothed orientations, shape (N, 4).
        noise_floor: the recording's jitter.
        tol_mm: the position tolerance the reduction used [mm].
        tol_deg: the orientation tolerance it used [deg].
        speed_error_pct: the largest film error of a speed level [%].

    """

    kept: IndexArray
    via: IndexArray
    speed_mm_s: FloatArray
    paint: NDArray[np.bool_]
    zone: tuple[str, ...]
    wait_s: FloatArray
    pos_mm: FloatArray
    quat: FloatArray
    noise_floor: NoiseFloor
    tol_mm: float
    tol_deg: float
    speed_error_pct: float


def plan_path(
    t_s: FloatArray,
    pos_mm: FloatArray,
    quat: FloatArray,
    brush: NDArray[np.int64],
    settings: PlanSettings,
) -> PlannedPath:
    """Plan the program's path of a recording (samples ``(N,)``, ``(N, 3)`` [mm], ``(N, 4)``).

    Raises:
        InvalidInputError: bad shapes or settings.

    """
    # Taught points are not a sampled signal: they have no jitter to measure.
    floor = NoiseFloor(0.0, 0.0) if settings.point_to_point else estimate_noise_floor(pos_mm, quat)
    user = settings.reduction
    config = ReductionConfig(
        max(user.tol_mm, floor.pos_mm), max(user.tol_deg, floor.ori_deg), user.max_segment_mm
    )
    switches = brush_switches(brush)
    forced = switches.copy()
    pos, q = pos_mm, quat
    if settings.point_to_point:
        forced[:] = True
    else:
        pos, q = prefilter_moving_average(pos, q, settings.prefilter_window)
        q = smooth_orientation(q, _odd_window(t_s, ORIENTATION_WINDOW_S))
    standing = _standing(t_s, pos)
    # Taught points are where the operator clicked: the replay moves on between them.
    stands = (
        ()
        if settings.point_to_point
        else gun_stands(t_s, pos, brush, standing, forced, config.tol_mm)
    )
    forced[[stand.sample for stand in stands]] = True
    arcs = settings.arcs and not settings.point_to_point
    reduced = reduce_path(pos, q, t_s, config, forced, arcs=arcs)
    if not settings.point_to_point:
        reduced = drop_dwell(pos, q, reduced, forced, config)
    kept, via = reduced.kept, reduced.via
    paint = brush[kept[:-1]] != 0
    lengths, d_in, d_out = _segment_geometry(pos, reduced)
    speed, error = _speeds(t_s, pos, brush, reduced, lengths, paint, settings)
    wait_s = np.zeros(kept.size)
    wait_s[np.searchsorted(kept, [stand.sample for stand in stands])] = [
        stand.wait_s for stand in stands
    ]
    switch = switches[kept] & ~settings.point_to_point
    stop = wait_s > 0
    stop[[0, -1]] = True
    if settings.point_to_point:
        stop |= switches[kept]
    else:
        stop |= standing[kept]
    zones = fit_zones(d_in, d_out, lengths, stop, switch & ~stop, config.tol_mm, settings.max_zone)
    return PlannedPath(
        kept, via, speed, paint, zones, wait_s, pos, q, floor, config.tol_mm, config.tol_deg, error
    )


def _odd_window(t_s: FloatArray, span_s: float) -> int:
    """The odd number of samples spanning about ``span_s`` [s] at the median sample rate."""
    if t_s.shape[0] < 3:
        return 1
    dt = float(np.median(np.diff(t_s)))
    n = round(span_s / dt) if dt > 0 else 1
    n = min(max(n, 1), t_s.shape[0])
    return n if n % 2 == 1 else n - 1


def _segment_geometry(
    pos: FloatArray, reduced: ReducedPath
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per segment its length [mm] and unit directions at its end and its start."""
    kept, via = reduced.kept, reduced.via
    a, b = pos[kept[:-1]], pos[kept[1:]]
    chord = b - a
    lengths = np.linalg.norm(chord, axis=1)
    d_in, d_out = chord.copy(), chord.copy()
    for j in np.flatnonzero(via >= 0):
        circle = circle_through(a[j], pos[via[j]], b[j])
        if circle is None:
            continue
        lengths[j] = circle.length_mm
        # tangents: perpendicular to the radius, in the direction of travel
        d_out[j] = circle.e2
        end = circle.end_rad
        d_in[j] = -math.sin(end) * circle.e1 + math.cos(end) * circle.e2
    return lengths, _unit(d_in), _unit(d_out)


def _unit(v: FloatArray) -> FloatArray:
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 1e-12)


def _sample_speeds_mm_s(t_s: FloatArray, pos: FloatArray) -> FloatArray:
    """Per sample the recorded speed [mm/s]: the centred chord over :data:`SPEED_WINDOW_S`."""
    n = t_s.shape[0]
    if n < 2:
        return np.zeros(n)
    half = max(_odd_window(t_s, SPEED_WINDOW_S) // 2, 1)
    lo = np.clip(np.arange(n) - half, 0, n - 1)
    hi = np.clip(np.arange(n) + half, 0, n - 1)
    span = t_s[hi] - t_s[lo]
    dist = np.linalg.norm(pos[hi] - pos[lo], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(span > 0, dist / np.where(span > 0, span, 1.0), 0.0)


def _standing(t_s: FloatArray, pos: FloatArray) -> NDArray[np.bool_]:
    """Per sample whether the gun stood (recorded speed below :data:`STANDING_MM_S`)."""
    return _sample_speeds_mm_s(t_s, pos) < STANDING_MM_S


def _taught_speeds_mm_s(t_s: FloatArray, pos: FloatArray, kept: IndexArray) -> FloatArray:
    """Per segment the speed the gun moved at over most of its length [mm/s] (nan: it stood).

    The distance-weighted median of the recorded speed of its samples: a segment that starts
    or ends in a ramp takes its cruise speed, the speed of most of the film it lays.
    """
    speed = _sample_speeds_mm_s(t_s, pos)
    step = np.concatenate((np.linalg.norm(np.diff(pos, axis=0), axis=1), [0.0]))
    out = np.full(kept.size - 1, np.nan)
    for j, (a, b) in enumerate(zip(kept[:-1].tolist(), kept[1:].tolist(), strict=True)):
        v, w = speed[a:b], step[a:b]
        if b > a and float(np.sum(w)) > 0.0 and float(np.max(v)) >= STANDING_MM_S:
            order = np.argsort(v)
            cum = np.cumsum(w[order])
            out[j] = float(v[order][int(np.searchsorted(cum, 0.5 * cum[-1]))])
    return out


def _speeds(
    t_s: FloatArray,
    pos: FloatArray,
    brush: NDArray[np.int64],
    reduced: ReducedPath,
    lengths: FloatArray,
    paint: NDArray[np.bool_],
    settings: PlanSettings,
) -> tuple[FloatArray, float]:
    """Per segment the programmed speed [mm/s], and the largest film error of a level [%]."""
    kept = reduced.kept
    travel = float(
        quantise_speeds(
            [settings.travel_speed_mm_s], settings.speed_quantum_mm_s, settings.travel_speed_mm_s
        )[0]
    )
    speed = np.full(kept.size - 1, travel)
    if settings.paint_speed_mm_s is not None:
        speed[paint] = settings.paint_speed_mm_s
        return speed, 0.0
    if settings.point_to_point:
        # Between taught points the gun moves at one speed: no ramps to absorb.
        taught = segment_speeds_mm_s(pos, t_s, kept)
        stroke = np.where(paint, np.arange(paint.size), -1)
    else:
        taught = _taught_speeds_mm_s(t_s, pos, kept)
        starts = np.concatenate(([True], (brush[kept[1:-1]] != brush[kept[:-2]]) | ~paint[:-1]))
        stroke = np.where(paint, np.cumsum(starts & paint) - 1, -1)
    levels = speed_levels(
        taught,
        lengths,
        stroke,
        settings.max_speeds,
        settings.speed_tol_pct,
        settings.speed_quantum_mm_s,
    )
    known = np.isfinite(levels.speed_mm_s)
    speed[paint & known] = levels.speed_mm_s[paint & known]
    # A painted segment without moving time (the gun stood): the middle level.
    middle = levels.levels_mm_s[len(levels.levels_mm_s) // 2] if levels.levels_mm_s else travel
    speed[paint & ~known] = middle
    return speed, levels.max_error_pct
