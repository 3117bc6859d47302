"""One slice of a face group: the cut of a plane with its faces, as seen from the gun's side.

The plane ``p . across = offset`` cuts the group's faces into segments (trimesh). Along the pass
direction the segments are sampled every :data:`SAMPLE_STEP_MM`; where several overlap (one
layer of the part above another) the one highest along the group's normal is kept, the one the
gun sees. A sample no segment covers lies over a hole or off the part.
"""

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from twin.part.raster.face_groups import FaceGroup

SAMPLE_STEP_MM = 2.0
# Samples per block of the (samples x segments) envelope evaluation.
_BLOCK = 256


@dataclass(frozen=True, eq=False)
class Slice:
    """The sampled cut of a face group with one plane.

    Attributes:
        t_mm: sample positions along the pass direction [mm] (T,).
        covered: whether a face lies under each sample (T,).
        points_mm: the surface point under each sample (T, 3) (undefined where not covered).
        normals: the smooth unit surface normal there (T, 3) (undefined where not covered).

    """

    t_mm: NDArray[np.float64]
    covered: NDArray[np.bool_]
    points_mm: NDArray[np.float64]
    normals: NDArray[np.float64]


def slice_group(
    mesh: trimesh.Trimesh,
    group: FaceGroup,
    along: NDArray[np.float64],
    across: NDArray[np.float64],
    offset_mm: float,
) -> Slice | None:
    """Cut ``group`` with the plane ``p . across = offset_mm``; None when it misses the faces.

    Args:
        mesh: the part.
        group: the faces to cut.
        along: unit pass direction (perpendicular to ``across``).
        across: unit plane normal.
        offset_mm: the plane's offset along ``across`` [mm].

    """
    segments, faces = trimesh.intersections.mesh_plane(
        mesh, across, offset_mm * across, return_faces=True, local_faces=group.faces
    )
    if len(segments) == 0:
        return None
    t = segments @ along  # (S, 2)
    h = segments @ group.normal
    lo, hi = t.min(axis=1), t.max(axis=1)
    keep = hi - lo > 1e-9  # a segment across the pass (edge-on) adds nothing to cover
    if not keep.any():
        return None
    segments, faces, t, h, lo, hi = (a[keep] for a in (segments, faces, t, h, lo, hi))
    start, end = float(lo.min()), float(hi.max())
    count = int(np.ceil((end - start) / SAMPLE_STEP_MM - 1e-9)) + 1
    grid = np.minimum(start + SAMPLE_STEP_MM * np.arange(count), end)
    best = np.full(count, -1, dtype=np.int64)
    fraction = np.zeros(count)
    for first in range(0, count, _BLOCK):
        g = grid[first : first + _BLOCK, None]
        inside = (g >= lo - 1e-9) & (g <= hi + 1e-9)
        u = np.clip((g - t[:, 0]) / (t[:, 1] - t[:, 0]), 0.0, 1.0)
        height = np.where(inside, h[:, 0] + u * (h[:, 1] - h[:, 0]), -np.inf)
        top = np.argmax(height, axis=1)
        rows = np.arange(top.size)
        hit = np.isfinite(height[rows, top])
        best[first : first + _BLOCK] = np.where(hit, top, -1)
        fraction[first : first + _BLOCK] = u[rows, top]
    covered = best >= 0
    pick = np.maximum(best, 0)
    seg = segments[pick]
    points = seg[:, 0] + fraction[:, None] * (seg[:, 1] - seg[:, 0])
    normals = np.zeros_like(points)
    normals[covered] = group.normals_at(mesh, faces[pick[covered]], points[covered])
    return Slice(grid, covered, points, normals)
