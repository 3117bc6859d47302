"""The views of a mesh part in its DFT map: view directions, screen axes, projection and depth.

``dft.png`` of a mesh part shows it in two orthographic views (:func:`mesh_views`):

* **front**, along the part's main painting normal: the area-weighted mean normal of the faces
  to be painted when it is at least :data:`MIN_MEAN_NORMAL` long (an open shell: a panel, a door
  skin); otherwise (a closed or folded part, whose normals cancel) the work-object axis
  (+x, +y, +z, -x, -y, -z, the first of equals) that the most painted area faces. A normal
  within :data:`VIEW_SNAP_DEG` of a work-object axis is taken as that axis (a door skin a
  fraction of a degree off +z is seen along +z, its axes numbered in x and y).
* **oblique**: the front view turned :data:`OBLIQUE_AZIMUTH_DEG` to the right and
  :data:`OBLIQUE_ELEVATION_DEG` up, so that relief and side walls show.

Screen up is the first of the work-object +y, +z, +x axes at least :data:`MIN_UP_ANGLE_DEG`
away from the view direction, made perpendicular to it; screen right completes the right-handed
frame (right x up = towards the viewer), so the flat panel's front view has x to the right and
y up, as its flat map. A screen axis along a work-object axis shows that coordinate
(``"x [mm]"``, decreasing to the right where the screen axis is the negative one); any other
the length along its direction. All positions in the work object [mm].
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint import Workpiece

FloatArray = NDArray[np.float64]

MIN_MEAN_NORMAL = 0.3
"""Shortest mean normal (of unit normals, area-weighted) taken as the main painting normal."""
AXIS_SNAP = 1e-6
"""A unit direction this close to a work-object axis is that axis (labels, exact screen axes)."""
VIEW_SNAP_DEG = 5.0
"""A painting normal within this angle of a work-object axis is that axis."""
OBLIQUE_AZIMUTH_DEG = 35.0
OBLIQUE_ELEVATION_DEG = 30.0
MIN_UP_ANGLE_DEG = 30.0
PAD_FRACTION = 0.03
"""Margin around the part in a view, as a fraction of its larger projected extent."""
_AXES = np.vstack((np.eye(3), -np.eye(3)))
_AXIS_NAMES = ("+x", "+y", "+z", "-x", "-y", "-z")
_UP_CANDIDATES = ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v)


def _axis_index(direction: FloatArray) -> int | None:
    """The index into ``_AXES`` of the axis ``direction`` is (within :data:`AXIS_SNAP`), or None."""
    close = np.flatnonzero(np.abs(_AXES - direction).max(axis=1) <= AXIS_SNAP)
    return int(close[0]) if close.size else None


def _direction_text(direction: FloatArray) -> str:
    k = _axis_index(direction)
    if k is not None:
        return _AXIS_NAMES[k]
    x, y, z = (0.0 if abs(c) < 0.005 else float(c) for c in direction)  # no "-0.00"
    return f"({x:.2f}, {y:.2f}, {z:.2f})"


@dataclass(frozen=True)
class MeshView:
    """One orthographic view of a mesh part.

    Attributes:
        title: the view's title (its name and where it looks from).
        toward: unit direction from the part to the viewer (3,).
        right: unit screen right (3,).
        up: unit screen up (3,).

    """

    title: str
    toward: FloatArray
    right: FloatArray
    up: FloatArray

    def _data_axis(self, screen: FloatArray) -> tuple[FloatArray, float, str]:
        """The direction an axis's numbers measure, its sign against the screen, its label."""
        k = _axis_index(screen)
        if k is None:
            return screen, 1.0, f"along {_direction_text(screen)} [mm]"
        sign = 1.0 if k < 3 else -1.0
        return _AXES[k % 3], sign, f"{'xyz'[k % 3]} [mm]"

    @property
    def labels(self) -> tuple[str, str]:
        """The labels of the horizontal and vertical axes."""
        return self._data_axis(self.right)[2], self._data_axis(self.up)[2]

    def project(self, points_mm: ArrayLike) -> FloatArray:
        """The axes' coordinates (horizontal, vertical) [mm] of points (..., 3) [mm]: (..., 2)."""
        points = np.asarray(points_mm, dtype=np.float64)
        axes = np.stack([self._data_axis(s)[0] for s in (self.right, self.up)])
        return points @ axes.T

    def depth_mm(self, points_mm: ArrayLike) -> FloatArray:
        """Distance towards the viewer [mm] of points (..., 3): the nearer, the larger."""
        return np.asarray(points_mm, dtype=np.float64) @ self.toward

    def extents_mm(self, points_mm: ArrayLike) -> tuple[tuple[float, float], tuple[float, float]]:
        """The (start, stop) [mm] of both axes around points (M, 3), left to right, bottom up.

        A margin of :data:`PAD_FRACTION` of the larger extent is added on every side; an axis
        whose numbers decrease across the screen has ``start > stop``.
        """
        points = np.asarray(points_mm, dtype=np.float64).reshape(-1, 3)
        screen = points @ np.stack((self.right, self.up)).T
        low, high = screen.min(axis=0), screen.max(axis=0)
        pad = PAD_FRACTION * max(float(np.max(high - low)), 1.0)
        ranges = []
        for k, axis in enumerate((self.right, self.up)):
            sign = self._data_axis(axis)[1]
            start, stop = sign * (low[k] - pad), sign * (high[k] + pad)
            ranges.append((float(start), float(stop)))
        return ranges[0], ranges[1]


