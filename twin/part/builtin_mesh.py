"""The built-in parts as triangle meshes (mm, work-object frame, normals to the painted side).

Each analytic patch of a built-in part (``twin.paint.workpieces``, docs/architecture.md §9)
becomes triangles with the patch's real outline: a rectangle is two triangles, a cylinder segment
a strip of quads along its axis, fine enough that no chord lies more than ``chord_mm`` from the
arc (default :data:`CHORD_TOLERANCE_MM`). Faces are counter-clockwise about the patch's normal,
so every face normal points to the painted side; a face is painted when its patch is.
"""

import itertools
import math
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from twin.exceptions import InvalidInputError
from twin.paint import CylinderPatch, PlanarPatch, SurfacePatch, load_workpiece

# Largest distance of a chord of a built-in cylinder segment from its arc [mm]: well below the
# 0.5 mm the raster and the mesh deposition need, and a face normal within 1.1 deg of the
# surface's on the curved panel (R 600 mm).
CHORD_TOLERANCE_MM = 0.1


@dataclass(frozen=True, eq=False)
class PartMesh:
    """A part as a triangle mesh with the faces to be painted.

    Attributes:
        name: the part name.
        mesh: the triangles [mm] in the work-object frame, normals to the painted side.
        painted_faces: whether each face is to be painted (F,).

    """

    name: str
    mesh: trimesh.Trimesh
    painted_faces: NDArray[np.bool_]


def _planar(patch: PlanarPatch) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    origin = np.asarray(patch.origin_mm, float)
    e1 = np.asarray(patch.e1, float) * patch.length1_mm
    e2 = np.asarray(patch.e2, float) * patch.length2_mm
    vertices = np.stack((origin, origin + e1, origin + e1 + e2, origin + e2))
    return vertices, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)


def cylinder_segments(radius_mm: float, span_deg: float, chord_mm: float) -> int:
    """Chords that approximate an arc of ``span_deg`` within ``chord_mm`` of it [mm].

    Raises:
        InvalidInputError: ``chord_mm`` is not positive.

    """
    if not (math.isfinite(chord_mm) and chord_mm > 0):
        raise InvalidInputError(f"chord tolerance {chord_mm} mm: must be > 0")
    # A chord spanning the angle phi lies R (1 - cos(phi/2)) from its arc at the middle.
    largest_rad = 2.0 * math.acos(max(1.0 - chord_mm / radius_mm, -1.0))
    return max(1, math.ceil(math.radians(span_deg) / largest_rad))


def _cylinder(
    patch: CylinderPatch, chord_mm: float
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    # Vertices on the quarter angles inside the span too, so the bounds are the arc's own.
    lo, hi = patch.theta_min_deg, patch.theta_max_deg
    quarters = [90.0 * q for q in range(math.ceil(lo / 90.0), math.floor(hi / 90.0) + 1)]
    stops = sorted({lo, hi, *quarters})
    pieces = [
        np.linspace(a, b, cylinder_segments(patch.radius_mm, b - a, chord_mm) + 1)[:-1]
        for a, b in itertools.pairwise(stops)
    ]
    theta = np.radians(np.concatenate((*pieces, [hi])))
    count = len(theta) - 1
    radial = np.stack((np.sin(theta), np.zeros_like(theta), np.cos(theta)), axis=-1)
    ring = np.asarray(patch.centre_mm, float) + patch.radius_mm * radial
    along = np.array([0.0, patch.length_mm, 0.0])
    vertices = np.concatenate((ring, ring + along))  # k: y = 0, count + 1 + k: y = length
    k = np.arange(count)
    top = k + count + 1
    # d/dtheta x d/dy points away from the axis: (k, k+1, top k+1) is counter-clockwise outside.
    faces = np.concatenate(
        (np.stack((k, k + 1, top + 1), 1), np.stack((k, top + 1, top), 1))
    ).astype(np.int64)
    return vertices, faces


def patch_triangles(
    patch: SurfacePatch, chord_mm: float = CHORD_TOLERANCE_MM
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertices (V, 3) [mm] and faces (F, 3) of one analytic patch.

    Raises:
        InvalidInputError: a patch kind without a mesh, or a bad chord tolerance.

    """
    if isinstance(patch, PlanarPatch):
        return _planar(patch)
    if isinstance(patch, CylinderPatch):
        return _cylinder(patch, chord_mm)
    raise InvalidInputError(f"patch {patch.name}: no mesh for a {type(patch).__name__}")


def builtin_mesh(name: str, chord_mm: float = CHORD_TOLERANCE_MM) -> PartMesh:
    """The built-in part ``name`` as a mesh (shared patch edges merged into one vertex).

    Raises:
        InvalidInputError: unknown part (the message lists the built-in ones).

    """
    workpiece = load_workpiece(name)
    vertices, faces, painted = [], [], []
    offset = 0
    for patch in workpiece.patches:
        v, f = patch_triangles(patch, chord_mm)
        vertices.append(v)
        faces.append(f + offset)
        painted.append(np.full(len(f), patch.painted))
        offset += len(v)
    mesh = trimesh.Trimesh(np.concatenate(vertices), np.concatenate(faces), process=False)
    mesh.merge_vertices()
    return PartMesh(name, mesh, np.concatenate(painted))
