"""Build the example parts of ``assets/parts/``: a car-door skin, a cabinet and a chair shell.

No CAD file and no CAD kernel: each part is a parametric surface tessellated here (numpy) the
way a CAD STL export is (chord tolerance, angle tolerance, longest edge) and written by trimesh
as a part folder (docs/architecture.md §5): ``part.toml``, ``mesh.stl`` (binary, mm, in the
work-object frame, face normals to the painted side), ``face_labels.txt`` where a mask needs it,
and a ``README.md`` with the part's provenance, size, triangle count, painted area, placement
and how much of it the arm reaches.

Nothing is random except the reach samples (fixed seed), and trimesh's binary STL header is 80
zero bytes (no name, no time), so every run writes the same bytes.

Usage: python assets/parts/make_parts.py [-o DIR] [NAME ...]
"""

import argparse
import itertools
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from twin.files import write_bytes_atomic, write_text_atomic
from twin.pose import Pose
from twin.robot import Kinematic
from twin.rotations import axis_angle_to_quat, matrix_to_quat, quat_multiply

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

PARTS_DIR = Path(__file__).resolve().parent
"""Where the checked-in part folders live (the default output)."""

CHORD_TOLERANCE_MM = 0.05
"""Export setting [choice]: the largest distance between a curve and its chord [mm]."""
ANGLE_TOLERANCE_DEG = 30.0
"""Export setting [choice]: the largest turn of the normal across one triangle edge [deg]."""
STANDOFF_MM = 250.0
"""The brushes' reference standoff (assets/brushes.toml) the reach check holds the gun at."""
REACH_SAMPLES = 400
"""Points sampled on the painted faces of each part for the reach figure of its README."""
REACH_SEED = 16
"""Seed of those samples."""
ROLLS = 8
"""Rolls of the gun about its spray axis tried per sample (360 / ROLLS deg apart)."""
WOBJ_QUAT = (0.5, 0.5, -0.5, -0.5)
"""The flat panel's work-object orientation: x_wobj = -y_base, y_wobj = up, z_wobj to the robot."""


@dataclass(frozen=True)
class Part:
    """One generated part: the mesh, the label of each face and what ``part.toml`` says.

    Attributes:
        name: part name (``[a-z0-9_]+``), the folder name.
        title: the README's title line.
        vertices_mm: (V, 3) vertices in the work-object frame [mm].
        faces: (F, 3) vertex indices, counter-clockwise seen from the painted side.
        labels: (F,) label of each face.
        masked: labels whose faces are not painted (a ``labels`` mask), empty for none.
        wobj: placement of the work object in the booth (robot base) [mm].
        target_um: the coating spec's NDFT [um].
        coating: what the coating is, for the README.
        placement: how the part stands in the booth, for the README.
        steps: how the geometry is made, one README list item each.

    """

    name: str
    title: str
    vertices_mm: FloatArray
    faces: IntArray
    labels: tuple[str, ...]
    masked: tuple[str, ...]
    wobj: Pose
    target_um: float
    coating: str
    placement: str
    steps: tuple[str, ...]


# ---------------------------------------------------------------------------------------------
# Tessellation helpers


def arc_segments(radius_mm: float, angle_rad: float) -> int:
    """Segments of a circular arc under the chord and angle tolerances."""
    chord_angle = 2.0 * math.acos(max(-1.0, 1.0 - CHORD_TOLERANCE_MM / radius_mm))
    step = min(chord_angle, math.radians(ANGLE_TOLERANCE_DEG))
    return max(1, math.ceil(abs(angle_rad) / step - 1e-9))


def chord_edge_mm(radius_mm: float) -> float:
    """Longest edge [mm] across a surface of curvature radius ``radius_mm`` (chord tolerance)."""
    return math.sqrt(8.0 * radius_mm * CHORD_TOLERANCE_MM)


def graded(length_mm: float, max_edge_mm: float, grading: float = 0.5) -> FloatArray:
    """Nodes in [0, 1] of a span: finer at both ends, the coarsest edge at most ``max_edge_mm``.

    Node k of n is ``k / n - grading * sin(2 pi k / n) / (2 pi)``: the edges at the ends are
    ``(1 - grading)`` times the mean, the middle ones ``(1 + grading)`` times.
    """
    n = max(1, math.ceil((1.0 + grading) * length_mm / max_edge_mm - 1e-9))
    k = np.arange(n + 1) / n
    return k - grading * np.sin(2.0 * np.pi * k) / (2.0 * np.pi)


