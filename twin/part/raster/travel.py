"""Moves with the gun off: the turn between two passes, the route from one face group to the next.

A turn is a half circle from a pass's end to the next pass's start, bulging away from the part
along the pass (as the bundled raster's turns). A route between groups keeps out of the part's
bounding box grown by a clearance: it lifts along the first group's axis out of the box, moves
over to the second group's side (by way of a third axis when the two face opposite ways), and
comes down along the second group's axis, so no leg crosses the box.
"""

import numpy as np
from numpy.typing import NDArray

# Turns between pass ends closer than this are left out [mm].
MIN_TURN_MM = 1.0


def turn_via(
    end_mm: NDArray[np.float64], start_mm: NDArray[np.float64], outward: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """The circle point of the half-circle turn from ``end_mm`` to ``start_mm`` [mm].

    ``outward`` is the direction the finished pass was travelling. None: a straight line will
    do (the ends nearly coincide, or the next start lies straight ahead or behind).
    """
    chord = start_mm - end_mm
    length = float(np.linalg.norm(chord))
    if length < MIN_TURN_MM:
        return None
    bulge = outward - (outward @ chord) / length**2 * chord
    size = float(np.linalg.norm(bulge))
    if size < 0.1 * float(np.linalg.norm(outward)):
        return None
    return 0.5 * (end_mm + start_mm) + 0.5 * length * bulge / size


def _lift(
    point: NDArray[np.float64], axis: NDArray[np.float64], bounds: NDArray, clearance_mm: float
) -> NDArray[np.float64]:
    """``point`` moved along ``axis`` until it is ``clearance_mm`` beyond the box's face."""
    face = float(np.max(bounds @ axis))  # the box's corners along a +-axis: its two faces
    return point + max(0.0, face + clearance_mm - float(point @ axis)) * axis


def group_route(
    from_mm: NDArray[np.float64],
    from_axis: NDArray[np.float64],
    to_mm: NDArray[np.float64],
    to_axis: NDArray[np.float64],
    main_axis: NDArray[np.float64],
    bounds_mm: NDArray[np.float64],
    clearance_mm: float,
) -> list[NDArray[np.float64]]:
    """Way points [mm] from one group's retract point to the next group's approach point.

    Args:
        from_mm: where the first group's raster ends (retracted).
        from_axis: that group's axis (a +-work-object axis).
        to_mm: where the next group's raster starts (its approach point).
        to_axis: that group's axis.
        main_axis: the main group's axis (the third axis for opposite groups when it can be).
        bounds_mm: the part's bounding box (2, 3) [mm].
        clearance_mm: how far out of the box the route keeps.

    Returns:
        The points after ``from_mm``, ending with ``to_mm``.

    """
    corners = np.stack(np.meshgrid(*bounds_mm.T, indexing="ij"), axis=-1).reshape(-1, 3)
    out_a = _lift(from_mm, from_axis, corners, clearance_mm)
    out_b = _lift(to_mm, to_axis, corners, clearance_mm)
    cosine = float(from_axis @ to_axis)
    if cosine > 0.5:
        legs = [out_a, out_b]
    elif cosine > -0.5:
        legs = [out_a, out_a + float((out_b - out_a) @ to_axis) * to_axis, out_b]
    else:
        third = main_axis if abs(float(main_axis @ from_axis)) < 0.5 else np.roll(from_axis, 1)
        up = _lift(out_a, third, corners, clearance_mm)
        legs = [out_a, up, up + float((out_b - up) @ to_axis) * to_axis, out_b]
    route: list[NDArray[np.float64]] = []
    previous = from_mm
    for point in (*legs, to_mm):
        if np.linalg.norm(point - previous) >= MIN_TURN_MM:
            route.append(point)
            previous = point
    return [*route[:-1], to_mm]
