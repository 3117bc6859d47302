"""A still picture of the booth rendered offscreen by MuJoCo: robot, gun, painted part, TCP path.

::

    prefer_offscreen_gl()      # before the first ``import mujoco`` of the process
    render_snapshot("viewer.png", load_workpiece("flat_panel"), dft_um, target_um=30.0,
                    q_rad=q, tcp_path_mm=recording.pos_mm, tcp_brush=recording.brush)

The scene of the part (``scene.xml``, ``scene_box.xml``, ``scene_curved.xml``) is loaded with
:func:`twin.robot.load_robot`, posed at ``q_rad`` and rendered with ``mujoco.Renderer``. The film
is drawn as user geoms: the 2 mm paint cells averaged over tiles of about ``tile_mm`` (the
blocks of :mod:`twin.viewer.workpiece_mesh`), each a thin box 1 mm above the surface in the
colour scale of :mod:`twin.viewer.colormap` (cells not to be painted in the DFT map's grey); the
TCP path as thin sticks coloured by brush (grey while the gun is off). A mesh part's film is its
own triangles (:mod:`twin.viewer.mesh_part_display`), MuJoCo triangle geoms 1 mm off its faces.
The film is lit without highlights: a face seen head-on shows the scale's colours within about
5 %, oblique faces darker.

Rendering needs an OpenGL backend: MuJoCo picks it from ``MUJOCO_GL`` when it is first
imported, so :func:`prefer_offscreen_gl` (``MUJOCO_GL=egl`` unless set) must run before any
import of ``mujoco`` (``twin.robot``, ``twin.teach`` ...). Headless Linux needs EGL and Mesa
(``apt-get install libegl1 libgl1-mesa-dri``).
"""

import importlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError, TwinError
from twin.paint import Workpiece
from twin.pose import Pose
from twin.rotations import quat_to_matrix
from twin.units import deg_to_rad, m_to_mm, mm_to_m
from twin.viewer.colormap import NOT_PAINTED_RGB, brush_colors, dft_colors
from twin.viewer.mesh_part_display import PICTURE_MAX_VERTICES, mesh_part_display
from twin.viewer.png import write_png
from twin.viewer.workpiece_mesh import DEFAULT_DISPLAY_CELL_MM, _block_mean, display_mesh

if TYPE_CHECKING:
    from twin.robot import PartGeometry, RobotVariant
    from twin.teach.recording import Recording

FloatArray = NDArray[np.float64]

OFFSCREEN_GL = "egl"
"""The ``MUJOCO_GL`` backend :func:`prefer_offscreen_gl` sets when none is chosen."""
NO_GL_HINT = (
    "render headless with MUJOCO_GL=egl, set before MuJoCo is first imported (twin view "
    "--snapshot sets it when MUJOCO_GL is unset), and install EGL with Mesa's drivers "
    "(apt-get install libegl1 libgl1-mesa-dri)"
)
DEFAULT_WIDTH_PX = 1000
DEFAULT_HEIGHT_PX = 700
MAX_SIDE_PX = 4096
TILE_LIFT_MM = 1.0
TILE_HALF_THICKNESS_MM = 0.5
PATH_HALF_WIDTH_MM = 2.5
MAX_PATH_SEGMENTS = 2000
HIDDEN_GROUP = 3  # MuJoCo draws geom groups 0-2 by default
FRAMING_MARGIN = 1.04


def prefer_offscreen_gl() -> None:
    """Choose MuJoCo's headless EGL backend (``MUJOCO_GL=egl``) unless one is already set.

    Only effective before ``mujoco`` is first imported in the process.
    """
    os.environ.setdefault("MUJOCO_GL", OFFSCREEN_GL)