def grid_faces(rows: int, cols: int, keep: NDArray[np.bool_] | None = None) -> IntArray:
    """Triangles of a (rows, cols) vertex grid numbered row-major, two per kept quad.

    Quad (j, i) spans vertices (j, i), (j, i + 1), (j + 1, i + 1), (j + 1, i); its triangles run
    in that order, counter-clockwise when i grows along x and j along y seen from +z.
    """
    j, i = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    if keep is not None:
        j, i = j[keep], i[keep]
    v00 = (j * cols + i).ravel()
    v10, v11, v01 = v00 + 1, v00 + cols + 1, v00 + cols
    first = np.stack((v00, v10, v11), axis=-1)
    second = np.stack((v00, v11, v01), axis=-1)
    return np.stack((first, second), axis=1).reshape(-1, 3).astype(np.int64)


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def swept_flange(
    loop: IntArray,
    vertices_mm: FloatArray,
    normals: FloatArray,
    profile: FloatArray,
    first_vertex: int,
) -> tuple[FloatArray, IntArray]:
    """A strip swept along a closed boundary loop of a sheet, folding away from the painted side.

    Args:
        loop: (L,) vertex indices of the loop, the sheet on its left seen from the normals.
        vertices_mm: (V, 3) the sheet's vertices.
        normals: (L, 3) the sheet's unit normals at the loop vertices.
        profile: (P, 2) the strip's cross-section after the loop itself: (a, d) [mm] is ``a``
            outward in the sheet's plane (mitred at corners) and ``d`` behind it (along -normal).
        first_vertex: the index the new vertices start at.

    Returns:
        The new vertices (P * L, 3) and the strip's triangles, wound like the sheet's.

    """
    p = vertices_mm[loop]
    forward = _unit(np.roll(p, -1, axis=0) - p)
    tangent = _unit(forward + np.roll(forward, 1, axis=0))
    outward = _unit(np.cross(tangent, normals))
    half_turn_cos = np.sum(outward * _unit(np.cross(forward, normals)), axis=-1)
    mitre = outward / half_turn_cos[:, None]
    rows = [p + a * mitre - d * normals for a, d in profile]
    new = np.concatenate(rows)
    size = len(loop)
    ring = [loop, *(first_vertex + k * size + np.arange(size) for k in range(len(profile)))]
    faces = []
    for inner, outer in itertools.pairwise(ring):
        a, b = np.roll(inner, -1), inner
        c, d = outer, np.roll(outer, -1)
        faces.append(np.stack((np.stack((a, b, c), -1), np.stack((a, c, d), -1)), 1))
    return new, np.concatenate(faces).reshape(-1, 3).astype(np.int64)


def arc_profile(radius_mm: float, angle_rad: float, start_mm: tuple[float, float]) -> FloatArray:
    """Flange cross-section points (a, d) of a bend turning from the sheet away from its face."""
    n = arc_segments(radius_mm, angle_rad)
    phi = np.linspace(0.0, angle_rad, n + 1)[1:]
    return np.stack(
        (start_mm[0] + radius_mm * np.sin(phi), start_mm[1] + radius_mm * (1.0 - np.cos(phi))),
        axis=-1,
    )


# ---------------------------------------------------------------------------------------------
# Car door


DOOR_LENGTH_MM = 1100.0
DOOR_HEIGHT_MM = 750.0
DOOR_BELT_MM = 420.0
"""Height of the belt line, the window's lower edge."""
DOOR_WINDOW_TOP_MM = 700.0
DOOR_A_PILLAR_RUN_MM = 260.0
"""How far back the front edge leans between the belt line and the top."""
DOOR_FRONT_FRAME_MM = 60.0
DOOR_REAR_FRAME_MM = 70.0
DOOR_CROWN_RADIUS_MM = (6000.0, 2000.0)
"""Crown radii along the door (x) and up it (y) [choice]."""
DOOR_CROWN_TOP_MM = (550.0, 300.0)
"""Where the crown stands out most (x, y)."""
DOOR_HEM_RADIUS_MM = 1.5
DOOR_HEM_WIDTH_MM = 8.0
DOOR_FLANGE_RADIUS_MM = 3.0
DOOR_FLANGE_DEPTH_MM = 15.0
DOOR_MAX_EDGE_MM = 25.0
DOOR_GRADING = 0.3
"""Span grading of the skin grid: its end edges (>= 11 mm) stay wider than the hem."""


def _door_front_mm(y_mm: FloatArray) -> FloatArray:
    """The door's front edge x [mm] at height y: vertical below the belt, leaning back above."""
    rise = np.clip((y_mm - DOOR_BELT_MM) / (DOOR_HEIGHT_MM - DOOR_BELT_MM), 0.0, None)
    return DOOR_A_PILLAR_RUN_MM * rise


