"""Benchmark of the paint on mesh parts: deposition with occlusion, ray engines, brute force.

Part: a ribbed panel of about 200,000 triangles, every triangle one cell (edges under 5 mm): a
1200 x 800 mm plate (z = 0, facing +z) with two ribs across it (5 mm thick, 60 mm high, at x =
400 and 800: two walls and a top each), so the ribs shade the plate near their feet.
Workload: 15,000 samples (60 s at 250 Hz) of a serpentine raster at 500 mm/s, pitch 40 mm, brush
2, gun perpendicular 250 mm above the plate (``benchmarks/paint.py``'s raster: 20 rows of 1,462 mm,
so the strokes overshoot the plate by 131 mm at each end).

Sections (each adds its keys to the result):

* ``deposit``: ``mesh_deposit_s`` is the best of ``REPEATS`` wall times of ``Deposition.add`` +
  reading the film with occlusion by embree rays (the default); ``mesh_setup_s`` building the
  deposition (spatial index, sight test, embree scene); ``mesh_deposit_s_depth_buffer`` the
  same with the depth buffer instead of rays.
* ``occlusion``: ``occlusion_rays_per_s`` of each engine on the segments from the gun to the lit
  cells of ``RAY_NODES`` nodes along the raster: embree (``EmbreeRays.blocked``), MuJoCo
  (``MujocoRays.blocked``: ``mj_multiRay`` per node) and the depth buffer (``visible_mask``,
  per candidate cell); ``occlusion_shaded_pct`` the share of those segments each finds blocked.
* ``brute_force``: ``brute_force_ratio`` is the time of evaluating the projection law on every
  cell for every node (timed on ``BRUTE_NODES`` nodes, scaled to the run's nodes; no occlusion)
  over ``mesh_deposit_s``.
* ``import``: ``import_s`` is the wall time of ``twin.part.import_part`` (read, check, write the
  part folder) of a binary STL of ``IMPORT_TRIANGLES`` triangles (a 1000 x 500-square sheet, its
  vertices repeated per triangle as STL stores them).

Usage: ``python benchmarks/mesh_paint.py [--json]``
"""

import argparse
import json
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from paint import BRUSH, RATE_HZ, SPEED_MM_S, serpentine_samples  # benchmarks/paint.py's raster

from twin.paint import (
    DEFAULT_MAX_STEP_FRACTION,
    BrushTable,
    Deposition,
    DepositionSettings,
    Workpiece,
    load_brush_table,
    mesh_workpiece,
)
from twin.paint.occlusion import visible_mask
from twin.paint.projection import surface_rate_mm_s
from twin.paint.ray_casting import EmbreeRays, MujocoRays
from twin.paint.sampling import spray_nodes
from twin.part import ImportRequest, import_part
from twin.part.mesh_file import write_mesh_stl
from twin.rotations import quat_to_matrix

SAMPLES = 15_000
PITCH_MM = 40.0
ROWS = 20
REPEATS = 2
PLATE_MM = (1200.0, 800.0)
PLATE_SQUARES = (355, 235)
RIB_X_MM = (400.0, 800.0)
RIB_THICK_MM = 5.0
RIB_HEIGHT_MM = 60.0
RIB_SQUARES = (17, 229)  # up the wall, along it
RAY_NODES = 40
IMPORT_TRIANGLES = 1_000_000
IMPORT_SQUARES = (1000, 500)
BRUTE_NODES = 20

Samples = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _sheet(origin, e1, e2, n1, n2) -> tuple[np.ndarray, np.ndarray]:
    """Triangles over ``origin + s e1 + t e2`` (0..1), n1 x n2 squares, normal e1 x e2."""
    s, t = np.meshgrid(np.linspace(0, 1, n1 + 1), np.linspace(0, 1, n2 + 1), indexing="ij")
    points = np.asarray(origin) + s[..., None] * np.asarray(e1) + t[..., None] * np.asarray(e2)
    index = np.arange((n1 + 1) * (n2 + 1)).reshape(n1 + 1, n2 + 1)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    return points.reshape(-1, 3), np.concatenate((np.stack((a, b, c), 1), np.stack((a, c, d), 1)))


