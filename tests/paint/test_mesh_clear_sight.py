"""Segments proved clear without rays: never one that a ray finds blocked; most on open floors."""

import numpy as np
import pytest

from tests.paint.meshes import merge, rectangle
from twin.paint import Deposition, load_brush_table, mesh_workpiece
from twin.paint.cell_blocks import cell_blocks
from twin.paint.clear_sight import ClearSight
from twin.paint.ray_casting import EmbreeRays
from twin.rotations import axis_angle_to_quat, quat_multiply

DOWN = np.array([0.0, 1.0, 0.0, 0.0])


def _floor_with_wall():
    """A 600 x 400 floor (z = 0, up) with a 60 mm wall standing on it at x = 300, both sides."""
    return mesh_workpiece(
        "floor_wall",
        *merge(
            rectangle((0, 0, 0), (600, 0, 0), (0, 400, 0), 60, 40),
            rectangle((300, 0, 0), (0, 0, 60), (0, 400, 0), 6, 40),  # faces -x
            rectangle((300, 0, 0), (0, 400, 0), (0, 0, 60), 40, 6),  # faces +x
        ),
    )


def _sight(part):
    """The sight test of the part's blocks."""
    mesh = part.mesh
    index = cell_blocks(part.centres_mm, part.areas_mm2)
    sight = ClearSight(
        mesh.vertices_mm, mesh.faces, part.normals, part.cell_face, mesh.cell_reach_mm, index
    )
    return sight, index


def test_a_clear_segment_is_never_blocked_and_the_open_floor_is_clear():
    part = _floor_with_wall()
    sight, index = _sight(part)
    rays = EmbreeRays(part.mesh.vertices_mm, part.mesh.faces)
    rng = np.random.default_rng(7)
    guns = np.column_stack(
        (rng.uniform(-100, 700, 60), rng.uniform(0, 400, 60), rng.uniform(10, 400, 60))
    )
    slots = index.cells.shape[1]
    n = index.cells.size
    node = np.repeat(np.arange(guns.shape[0]), n)
    block = np.tile(np.arange(n) // slots, guns.shape[0])
    cell = index.cells.ravel()[np.tile(np.arange(n), guns.shape[0])]
    real = cell >= 0
    node, block, cell = node[real], block[real], cell[real]
    r = part.centres_mm[cell] - guns[node]
    facing = -np.einsum("ij,ij->i", r, part.normals[cell]) > 0
    node, block, cell, r = node[facing], block[facing], cell[facing], r[facing]
    length = np.linalg.norm(r, axis=1)
    blocked = rays.blocked(guns[node], r / length[:, None], length)
    clear = sight.clear(guns, node, block)
    assert blocked.any()  # the wall does shade the floor
    assert not (clear & blocked).any()
    floor = part.centres_mm[cell, 2] == 0.0
    assert clear[floor & ~blocked].mean() > 0.5
    # A gun high over the floor far from the wall sees it clear.
    far = np.flatnonzero(np.all(part.centres_mm[np.maximum(index.cells, 0), 0] < 150.0, axis=1))
    over = np.array([[75.0, 200.0, 250.0]])
    assert sight.clear(over, np.zeros(far.size, np.int64), far).all()


@pytest.mark.parametrize("tilt_deg", [0.0, 30.0])
def test_the_film_is_the_same_with_and_without_the_sight_test(monkeypatch, tilt_deg):
    brushes = load_brush_table()
    quat = quat_multiply(DOWN, axis_angle_to_quat([0.0, 1.0, 0.0], np.radians(tilt_deg)))
    n = 200
    samples = (
        np.linspace(0.0, 2.0, n),
        np.column_stack((np.linspace(100, 500, n), np.full(n, 200.0), np.full(n, 220.0))),
        np.tile(quat, (n, 1)),
        np.full(n, 2),
    )
    films = []
    for planes in (32, 0):  # 0: no plane indexed, so every lit cell gets a ray
        monkeypatch.setattr("twin.paint.clear_sight.MAX_PLANES", planes)
        deposition = Deposition(_floor_with_wall(), brushes)
        deposition.add(*samples)
        films.append(deposition.dft_mm)
    assert films[0].any()
    np.testing.assert_array_equal(films[0], films[1])