def _door_surface(x_mm: FloatArray, y_mm: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Points and unit normals of the crowned skin z(x, y) (doubly curved, +z to the robot)."""
    rx, ry = DOOR_CROWN_RADIUS_MM
    dx, dy = x_mm - DOOR_CROWN_TOP_MM[0], y_mm - DOOR_CROWN_TOP_MM[1]
    z = -(dx * dx / (2.0 * rx) + dy * dy / (2.0 * ry))
    normals = _unit(np.stack((dx / rx, dy / ry, np.ones_like(dx)), axis=-1))
    return np.stack((x_mm, y_mm, z), axis=-1), normals


def build_car_door() -> Part:
    """The car-door outer skin with its window opening, hemmed outer edge and window flange."""
    length, height = DOOR_LENGTH_MM, DOOR_HEIGHT_MM
    max_edge = min(DOOR_MAX_EDGE_MM, chord_edge_mm(min(DOOR_CROWN_RADIUS_MM)))
    window_width = length - DOOR_FRONT_FRAME_MM - DOOR_REAR_FRAME_MM
    columns = [
        graded(DOOR_FRONT_FRAME_MM, max_edge, DOOR_GRADING),
        graded(window_width, max_edge, DOOR_GRADING),
        graded(DOOR_REAR_FRAME_MM, max_edge, DOOR_GRADING),
    ]
    spans_y = (
        (0.0, DOOR_BELT_MM),
        (DOOR_BELT_MM, DOOR_WINDOW_TOP_MM),
        (DOOR_WINDOW_TOP_MM, height),
    )
    y = np.concatenate(
        [
            lo + (hi - lo) * graded(hi - lo, max_edge, DOOR_GRADING)[k > 0 :]
            for k, (lo, hi) in enumerate(spans_y)
        ]
    )
    counts = [len(c) - 1 for c in columns]
    front = _door_front_mm(y)[:, None]
    bounds = (front, front + DOOR_FRONT_FRAME_MM, np.full_like(front, length - DOOR_REAR_FRAME_MM))
    ends = (bounds[1], bounds[2], np.full_like(front, length))
    x = np.concatenate(
        [
            lo + (hi - lo) * c[None, k > 0 :]
            for k, (c, lo, hi) in enumerate(zip(columns, bounds, ends, strict=True))
        ],
        axis=1,
    )
    yy = np.broadcast_to(y[:, None], x.shape)
    points, normals = _door_surface(x, yy)
    rows, cols = x.shape
    i_left, i_right = counts[0], counts[0] + counts[1]
    j_low = len(graded(DOOR_BELT_MM, max_edge, DOOR_GRADING)) - 1
    j_high = j_low + len(graded(DOOR_WINDOW_TOP_MM - DOOR_BELT_MM, max_edge, DOOR_GRADING)) - 1
    jq, iq = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    window = (jq >= j_low) & (jq < j_high) & (iq >= i_left) & (iq < i_right)
    vertices = points.reshape(-1, 3)
    vertex_normals = normals.reshape(-1, 3)
    faces = [grid_faces(rows, cols, ~window)]
    labels = ["skin"] * len(faces[0])

    def index(j: IntArray | int, i: IntArray | int) -> IntArray:
        return np.asarray(j * cols + i, dtype=np.int64)

    outer = np.concatenate(
        (
            index(0, np.arange(cols - 1)),
            index(np.arange(rows - 1), cols - 1),
            index(rows - 1, np.arange(cols - 1, 0, -1)),
            index(np.arange(rows - 1, 0, -1), 0),
        )
    )
    hole = np.concatenate(
        (
            index(j_low, np.arange(i_right, i_left, -1)),
            index(np.arange(j_low, j_high), i_left),
            index(j_high, np.arange(i_left, i_right)),
            index(np.arange(j_high, j_low, -1), i_right),
        )
    )
    hem = np.concatenate(
        (
            arc_profile(DOOR_HEM_RADIUS_MM, math.pi, (0.0, 0.0)),
            [[-DOOR_HEM_WIDTH_MM, 2.0 * DOOR_HEM_RADIUS_MM]],
        )
    )
    flange = np.concatenate(
        (
            arc_profile(DOOR_FLANGE_RADIUS_MM, math.pi / 2, (0.0, 0.0)),
            [[DOOR_FLANGE_RADIUS_MM, DOOR_FLANGE_RADIUS_MM + DOOR_FLANGE_DEPTH_MM]],
        )
    )
    all_vertices = [vertices]
    count = len(vertices)
    for loop, profile, label in ((outer, hem, "hem"), (hole, flange, "flange")):
        new, strip = swept_flange(loop, vertices, vertex_normals[loop], profile, count)
        all_vertices.append(new)
        faces.append(strip)
        labels += [label] * len(strip)
        count += len(new)
    wobj = Pose((1200.0, 550.0, 300.0), WOBJ_QUAT)
    return Part(
        name="car_door",
        title="Car door outer skin",
        vertices_mm=np.concatenate(all_vertices),
        faces=np.concatenate(faces),
        labels=tuple(labels),
        masked=("hem", "flange"),
        wobj=wobj,
        target_um=40.0,
        coating="clearcoat, 40 µm NDFT [choice: a typical 2K automotive clearcoat]",
        placement=(
            "The door stands upright on the part stand like the flat panel, outer skin to the "
            f"robot: its length runs along the booth's -y (front edge at y = {wobj.pos_mm[1]:g} "
            f"mm), its height up from z = {wobj.pos_mm[2]:g} mm, the crown's peak at "
            f"x = {wobj.pos_mm[0]:g} mm in front of the robot."
        ),
        steps=(
            f"Planform {length:g} x {height:g} mm: front edge vertical up to the belt line at "
            f"y = {DOOR_BELT_MM:g} mm, then leaning back {DOOR_A_PILLAR_RUN_MM:g} mm to the top "
            f"(the A-pillar); window opening from the belt line to y = {DOOR_WINDOW_TOP_MM:g} "
            f"mm between a {DOOR_FRONT_FRAME_MM:g} mm front and a {DOOR_REAR_FRAME_MM:g} mm "
            "rear frame.",
            "Skin z(x, y) = -(dx² / 2Rx + dy² / 2Ry), Rx = "
            f"{DOOR_CROWN_RADIUS_MM[0]:g} mm, Ry = {DOOR_CROWN_RADIUS_MM[1]:g} mm around "
            f"({DOOR_CROWN_TOP_MM[0]:g}, {DOOR_CROWN_TOP_MM[1]:g}) mm: a doubly curved crown "
            "to the robot (+z).",
            "Structured grid, finer toward the edges of every span, longest edge "
            f"{max_edge:.1f} mm (chord tolerance {CHORD_TOLERANCE_MM:g} mm on the crown).",
            f"Hemmed outer edge: a 180° bend of radius {DOOR_HEM_RADIUS_MM:g} mm and a "
            f"hem flange {DOOR_HEM_WIDTH_MM:g} mm wide behind the skin (label `hem`).",
            f"Window flange: a 90° bend of radius {DOOR_FLANGE_RADIUS_MM:g} mm and a "
            f"{DOOR_FLANGE_DEPTH_MM:g} mm return into the door (label `flange`).",
            f"Bends split under the chord tolerance and {ANGLE_TOLERANCE_DEG:g}° per segment, "
            "mitred at the corners.",
        ),
    )


# ---------------------------------------------------------------------------------------------
# Cabinet


CABINET_SIZE_MM = (800.0, 720.0, 450.0)
"""Outer width (x), height (y) and depth (z, the open front at z = depth, to the robot)."""
CABINET_WALL_MM = 18.0
"""Board thickness of the carcass (MDF) [choice]."""
CABINET_MAX_EDGE_MM = 35.0


def build_cabinet() -> Part:
    """An open cabinet carcass (a closed solid): back, sides, top and bottom; painted inside."""
    wall = CABINET_WALL_MM
    axes = []
    for size in CABINET_SIZE_MM:
        inner = wall + (size - 2.0 * wall) * graded(size - 2.0 * wall, CABINET_MAX_EDGE_MM)
        axes.append(np.concatenate(([0.0], inner, [size])))
    depth = CABINET_SIZE_MM[2]
    inner_z = wall + (depth - wall) * graded(depth - wall, CABINET_MAX_EDGE_MM)
    axes[2] = np.concatenate(([0.0], inner_z))
    shape = tuple(len(a) for a in axes)
    centres = [0.5 * (a[1:] + a[:-1]) for a in axes]
    cx, cy, cz = np.meshgrid(*centres, indexing="ij")
    cavity = (
        (cx > wall)
        & (cx < CABINET_SIZE_MM[0] - wall)
        & (cy > wall)
        & (cy < CABINET_SIZE_MM[1] - wall)
        & (cz > wall)
    )
    solid = ~cavity
    faces, labels = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        pad = [(0, 0)] * 3
        pad[axis] = (1, 1)
        filled = np.pad(solid, pad)
        hollow = np.pad(cavity, pad)
        lower = np.take(filled, range(shape[axis]), axis=axis)
        upper = np.take(filled, range(1, shape[axis] + 1), axis=axis)
        lower_cavity = np.take(hollow, range(shape[axis]), axis=axis)
        upper_cavity = np.take(hollow, range(1, shape[axis] + 1), axis=axis)
        for sign, here, there, there_cavity in (
            (1, lower, upper, upper_cavity),
            (-1, upper, lower, lower_cavity),
        ):
            where = np.argwhere(here & ~there)
            plane, cu, cv = where[:, axis], where[:, u], where[:, v]
            corners = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                idx = np.empty((len(where), 3), dtype=np.int64)
                idx[:, axis], idx[:, u], idx[:, v] = plane, cu + du, cv + dv
                corners.append(np.ravel_multi_index(idx.T, shape))
            if sign < 0:
                corners = corners[::-1]
            a, b, c, d = corners
            faces.append(np.stack((np.stack((a, b, c), -1), np.stack((a, c, d), -1)), 1))
            inside = there_cavity[here & ~there]
            front = (axis == 2) & (sign > 0) & (plane == shape[2] - 1)
            label = np.where(inside, "inside", np.where(front, "front_edge", "outside"))
            labels.append(np.repeat(label, 2))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    width, height, depth = CABINET_SIZE_MM
    wobj = Pose((1375.0, 400.0, 300.0), WOBJ_QUAT)
    return Part(
        name="cabinet",
        title="Open cabinet carcass",
        vertices_mm=grid,
        faces=np.concatenate(faces).reshape(-1, 3).astype(np.int64),
        labels=tuple(np.concatenate(labels).tolist()),
        masked=("outside",),
        wobj=wobj,
        target_um=35.0,
        coating="MDF topcoat, 35 µm NDFT [choice: one coat of a waterborne cabinet lacquer]",
        placement=(
            "The cabinet stands on the part stand with its open front to the robot: back panel "
            f"at x = {wobj.pos_mm[0]:g} mm (outer face), front edges at "
            f"x = {wobj.pos_mm[0] - depth:g} mm, the width along the booth's -y from "
            f"y = {wobj.pos_mm[1]:g} mm, the bottom at z = {wobj.pos_mm[2]:g} mm."
        ),
        steps=(
            f"Carcass {width:g} x {height:g} x {depth:g} mm (width x height x depth) of "
            f"{wall:g} mm boards: back, two sides, top and bottom, open at the front (+z).",
            "A closed solid (watertight): the boundary of the board cells of one rectilinear "
            "grid, so every inside corner is a sharp 90° meeting of two or three faces.",
            "Grid finer toward the inside corners, longest edge "
            f"{CABINET_MAX_EDGE_MM:g} mm; each grid rectangle two triangles.",
            "Labels: `inside` (the five inner faces), `front_edge` (the board edges around the "
            "opening), `outside` (not painted).",
        ),
    )


# ---------------------------------------------------------------------------------------------
# Chair shell


CHAIR_LIP = (30.0, 95.0)
"""The seat's rolled front edge: radius [mm] and turn [deg]."""
CHAIR_SEAT_MM = 380.0
"""Seat depth, falling 5 deg to the back."""
CHAIR_TRANSITION = (90.0, -80.0)
"""The curved seat-to-back transition: radius [mm] and turn [deg] (concave, painted side)."""
CHAIR_LUMBAR_MM = 120.0
CHAIR_BACK_CURVE = (500.0, 12.0)
"""The back's gentle backward curve above the lumbar part: radius [mm], turn [deg]."""
CHAIR_BACK_MM = 180.0
CHAIR_TOP_ROLL = (25.0, 45.0)
"""The rolled top edge of the back: radius [mm] and turn [deg]."""
CHAIR_HALF_WIDTH = ((0.0, 235.0), (0.45, 215.0), (0.62, 205.0), (1.0, 240.0))
"""Half width [mm] along the profile (share of its length): seat, waist, top of the back."""
CHAIR_DISH = ((0.0, 25.0), (0.45, 25.0), (0.62, 50.0), (1.0, 70.0))
"""How far the side edges stand out to the painted side [mm] along the profile."""
CHAIR_CORNER_MM = 50.0
"""Radius of the four rounded corners of the outline."""
CHAIR_MAX_EDGE_MM = 25.0


def _chair_profile() -> tuple[FloatArray, FloatArray]:
    """Points (z, y) and painted-side unit normals of the side profile, lip to top roll.

    A turtle walks the profile: lines and arcs, a positive turn counter-clockwise in the
    (z, y) plane; the painted side is on the right of the walking direction.
    """
    heading = math.pi / 2
    point = np.array([0.0, -CHAIR_LIP[0]])
    points, headings = [point], [heading]

    def line(length_mm: float) -> None:
        nonlocal point
        n = max(1, math.ceil(length_mm / CHAIR_MAX_EDGE_MM - 1e-9))
        direction = np.array([math.cos(heading), math.sin(heading)])
        for k in range(1, n + 1):
            points.append(point + direction * length_mm * k / n)
            headings.append(heading)
        point = points[-1]

    def arc(radius_mm: float, turn_deg: float) -> None:
        nonlocal point, heading
        turn = math.radians(turn_deg)
        side = 1.0 if turn > 0 else -1.0
        centre = point + side * radius_mm * np.array([-math.sin(heading), math.cos(heading)])
        n = arc_segments(radius_mm, turn)
        for k in range(1, n + 1):
            h = heading + turn * k / n
            points.append(centre - side * radius_mm * np.array([-math.sin(h), math.cos(h)]))
            headings.append(h)
        point, heading = points[-1], heading + turn

    arc(CHAIR_LIP[0], CHAIR_LIP[1])
    line(CHAIR_SEAT_MM)
    arc(*CHAIR_TRANSITION)
    line(CHAIR_LUMBAR_MM)
    arc(*CHAIR_BACK_CURVE)
    line(CHAIR_BACK_MM)
    arc(*CHAIR_TOP_ROLL)
    h = np.array(headings)
    return np.array(points), np.stack((np.sin(h), -np.cos(h)), axis=-1)


def _rounded_half_width(s_mm: FloatArray, half_mm: FloatArray, total_mm: float) -> FloatArray:
    """Half widths with the outline's corners rounded at both ends of the profile."""
    r = CHAIR_CORNER_MM
    end = np.minimum(s_mm, total_mm - s_mm)
    inset = np.where(end < r, r - np.sqrt(np.clip(r * r - (r - end) ** 2, 0.0, None)), 0.0)
    return half_mm - inset


def build_chair_shell() -> Part:
    """A moulded one-piece seat shell: rolled front, seat, curved transition, back, rolled top."""
    profile, profile_normals = _chair_profile()
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(profile, axis=0), axis=1))))
    share = s / s[-1]
    half = _rounded_half_width(s, np.interp(share, *zip(*CHAIR_HALF_WIDTH, strict=True)), s[-1])
    dish = np.interp(share, *zip(*CHAIR_DISH, strict=True))
    widest = float(np.max(half))
    dish_radius = widest * widest / (2.0 * float(np.max(dish)))
    max_edge = min(CHAIR_MAX_EDGE_MM, chord_edge_mm(dish_radius))
    t = 2.0 * graded(2.0 * widest, max_edge, grading=0.3) - 1.0
    x = half[:, None] * t[None, :]
    rise = dish[:, None] * t[None, :] ** 2
    zy = profile[:, None, :] + rise[..., None] * profile_normals[:, None, :]
    points = np.stack((x, zy[..., 1], zy[..., 0]), axis=-1)
    # Rows run along the profile (j, backward on the seat), columns across (i, growing with
    # x): x cross (-z) = +y, so the grid's triangles are counter-clockwise seen from the seat.
    faces = grid_faces(*x.shape)
    wobj = Pose((750.0, 0.0, 400.0), WOBJ_QUAT)
    top = wobj.pos_mm[2] + float(points[..., 1].max())
    return Part(
        name="chair_shell",
        title="Moulded chair shell",
        vertices_mm=points.reshape(-1, 3),
        faces=faces,
        labels=("shell",) * len(faces),
        masked=(),
        wobj=wobj,
        target_um=25.0,
        coating="soft-touch topcoat on a polypropylene shell, 25 µm NDFT [choice]",
        placement=(
            "The shell sits on the part stand facing the robot: the front of the seat at "
            f"x = {wobj.pos_mm[0]:g} mm, the seat at z = {wobj.pos_mm[2]:g} mm, the back rising "
            f"behind it to z = {top:.0f} mm, centred on y = {wobj.pos_mm[1]:g} mm."
        ),
        steps=(
            "Side profile walked as lines and arcs: a rolled front edge (radius "
            f"{CHAIR_LIP[0]:g} mm, {CHAIR_LIP[1]:g}°), the seat ({CHAIR_SEAT_MM:g} mm, falling "
            f"5° to the back), the transition (radius {CHAIR_TRANSITION[0]:g} mm, "
            f"{-CHAIR_TRANSITION[1]:g}°), the back ({CHAIR_LUMBAR_MM:g} mm, a "
            f"{CHAIR_BACK_CURVE[0]:g} mm arc of {CHAIR_BACK_CURVE[1]:g}°, {CHAIR_BACK_MM:g} mm) "
            f"and a rolled top edge (radius {CHAIR_TOP_ROLL[0]:g} mm, {CHAIR_TOP_ROLL[1]:g}°).",
            "Swept across the width: half width 235 mm at the seat, 205 mm at the waist, "
            f"240 mm at the top, corners rounded to {CHAIR_CORNER_MM:g} mm; the side edges "
            "dished 25 mm (seat) to 70 mm (top of the back) to the sitting side.",
            "Profile split under the chord and angle tolerances (longest edge "
            f"{CHAIR_MAX_EDGE_MM:g} mm), across the width finer toward the edges (longest edge "
            f"{max_edge:.1f} mm); an open sheet, painted on the sitting side.",
        ),
    )


