"""Edges shared by a mesh's faces: watertightness and winding that disagrees with neighbours.

Two faces that share an edge (an edge of exactly two faces) agree when they run along it in
opposite directions: both are counter-clockwise seen from the side their normals point to
(docs/architecture.md §9). Across shared edges, the faces of each connected piece of the mesh
fall into two classes of orientation (one class if the piece is consistently wound); the faces
of the smaller class *disagree with their neighbours* (a tie: the class without the piece's
first face). A single flipped face in a sheet counts, its neighbours do not. A piece that
cannot be oriented at all (a Moebius strip) counts no face. Vertices are compared by index:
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
    """The distinct vertices (exactly equal coordinates merged) and the faces re-indexed.

    Rows are compared by their bit patterns (-0.0 made 0.0 first), sorted with ``lexsort``
    (``np.unique(axis=0)`` is ten times slower on a million-face STL).
    """
    values = np.ascontiguousarray(vertices, dtype=np.float64) + 0.0
    bits = values.view(np.int64)
    order = np.lexsort((bits[:, 2], bits[:, 1], bits[:, 0]))
    ordered = bits[order]
    new = np.r_[True, np.any(ordered[1:] != ordered[:-1], axis=1)]
    inverse = np.empty(len(values), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return values[order[new]], inverse[faces]


def edge_topology(faces: NDArray[np.int64], vertex_count: int) -> EdgeTopology:
    """Watertightness and winding agreement of ``faces`` (F, 3) over ``vertex_count`` vertices."""
    count = faces.shape[0]
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    low, high = directed.min(axis=1), directed.max(axis=1)
    keys = low * np.int64(vertex_count) + high
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    starts = np.r_[True, sorted_keys[1:] != sorted_keys[:-1]]
    uses = np.bincount(np.cumsum(starts) - 1)
    first = np.flatnonzero(starts)[uses == 2]  # the edges of exactly two faces: positions
    face_a, face_b = order[first] // 3, order[first + 1] // 3
    forward = directed[:, 0] < directed[:, 1]
    same_way = forward[order[first]] == forward[order[first + 1]]
    return EdgeTopology(
        watertight=bool(np.all(uses == 2)),
        disagreeing=_minority_class(count, face_a, face_b, same_way),
    )


def _minority_class(
    count: int, face_a: NDArray[np.int64], face_b: NDArray[np.int64], same_way: NDArray[np.bool_]
) -> NDArray[np.bool_]:
    """The faces of each piece's smaller orientation class (module docstring).

    Face f as wound is node f, flipped node f + count: faces that agree join f-g and f'-g',
    faces that run an edge the same way join f-g' and f'-g. A piece's two classes are then two
    components; f and f' in one component: the piece cannot be oriented.
    """
    a = np.concatenate((face_a, face_a + count))
    b = np.concatenate(
        (np.where(same_way, face_b + count, face_b), np.where(same_way, face_b, face_b + count))
    )
    root = connected_roots(2 * count, a, b)
    wound, flipped = root[:count], root[count:]
    orientable = wound != flipped
    piece = np.minimum(wound, flipped)
    bit = wound < flipped
    _, first_face, piece_id = np.unique(piece, return_index=True, return_inverse=True)
    ones = np.bincount(piece_id, weights=bit)
    total = np.bincount(piece_id)
    majority = np.where(2 * ones == total, bit[first_face], 2 * ones > total)
    return orientable & (bit != majority[piece_id])


def connected_roots(nodes: int, a: NDArray[np.int64], b: NDArray[np.int64]) -> NDArray[np.int64]:
    """The smallest node of each node's connected component, edges ``a[k]-b[k]``.

    Vectorised hooking and pointer jumping: each round hooks every edge's larger root onto the
    smaller one, then shortens every path to its root; a few rounds per doubling of a chain.
    """
    parent = np.arange(nodes, dtype=np.int64)
    while True:
        root_a, root_b = parent[a], parent[b]
        differ = root_a != root_b
        if not differ.any():
            return parent
        lo = np.minimum(root_a[differ], root_b[differ])
        hi = np.maximum(root_a[differ], root_b[differ])
        parent[hi] = lo  # any of the smaller roots: parents only ever decrease, no cycle
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand
