"""Small meshes written as files for the part tests (made here, no third-party CAD)."""

from pathlib import Path

import numpy as np
import trimesh


def grid_sheet(
    size_mm: tuple[float, float] = (1000.0, 700.0), cells: tuple[int, int] = (10, 7)
) -> tuple[np.ndarray, np.ndarray]:
    """A flat sheet in z = 0 facing +z (counter-clockwise seen from +z), two triangles a cell."""
    nx, ny = cells
    xs = np.linspace(0.0, size_mm[0], nx + 1)
    ys = np.linspace(0.0, size_mm[1], ny + 1)
    vx, vy = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.column_stack((vx.ravel(), vy.ravel(), np.zeros(vx.size)))
    index = np.arange(vx.size).reshape(nx + 1, ny + 1)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    faces = np.concatenate((np.column_stack((a, b, c)), np.column_stack((a, c, d))))
    return vertices, faces


def write_mesh(
    path: Path, vertices: np.ndarray, faces: np.ndarray, file_type: str | None = None
) -> Path:
    """Write ``vertices``/``faces`` with trimesh (the format from the suffix, or ``file_type``)."""
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    data = mesh.export(file_type=file_type or path.suffix[1:])
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    return path


def box_mesh(extents_mm: tuple[float, float, float] = (600.0, 400.0, 300.0)) -> trimesh.Trimesh:
    """A closed box (outward normals) centred on the origin."""
    return trimesh.creation.box(extents_mm)
