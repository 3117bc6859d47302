"""Where a painted straight move would ask a joint for more than its speed: split it there.

A controller plans a move at one cruise speed and lowers it where a joint would exceed its
speed limit; the twin lowers it over the whole move (docs/architecture.md §10). A stroke that
comes close to the stretched arm or the wrist singularity near one of its ends would then run
slower over its whole length and lay a heavier film than the recording's. So the builder
samples every painted straight move every :data:`GRID_MM` along the robot's joint path, finds
the steps on which the joints cannot keep the move's speed, and splits the move
:data:`SPLIT_MARGIN_MM` outside that stretch: only the piece that must be slow is slow, the
rest keeps the taught speed. A piece shorter than :data:`MIN_PIECE_MM` is not split off.
"""

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.rotations import quat_slerp

FloatArray = NDArray[np.float64]

GRID_MM = 2.0
"""Step of the sampled move [mm] (the controller plans on the same grid)."""
SPLIT_MARGIN_MM = 10.0
"""Distance of a split point from the slow stretch [mm]: room for the corner path there."""
MIN_PIECE_MM = 20.0
"""Shortest piece at the move's own speed that a split makes [mm]."""


def sample_move(
    start_mm: FloatArray, start_quat: FloatArray, end_mm: FloatArray, end_quat: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Poses ``(m, 3)`` [mm], ``(m, 4)`` along a straight move at about :data:`GRID_MM` steps.

    Positions on the line, orientations the SLERP of the ends (as the robot moves).
    """
    length = float(np.linalg.norm(end_mm - start_mm))
    s = np.linspace(0.0, 1.0, max(math.ceil(length / GRID_MM), 1) + 1)
    return start_mm + s[:, None] * (end_mm - start_mm), quat_slerp(start_quat, end_quat, s)


def slow_splits(limit_mm_s: ArrayLike, speed_mm_s: float, length_mm: float) -> tuple[float, ...]:
    """Fractions in (0, 1) along a straight move where to split it (none: keep it whole).

    Every stretch of steps on which the joints cannot keep ``speed_mm_s`` becomes a piece of
    its own, :data:`SPLIT_MARGIN_MM` longer on each side; stretches closer than
    :data:`MIN_PIECE_MM` to each other or to an end of the move join it.

    Args:
        limit_mm_s: per equal step of the move the highest TCP speed its joints allow [mm/s],
            shape (m,).
        speed_mm_s: the move's programmed speed [mm/s].
        length_mm: the move's length [mm].

    """
    limit = np.asarray(limit_mm_s, dtype=np.float64)
    slow = np.concatenate(([False], limit < speed_mm_s, [False]))
    edges = np.flatnonzero(np.diff(slow.astype(np.int8)))
    if edges.size == 0 or length_mm <= 0.0:
        return ()
    margin, least = SPLIT_MARGIN_MM / length_mm, MIN_PIECE_MM / length_mm
    pieces: list[list[float]] = []
    starts, ends = edges[::2] / limit.size - margin, edges[1::2] / limit.size + margin
    for lo, hi in zip(starts.tolist(), ends.tolist(), strict=True):
        if pieces and lo - pieces[-1][1] < least:
            pieces[-1][1] = hi
        else:
            pieces.append([lo, hi])
    # a cut before a slow piece leaves MIN_PIECE_MM at speed before it, one after it after it
    cuts = [(lo, least <= lo < 1.0) for lo, _ in pieces] + [
        (hi, 0.0 < hi <= 1.0 - least) for _, hi in pieces
    ]
    return tuple(sorted(float(s) for s, keep in cuts if keep))
