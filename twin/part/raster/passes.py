"""The passes over one face group: planes ``pitch`` apart, cut, offset, oriented, overrun.

A group's frame (docs/raster.md): ``along`` is the pass direction projected onto the group's
mean plane, ``across = normal x along`` the direction the passes are stacked in. The planes
``p . across = s_k`` are ``pitch`` apart and centred on the group; there are enough of them that
the outermost lie on or just beyond the group's edges (at most half a pitch), where the cut is
taken just inside the edge and the pass moved out to its plane. On each cut the gun sits
``standoff`` along the smooth normal, its z axis against it and its x axis along the cut
(tangent, toward +along) on every pass, turned by the settings' roll about z, so the wrist
keeps its roll from pass to pass. Samples with no face under them (a hole, a gap) switch the
gun off; the pass runs on ``overrun`` past its first and last painted sample along the tangent,
gun on. Passes alternate direction.
"""

import math
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from twin.part.raster.face_groups import FaceGroup
from twin.part.raster.settings import RasterSettings
from twin.part.raster.slicing import Slice, slice_group
from twin.rotations import continuous_quaternion_signs, matrix_to_quat
from twin.teach.reduction import ReductionConfig, reduce_path

# How far inside the group's edge its outermost cuts are taken [mm].
EDGE_INSET_MM = 0.5
# The pass direction must be at least this far from a group's normal [deg].
MIN_DIRECTION_DEG = 15.0
# Gaps along a cut shorter than this are bridged (mesh seams, not holes) [mm].
MIN_GAP_MM = 5.0
# The pass polylines keep the cut within these of the sampled path.
PATH_TOLERANCE = ReductionConfig(tol_mm=0.1, tol_deg=0.25, max_segment_mm=1.0e6)


@dataclass(frozen=True, eq=False)
class RasterPass:
    """One pass: a polyline of gun poses in the work-object frame, in travel order.

    Attributes:
        group: the face group's name.
        offset_mm: the pass plane's offset across the passes [mm].
        pos_mm: TCP positions (K, 3) [mm].
        quat: TCP orientations (K, 4) (w, x, y, z), signs continuous.
        gun_on: whether the gun paints from point i to i + 1 (K - 1,).
        via_mm: the circle point of the move from point i to i + 1 when it is an arc, NaN
            when it is a line (K - 1, 3) [mm].

    """

    group: str
    offset_mm: float
    pos_mm: NDArray[np.float64]
    quat: NDArray[np.float64]
    gun_on: NDArray[np.bool_]
    via_mm: NDArray[np.float64]

    def reversed(self) -> "RasterPass":
        """The same pass travelled the other way."""
        return RasterPass(
            self.group,
            self.offset_mm,
            self.pos_mm[::-1],
            self.quat[::-1],
            self.gun_on[::-1],
            self.via_mm[::-1],
        )

    def length_mm(self, gun_on: bool) -> float:
        """Length of the moves with the gun on (or off) [mm]; arcs as their two chords."""
        via = np.where(np.isnan(self.via_mm), self.pos_mm[:-1], self.via_mm)
        chords = np.linalg.norm(via - self.pos_mm[:-1], axis=1)
        chords += np.linalg.norm(self.pos_mm[1:] - via, axis=1)
        return float(chords[self.gun_on == gun_on].sum())


def gun_quaternions(
    normals: NDArray[np.float64], across: NDArray[np.float64], roll_deg: float = 0.0
) -> NDArray:
    """TCP quaternions (N, 4): z against the normals, x along the cut ``across x normal``.

    ``roll_deg`` turns the gun about its z axis from there (right hand about z).
    """
    x = np.cross(across, normals)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    z = -normals
    y = np.cross(z, x)
    c, s = math.cos(math.radians(roll_deg)), math.sin(math.radians(roll_deg))
    return matrix_to_quat(np.stack((c * x + s * y, c * y - s * x, z), axis=-1))


