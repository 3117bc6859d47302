"""Standing with the gun on: where a program waits so that a stand keeps its film.

The reduction drops the kept points within the noise where the gun stands (at a start, a stop
or a brush switch: :mod:`twin.teach.reduction.dwell`), but a gun that stands (or crawls) while
it sprays still deposits paint, as much as it would lay on a stroke of ``v * t`` at speed ``v``.
So every stretch of samples with the gun on whose recorded speed is below the standing speed
becomes a wait with the gun on (``WaitTime`` after a stop point, docs/architecture.md §10):

- a stretch is cut into pieces that stay within the tolerance of their first sample (a crawl
  becomes several waits along its way, each where the gun stood);
- a piece shorter than :data:`MIN_STAND_S` is a hesitation within a start or stop ramp, which
  the stroke's speed level absorbs like the ramp;
- the program waits at a forced sample of the piece (the brush switch that ends it), else at its
  middle sample, never at its first one: the gun must already spray when the wait starts.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

MIN_STAND_S = 0.1
"""Shortest stand with the gun on that the program keeps as a wait [s]."""
WAIT_QUANTUM_S = 0.01
"""Waits are rounded to multiples of this [s]."""


@dataclass(frozen=True)
class Stand:
    """Where and how long the gun stood spraying.

    Attributes:
        sample: the sample the program waits at (kept as a stop point).
        wait_s: how long the gun stood there with the gun on [s] (a multiple of
            :data:`WAIT_QUANTUM_S`).

    """

    sample: int
    wait_s: float


def gun_stands(
    t_s: FloatArray,
    pos_mm: FloatArray,
    brush: NDArray[np.int64],
    standing: NDArray[np.bool_],
    forced: NDArray[np.bool_],
    tol_mm: float,
) -> tuple[Stand, ...]:
    """The stands of a recording (samples ``(N,)``, ``(N, 3)`` [mm]), in sample order.

    ``standing`` marks the samples whose recorded speed is below the standing speed,
    ``forced`` the samples the reduction keeps in place; ``tol_mm`` [mm] is the position
    tolerance of the reduction. The brush of a sample sprays until the next sample.
    """
    n = t_s.shape[0]
    spraying = standing & (brush != 0)
    stands: list[Stand] = []
    i = 0
    while i < n:
        if not spraying[i]:
            i += 1
            continue
        end = i
        while end + 1 < n and spraying[end + 1] and _within(pos_mm, i, end + 1, tol_mm):
            end += 1
        stand = _stand(t_s, forced, i, end)
        if stand is not None:
            stands.append(stand)
        i = end + 1
    return tuple(stands)


def _within(pos_mm: FloatArray, first: int, k: int, tol_mm: float) -> bool:
    return float(np.linalg.norm(pos_mm[k] - pos_mm[first])) <= tol_mm


def _stand(t_s: FloatArray, forced: NDArray[np.bool_], first: int, last: int) -> Stand | None:
    """The stand of samples ``first .. last`` (their spray lasts to sample ``last + 1``)."""
    until = min(last + 1, t_s.shape[0] - 1)
    wait_s = round(float(t_s[until] - t_s[first]) / WAIT_QUANTUM_S) * WAIT_QUANTUM_S
    if wait_s < MIN_STAND_S:
        return None
    anchors = np.flatnonzero(forced[first + 1 : until + 1]) + first + 1
    sample = int(anchors[-1]) if anchors.size else (first + until + 1) // 2
    return Stand(sample, round(wait_s, 2))