BUILDERS: dict[str, Callable[[], Part]] = {
    "car_door": build_car_door,
    "cabinet": build_cabinet,
    "chair_shell": build_chair_shell,
}


# ---------------------------------------------------------------------------------------------
# Checks, reach and the files


def written_mesh(part: Part) -> trimesh.Trimesh:
    """The part's mesh as ``mesh.stl`` holds it: the used vertices in float32, faces in order."""
    used, faces = np.unique(part.faces, return_inverse=True)
    vertices = part.vertices_mm[used].astype(np.float32).astype(np.float64)
    return trimesh.Trimesh(vertices, faces.reshape(-1, 3), process=False)


def check_part(part: Part, mesh: trimesh.Trimesh) -> None:
    """Refuse a part whose mesh is not what it should be (a bug in its builder).

    Raises:
        ValueError: labels and faces differ in count, a face is degenerate, or the winding
            is inconsistent.

    """
    if len(part.labels) != len(mesh.faces):
        raise ValueError(f"{part.name}: {len(part.labels)} labels for {len(mesh.faces)} faces")
    smallest = float(mesh.area_faces.min())
    if smallest < 0.01:
        raise ValueError(f"{part.name}: a face of {smallest:g} mm² (degenerate)")
    welded = trimesh.Trimesh(mesh.vertices, mesh.faces)
    if not welded.is_winding_consistent:
        raise ValueError(f"{part.name}: inconsistent winding")


