"""Triangle meshes for the mesh-paint tests: parametric sheets made of grid triangles."""

import numpy as np


def sheet(points_mm):
    """Triangles over a grid of points (n1, n2, 3): normal (d/di x d/dj), two per grid square."""
    points = np.asarray(points_mm, float)
    n1, n2 = points.shape[:2]
    index = np.arange(n1 * n2).reshape(n1, n2)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    faces = np.concatenate((np.stack((a, b, c), axis=1), np.stack((a, c, d), axis=1)))
    return points.reshape(-1, 3), faces


def rectangle(origin_mm, e1_mm, e2_mm, n1, n2):
    """A flat rectangle ``origin + s e1 + t e2`` (0 <= s, t <= 1), n1 x n2 grid squares."""
    s, t = np.meshgrid(np.linspace(0.0, 1.0, n1 + 1), np.linspace(0.0, 1.0, n2 + 1), indexing="ij")
    origin, e1, e2 = (np.asarray(v, float) for v in (origin_mm, e1_mm, e2_mm))
    return sheet(origin + s[..., None] * e1 + t[..., None] * e2)


def cylinder_segment(n_theta, n_y):
    """The curved panel as triangles: R 600, -40..40 deg about the axis (400, y, -600), y 0..700."""
    theta, y = np.meshgrid(
        np.radians(np.linspace(-40.0, 40.0, n_theta + 1)),
        np.linspace(0.0, 700.0, n_y + 1),
        indexing="ij",
    )
    points = np.stack((400.0 + 600.0 * np.sin(theta), y, -600.0 + 600.0 * np.cos(theta)), axis=-1)
    return sheet(points)


def merge(*meshes):
    """One mesh (vertices, faces) from several."""
    vertices, faces, offset = [], [], 0
    for v, f in meshes:
        vertices.append(v)
        faces.append(f + offset)
        offset += v.shape[0]
    return np.concatenate(vertices), np.concatenate(faces)
