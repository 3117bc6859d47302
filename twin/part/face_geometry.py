"""Per-face geometry of a triangle mesh: cross products (area and normal), centroids."""

import numpy as np
from numpy.typing import NDArray


def face_cross(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    """``(v1 - v0) x (v2 - v0)`` per face (F, 3): twice its area along its own normal."""
    corners = vertices[faces]
    return np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])


def face_areas(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    """Area of each face (F,) [units of ``vertices`` squared]."""
    return 0.5 * np.linalg.norm(face_cross(vertices, faces), axis=1)


def face_centroids(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    """Centroid of each face (F, 3)."""
    return vertices[faces].mean(axis=1)


def longest_edges(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    """Length of each face's longest edge (F,)."""
    corners = vertices[faces]
    edges = corners[:, [1, 2, 0]] - corners
    return np.sqrt((edges**2).sum(axis=2).max(axis=1))
