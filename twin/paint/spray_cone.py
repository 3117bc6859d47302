"""Which spheres can reach a spray: the cone of the footprint's support, circumscribed.

The support of a footprint is an ellipse (semi-axes a along TCP x, b along TCP y) on the
reference plane at the standoff h, so the spray fills the elliptical cone through it from the
nozzle. A sphere (centre (x, y, z) in the gun frame, radius rho) can reach that cone only if it
reaches every half-space of a circumscribing solid: the four planes of the pyramid
``|x| <= z a/h``, ``|y| <= z b/h`` and the circular cone ``sqrt(x^2 + y^2) <= z max(a, b)/h``
(a sphere reaches the inner side of a plane through the apex when its centre lies within rho
of it; for the cone ``sqrt(x^2 + y^2) cos(alpha) - z sin(alpha)`` never exceeds the distance to
it), and ``z >= -rho``.
"""

import numpy as np
from numpy.typing import NDArray

from twin.paint.brushes import Brush


def spheres_in_spray(
    local_mm: NDArray[np.float64], radius_mm: NDArray[np.float64], brush: Brush
) -> NDArray[np.bool_]:
    """Whether spheres (gun-frame centres (..., 3) [mm], radii (...) [mm]) may reach the spray."""
    a, b = brush.footprint.semi_axes_mm
    h = brush.standoff_mm
    x, y, z = local_mm[..., 0], local_mm[..., 1], local_mm[..., 2]
    slope = max(a, b) / h
    lateral = np.sqrt(x * x + y * y)
    return (
        (z >= -radius_mm)
        & (np.abs(x) - z * (a / h) <= radius_mm * np.hypot(1.0, a / h))
        & (np.abs(y) - z * (b / h) <= radius_mm * np.hypot(1.0, b / h))
        & (lateral - z * slope <= radius_mm * np.hypot(1.0, slope))
    )
