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
from numpy.typing import ArrayLike, NDArray

from twin.files import write_bytes_atomic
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


def joined_spans(breaks: Sequence[ArrayLike], nodes: Sequence[FloatArray]) -> FloatArray:
    """Consecutive spans ``breaks[k]..breaks[k + 1]`` split at ``nodes[k]`` (in [0, 1]), joined
    along the last axis with each shared end once (breaks may be arrays (..., 1)).
    """  # noqa: D205
    lead = np.broadcast_shapes(*(np.shape(b) for b in breaks))[:-1]
    parts = [
        np.broadcast_to(lo + (np.asarray(hi) - lo) * t[k > 0 :], (*lead, len(t) - (k > 0)))
        for k, (lo, hi, t) in enumerate(zip(breaks[:-1], breaks[1:], nodes, strict=True))
    ]
    return np.concatenate(parts, axis=-1)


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


def bend_profile(radius_mm: float, angle_rad: float, leg_mm: tuple[float, float]) -> FloatArray:
    """A flange cross-section for :func:`swept_flange`: a bend away from the painted face, then
    a straight leg.

    The bend of ``radius_mm`` turns the sheet by ``angle_rad`` from its edge (split under the
    tolerances); the leg ends ``leg_mm`` = (a, d) [mm] further on.
    """  # noqa: D205
    n = arc_segments(radius_mm, angle_rad)
    phi = np.linspace(0.0, angle_rad, n + 1)[1:]
    bend = np.stack((radius_mm * np.sin(phi), radius_mm * (1.0 - np.cos(phi))), axis=-1)
    return np.concatenate((bend, bend[-1:] + np.asarray(leg_mm)))


def rectangle_loop(cols: int, rows: tuple[int, int], columns: tuple[int, int]) -> IntArray:
    """Vertex indices around a rectangle of a row-major grid with ``cols`` columns.

    The rectangle spans grid rows ``rows`` = (j0, j1) and columns ``columns`` = (i0, i1); the
    loop runs counter-clockwise seen from +z when i grows along x and j along y.
    """
    (j0, j1), (i0, i1) = rows, columns
    j, i = np.arange(j0, j1), np.arange(i0, i1)
    return np.concatenate(
        (j0 * cols + i, j * cols + i1, j1 * cols + i1 + i0 - i, (j1 + j0 - j) * cols + i0)
    ).astype(np.int64)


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


def _door_skin(max_edge_mm: float) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    """The skin's grid: points and normals (rows, cols, 3), and the window's grid rectangle.

    Rows are heights (belt line and window top on grid rows), columns run from the front edge
    through the front frame, the window and the rear frame, leaning with the A-pillar above the
    belt. Returns the window as (j0, j1, i0, i1).
    """
    length = DOOR_LENGTH_MM
    spans_x = (
        DOOR_FRONT_FRAME_MM,
        length - DOOR_FRONT_FRAME_MM - DOOR_REAR_FRAME_MM,
        DOOR_REAR_FRAME_MM,
    )
    spans_y = (DOOR_BELT_MM, DOOR_WINDOW_TOP_MM - DOOR_BELT_MM, DOOR_HEIGHT_MM - DOOR_WINDOW_TOP_MM)
    nodes_x = [graded(span, max_edge_mm, DOOR_GRADING) for span in spans_x]
    nodes_y = [graded(span, max_edge_mm, DOOR_GRADING) for span in spans_y]
    y = joined_spans(np.cumsum((0.0, *spans_y)), nodes_y)
    front = _door_front_mm(y)[:, None]
    x = joined_spans(
        (front, front + DOOR_FRONT_FRAME_MM, length - DOOR_REAR_FRAME_MM, length),
        nodes_x,
    )
    points, normals = _door_surface(x, np.broadcast_to(y[:, None], x.shape))
    j0 = len(nodes_y[0]) - 1
    i0 = len(nodes_x[0]) - 1
    window = (j0, j0 + len(nodes_y[1]) - 1, i0, i0 + len(nodes_x[1]) - 1)
    return points, normals, window


def build_car_door() -> Part:
    """The car-door outer skin with its window opening, hemmed outer edge and window flange."""
    max_edge = min(DOOR_MAX_EDGE_MM, chord_edge_mm(min(DOOR_CROWN_RADIUS_MM)))
    points, normals, (j0, j1, i0, i1) = _door_skin(max_edge)
    rows, cols = points.shape[:2]
    jq, iq = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    window = (jq >= j0) & (jq < j1) & (iq >= i0) & (iq < i1)
    vertices = points.reshape(-1, 3)
    vertex_normals = normals.reshape(-1, 3)
    faces = [grid_faces(rows, cols, ~window)]
    labels = ["skin"] * len(faces[0])
    hem = bend_profile(DOOR_HEM_RADIUS_MM, math.pi, (-DOOR_HEM_WIDTH_MM, 0.0))
    flange = bend_profile(DOOR_FLANGE_RADIUS_MM, math.pi / 2, (0.0, DOOR_FLANGE_DEPTH_MM))
    loops = (
        (rectangle_loop(cols, (0, rows - 1), (0, cols - 1)), hem, "hem"),
        (rectangle_loop(cols, (j0, j1), (i0, i1))[::-1], flange, "flange"),  # skin on its left
    )
    all_vertices = [vertices]
    count = len(vertices)
    for loop, profile, label in loops:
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
            f"Planform {DOOR_LENGTH_MM:g} x {DOOR_HEIGHT_MM:g} mm: front edge vertical up to "
            f"the belt line at y = {DOOR_BELT_MM:g} mm, then leaning back "
            f"{DOOR_A_PILLAR_RUN_MM:g} mm to the top "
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


def cell_boundary(solid: NDArray[np.bool_]) -> tuple[IntArray, IntArray]:
    """The boundary of the solid cells of a rectilinear grid, as outward-wound quads.

    Args:
        solid: (nx, ny, nz) True where a grid cell is solid.

    Returns:
        Quads (Q, 4) of node indices (row-major over the (nx + 1, ny + 1, nz + 1) nodes),
        counter-clockwise seen from outside, and (Q, 3) the empty cell each one faces (an
        index may be -1 or n: beyond the grid).

    """
    nodes = tuple(n + 1 for n in solid.shape)
    padded = np.pad(solid, 1)
    quads, faced = [], []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        step = np.zeros(3, dtype=np.int64)
        step[axis] = 1
        for sign in (1, -1):
            window = [slice(1, -1)] * 3
            window[axis] = slice(1 + sign, padded.shape[axis] - 1 + sign)
            cells = np.argwhere(solid & ~padded[tuple(window)])
            plane = cells[:, axis] + (sign > 0)
            corners = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                node = np.empty_like(cells)
                node[:, axis], node[:, u], node[:, v] = plane, cells[:, u] + du, cells[:, v] + dv
                corners.append(np.ravel_multi_index(node.T, nodes))
            quads.append(np.stack(corners if sign > 0 else corners[::-1], axis=-1))
            faced.append(cells + sign * step)
    return np.concatenate(quads), np.concatenate(faced)