def _view(title: str, toward: FloatArray) -> MeshView:
    limit = math.cos(math.radians(MIN_UP_ANGLE_DEG))
    reference = next(np.array(c) for c in _UP_CANDIDATES if abs(float(np.dot(c, toward))) <= limit)
    up = _unit(reference - np.dot(reference, toward) * toward)
    right = np.cross(up, toward)
    for axis in (up, right):  # exact axes where they are axes (labels, byte-stable output)
        k = _axis_index(axis)
        if k is not None:
            axis[:] = _AXES[k]
    return MeshView(f"{title}: from {_direction_text(toward)}", toward, right, up)


def painting_normal(workpiece: Workpiece) -> FloatArray:
    """The main painting normal of a mesh part (3,) (see the module docstring).

    Raises:
        InvalidInputError: not a mesh part, or no face with an area.

    """
    mesh = workpiece.mesh
    if mesh is None:
        raise InvalidInputError(f"workpiece {workpiece.name} is not a mesh part")
    weights = mesh.face_areas_mm2 * mesh.painted_faces
    if weights.sum() <= 0:
        weights = mesh.face_areas_mm2
    if weights.sum() <= 0:
        raise InvalidInputError(f"mesh {workpiece.name}: no face has an area")
    mean = weights @ mesh.face_normals / weights.sum()
    if np.linalg.norm(mean) >= MIN_MEAN_NORMAL:
        direction = _unit(mean)
        nearest = int(np.argmax(_AXES @ direction))
        if _AXES[nearest] @ direction >= math.cos(math.radians(VIEW_SNAP_DEG)):
            return _AXES[nearest].copy()
        return direction
    facing = weights @ np.clip(mesh.face_normals @ _AXES.T, 0.0, None)
    return _AXES[int(np.argmax(facing))].copy()


def mesh_views(workpiece: Workpiece) -> tuple[MeshView, MeshView]:
    """The front and oblique views of a mesh part (see the module docstring).

    Raises:
        InvalidInputError: not a mesh part, or no face with an area.

    """
    front = _view("front", painting_normal(workpiece))
    azimuth, elevation = math.radians(OBLIQUE_AZIMUTH_DEG), math.radians(OBLIQUE_ELEVATION_DEG)
    turned = math.cos(azimuth) * front.toward + math.sin(azimuth) * front.right
    oblique = math.cos(elevation) * turned + math.sin(elevation) * front.up
    return front, _view("oblique", _unit(oblique))