def painted_faces(part: Part) -> NDArray[np.bool_]:
    """(F,) True where the face is painted (its label is not masked)."""
    return ~np.isin(np.array(part.labels), part.masked)


def gun_poses(points_mm: FloatArray, normals: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TCP poses at the standoff along the normals, spraying against them, in ROLLS rolls each.

    Returns positions (N * ROLLS, 3) [mm] and quaternions (N * ROLLS, 4), sample-major.
    """
    spray = -normals
    reference = np.where(np.abs(spray[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x_axis = _unit(reference - np.sum(reference * spray, axis=1, keepdims=True) * spray)
    y_axis = np.cross(spray, x_axis)
    quat = matrix_to_quat(np.stack((x_axis, y_axis, spray), axis=-1))
    rolls = axis_angle_to_quat((0.0, 0.0, 1.0), 2.0 * np.pi * np.arange(ROLLS) / ROLLS)
    rolled = quat_multiply(quat[:, None, :], rolls[None, :, :]).reshape(-1, 4)
    pos = np.repeat(points_mm + STANDOFF_MM * normals, ROLLS, axis=0)
    return pos, rolled / np.linalg.norm(rolled, axis=1, keepdims=True)


def reach_share(
    mesh: trimesh.Trimesh, painted: NDArray[np.bool_], wobj: Pose
) -> tuple[int, FloatArray]:
    """How many of REACH_SAMPLES seeded points on the painted faces the arm can paint.

    A point counts when the default gun on IRB 52-7/1.45, its TCP at STANDOFF_MM along the
    face normal and spraying against it, reaches it (twin.robot.Kinematic: joint limits and
    singularity margins) in at least one of ROLLS rolls about the spray axis.

    Returns the count and the unreachable points (M, 3) [mm, work object].
    """
    rng = np.random.default_rng(REACH_SEED)
    candidates = np.flatnonzero(painted)
    weights = mesh.area_faces[candidates]
    faces = rng.choice(candidates, size=REACH_SAMPLES, p=weights / weights.sum())
    r1, r2 = np.sqrt(rng.random(REACH_SAMPLES)), rng.random(REACH_SAMPLES)
    corners = mesh.triangles[faces]
    points = (
        (1.0 - r1)[:, None] * corners[:, 0]
        + (r1 * (1.0 - r2))[:, None] * corners[:, 1]
        + (r1 * r2)[:, None] * corners[:, 2]
    )
    pos, quat = gun_poses(points, mesh.face_normals[faces])
    ok = Kinematic(wobj=wobj).check_many(pos, quat).ok.reshape(-1, ROLLS).any(axis=1)
    return int(ok.sum()), points[~ok]


def _toml_list(values: Sequence[float | str]) -> str:
    return "[" + ", ".join(f'"{v}"' if isinstance(v, str) else repr(float(v)) for v in values) + "]"


def part_toml(part: Part) -> str:
    """The ``part.toml`` text of a part (docs/architecture.md §5)."""
    lines = [
        'format = "paint-twin part v1"',
        f'name = "{part.name}"',
        'mesh = "mesh.stl"',
        'source = "make_parts.py"',
        'source_units = "mm"',
        f"target_um = {part.target_um!r}",
        "",
        "[wobj]",
        f"pos_mm = {_toml_list(part.wobj.pos_mm)}",
        f"quat = {_toml_list(part.wobj.quat)}",
    ]
    if part.masked:
        lines += [
            "",
            "[[mask]]",
            'kind = "labels"',
            'file = "face_labels.txt"',
            f"exclude = {_toml_list(part.masked)}",
        ]
    return "\n".join(lines) + "\n"


def readme(part: Part, mesh: trimesh.Trimesh, reached: int, missed: FloatArray) -> str:
    """The part's README.md (MuJoCo Menagerie style)."""
    painted = painted_faces(part)
    size = mesh.bounds[1] - mesh.bounds[0]
    area = float(mesh.area_faces[painted].sum())
    closed = trimesh.Trimesh(mesh.vertices, mesh.faces).is_watertight
    labels, counts = np.unique(np.array(part.labels), return_counts=True)
    pairs = zip(labels.tolist(), counts.tolist(), strict=True)
    label_text = ", ".join(f"`{label}` {count}" for label, count in pairs)
    mask = (
        "`face_labels.txt` (one label per face), not painted: "
        + ", ".join(f"`{m}`" for m in part.masked)
        if part.masked
        else "none (every face is painted)"
    )
    if len(missed):
        low, high = missed.min(axis=0), missed.max(axis=0)
        where = (
            f" The {len(missed)} missed lie at x {low[0]:.0f}..{high[0]:.0f}, "
            f"y {low[1]:.0f}..{high[1]:.0f}, z {low[2]:.0f}..{high[2]:.0f} mm (work object)."
        )
    else:
        where = ""
    steps = "\n".join(f"{k}. {step}" for k, step in enumerate(part.steps, start=1))
    files = "`part.toml`, `mesh.stl`" + (", `face_labels.txt`" if part.masked else "")
    return f"""# {part.title} (paint-twin part)

A realistic part to rehearse painting on, {"a closed" if closed else "an open"} triangle mesh
in mm in its work-object frame, face normals to the painted side. Generated by
`make_parts.py` (no CAD file); regenerate with `python assets/parts/make_parts.py`.

## Overview

| | |
|---|---|
| Provenance | generated by make_parts.py (numpy + trimesh, no third-party CAD) |
| Size | {size[0]:.1f} x {size[1]:.1f} x {size[2]:.1f} mm (bounding box, x y z) |
| Triangles | {len(mesh.faces)} |
| Vertices | {len(mesh.vertices)} |
| Edges | {mesh.edges_unique_length.min():.2f} to {mesh.edges_unique_length.max():.1f} mm |
| Closed (watertight) | {"yes" if closed else "no"} |
| Painted area | {round(area)} mm² ({area / 1e6:.4f} m², {int(painted.sum())} faces) |
| Face labels | {label_text} |
| Paint mask | {mask} |
| Coating target | {part.coating} |

## Derivation steps

{steps}

Tessellated like a CAD STL export: chord tolerance {CHORD_TOLERANCE_MM:g} mm, angle tolerance
{ANGLE_TOLERANCE_DEG:g}°, a longest edge per surface; written by trimesh as binary STL.

## Work-object placement

`[wobj]` pos_mm {list(part.wobj.pos_mm)}, quat {list(part.wobj.quat)} (w, x, y, z) in the
flat-panel booth (`assets/irb52/scene.xml`, robot base at the origin): x_wobj = -y_base,
y_wobj = +z_base, z_wobj = -x_base, as the flat panel's work object.
{part.placement}

Reach: {reached} of {REACH_SAMPLES} points sampled on the painted faces (area-weighted, seed
{REACH_SEED}) are reachable by the default gun on IRB 52-7/1.45 with its TCP {STANDOFF_MM:g} mm
along the face normal, spraying square to the surface, for at least one of {ROLLS} rolls about
the spray axis (`twin.robot.Kinematic`: joint limits and singularity margins; collisions are not
checked).{where}

## Files

{files}

## License

Apache-2.0, as the repository (the geometry is generated, not taken from a model).
"""


def write_part(part: Part, folder: Path) -> str:
    """Check a part and write its folder; returns a one-line summary."""
    mesh = written_mesh(part)
    check_part(part, mesh)
    reached, missed = reach_share(mesh, painted_faces(part), part.wobj)
    folder.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(folder / "mesh.stl", mesh.export(file_type="stl"))
    if part.masked:
        write_text_atomic(folder / "face_labels.txt", "\n".join(part.labels) + "\n")
    write_text_atomic(folder / "part.toml", part_toml(part))
    write_text_atomic(folder / "README.md", readme(part, mesh, reached, missed))
    return f"{part.name}: {len(mesh.faces)} triangles, reach {reached}/{REACH_SAMPLES} -> {folder}"


def main(argv: list[str] | None = None) -> int:
    """Write the parts named on the command line (default: all); exit status 0, 2 bad usage."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help=f"parts (default: all of {list(BUILDERS)})")
    parser.add_argument("-o", "--out", type=Path, default=PARTS_DIR, help="output folder")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.names) - set(BUILDERS))
    if unknown:
        print(f"make_parts: unknown parts {unknown} (known: {list(BUILDERS)})", file=sys.stderr)
        return 2
    for name in args.names or list(BUILDERS):
        print(write_part(BUILDERS[name](), args.out / name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