def ribbed_panel() -> Workpiece:
    """The benchmark part (about 200,000 triangles, one cell each)."""
    lx, ly = PLATE_MM
    up, along = RIB_SQUARES
    sheets = [_sheet((0, 0, 0), (lx, 0, 0), (0, ly, 0), *PLATE_SQUARES)]
    for x in RIB_X_MM:
        top = (0.0, 0.0, RIB_HEIGHT_MM)
        sheets += [
            _sheet((x, 0, 0), top, (0, ly, 0), up, along),  # wall facing -x
            _sheet((x + RIB_THICK_MM, 0, 0), (0, ly, 0), top, along, up),  # wall facing +x
            _sheet((x, 0, RIB_HEIGHT_MM), (RIB_THICK_MM, 0, 0), (0, ly, 0), 2, along),  # top
        ]
    vertices, faces, offset = [], [], 0
    for v, f in sheets:
        vertices.append(v)
        faces.append(f + offset)
        offset += v.shape[0]
    return mesh_workpiece("ribbed_panel", np.concatenate(vertices), np.concatenate(faces))


def raster_samples() -> Samples:
    """The serpentine raster over the middle of the plate (gun on throughout)."""
    row_length = (SAMPLES / RATE_HZ * SPEED_MM_S - (ROWS - 1) * PITCH_MM) / ROWS
    middle_x, middle_y = PLATE_MM[0] / 2, PLATE_MM[1] / 2
    rows = middle_y - PITCH_MM * (ROWS - 1) / 2 + PITCH_MM * np.arange(ROWS)
    return serpentine_samples((middle_x - row_length / 2, middle_x + row_length / 2), rows, SAMPLES)


def _nodes(brushes: BrushTable, samples: Samples):
    """The spray nodes the deposition evaluates for ``samples``."""
    brush = brushes.get(BRUSH)
    step = np.zeros(BRUSH + 1)
    step[BRUSH] = DEFAULT_MAX_STEP_FRACTION * min(brush.footprint.semi_axes_mm)
    standoff = np.zeros(BRUSH + 1)
    standoff[BRUSH] = brush.standoff_mm
    return spray_nodes(*samples, step, standoff)


def deposit_section(part: Workpiece, brushes: BrushTable, samples: Samples) -> dict:
    """``mesh_deposit_s``, ``mesh_setup_s`` and ``mesh_deposit_s_depth_buffer``."""
    result = {}
    for engine, key in (
        ("embree", "mesh_deposit_s"),
        ("depth_buffer", "mesh_deposit_s_depth_buffer"),
    ):
        best, setup = float("inf"), float("inf")
        for _ in range(REPEATS):
            start = time.perf_counter()
            deposition = Deposition(part, brushes, DepositionSettings(mesh_occlusion=engine))
            middle = time.perf_counter()
            deposition.add(*samples)
            _ = deposition.dft_mm
            best = min(best, time.perf_counter() - middle)
            setup = min(setup, middle - start)
        result[key] = round(best, 3)
        if engine == "embree":
            result["mesh_setup_s"] = round(setup, 3)
    return result


def _segments(part: Workpiece, brushes: BrushTable, samples: Samples):
    """Gun-to-cell segments of the lit cells of ``RAY_NODES`` nodes spread along the raster."""
    nodes = _nodes(brushes, samples)
    brush = brushes.get(BRUSH)
    picks = np.linspace(0, len(nodes) - 1, RAY_NODES).round().astype(int)
    parts = []
    for k, e in enumerate(picks.tolist()):
        rot = quat_to_matrix(nodes.quat[e])
        rate = surface_rate_mm_s(part.centres_mm, part.normals, nodes.pos_mm[e], rot, brush)
        lit = np.flatnonzero(rate)
        r = part.centres_mm[lit] - nodes.pos_mm[e]
        local = r @ rot
        facing = -np.einsum("ij,ij->i", r, part.normals[lit])
        parts.append(
            (np.full(lit.size, k), np.tile(nodes.pos_mm[e], (lit.size, 1)), r, local, facing)
        )
    node, origins, r, local, facing = (np.concatenate(c) for c in zip(*parts, strict=True))
    return node, origins, r, local, facing


