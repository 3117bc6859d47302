"""Edges shared by a mesh's faces: watertightness and winding that disagrees with neighbours.

Two faces that share an edge agree when they run along it in opposite directions (both
counter-clockwise seen from the side their normals point to, docs/architecture.md §9). A face
*disagrees with its neighbours* when more than half of its shared edges (edges used by exactly
two faces) are run in the same direction by the neighbour: a single flipped face in a sheet
counts, its three neighbours (one bad edge of three) do not. Vertices are compared by index:
merge duplicate vertices first (:func:`merged_vertices`), as an STL file repeats them per face.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class EdgeTopology:
    """What the shared edges say about a mesh.

    Attributes:
        watertight: every edge is used by exactly two faces (a closed surface).
        disagreeing: per face (F,), whether it disagrees with its neighbours (module docstring).

    """

    watertight: bool
    disagreeing: NDArray[np.bool_]

    @property
    def disagreeing_share(self) -> float:
        """Share of the faces that disagree with their neighbours (0..1)."""
        return float(self.disagreeing.mean()) if self.disagreeing.size else 0.0


def merged_vertices(
    vertices: NDArray[np.float64], faces: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The distinct vertices (exactly equal coordinates merged) and the faces re-indexed."""
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    return unique, inverse.ravel()[faces]


def edge_topology(faces: NDArray[np.int64], vertex_count: int) -> EdgeTopology:
    """Watertightness and winding agreement of ``faces`` (F, 3) over ``vertex_count`` vertices."""
    count = faces.shape[0]
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    low, high = directed.min(axis=1), directed.max(axis=1)
    keys = low * np.int64(vertex_count) + high
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    starts = np.r_[True, sorted_keys[1:] != sorted_keys[:-1]]
    group = np.cumsum(starts) - 1
    uses = np.bincount(group)
    pair = uses[group] == 2
    index = np.arange(order.size)
    partner = np.clip(np.where(starts, index + 1, index - 1), 0, order.size - 1)
    forward = (directed[:, 0] < directed[:, 1])[order]
    same_way = pair & (forward == forward[partner])
    bad = np.empty(order.size, dtype=bool)
    shared = np.empty(order.size, dtype=bool)
    bad[order] = same_way
    shared[order] = pair
    bad_per_face = bad.reshape(count, 3).sum(axis=1)
    shared_per_face = shared.reshape(count, 3).sum(axis=1)
    return EdgeTopology(
        watertight=bool(np.all(uses == 2)),
        disagreeing=2 * bad_per_face > shared_per_face,
    )
