"""Validation of the paint on mesh parts against the analytic parts and against mass balance.

Each comparison replays one recording on both sides: the golden flat-panel rehearsal on the flat
panel and its triangle mesh; a raster along the curved panel's normals on the cylinder segment
and its mesh.
"""

from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest

from tests.paint.meshes import cylinder_segment, merge, rectangle
from twin.paint import (
    Deposition,
    DepositionSettings,
    deposit_recording,
    load_workpiece,
    mesh_workpiece,
)
from twin.rotations import matrix_to_quat, quat_to_matrix
from twin.teach.recording import read_recording

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
RAY_ENGINES = ("embree", "mujoco")
COMPARED = ("coverage_pct", "dft_mean_um", "dft_cv")


def _relative_errors(analytic, meshed):
    a, m = analytic.to_dict(), meshed.to_dict()
    assert a.keys() == m.keys()
    return {key: abs(m[key] / a[key] - 1.0) for key in COMPARED}


def test_a_meshed_flat_panel_scores_within_1_pct_of_the_analytic_panel(brushes):
    recording = read_recording(GOLDEN / "offline_flat_panel" / "recording.csv")
    mesh = mesh_workpiece("flat_panel", *rectangle((0, 0, 0), (1000, 0, 0), (0, 700, 0), 100, 70))
    assert mesh.cell_count > 100_000  # 10 mm grid squares split into 5 mm cells
    analytic = deposit_recording(recording, load_workpiece("flat_panel"), brushes).score(25.0)
    meshed = deposit_recording(recording, mesh, brushes).score(25.0)
    assert analytic.coverage_pct > 80.0  # a real raster, not an empty film
    errors = _relative_errors(analytic, meshed)
    assert max(errors.values()) < 0.01, errors
    assert meshed.gun_on_off_part_s == pytest.approx(analytic.gun_on_off_part_s)
    assert meshed.deposited_ml == pytest.approx(analytic.deposited_ml, rel=0.01)


def _curved_raster(pitch_mm=50.0, standoff_mm=250.0, speed_mm_s=500.0, rate_hz=250.0):
    """Strokes along y at fixed angles, the gun on the normal at ``standoff_mm``, brush 2."""
    radius = 600.0 + standoff_mm
    corners = []
    for k, theta in enumerate(np.arange(-35.0, 35.01, np.degrees(pitch_mm / 600.0))):
        corners += [(theta, 10.0), (theta, 690.0)][:: 1 if k % 2 == 0 else -1]
    corners = np.array(corners)
    path = np.concatenate(
        [a + np.linspace(0, 1, 100)[:-1, None] * (b - a) for a, b in pairwise(corners)]
        + [corners[-1:]]
    )

    def point(theta_deg, y):
        t = np.radians(theta_deg)
        return np.stack((400 + radius * np.sin(t), y, -600 + radius * np.cos(t)), axis=-1)

    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(point(*path.T), axis=0), axis=1))]
    t = np.arange(0.0, arc[-1] / speed_mm_s, 1.0 / rate_hz)
    theta = np.interp(t * speed_mm_s, arc, path[:, 0])
    y = np.interp(t * speed_mm_s, arc, path[:, 1])
    spray = -np.stack((np.sin(np.radians(theta)), 0 * theta, np.cos(np.radians(theta))), axis=-1)
    along = np.tile([0.0, 1.0, 0.0], (t.size, 1))
    frame = np.stack((along, np.cross(spray, along), spray), axis=-1)
    return t, point(theta, y), matrix_to_quat(frame), np.full(t.size, 2)


def test_a_meshed_cylinder_segment_scores_within_2_pct_of_the_curved_panel(brushes):
    samples = _curved_raster()
    mesh = mesh_workpiece("curved_panel", *cylinder_segment(63, 70))
    scores = []
    for part in (load_workpiece("curved_panel"), mesh):
        deposition = Deposition(part, brushes)
        deposition.add(*samples)
        scores.append(deposition.score(30.0))
    assert scores[0].coverage_pct > 50.0
    errors = _relative_errors(*scores)
    assert max(errors.values()) < 0.02, errors
    assert scores[1].gun_on_off_part_s == scores[0].gun_on_off_part_s == 0.0


def _spray(part, brushes, pos_mm, quat, engine, seconds=1.0, brush=2):
    """A gun standing still for ``seconds`` with ``brush``."""
    deposition = Deposition(part, brushes, DepositionSettings(mesh_occlusion=engine))
    deposition.add([0.0, seconds], [pos_mm, pos_mm], [quat, quat], [brush, brush])
    return deposition


