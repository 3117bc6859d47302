"""Deposition on mesh cells: the projection law exactly, engines, threads, streaming, settings."""

import numpy as np
import pytest

from tests.paint.meshes import cylinder_segment, merge, rectangle
from twin.exceptions import InvalidInputError
from twin.paint import Deposition, DepositionSettings, PaintScore, mesh_workpiece
from twin.paint.projection import surface_rate_mm_s
from twin.rotations import axis_angle_to_quat, quat_multiply, quat_to_matrix

DOWN = np.array([0.0, 1.0, 0.0, 0.0])
CYLINDER = mesh_workpiece("curved_panel", *cylinder_segment(40, 50))


def _dwell(part, brushes, pos_mm, quat, brush=2, seconds=0.5, engine="embree"):
    deposition = Deposition(part, brushes, DepositionSettings(mesh_occlusion=engine))
    deposition.add([0.0, seconds], [pos_mm, pos_mm], [quat, quat], [brush, brush])
    return deposition


@pytest.mark.parametrize("brush", [1, 2, 3, 4])
@pytest.mark.parametrize("tilt_deg", [0.0, 25.0])
def test_a_standing_gun_leaves_the_projection_law_on_every_cell(brushes, brush, tilt_deg):
    # Convex part: no cell is shadowed, so the film is dt * rate on every cell, including the
    # flat fan's elongated support (the candidate pyramid must not cut it).
    quat = quat_multiply(DOWN, axis_angle_to_quat([0.3, 0.9, 0.0], np.radians(tilt_deg)))
    pos = np.array([380.0, 300.0, 260.0])
    film = _dwell(CYLINDER, brushes, pos, quat, brush).dft_mm
    law = 0.5 * surface_rate_mm_s(
        CYLINDER.centres_mm, CYLINDER.normals, pos, quat_to_matrix(quat), brushes.get(brush)
    )
    assert law.max() > 0 and np.count_nonzero(law) > 500
    np.testing.assert_allclose(film, law, rtol=1e-12, atol=1e-15 * law.max())


def _two_levels():
    """A floor with a square table 80 mm above it: the table shades part of the floor."""
    floor = rectangle((0, 0, 0), (600, 0, 0), (0, 600, 0), 60, 60)
    table = rectangle((200, 200, 80), (200, 0, 0), (0, 200, 0), 20, 20)
    return mesh_workpiece("table", *merge(floor, table))


def test_embree_and_mujoco_agree_and_the_shade_is_where_rays_say(brushes):
    part = _two_levels()
    pos = np.array([250.0, 260.0, 330.0])
    films = {e: _dwell(part, brushes, pos, DOWN, engine=e).dft_mm for e in ("embree", "mujoco")}
    np.testing.assert_array_equal(films["embree"] > 0, films["mujoco"] > 0)
    np.testing.assert_allclose(films["embree"], films["mujoco"], rtol=1e-12)
    # A floor cell is shaded exactly when the line from the gun crosses the table's square.
    floor = part.centres_mm[:, 2] == 0.0
    r = part.centres_mm - pos
    crossing = pos + r * ((80.0 - pos[2]) / r[:, 2])[:, None]
    under = np.all((crossing[:, :2] > 200.0) & (crossing[:, :2] < 400.0), axis=1)
    lit = surface_rate_mm_s(
        part.centres_mm, part.normals, pos, quat_to_matrix(DOWN), brushes.get(2)
    )
    shaded = floor & under & (lit > 0)
    assert shaded.sum() > 300
    assert not films["embree"][shaded].any()
    assert (films["embree"][floor & ~under & (lit > 0)] > 0).all()


def test_the_depth_buffer_engine_shades_about_what_the_rays_shade(brushes):
    part = _two_levels()
    pos = np.array([250.0, 260.0, 330.0])
    films = {
        e: _dwell(part, brushes, pos, DOWN, engine=e).dft_mm for e in ("embree", "depth_buffer")
    }
    table = part.centres_mm[:, 2] == 80.0
    np.testing.assert_array_equal(films["depth_buffer"][table], films["embree"][table])
    # It decides per pixel of about two cells, so it errs along the table's shadow edge only.
    lit_by_rays = films["embree"] > 0
    differ = lit_by_rays != (films["depth_buffer"] > 0)
    assert 0 < differ.sum() < 0.02 * lit_by_rays.sum()


def test_threads_do_not_change_the_film(brushes, monkeypatch):
    samples = (
        np.linspace(0.0, 2.0, 501),
        np.column_stack((np.linspace(50, 550, 501), np.full(501, 250.0), np.full(501, 330.0))),
        np.tile(DOWN, (501, 1)),
        np.full(501, 2),
    )
    films = []
    for threads in (1, 2):
        monkeypatch.setattr("twin.paint.mesh_deposition.THREADS", threads)
        deposition = Deposition(_two_levels(), brushes)
        deposition.add(*samples)
        films.append(deposition.dft_mm)
    np.testing.assert_array_equal(films[0], films[1])


def test_samples_one_by_one_or_all_at_once_give_the_same_film_and_score(brushes):
    part = _two_levels()
    n = 300
    t = np.linspace(0.0, 1.2, n)
    pos = np.column_stack((np.linspace(100, 500, n), np.full(n, 300.0), np.full(n, 330.0)))
    together = Deposition(part, brushes)
    together.add(t, pos, np.tile(DOWN, (n, 1)), np.full(n, 2))
    apart = Deposition(part, brushes)
    for k in range(n):
        apart.add(t[k], pos[k], DOWN, 2)
    np.testing.assert_allclose(apart.dft_mm, together.dft_mm, rtol=1e-9, atol=1e-15)
    score = apart.score(30.0)
    assert isinstance(score, PaintScore) and score.workpiece == "table"
    assert score.to_dict().keys() == together.score(30.0).to_dict().keys()


def test_gun_on_time_off_the_part_counts_where_the_axis_misses_the_front_faces(brushes):
    part = _two_levels()
    deposition = Deposition(part, brushes)
    t = np.array([0.0, 1.0, 2.0, 3.0])
    pos = np.array([[300.0, 300.0, 330.0], [300.0, 300.0, 330.0], [900.0, 300.0, 330.0], [0, 0, 0]])
    up = np.array([1.0, 0.0, 0.0, 0.0])  # spray along +z: away from the floor's painted side
    quat = np.array([DOWN, DOWN, DOWN, up])
    deposition.add(t[:3], pos[:3], quat[:3], [2, 2, 0])
    deposition.add(t[3] + np.array([0.0, 1.0]), [[300, 300, -50.0]] * 2, [up, up], [2, 0])
    # 0..1 s over the table; 1..2 s moving off the floor's edge (x 600 at t = 1.5 s); 3..4 s
    # under the floor spraying at its back.
    assert deposition.timing.gun_on_off_part_s == pytest.approx(0.5 + 1.0, abs=0.02)


def test_an_unknown_occlusion_engine_is_refused():
    with pytest.raises(InvalidInputError, match="mesh_occlusion = 'zbuffer': must be one of"):
        DepositionSettings(mesh_occlusion="zbuffer")
