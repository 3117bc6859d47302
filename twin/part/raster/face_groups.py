"""Face groups: the painted faces split by the work-object axis their normal is closest to.

Each group (``+x``, ``-x``, ``+y``, ``-y``, ``+z``, ``-z``) is rastered on its own, from the
side its axis points to (docs/raster.md): a box's top and its four sides are five groups; a
panel curved by up to 45 deg from its axis stays one. The group's own vertex normals (angle
weighted over its faces only) give the smooth normal the gun follows, so a face of another group
across an edge never tilts it.
"""

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError

AXES: dict[str, tuple[float, float, float]] = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}


@dataclass(frozen=True, eq=False)
class FaceGroup:
    """Painted faces whose normals lie closest to one work-object axis.

    Attributes:
        name: the axis name (``+z``, ...).
        axis: that axis, unit (3,).
        faces: indices of the group's faces in the mesh (G,).
        normal: the group's area-weighted mean normal, unit (3,).
        area_mm2: the group's area [mm^2].
        vertex_normals: unit normals (V, 3) of the mesh's vertices over this group's faces
            (zero at vertices the group does not use).

    """

    name: str
    axis: NDArray[np.float64]
    faces: NDArray[np.int64]
    normal: NDArray[np.float64]
    area_mm2: float
    vertex_normals: NDArray[np.float64]

    def normals_at(self, mesh: trimesh.Trimesh, faces: ArrayLike, points_mm: ArrayLike) -> NDArray:
        """Smooth unit normals (N, 3) at points on the given faces (barycentric blend)."""
        faces = np.asarray(faces, dtype=np.int64)
        triangles = mesh.triangles[faces]
        weights = trimesh.triangles.points_to_barycentric(triangles, np.asarray(points_mm, float))
        blend = np.einsum("nk,nkj->nj", weights, self.vertex_normals[mesh.faces[faces]])
        length = np.linalg.norm(blend, axis=1, keepdims=True)
        flat = mesh.face_normals[faces]
        return np.where(length > 1e-9, blend / np.maximum(length, 1e-12), flat)


def face_groups(mesh: trimesh.Trimesh, painted_faces: ArrayLike) -> tuple[FaceGroup, ...]:
    """The face groups of the painted faces, largest area first.

    Raises:
        InvalidInputError: ``painted_faces`` is not one flag per face, or no face is painted.

    """
    painted = np.asarray(painted_faces, dtype=bool)
    if painted.shape != (len(mesh.faces),):
        raise InvalidInputError(
            f"painted faces: shape {painted.shape}, expected one flag per face ({len(mesh.faces)},)"
        )
    areas = mesh.area_faces
    painted &= areas > 0
    if not painted.any():
        raise InvalidInputError("the part has no painted face of non-zero area to raster")
    names = list(AXES)
    axes = np.array([AXES[name] for name in names])
    nearest = np.argmax(mesh.face_normals @ axes.T, axis=1)
    groups = []
    for k, name in enumerate(names):
        faces = np.flatnonzero(painted & (nearest == k))
        if faces.size == 0:
            continue
        weighted = (mesh.face_normals[faces] * areas[faces, None]).sum(axis=0)
        vertex = np.zeros((len(mesh.vertices), 3))
        angles = mesh.face_angles[faces]
        for corner in range(3):
            np.add.at(
                vertex,
                mesh.faces[faces, corner],
                mesh.face_normals[faces] * angles[:, corner, None],
            )
        length = np.linalg.norm(vertex, axis=1, keepdims=True)
        vertex = np.where(length > 1e-12, vertex / np.maximum(length, 1e-12), 0.0)
        groups.append(
            FaceGroup(
                name=name,
                axis=axes[k],
                faces=faces.astype(np.int64),
                normal=weighted / np.linalg.norm(weighted),
                area_mm2=float(areas[faces].sum()),
                vertex_normals=vertex,
            )
        )
    return tuple(sorted(groups, key=lambda g: -g.area_mm2))
