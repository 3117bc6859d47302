"""The figures of ``twin part info``: size, closure, winding and cell count of a mesh part."""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from twin.exceptions import InvalidInputError
from twin.paint import DEFAULT_MESH_CELL_MM, MeshSurface
from twin.part.definition import PartDefinition
from twin.part.face_geometry import face_areas
from twin.part.mesh_topology import edge_topology


def mesh_cell_count(
    vertices_mm: NDArray[np.float64], faces: NDArray[np.int64], cell_mm: float
) -> int:
    """The number of surface cells a mesh is cut into at ``cell_mm`` [mm].

    The count of ``twin.paint``'s own subdivision (:class:`twin.paint.MeshSurface`: each face
    into k^2 similar triangles, k = ceil(longest edge / cell_mm)), counted without the cells.

    Raises:
        InvalidInputError: ``cell_mm`` is not a finite number > 0.

    """
    if not (math.isfinite(cell_mm) and cell_mm > 0):
        raise InvalidInputError(f"cell_mm = {cell_mm!r}: must be a finite number > 0 [mm]")
    painted = np.ones(faces.shape[0], dtype=bool)
    return MeshSurface(vertices_mm, faces, painted, cell_mm).cell_count


@dataclass(frozen=True)
class PartInfo:
    """What ``twin part info`` reports about a mesh part.

    Attributes:
        name: the part name.
        triangles: face count.
        area_mm2: total surface area [mm^2].
        painted_area_mm2: area of the faces to paint (the mask's complement) [mm^2].
        bounds_mm: (min, max) corners in the work-object frame [mm].
        watertight: every edge is shared by exactly two faces.
        inconsistent_normals_pct: share of faces whose winding disagrees with their
            neighbours across shared edges [%].
        cell_mm: the cell size of ``cells`` [mm].
        cells: surface cells at ``cell_mm``.
        target_um: NDFT of the coating spec [um].

    """

    name: str
    triangles: int
    area_mm2: float
    painted_area_mm2: float
    bounds_mm: tuple[tuple[float, ...], tuple[float, ...]]
    watertight: bool
    inconsistent_normals_pct: float
    cell_mm: float
    cells: int
    target_um: float

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``twin part info --json`` (docs/architecture.md §5)."""
        return {
            "name": self.name,
            "triangles": self.triangles,
            "area_mm2": round(self.area_mm2, 3),
            "painted_area_mm2": round(self.painted_area_mm2, 3),
            "bounds_mm": [[round(v, 3) for v in corner] for corner in self.bounds_mm],
            "watertight": self.watertight,
            "inconsistent_normals_pct": round(self.inconsistent_normals_pct, 3),
            "cell_mm": self.cell_mm,
            "cells": self.cells,
            "target_um": self.target_um,
        }


def part_info(part: PartDefinition, cell_mm: float = DEFAULT_MESH_CELL_MM) -> PartInfo:
    """The figures of the mesh part ``part`` (cells at ``cell_mm`` [mm]).

    Raises:
        InvalidInputError: a built-in part (it has no mesh), or a bad ``cell_mm``.

    """
    if part.mesh is None:
        raise InvalidInputError(
            f"part {part.name!r} is a built-in analytic part: it has no mesh to report on"
        )
    vertices = np.asarray(part.mesh.vertices, dtype=np.float64)
    faces = np.asarray(part.mesh.faces, dtype=np.int64)
    areas = face_areas(vertices, faces)
    painted = np.ones(len(faces), bool) if part.painted_faces is None else part.painted_faces
    topology = edge_topology(faces, vertices.shape[0])
    return PartInfo(
        name=part.name,
        triangles=int(faces.shape[0]),
        area_mm2=float(areas.sum()),
        painted_area_mm2=float(areas[painted].sum()),
        bounds_mm=(tuple(vertices.min(axis=0).tolist()), tuple(vertices.max(axis=0).tolist())),
        watertight=topology.watertight,
        inconsistent_normals_pct=100.0 * topology.disagreeing_share,
        cell_mm=float(cell_mm),
        cells=mesh_cell_count(vertices, faces, cell_mm),
        target_um=part.target_um,
    )