FRONT = rectangle((0, 0, 0), (400, 0, 0), (0, 400, 0), 40, 40)
HIDDEN = rectangle((100, 100, -80), (200, 0, 0), (0, 200, 0), 20, 20)
DOWN = np.array([0.0, 1.0, 0.0, 0.0])


@pytest.mark.parametrize("engine", RAY_ENGINES)
@pytest.mark.parametrize("flipped", [False, True], ids=["front_face", "back_face"])
def test_a_face_hidden_behind_another_gets_no_paint(engine, flipped, brushes):
    # The hidden square lies 80 mm under the middle of the front square, facing the gun; every
    # ray to it crosses the front square, whichever side of it faces the gun.
    vertices, faces = FRONT
    front = (vertices, faces[:, ::-1]) if flipped else FRONT
    part = mesh_workpiece("two_layers", *merge(front, HIDDEN))
    hidden = part.cell_face >= faces.shape[0]
    film = _spray(part, brushes, [200.0, 200.0, 250.0], DOWN, engine).dft_mm
    assert not film[hidden].any()
    assert film[~hidden].any() != flipped  # a front face facing away catches nothing either
    alone = mesh_workpiece("hidden_alone", *HIDDEN)
    assert (
        _spray(alone, brushes, [200.0, 200.0, 250.0], DOWN, engine).dft_mm.min() > 0
    )  # it can be painted


def _box_mesh(size_mm=(600.0, 400.0, 300.0), squares=(60, 40, 30)):
    """A closed box x 0..600, y 0..400, z -300..0, normals out."""
    lx, ly, lz = size_mm
    nx, ny, nz = squares
    return merge(
        rectangle((0, 0, 0), (lx, 0, 0), (0, ly, 0), nx, ny),  # top, +z
        rectangle((0, 0, -lz), (0, ly, 0), (lx, 0, 0), ny, nx),  # bottom, -z
        rectangle((lx, 0, -lz), (0, ly, 0), (0, 0, lz), ny, nz),  # +x
        rectangle((0, 0, -lz), (0, 0, lz), (0, ly, 0), nz, ny),  # -x
        rectangle((0, ly, -lz), (0, 0, lz), (lx, 0, 0), nz, nx),  # +y
        rectangle((0, 0, -lz), (lx, 0, 0), (0, 0, lz), nx, nz),  # -y
    )


def _share_of_spray_on_box(brush, pos_mm, rot, low, high, step_mm=0.25):
    """Share of the footprint's mass whose rays meet the box [low, high] (slab test)."""
    a, b = brush.footprint.semi_axes_mm
    x, y = np.meshgrid(
        np.arange(-a, a, step_mm) + step_mm / 2, np.arange(-b, b, step_mm) + step_mm / 2
    )
    density = brush.footprint.density_per_mm2(x, y)
    dirs = np.stack((x, y, np.full_like(x, brush.standoff_mm)), axis=-1) @ rot.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (low - pos_mm) / dirs, (high - pos_mm) / dirs
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    far = np.nanmin(np.maximum(t1, t2), axis=-1)
    return float((density * ((far >= near) & (far > 0))).sum() / density.sum())


@pytest.mark.parametrize("engine", RAY_ENGINES)
def test_mass_balance_deposited_plus_overspray_is_sprayed_times_efficiency(engine, brushes):
    # A closed box sprayed over its corner by a tilted gun: the top and two sides catch paint,
    # the rest misses the part; no face is painted twice and no back face is painted.
    part = mesh_workpiece("box", *_box_mesh())
    pos = np.array([700.0, 500.0, 200.0])
    spray = np.array([620.0, 420.0, -20.0]) - pos  # just past the corner, from outside the box
    spray /= np.linalg.norm(spray)
    side = np.cross(spray, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    quat = matrix_to_quat(np.stack((side, np.cross(spray, side), spray), axis=-1))
    deposition = _spray(part, brushes, pos, quat, engine, seconds=2.0)
    volumes = deposition.volumes
    brush = brushes.get(2)
    assert volumes.sprayed_ml * brush.solids_fraction * brush.transfer_efficiency == pytest.approx(
        volumes.depositable_ml, rel=1e-12
    )
    on_box = _share_of_spray_on_box(
        brush, pos, quat_to_matrix(quat), np.array([0.0, 0.0, -300.0]), np.array([600, 400, 0.0])
    )
    overspray_ml = volumes.depositable_ml * (1.0 - on_box)
    assert 0.2 < on_box < 0.8  # the corner splits the spray
    assert volumes.deposited_ml + overspray_ml == pytest.approx(volumes.depositable_ml, rel=1e-3)
    score = deposition.score(30.0)
    assert score.overspray_off_part_pct == pytest.approx(100.0 * (1.0 - on_box), abs=0.1)
