"""A mesh part in a booth scene: the scene's own part replaced through ``mujoco.MjSpec``.

A booth scene (``assets/irb52/scene*.xml``) holds its part as body ``workpiece`` inside the
frame ``wobj`` (the work object; the robot base is the world origin). :func:`booth_spec` loads a
scene and, given a :class:`PartGeometry`, moves frame ``wobj`` to the part's placement and puts
the mesh in body ``workpiece`` in place of the scene's geoms, so every consumer of the model
(snapshots, the physics of the virtual controller, reach) sees the mesh:

- one visual geom ``workpiece_visual`` (the whole mesh; it takes part in no contact);
- collision geoms ``workpiece_collision_K`` (group 3, hidden): MuJoCo collides a mesh through its
  convex hull, which would fill a concave part (the inside of a cabinet), so the mesh is cut
  into cubes of :data:`COLLISION_CHUNK_MM` and each piece collides through its own hull. A
  piece is backed by a copy of its vertices :data:`COLLISION_BACKING_MM` behind its faces
  (against their mean normal), so a flat piece still has a hull (a thin slab).

The part is in mm in the work-object frame; the MJCF is in metres: the conversion is here only.
"""

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from twin.exceptions import FileFormatError, InvalidInputError
from twin.pose import Pose
from twin.units import mm_to_m

WORKPIECE_BODY = "workpiece"
WOBJ_FRAME = "wobj"
COLLISION_CHUNK_MM = 100.0
"""Edge of the cubes the collision geometry is cut into [mm] (the hull's error within one)."""
COLLISION_BACKING_MM = 1.0
"""How far behind its faces a collision piece is backed [mm] (a flat piece's slab)."""
COLLISION_GROUP = 3
"""Geom group of the collision pieces (MuJoCo draws groups 0..2 by default)."""
PART_RGBA = (0.85, 0.85, 0.82, 1.0)
"""The colour of the built-in parts' geoms."""
_MIN_PIECE_VERTICES = 4


@dataclass(frozen=True, eq=False)
class PartGeometry:
    """A triangle mesh to put in a booth: vertices in the work-object frame, and its placement.

    Attributes:
        name: the part's name (for messages).
        vertices_mm: vertex positions (V, 3) in the work-object frame [mm].
        faces: vertex indices (F, 3) of each triangle.
        wobj: the work object in the robot base frame (mm + quaternion).

    """

    name: str
    vertices_mm: NDArray[np.float64]
    faces: NDArray[np.int64]
    wobj: Pose

    def __post_init__(self) -> None:
        """Check the arrays.

        Raises:
            InvalidInputError: not (V, 3) finite vertices and (F >= 1, 3) indices into them.

        """
        vertices = np.asarray(self.vertices_mm, dtype=np.float64)
        faces = np.asarray(self.faces)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
            raise InvalidInputError(f"part {self.name}: vertices_mm must be (V, 3) finite values")
        if faces.ndim != 2 or faces.shape[1] != 3 or faces.shape[0] == 0:
            raise InvalidInputError(f"part {self.name}: faces must be (F, 3) with F >= 1")
        if not np.issubdtype(faces.dtype, np.integer) or faces.min() < 0:
            raise InvalidInputError(f"part {self.name}: faces must be vertex indices >= 0")
        if faces.max() >= vertices.shape[0]:
            raise InvalidInputError(
                f"part {self.name}: face index {int(faces.max())} beyond the "
                f"{vertices.shape[0]} vertices"
            )
        object.__setattr__(self, "vertices_mm", vertices)
        object.__setattr__(self, "faces", faces.astype(np.int64))


def booth_spec(path: Path, part: PartGeometry | None = None) -> mujoco.MjSpec:
    """The scene at ``path`` as an ``MjSpec``, with ``part`` in place of its own part.

    Raises:
        FileFormatError: MuJoCo cannot parse the scene, or (with a part) the scene has no frame
            ``wobj`` or no body ``workpiece``.

    """
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:  # MuJoCo reports parse errors as ValueError
        raise FileFormatError(str(path), None, f"MuJoCo could not load the model: {exc}") from exc
    if part is not None:
        place_part(spec, part, path)
    return spec


def place_part(spec: mujoco.MjSpec, part: PartGeometry, path: Path) -> None:
    """Move frame ``wobj`` to ``part.wobj`` and replace body ``workpiece``'s geoms by the mesh.

    Raises:
        FileFormatError: the scene has no frame ``wobj`` or no body ``workpiece``.

    """
    frame = spec.frame(WOBJ_FRAME)
    body = spec.body(WORKPIECE_BODY)
    if frame is None or body is None:
        raise FileFormatError(
            str(path), None, f"a mesh part needs frame {WOBJ_FRAME!r} and body {WORKPIECE_BODY!r}"
        )
    frame.pos = mm_to_m(part.wobj.pos_mm)
    frame.quat = np.array(part.wobj.quat)
    for geom in list(body.geoms):
        spec.delete(geom)
    vertices_m = mm_to_m(part.vertices_mm)
    _add_mesh(spec, "workpiece_mesh", vertices_m, part.faces)
    body.add_geom(
        name="workpiece_visual",
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname="workpiece_mesh",
        contype=0,
        conaffinity=0,
        rgba=PART_RGBA,
    )
    for index, piece_m in enumerate(collision_pieces(part.vertices_mm, part.faces)):
        name = f"workpiece_collision_{index}"
        hull_faces = np.zeros((0, 3), dtype=np.int64)  # MuJoCo builds the hull of the points
        _add_mesh(spec, name, mm_to_m(piece_m), hull_faces)
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=name,
            contype=1,
            conaffinity=1,
            group=COLLISION_GROUP,
            rgba=PART_RGBA,
        )


def _add_mesh(
    spec: mujoco.MjSpec, name: str, vertices_m: NDArray[np.float64], faces: NDArray[np.int64]
) -> None:
    """Add a mesh asset (metres); its inertia is a shell's (an open surface has no volume)."""
    mesh = spec.add_mesh(name=name)
    mesh.uservert = vertices_m.ravel().tolist()
    if faces.size:
        mesh.userface = faces.ravel().tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL


def collision_pieces(
    vertices_mm: NDArray[np.float64], faces: NDArray[np.int64]
) -> list[NDArray[np.float64]]:
    """The point sets (mm) whose hulls make the collision geometry (see the module docstring).

    Each face goes to the cube of :data:`COLLISION_CHUNK_MM` its centroid lies in; a piece is
    the vertices of its faces plus their copy :data:`COLLISION_BACKING_MM` behind them.
    """
    corners = vertices_mm[faces]
    centroids = corners.mean(axis=1)
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    keys = np.floor((centroids - centroids.min(axis=0)) / COLLISION_CHUNK_MM).astype(np.int64)
    _, chunk = np.unique(keys, axis=0, return_inverse=True)
    order = np.argsort(chunk.ravel(), kind="stable")
    bounds = np.flatnonzero(np.diff(chunk.ravel()[order])) + 1
    pieces = []
    for members in np.split(order, bounds):
        points = np.unique(corners[members].reshape(-1, 3), axis=0)
        normal = cross[members].sum(axis=0)
        length = float(np.linalg.norm(normal))
        piece = points
        if length > 0.0:  # faces that cancel out (a thin fold) are a solid of their own
            piece = np.concatenate((points, points - COLLISION_BACKING_MM * normal / length))
        if len(piece) >= _MIN_PIECE_VERTICES and np.linalg.matrix_rank(piece - piece[0]) == 3:
            pieces.append(piece)
    return pieces