def build_cabinet() -> Part:
    """An open cabinet carcass (a closed solid): back, sides, top and bottom; painted inside."""
    wall = CABINET_WALL_MM
    width, height, depth = CABINET_SIZE_MM
    boards = np.array([0.0, 1.0])
    axes = [
        joined_spans(
            (0.0, wall, size - wall, size),
            (boards, graded(size - 2 * wall, CABINET_MAX_EDGE_MM), boards),
        )
        for size in (width, height)
    ]
    axes.append(
        joined_spans((0.0, wall, depth), (boards, graded(depth - wall, CABINET_MAX_EDGE_MM)))
    )
    cx, cy, cz = np.meshgrid(*(0.5 * (a[1:] + a[:-1]) for a in axes), indexing="ij")
    cavity = (cx > wall) & (cx < width - wall) & (cy > wall) & (cy < height - wall) & (cz > wall)
    quads, faced = cell_boundary(~cavity)
    in_grid = np.all((faced >= 0) & (faced < cavity.shape), axis=1)
    front = faced[:, 2] == cavity.shape[2]
    label = np.where(in_grid, "inside", np.where(front, "front_edge", "outside"))
    faces = np.stack((quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]), axis=1).reshape(-1, 3)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    wobj = Pose((1375.0, 400.0, 300.0), WOBJ_QUAT)
    return Part(
        name="cabinet",
        title="Open cabinet carcass",
        vertices_mm=grid,
        faces=faces.astype(np.int64),
        labels=tuple(np.repeat(label, 2).tolist()),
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
"""Seat depth; it falls to the back by the lip's turn beyond 90 deg."""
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
CHAIR_WIDTH_GRADING = 0.3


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
    t = 2.0 * graded(2.0 * widest, max_edge, CHAIR_WIDTH_GRADING) - 1.0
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
            f"{CHAIR_LIP[1] - 90:g}° to the back), the transition (radius "
            f"{CHAIR_TRANSITION[0]:g} mm, "
            f"{-CHAIR_TRANSITION[1]:g}°), the back ({CHAIR_LUMBAR_MM:g} mm, a "
            f"{CHAIR_BACK_CURVE[0]:g} mm arc of {CHAIR_BACK_CURVE[1]:g}°, {CHAIR_BACK_MM:g} mm) "
            f"and a rolled top edge (radius {CHAIR_TOP_ROLL[0]:g} mm, {CHAIR_TOP_ROLL[1]:g}°).",
            "Swept across the width: half width "
            + ", ".join(f"{w:g} mm at {100 * at:g} %" for at, w in CHAIR_HALF_WIDTH)
            + f" of the profile, corners rounded to {CHAIR_CORNER_MM:g} mm; the side edges "
            "dished to the sitting side by "
            + ", ".join(f"{d:g} mm at {100 * at:g} %" for at, d in CHAIR_DISH)
            + ".",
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


@dataclass(frozen=True)
class ReachFigure:
    """What :func:`reach_share` found.

    Attributes:
        reached: how many of the REACH_SAMPLES points the arm paints.
        missed_mm: (M, 3) the points it does not reach [mm, work object].
        tcp_base_mm: (REACH_SAMPLES, 3) the TCP of every sample in the robot base [mm].

    """

    reached: int
    missed_mm: FloatArray
    tcp_base_mm: FloatArray


def reach_share(mesh: trimesh.Trimesh, painted: NDArray[np.bool_], wobj: Pose) -> ReachFigure:
    """How many of REACH_SAMPLES seeded points on the painted faces the arm can paint.

    A point counts when the default gun on IRB 52-7/1.45, its TCP at STANDOFF_MM along the
    face normal and spraying against it, reaches it (twin.robot.Kinematic: joint limits and
    singularity margins) in at least one of ROLLS rolls about the spray axis.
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
    normals = mesh.face_normals[faces]
    pos, quat = gun_poses(points, normals)
    ok = Kinematic(wobj=wobj).check_many(pos, quat).ok.reshape(-1, ROLLS).any(axis=1)
    return ReachFigure(int(ok.sum()), points[~ok], wobj.apply(points + STANDOFF_MM * normals))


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


def _span_text(points_mm: FloatArray) -> str:
    low, high = points_mm.min(axis=0), points_mm.max(axis=0)
    return ", ".join(f"{a} {lo:.0f}..{hi:.0f}" for a, lo, hi in zip("xyz", low, high, strict=True))


def readme(part: Part, mesh: trimesh.Trimesh, reach: ReachFigure) -> str:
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
    where = f"the TCPs lie at {_span_text(reach.tcp_base_mm)} mm in the base frame."
    if len(reach.missed_mm):
        where += f" The {len(reach.missed_mm)} missed lie at {_span_text(reach.missed_mm)} mm"
        where += " (work object)."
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

Reach: {reach.reached} of {REACH_SAMPLES} points sampled on the painted faces (area-weighted,
seed {REACH_SEED}) are reachable by the default gun on IRB 52-7/1.45 with its TCP
{STANDOFF_MM:g} mm along the face normal, spraying square to the surface, for at least one of
{ROLLS} rolls about the spray axis (`twin.robot.Kinematic`: joint limits and singularity
margins; collisions are not checked); {where}

## Files

{files}

## License

Apache-2.0, as the repository (the geometry is generated, not taken from a model).
"""


def write_part(part: Part, folder: Path) -> str:
    """Check a part and write its folder (each file atomically, once all are made).

    Returns a one-line summary.

    Raises:
        ValueError: the part's mesh is unsound (:func:`check_part`); nothing is written.
        OSError: the folder cannot be written.

    """
    mesh = written_mesh(part)
    check_part(part, mesh)
    reach = reach_share(mesh, painted_faces(part), part.wobj)
    files = {"mesh.stl": mesh.export(file_type="stl")}
    if part.masked:
        files["face_labels.txt"] = ("\n".join(part.labels) + "\n").encode()
    files["part.toml"] = part_toml(part).encode()
    files["README.md"] = readme(part, mesh, reach).encode()
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        write_bytes_atomic(folder / name, data)
    return (
        f"{part.name}: {len(mesh.faces)} triangles, reach {reach.reached}/{REACH_SAMPLES} "
        f"-> {folder}"
    )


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