def import_mujoco_offscreen() -> ModuleType:
    """Import ``mujoco`` with an offscreen backend preferred (see :func:`prefer_offscreen_gl`).

    Raises:
        TwinError: MuJoCo's OpenGL setup failed at import (an unknown ``MUJOCO_GL`` value or
            a backend whose libraries are missing).

    """
    prefer_offscreen_gl()
    try:
        return importlib.import_module("mujoco")
    except (ImportError, RuntimeError, AttributeError, OSError) as exc:
        # MuJoCo's gl_context raises RuntimeError for an unknown MUJOCO_GL; PyOpenGL raises
        # AttributeError/ImportError when the chosen backend's library is missing.
        raise TwinError(
            f"offscreen rendering: MuJoCo could not set up OpenGL with "
            f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} ({exc}); {NO_GL_HINT}"
        ) from exc


def _renderer(mujoco: ModuleType, model: Any, height_px: int, width_px: int, geoms: int) -> Any:
    """A ``mujoco.Renderer`` with room for ``geoms`` geoms (and a margin).

    Raises:
        TwinError: no OpenGL context could be made with the chosen backend.

    """
    try:
        return mujoco.Renderer(model, height_px, width_px, max_geom=geoms + 100)
    except (mujoco.FatalError, ImportError, RuntimeError, AttributeError) as exc:
        raise TwinError(
            f"offscreen rendering: no OpenGL context with "
            f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} ({exc}); {NO_GL_HINT}"
        ) from exc


def require_offscreen_gl() -> None:
    """Check that offscreen rendering works here: import MuJoCo and make a 1-pixel context.

    Call it first in a process that will render (it sets ``MUJOCO_GL=egl`` unless set), so
    that a missing backend is reported before any long work.

    Raises:
        TwinError: MuJoCo's OpenGL setup or the context failed (see :data:`NO_GL_HINT`).

    """
    mujoco = import_mujoco_offscreen()
    with _renderer(mujoco, mujoco.MjModel.from_xml_string("<mujoco/>"), 1, 1, 0):
        pass


