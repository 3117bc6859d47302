"""The checks a mesh passes before it becomes a part (docs/architecture.md §5, ``twin part``).

Errors (the part cannot be used): no triangles, more than :data:`MAX_TRIANGLES`, a vertex that is
not finite, no face with an area, a part larger than the booth (wrong units: the message says
which units would fit). Warnings (the part is used): degenerate or zero-area faces (dropped,
with their count and the first one's index), faces whose winding disagrees with their neighbours
(:mod:`twin.part.mesh_topology`; the painted side follows each face's own normal), a part
smaller than :data:`SMALL_PART_MM` (probably wrong units too). Face and vertex indices are those
of the file (zero-based; a glTF scene's meshes one after another).
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from twin.exceptions import FileFormatError
from twin.part.face_geometry import face_areas, longest_edges
from twin.part.mesh_topology import EdgeTopology, edge_topology, merged_vertices
from twin.units import LENGTH_UNITS_MM, length_to_mm

MAX_TRIANGLES = 5_000_000
"""The most triangles a part may have."""
BOOTH_SIZE_MM = 8000.0
"""The booth's extent [mm] (its floor is 8 x 8 m): no part is larger."""
SMALL_PART_MM = 10.0
"""A part smaller than this [mm] is warned about (a part in metres imported as mm)."""
DEGENERATE_AREA_RATIO = 1e-9
"""A face whose area is below this times its longest edge squared has no area (a sliver)."""


@dataclass(frozen=True, eq=False)
class CheckedMesh:
    """A mesh that passed the checks: in mm, duplicate vertices merged, degenerate faces dropped.

    Attributes:
        vertices_mm: vertex positions (V, 3) [mm].
        faces: vertex indices (F, 3), in the file's order less the dropped faces.
        topology: watertightness and winding agreement of ``faces``.
        warnings: what was dropped or looks wrong, one sentence each.

    """

    vertices_mm: NDArray[np.float64]
    faces: NDArray[np.int64]
    topology: EdgeTopology
    warnings: tuple[str, ...]


def check_triangle_count(count: int, where: str) -> None:
    """Refuse a mesh of no triangles or more than :data:`MAX_TRIANGLES`.

    Raises:
        FileFormatError: naming ``where`` and the count.

    """
    if count == 0:
        raise FileFormatError(where, None, "empty mesh: it holds no triangles")
    if count > MAX_TRIANGLES:
        raise FileFormatError(
            where,
            None,
            f"{count:,} triangles: a part may have at most {MAX_TRIANGLES:,} (decimate the "
            "mesh in your CAD tool)",
        )


def check_mesh(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], units: str, where: str
) -> CheckedMesh:
    """Check a mesh read from ``where`` in ``units`` and return it in mm (module docstring).

    Raises:
        FileFormatError: an error of the module docstring, naming ``where`` (and the vertex or
            face index where there is one).

    """
    check_triangle_count(int(faces.shape[0]), where)
    finite = np.isfinite(vertices).all(axis=1)
    if not finite.all():
        first = int(np.flatnonzero(~finite)[0])
        raise FileFormatError(
            where,
            None,
            f"vertex {first} is {_point(vertices[first])}: every coordinate must be finite "
            f"({int((~finite).sum())} of the {finite.size} vertices are not)",
        )
    vertices_mm = length_to_mm(vertices, units)
    warnings = list(_size_warnings(vertices, units, where))
    vertices_mm, faces = merged_vertices(vertices_mm, faces)
    degenerate = _degenerate(vertices_mm, faces)
    if degenerate.all():
        raise FileFormatError(where, None, "no face has an area (every face is degenerate)")
    if degenerate.any():
        first = int(np.flatnonzero(degenerate)[0])
        warnings.append(
            f"{int(degenerate.sum())} degenerate or zero-area faces dropped (the first: face "
            f"{first})"
        )
        faces = faces[~degenerate]
    topology = edge_topology(faces, vertices_mm.shape[0])
    if topology.disagreeing.any():
        first = int(np.flatnonzero(~degenerate)[topology.disagreeing][0])
        warnings.append(
            f"inconsistent normals: {100.0 * topology.disagreeing_share:.2f} % of the faces "
            f"(the first: face {first}) disagree with their neighbours across shared edges; "
            "the painted side follows each face's own normal"
        )
    return CheckedMesh(vertices_mm, faces, topology, tuple(warnings))


def _size_warnings(vertices: NDArray[np.float64], units: str, where: str) -> list[str]:
    """The size check: an error beyond the booth, a warning below :data:`SMALL_PART_MM`."""
    extent = float(np.ptp(vertices, axis=0).max())
    size_mm = extent * LENGTH_UNITS_MM[units]
    fitting = [
        u for u, mm in LENGTH_UNITS_MM.items() if SMALL_PART_MM <= extent * mm <= BOOTH_SIZE_MM
    ]
    hint = (
        f"in {' or '.join(repr(u) for u in fitting)} it would be "
        + " or ".join(f"{extent * LENGTH_UNITS_MM[u]:,.0f} mm" for u in fitting)
        + f": import it with --units {fitting[0]}"
        if fitting
        else "no unit (mm, m, in) makes it fit"
    )
    if size_mm > BOOTH_SIZE_MM:
        raise FileFormatError(
            where,
            None,
            f"the part is {size_mm:,.0f} mm across in {units!r}, larger than the booth "
            f"({BOOTH_SIZE_MM:,.0f} mm): wrong units? {hint}",
        )
    if size_mm < SMALL_PART_MM:
        return [f"the part is only {size_mm:.3g} mm across in {units!r}: wrong units? {hint}"]
    return []


def _degenerate(vertices_mm: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Faces with a repeated vertex or (next to) no area (:data:`DEGENERATE_AREA_RATIO`)."""
    longest = longest_edges(vertices_mm, faces)
    area = face_areas(vertices_mm, faces)
    repeated = (
        (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    )
    return repeated | (area <= DEGENERATE_AREA_RATIO * longest**2)


def _point(point: NDArray[np.float64]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in point) + ")"