def occlusion_section(part: Workpiece, brushes: BrushTable, samples: Samples) -> dict:
    """``occlusion_rays_per_s`` and ``occlusion_shaded_pct`` of each engine."""
    node, origins, r, local, facing = _segments(part, brushes, samples)
    length = np.linalg.norm(r, axis=1)
    dirs = r / length[:, None]
    h = brushes.get(BRUSH).standoff_mm
    cell_mm = float(np.sqrt(2.0 * np.median(part.areas_mm2)))
    mesh = part.mesh
    engines: dict[str, Callable[[], np.ndarray]] = {
        "embree": lambda: EmbreeRays(mesh.vertices_mm, mesh.faces),
        "mujoco": lambda: MujocoRays(mesh.vertices_mm, mesh.faces),
    }
    rates, shaded = {}, {}
    for name, build in engines.items():
        rays = build()
        start = time.perf_counter()
        blocked = rays.blocked(origins, dirs, length)
        rates[name] = round(length.size / (time.perf_counter() - start))
        shaded[name] = round(100.0 * float(blocked.mean()), 3)
    scale = h / local[:, 2]
    start = time.perf_counter()
    seen = visible_mask(
        node,
        local[:, 0] * scale,
        local[:, 1] * scale,
        length,
        facing / length,
        local[:, 2],
        h,
        cell_mm,
    )
    rates["depth_buffer"] = round(length.size / (time.perf_counter() - start))
    shaded["depth_buffer"] = round(100.0 * float(1.0 - seen.mean()), 3)
    return {
        "occlusion_rays_per_s": rates,
        "occlusion_shaded_pct": shaded,
        "ray_segments": int(length.size),
    }


def brute_force_section(
    part: Workpiece, brushes: BrushTable, samples: Samples, deposit_s: float
) -> dict:
    """``brute_force_s_estimate`` and ``brute_force_ratio`` (over ``mesh_deposit_s``)."""
    nodes = _nodes(brushes, samples)
    brush = brushes.get(BRUSH)
    start = time.perf_counter()
    for e in range(BRUTE_NODES):
        rot = quat_to_matrix(nodes.quat[e])
        surface_rate_mm_s(part.centres_mm, part.normals, nodes.pos_mm[e], rot, brush)
    brute_s = (time.perf_counter() - start) * len(nodes) / BRUTE_NODES
    return {
        "brute_force_s_estimate": round(brute_s, 2),
        "brute_force_ratio": round(brute_s / deposit_s, 1),
        "nodes": len(nodes),
    }


def import_section() -> dict:
    """``import_s``: a 1,000,000-triangle binary STL into a part folder."""
    n1, n2 = IMPORT_SQUARES
    vertices, faces = _sheet((0, 0, 0), (2000.0, 0, 0), (0, 1000.0, 0), n1, n2)
    with tempfile.TemporaryDirectory(prefix="mesh-import-") as folder:
        source = Path(folder) / "sheet.stl"
        write_mesh_stl(source, vertices, faces)
        start = time.perf_counter()
        import_part(ImportRequest(source, "sheet", "mm", Path(folder) / "sheet"))
        import_s = time.perf_counter() - start
    return {"import_s": round(import_s, 2), "import_triangles": int(faces.shape[0])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()

    part = ribbed_panel()
    brushes = load_brush_table()
    samples = raster_samples()
    result = {
        "triangles": int(part.mesh.faces.shape[0]),
        "cells": part.cell_count,
        "samples": SAMPLES,
    }
    result |= deposit_section(part, brushes, samples)
    result |= occlusion_section(part, brushes, samples)
    result |= brute_force_section(part, brushes, samples, result["mesh_deposit_s"])
    result |= import_section()
    if args.json:
        print(json.dumps(result))
        return 0
    print(
        f"ribbed panel: {result['triangles']:,} triangles, {result['cells']:,} cells; "
        f"{SAMPLES:,} samples at {RATE_HZ:g} Hz ({result['nodes']:,} spray nodes)"
    )
    print(
        f"deposit with embree occlusion: {result['mesh_deposit_s']:.3f} s (best of {REPEATS}; "
        f"target <= 1.0 s), set-up {result['mesh_setup_s']:.3f} s"
    )
    print(f"the same with the depth buffer: {result['mesh_deposit_s_depth_buffer']:.3f} s")
    print(f"occlusion on {result['ray_segments']:,} gun-to-cell segments of {RAY_NODES} nodes:")
    for name, rate in result["occlusion_rays_per_s"].items():
        shaded = result["occlusion_shaded_pct"][name]
        print(f"  {name:<13} {rate / 1e6:8.2f} M/s   shaded {shaded:6.2f} %")
    print(
        f"brute force (the law on every cell for every node, no occlusion): "
        f"{result['brute_force_s_estimate']:.1f} s, {result['brute_force_ratio']:.0f}x the deposit"
    )
    print(
        f"import of a {result['import_triangles']:,}-triangle STL into a part folder: "
        f"{result['import_s']:.2f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