@dataclass(frozen=True)
class SnapshotCamera:
    """A free camera (MuJoCo ``mjCAMERA_FREE``) in the world frame of the scene.

    Attributes:
        azimuth_deg: heading of the view [deg] (0 looks along world +x, 90 along +y).
        elevation_deg: pitch of the view [deg] (negative looks down).
        distance_mm: distance from the look-at point [mm]; None frames robot, part and path.
        lookat_mm: the point looked at (world) [mm]; None: the centre of robot, part and path.

    """

    azimuth_deg: float = -50.0
    elevation_deg: float = -25.0
    distance_mm: float | None = None
    lookat_mm: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        """Check the camera numbers (finite; distance > 0).

        Raises:
            InvalidInputError: naming the bad field.

        """
        for name in ("azimuth_deg", "elevation_deg"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInputError(f"camera.{name} = {getattr(self, name)!r}: not finite")
        if self.distance_mm is not None and not (
            math.isfinite(self.distance_mm) and self.distance_mm > 0
        ):
            raise InvalidInputError(f"camera.distance_mm = {self.distance_mm!r}: must be > 0")
        if self.lookat_mm is not None and not np.all(np.isfinite(self.lookat_mm)):
            raise InvalidInputError(f"camera.lookat_mm = {self.lookat_mm!r}: not finite")


@dataclass(frozen=True)
class _Boxes:
    """Oriented boxes in one frame.

    Attributes:
        centres_mm: centres (K, 3) [mm].
        rotations: box axes as the columns of (K, 3, 3) rotation matrices.
        half_mm: half sizes along the box axes (K, 3) [mm].
        rgb: colours (K, 3) uint8.

    """

    centres_mm: FloatArray
    rotations: FloatArray
    half_mm: FloatArray
    rgb: NDArray[np.uint8]

    def moved(self, pose: Pose) -> "_Boxes":
        """The boxes in frame a, for boxes given in frame b and ``pose`` = ``T_a_b``."""
        rotation = quat_to_matrix(pose.q)
        return _Boxes(
            centres_mm=pose.apply(self.centres_mm),
            rotations=np.einsum("ij,kjl->kil", rotation, self.rotations),
            half_mm=self.half_mm,
            rgb=self.rgb,
        )

    @staticmethod
    def join(*parts: "_Boxes") -> "_Boxes":
        """All boxes of ``parts`` (the same frame) in one set."""
        return _Boxes(*(np.concatenate([getattr(p, f) for p in parts]) for f in _BOX_FIELDS))


_BOX_FIELDS = ("centres_mm", "rotations", "half_mm", "rgb")


def _film_tiles(
    workpiece: Workpiece, dft_um: FloatArray, target_um: float, tile_mm: float
) -> _Boxes:
    """The film as thin boxes just above the surface of the part, in the work object.

    The tiles are the blocks of :func:`twin.viewer.workpiece_mesh.display_mesh`, each coloured
    by the mean film of its cells.
    """
    mesh = display_mesh(workpiece, tile_mm)
    tiles = []
    first = 0
    for k, (patch, block) in enumerate(zip(workpiece.patches, mesh.blocks, strict=True)):
        n1, n2 = patch.shape
        nv1, nv2 = -(-n1 // block) + 1, -(-n2 // block) + 1  # block corners per axis
        corners = mesh.vertices_mm[first : first + nv1 * nv2].reshape(nv1, nv2, 3)
        first += nv1 * nv2
        c00, c10, c01, c11 = corners[:-1, :-1], corners[1:, :-1], corners[:-1, 1:], corners[1:, 1:]
        e1 = 0.5 * ((c10 - c00) + (c11 - c01))
        e2 = 0.5 * ((c01 - c00) + (c11 - c10))
        cells = slice(workpiece.patch_offsets[k], workpiece.patch_offsets[k + 1])
        z = _unit(_block_mean(workpiece.normals[cells].reshape(n1, n2, 3), block))
        x = _unit(e1 - np.sum(e1 * z, axis=-1, keepdims=True) * z)
        y = np.cross(z, x)
        half = np.stack(
            (
                0.5 * np.linalg.norm(e1, axis=-1),
                0.5 * np.abs(np.sum(e2 * y, axis=-1)),
                np.full(e1.shape[:2], TILE_HALF_THICKNESS_MM),
            ),
            axis=-1,
        )
        centre = 0.25 * (c00 + c10 + c01 + c11) + (TILE_LIFT_MM + TILE_HALF_THICKNESS_MM) * z
        if patch.painted:
            rgb = dft_colors(_block_mean(dft_um[cells].reshape(n1, n2), block), target_um)
        else:
            rgb = np.broadcast_to(np.array(NOT_PAINTED_RGB, np.uint8), (*e1.shape[:2], 3))
        tiles.append(
            _Boxes(
                centre.reshape(-1, 3),
                np.stack((x, y, z), axis=-1).reshape(-1, 3, 3),
                half.reshape(-1, 3),
                rgb.reshape(-1, 3),
            )
        )
    return _Boxes.join(*tiles)


@dataclass(frozen=True)
class _Triangles:
    """Triangles in one frame.

    Attributes:
        corners_mm: corners (K, 3, 3) [mm], counter-clockwise seen from the front.
        rgb: colours (K, 3) uint8.

    """

    corners_mm: FloatArray
    rgb: NDArray[np.uint8]

    def moved(self, pose: Pose) -> "_Triangles":
        """The triangles in frame a, for triangles given in frame b and ``pose`` = ``T_a_b``."""
        return _Triangles(pose.apply(self.corners_mm.reshape(-1, 3)).reshape(-1, 3, 3), self.rgb)


def _film(
    workpiece: Workpiece, dft_um: FloatArray, target_um: float, tile_mm: float
) -> tuple[list[_Boxes], _Triangles]:
    """The film in the work object: tiles of an analytic part, or a mesh part's triangles.

    A mesh part's film is its display mesh for pictures
    (:func:`twin.viewer.mesh_part_display.mesh_part_display` at ``tile_mm`` within
    :data:`twin.viewer.mesh_part_display.PICTURE_MAX_VERTICES`), each triangle in the colour of
    the mean film of its cells, lifted :data:`TILE_LIFT_MM` off its face.
    """
    if workpiece.mesh is None:
        return [_film_tiles(workpiece, dft_um, target_um, tile_mm)], _Triangles(
            np.empty((0, 3, 3)), np.empty((0, 3), np.uint8)
        )
    display = mesh_part_display(workpiece, tile_mm, PICTURE_MAX_VERTICES)
    shown = display.element_normals[display.triangle_element]
    keep = np.flatnonzero(np.any(shown != 0.0, axis=1))  # faces of zero area have no normal
    rgb = dft_colors(display.triangle_values(dft_um)[keep], target_um)
    rgb[~display.element_painted[display.triangle_element[keep]]] = NOT_PAINTED_RGB
    corners = display.vertices_mm[display.triangles[keep]] + TILE_LIFT_MM * shown[keep, None]
    return [], _Triangles(corners, rgb)


def _path_segments(points_mm: FloatArray, brush: NDArray[np.int64]) -> _Boxes:
    """Thin square sticks between successive path points, in the frame of the points.

    Each is coloured by the brush of its first point; zero-length steps are left out.
    """
    start, step = points_mm[:-1], np.diff(points_mm, axis=0)
    length = np.linalg.norm(step, axis=1)
    keep = length > 1e-6
    start, step, length = start[keep], step[keep], length[keep]
    z = step / length[:, None]
    helper = np.where(np.abs(z[:, 2:3]) < 0.9, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    x = _unit(np.cross(helper, z))
    half = np.column_stack((np.full((len(z), 2), PATH_HALF_WIDTH_MM), 0.5 * length))
    return _Boxes(
        start + 0.5 * step,
        np.stack((x, np.cross(z, x), z), axis=-1),
        half,
        brush_colors(brush[:-1][keep]),
    )


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rgba(rgb: NDArray[np.uint8]) -> NDArray[np.float32]:
    alpha = np.ones((*rgb.shape[:-1], 1))
    return np.concatenate((rgb / 255.0, alpha), axis=-1).astype(np.float32)


def _path_points(
    tcp_path_mm: ArrayLike | None, tcp_brush: ArrayLike | None
) -> tuple[FloatArray, NDArray[np.int64]]:
    """The path (M, 3) [mm] decimated to at most MAX_PATH_SEGMENTS segments, and its brushes.

    Raises:
        InvalidInputError: not (M, 3) finite points, or brushes of another length.

    """
    if tcp_path_mm is None:
        return np.empty((0, 3)), np.empty(0, np.int64)
    points = np.asarray(tcp_path_mm, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise InvalidInputError(
            f"tcp_path_mm: expected finite points of shape (M, 3), got {points.shape}"
        )
    brush = np.ones(len(points), np.int64) if tcp_brush is None else np.asarray(tcp_brush)
    if brush.shape != (len(points),):
        raise InvalidInputError(
            f"tcp_brush: shape {brush.shape}, expected one brush per path point ({len(points)},)"
        )
    if len(points) < 2:
        return np.empty((0, 3)), np.empty(0, np.int64)
    stride = max(1, math.ceil((len(points) - 1) / MAX_PATH_SEGMENTS))
    keep = np.unique(np.r_[np.arange(0, len(points), stride), len(points) - 1])
    return points[keep], brush[keep].astype(np.int64)


def _check_size(width_px: int, height_px: int) -> None:
    for name, value in (("width_px", width_px), ("height_px", height_px)):
        if not (isinstance(value, int) and 1 <= value <= MAX_SIDE_PX):
            raise InvalidInputError(f"{name} = {value!r}: must be an integer 1..{MAX_SIDE_PX}")


def _camera_axes(azimuth_deg: float, elevation_deg: float) -> FloatArray:
    """Forward, right and up unit vectors (3, 3) of MuJoCo's free camera (world frame)."""
    az, el = deg_to_rad(azimuth_deg), deg_to_rad(elevation_deg)
    forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.array([np.sin(az), -np.cos(az), 0.0])
    return np.stack((forward, right, np.cross(right, forward)))


def _free_camera(
    mujoco: ModuleType, camera: SnapshotCamera, points_m: FloatArray, fovy_deg: float, aspect: float
) -> Any:
    """The MjvCamera of ``camera``.

    A missing look-at is the centre of the box around ``points_m`` (K, 3) [m], a missing
    distance the nearest that keeps all of them in view.
    """
    lookat = (
        mm_to_m(camera.lookat_mm)
        if camera.lookat_mm is not None
        else 0.5 * (points_m.min(axis=0) + points_m.max(axis=0))
    )
    if camera.distance_mm is not None:
        distance = float(mm_to_m(camera.distance_mm))
    else:
        forward, right, up = _camera_axes(camera.azimuth_deg, camera.elevation_deg)
        rel = points_m - lookat
        tan_y = math.tan(0.5 * float(deg_to_rad(fovy_deg)))
        need = np.maximum(np.abs(rel @ up) / tan_y, np.abs(rel @ right) / (tan_y * aspect))
        distance = FRAMING_MARGIN * float(np.max(need - rel @ forward))
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = lookat
    cam.distance = distance
    cam.azimuth = camera.azimuth_deg
    cam.elevation = camera.elevation_deg
    return cam


def _geom_corners_m(mujoco: ModuleType, model: Any, data: Any) -> FloatArray:
    """World corners (8 G, 3) [m] of the bounding boxes of the visible geoms (planes left out)."""
    shown = np.flatnonzero(
        (model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE) & (model.geom_group < HIDDEN_GROUP)
    )
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, 8).T
    aabb = model.geom_aabb[shown]  # local centre (3) and half sizes (3)
    local = aabb[:, None, :3] + signs[None] * aabb[:, None, 3:]
    rot = data.geom_xmat[shown].reshape(-1, 3, 3)
    return (data.geom_xpos[shown][:, None] + np.einsum("gij,gkj->gki", rot, local)).reshape(-1, 3)


def _add_boxes(mujoco: ModuleType, scene: Any, boxes: _Boxes) -> None:
    """Append boxes (world frame) to an updated MjvScene as user geoms that cast no shadow."""
    kind = mujoco.mjtGeom.mjGEOM_BOX
    rgba = _rgba(boxes.rgb)
    half_m, centres_m = mm_to_m(boxes.half_mm), mm_to_m(boxes.centres_mm)
    mats = boxes.rotations.reshape(-1, 9)
    for k in range(len(centres_m)):
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, kind, half_m[k], centres_m[k], mats[k], rgba[k])
        geom.specular = 0.0
        geom.castshadow = 0
        scene.ngeom += 1


def _add_triangles(mujoco: ModuleType, scene: Any, triangles: _Triangles) -> None:
    """Append triangles (world frame) to an updated MjvScene as user geoms without shadows.

    MuJoCo draws a triangle geom with corners (0, 0, 0), (size[0], 0, 0), (0, size[1], 0) in
    the geom's frame; a frame whose axes are the two edges (and the normal) puts them on ours.
    """
    kind = mujoco.mjtGeom.mjGEOM_TRIANGLE
    rgba = _rgba(triangles.rgb)
    corners_m = mm_to_m(triangles.corners_mm)
    first = corners_m[:, 0]
    edge1, edge2 = corners_m[:, 1] - first, corners_m[:, 2] - first
    normal = _unit(np.cross(edge1, edge2))
    mats = np.stack((edge1, edge2, normal), axis=-1).reshape(-1, 9)
    size = np.array([1.0, 1.0, 0.0])
    for k in range(len(first)):
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, kind, size, first[k], mats[k], rgba[k])
        geom.specular = 0.0
        geom.castshadow = 0
        scene.ngeom += 1


def render_snapshot_image(
    workpiece: Workpiece,
    dft_um: ArrayLike,
    *,
    target_um: float,
    q_rad: ArrayLike | None = None,
    tcp_path_mm: ArrayLike | None = None,
    tcp_brush: ArrayLike | None = None,
    wobj: Pose | None = None,
    scene: str | None = None,
    part: "PartGeometry | None" = None,
    variant: "RobotVariant | None" = None,
    width_px: int = DEFAULT_WIDTH_PX,
    height_px: int = DEFAULT_HEIGHT_PX,
    camera: SnapshotCamera | None = None,
    tile_mm: float = DEFAULT_DISPLAY_CELL_MM,
) -> NDArray[np.uint8]:
    """Render the booth offscreen as an ``(height_px, width_px, 3)`` uint8 image.

    Args:
        workpiece: the painted part.
        dft_um: film thickness per cell (N,) [um].
        target_um: target DFT [um] of the colour scale.
        q_rad: robot joints [rad] (6,); None: the scene's ``home`` keyframe.
        tcp_path_mm: TCP path (M, 3) in the work object [mm], drawn as thin sticks; None: none.
        tcp_brush: brush number per path point (M,) (colours; 0 = gun off); None: all on.
        wobj: the work object in the robot base frame (``T_base_wobj``); None: the scene's.
            Another pose than the scene's hides the scene's own part (only the film is drawn).
        scene: booth scene file (:data:`twin.robot.SCENES` or a path); None: the part's booth.
        part: a mesh part's geometry, put in the scene at its work object (None: the scene's
            own part; ``twin.part.PartDefinition.geometry``).
        variant: robot variant; None: the default IRB 52-7/1.45.
        width_px: image width [px].
        height_px: image height [px].
        camera: the view; None: :class:`SnapshotCamera` defaults (robot, part and path framed).
        tile_mm: edge of the film tiles [mm] (cells are averaged over each tile).

    Raises:
        InvalidInputError: bad film, joints, path, size or camera.
        TwinError: no OpenGL backend could be set up (see :data:`NO_GL_HINT`).
        AssetNotFoundError, FileFormatError: the scene cannot be loaded.

    """
    _check_size(width_px, height_px)
    film = workpiece.cell_values(dft_um)
    path_mm, path_brush = _path_points(tcp_path_mm, tcp_brush)
    mujoco = import_mujoco_offscreen()
    from twin.robot import DEFAULT_VARIANT, booth_scene, load_robot
    from twin.viewer.geometry import skipped_bodies
    from twin.viewer.replay import _same_pose

    robot = load_robot(scene or booth_scene(workpiece.name), variant or DEFAULT_VARIANT, part)
    model = robot.model
    model.vis.global_.offwidth = max(width_px, int(model.vis.global_.offwidth))
    model.vis.global_.offheight = max(height_px, int(model.vis.global_.offheight))
    scene_wobj = robot.T_base_wobj()
    if wobj is not None and not _same_pose(wobj, scene_wobj):
        hidden = skipped_bodies(model, ("workpiece",))
        model.geom_group[np.isin(model.geom_bodyid, list(hidden))] = HIDDEN_GROUP
    data = robot.make_data()
    if q_rad is not None:
        robot.set_joint_positions(data, q_rad)
    base_pos_m, base_quat = robot.site_pose_m(data, "base")
    T_world_wobj = Pose.from_arrays(m_to_mm(base_pos_m), base_quat, "T_world_base").compose(
        wobj or scene_wobj
    )

    boxes_wobj, triangles_wobj = _film(workpiece, film, target_um, tile_mm)
    if len(path_mm) > 1:
        boxes_wobj.append(_path_segments(path_mm, path_brush))
    boxes = _Boxes.join(*boxes_wobj).moved(T_world_wobj) if boxes_wobj else None
    triangles = triangles_wobj.moved(T_world_wobj)
    framed = np.concatenate(
        (
            _geom_corners_m(mujoco, model, data),
            mm_to_m(boxes.centres_mm if boxes is not None else np.empty((0, 3))),
            mm_to_m(triangles.corners_mm.reshape(-1, 3)),
        )
    )
    cam = _free_camera(
        mujoco,
        camera or SnapshotCamera(),
        framed,
        float(model.vis.global_.fovy),
        width_px / height_px,
    )
    user_geoms = (len(boxes.centres_mm) if boxes is not None else 0) + len(triangles.rgb)
    renderer = _renderer(mujoco, model, height_px, width_px, model.ngeom + user_geoms)
    with renderer:
        renderer.update_scene(data, cam)
        if boxes is not None:
            _add_boxes(mujoco, renderer.scene, boxes)
        _add_triangles(mujoco, renderer.scene, triangles)
        return renderer.render()


def render_snapshot(
    path: str | os.PathLike[str],
    workpiece: Workpiece,
    dft_um: ArrayLike,
    *,
    target_um: float,
    q_rad: ArrayLike | None = None,
    tcp_path_mm: ArrayLike | None = None,
    tcp_brush: ArrayLike | None = None,
    wobj: Pose | None = None,
    scene: str | None = None,
    part: "PartGeometry | None" = None,
    variant: "RobotVariant | None" = None,
    width_px: int = DEFAULT_WIDTH_PX,
    height_px: int = DEFAULT_HEIGHT_PX,
    camera: SnapshotCamera | None = None,
    tile_mm: float = DEFAULT_DISPLAY_CELL_MM,
) -> Path:
    """Render the booth offscreen and write it as a PNG, atomically (temp file + rename).

    The arguments after ``path`` are those of :func:`render_snapshot_image`.

    Raises:
        InvalidInputError, TwinError: as :func:`render_snapshot_image`.
        OSError: the folder does not exist or is not writable.

    """
    image = render_snapshot_image(
        workpiece,
        dft_um,
        target_um=target_um,
        q_rad=q_rad,
        tcp_path_mm=tcp_path_mm,
        tcp_brush=tcp_brush,
        wobj=wobj,
        scene=scene,
        part=part,
        variant=variant,
        width_px=width_px,
        height_px=height_px,
        camera=camera,
        tile_mm=tile_mm,
    )
    return write_png(path, image)


def snapshot_sample(brush: ArrayLike) -> int:
    """Index of the sample to pose the robot at: the last with the gun on, else the middle one.

    Raises:
        InvalidInputError: no samples.

    """
    b = np.asarray(brush)
    if b.size == 0:
        raise InvalidInputError("snapshot: the recording has no samples")
    on = np.flatnonzero(b != 0)
    return int(on[-1]) if on.size else b.size // 2


def recording_joints_rad(recording: "Recording", index: int) -> FloatArray | None:
    """Robot joints [rad] (6,) at one sample of a recording.

    The recorded joints when it has them (online recordings), else the closed-form IK solution
    of the recorded TCP pose (work object ``recording.meta.wobj``, the scene's default gun)
    nearest to the ``home`` configuration; None when no solution lies inside the joint limits.

    Raises:
        InvalidInputError: index out of range, or an unknown robot variant in the metadata.

    """
    from twin.robot import DEFAULT_GUN, HOME_Q_DEG, get_variant, nearest_ik

    if not 0 <= index < len(recording):
        raise InvalidInputError(f"snapshot: sample {index} outside 0..{len(recording) - 1}")
    if recording.joints_deg is not None:
        return deg_to_rad(recording.joints_deg[index])
    T_base_tcp = recording.meta.wobj.compose(
        Pose.from_arrays(recording.pos_mm[index], recording.quat[index], f"sample {index}")
    )
    variant = get_variant(recording.meta.robot)
    solution = nearest_ik(T_base_tcp, deg_to_rad(HOME_Q_DEG), variant, DEFAULT_GUN)
    return None if solution is None else np.asarray(solution.q_rad, dtype=np.float64)
