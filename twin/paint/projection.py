"""The projection law: film build rate on surface cells from a gun pose (docs/architecture.md §9).

For a cell at ``c`` with unit normal ``n`` and a gun at ``P`` whose axes are the columns of
``R`` (TCP x, y and the spray axis z), with ``r = c - P``, distance ``d = |r|``:

    cos(theta_p) = (r . z) / d          angle between the ray and the gun axis
    cos(theta_s) = -(r . n) / d         angle between the ray and the surface normal
    projected point on the reference plane: (x, y) = h (r . x, r . y) / (r . z)
    f_s = f_p(x, y) * h^2 cos(theta_s) / (d^2 cos^3(theta_p)) = f_p(x, y) h^2 (-r . n) / (r . z)^3

``f_p = F * density`` is the planar rate [mm/s]; f_s is the thickness rate on the cell [mm/s].
Cells behind the gun (r . z <= 0) and back faces (r . n >= 0) receive nothing. The law
conserves mass: on any surface that catches the whole cone, the integral of f_s is F.
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.paint.brushes import Brush

FloatArray = NDArray[np.float64]


def projected_coords_mm(
    centres_mm: ArrayLike, gun_pos_mm: ArrayLike, gun_rot: ArrayLike, standoff_mm: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Projected reference-plane coordinates of cells seen from a gun.

    Args:
        centres_mm: cell centres (..., 3) [mm].
        gun_pos_mm: TCP position (3,) [mm].
        gun_rot: TCP rotation matrix (3, 3); columns are the TCP x, y, z axes.
        standoff_mm: reference standoff h [mm].

    Returns:
        (x_mm, y_mm, axial_mm): projected coordinates and the axial distance ``r . z``
        (x and y are meaningless where ``axial_mm <= 0``).

    """
    local = (np.asarray(centres_mm, float) - np.asarray(gun_pos_mm, float)) @ np.asarray(
        gun_rot, float
    )
    axial = local[..., 2]
    scale = standoff_mm / np.where(axial > 0, axial, 1.0)
    return local[..., 0] * scale, local[..., 1] * scale, axial


def surface_rate_mm_s(
    centres_mm: ArrayLike,
    normals: ArrayLike,
    gun_pos_mm: ArrayLike,
    gun_rot: ArrayLike,
    brush: Brush,
) -> FloatArray:
    """Film thickness rate [mm/s] on cells from one gun pose and brush (the projection law).

    Args:
        centres_mm: cell centres (..., 3) [mm].
        normals: unit outward cell normals (..., 3).
        gun_pos_mm: TCP position (3,) [mm].
        gun_rot: TCP rotation matrix (3, 3).
        brush: the active brush.

    """
    centres = np.asarray(centres_mm, float)
    shape = centres.shape[:-1]
    r = (centres - np.asarray(gun_pos_mm, float)).reshape(-1, 3)
    local = r @ np.asarray(gun_rot, float)
    facing = -np.einsum("ij,ij->i", r, np.asarray(normals, float).reshape(-1, 3))
    return gun_frame_rate_mm_s(local[:, 0], local[:, 1], local[:, 2], facing, brush).reshape(shape)


def gun_frame_rate_mm_s(
    x_mm: FloatArray, y_mm: FloatArray, axial_mm: FloatArray, facing_mm: FloatArray, brush: Brush
) -> FloatArray:
    """The projection law from cell offsets ``r = c - P`` already in the gun frame.

    Args:
        x_mm: ``r . x`` of each cell [mm] (any shape, like the others).
        y_mm: ``r . y`` [mm].
        axial_mm: ``r . z`` [mm].
        facing_mm: ``-r . n`` [mm].
        brush: the active brush.

    Returns:
        The film thickness rate [mm/s]; 0 behind the gun and on back faces.

    """
    front = (axial_mm > 0) & (facing_mm > 0)
    inv_axial = np.divide(1.0, axial_mm, out=np.zeros_like(axial_mm), where=front)
    scale = brush.standoff_mm * inv_axial
    density = brush.footprint.density_per_mm2(x_mm * scale, y_mm * scale)
    gain = brush.deposit_rate_mm3_s * brush.standoff_mm**2
    return gain * density * np.where(front, facing_mm, 0.0) * inv_axial**3