def _runs(covered: NDArray[np.bool_], t_mm: NDArray[np.float64]) -> list[tuple[int, int]]:
    """Inclusive index ranges of the covered samples, short gaps bridged."""
    edges = np.diff(np.concatenate(([0], covered.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    runs: list[tuple[int, int]] = []
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        if runs and t_mm[a] - t_mm[runs[-1][1]] < MIN_GAP_MM:
            runs[-1] = (runs[-1][0], b)
        else:
            runs.append((a, b))
    return runs


def _pass_from_slice(
    cut: Slice, shift: NDArray[np.float64], across: NDArray[np.float64], settings: RasterSettings
) -> tuple[NDArray, NDArray, NDArray, NDArray] | None:
    """Gun positions, quaternions, gun-on flags and arc points of one slice, along +along."""
    runs = _runs(cut.covered, cut.t_mm)
    if not runs:
        return None
    normals = cut.normals.copy()
    pos = cut.points_mm + settings.standoff_mm * normals + shift
    for a, b in runs:  # bridged gaps: the line between their ends
        inside = np.arange(a, b + 1)
        gap = inside[~cut.covered[inside]]
        if gap.size:
            ok = inside[cut.covered[inside]]
            pos[gap] = np.column_stack([np.interp(gap, ok, pos[ok, k]) for k in range(3)])
            blend = np.column_stack([np.interp(gap, ok, normals[ok, k]) for k in range(3)])
            normals[gap] = blend / np.linalg.norm(blend, axis=1, keepdims=True)
    quat = np.zeros((len(pos), 4))
    used = np.concatenate([np.arange(a, b + 1) for a, b in runs])
    quat[used] = gun_quaternions(normals[used], across, settings.roll_deg)
    first, last = runs[0][0], runs[-1][1]
    tangent_in = np.cross(across, normals[first])
    tangent_out = np.cross(across, normals[last])
    start = pos[first] - settings.overrun_mm * tangent_in / np.linalg.norm(tangent_in)
    end = pos[last] + settings.overrun_mm * tangent_out / np.linalg.norm(tangent_out)
    # The whole pass as one sample sequence: overrun, runs (gun off from a run's end to the
    # next run's start), overrun; the reduction keeps both ends of every gap.
    index = np.concatenate([[first], *[np.arange(a, b + 1) for a, b in runs], [last]])
    path = pos[index]
    path[0], path[-1] = start, end
    on = np.ones(len(index), dtype=bool)
    forced = np.zeros(len(index), dtype=bool)
    at = 1
    for a, b in runs[:-1]:  # a gap follows: its two ends stay, the gun is off between them
        at += b - a + 1
        forced[at - 1 : at + 1] = True
        on[at - 1] = False
    if settings.overrun_mm == 0.0:  # no overrun: the runs' ends are the pass's ends
        index, path, on, forced = index[1:-1], path[1:-1], on[1:-1], forced[1:-1]
        if len(index) < 2:  # a single sample of the part under the plane: nothing to paint
            return None
    along_mm = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))))
    reduced = reduce_path(path, quat[index], along_mm, PATH_TOLERANCE, forced)
    kept = reduced.kept
    via = np.where(reduced.via[:, None] >= 0, path[np.maximum(reduced.via, 0)], np.nan)
    return path[kept], quat[index[kept]], on[kept[:-1]], via


def pass_frame(
    group: FaceGroup, direction: NDArray[np.float64], main_normal: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(along, across) of ``group``: ``direction`` in its plane, else a fallback.

    For a group whose normal is within :data:`MIN_DIRECTION_DEG` of the direction (a box's side
    facing along it) the passes run along ``main_normal x normal`` (round the part), or, where
    that is no better, along the work-object axis farthest from the normal.
    """
    n = group.normal
    least = math.sin(math.radians(MIN_DIRECTION_DEG))
    for candidate in (direction, np.cross(main_normal, n)):
        along = candidate - (candidate @ n) * n
        length = float(np.linalg.norm(along))
        if length > 1e-9 and length >= least * float(np.linalg.norm(candidate)):
            return along / length, np.cross(n, along / length)
    axes = np.eye(3)
    farthest = axes[int(np.argmin(np.abs(axes @ n)))]
    along = farthest - (farthest @ n) * n
    along /= np.linalg.norm(along)
    return along, np.cross(n, along)


def group_passes(
    mesh: trimesh.Trimesh,
    group: FaceGroup,
    along: NDArray[np.float64],
    across: NDArray[np.float64],
    settings: RasterSettings,
) -> list[RasterPass]:
    """The passes over ``group`` in painting order (alternating direction)."""
    offsets = mesh.vertices[np.unique(mesh.faces[group.faces])] @ across
    low, high = float(offsets.min()), float(offsets.max())
    width = high - low
    count = math.ceil(width / settings.pitch_mm - 1e-6) + 1 if width > 1e-6 else 1
    centre = 0.5 * (low + high)
    inset = min(EDGE_INSET_MM, 0.25 * width)
    passes: list[RasterPass] = []
    for k in range(count):
        s = centre + (k - 0.5 * (count - 1)) * settings.pitch_mm
        s_cut = min(max(s, low + inset), high - inset)
        cut = slice_group(mesh, group, along, across, s_cut)
        built = (
            None if cut is None else _pass_from_slice(cut, (s - s_cut) * across, across, settings)
        )
        if built is None:
            continue
        pos, quat, on, via = built
        found = RasterPass(group.name, s, pos, continuous_quaternion_signs(quat), on, via)
        passes.append(found.reversed() if len(passes) % 2 else found)
    return passes
