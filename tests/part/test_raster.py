"""The automatic raster: passes, gun poses, holes, face groups, defaults and bad settings."""

import numpy as np
import pytest
import trimesh

from twin.exceptions import InvalidInputError
from twin.paint import load_brush_table, load_workpiece
from twin.part.builtin_mesh import builtin_mesh
from twin.part.raster import (
    RasterSettings,
    default_overrun_mm,
    default_pitch_mm,
    generate_raster,
    parse_direction,
)
from twin.part.raster.brush_defaults import RIPPLE_LIMIT, _ripple, _stripe
from twin.rotations import quat_angle_rad, quat_rotate
from twin.teach import SimulatedOperator
from twin.teach.stroke_script import parse_stroke_script

SETTINGS = RasterSettings(
    pitch_mm=100.0, standoff_mm=250.0, speed_mm_s=400.0, direction=(1.0, 0.0, 0.0), overrun_mm=120.0
)


def _raster(name: str, settings: RasterSettings = SETTINGS):
    part = builtin_mesh(name)
    return generate_raster(name, part.mesh, part.painted_faces, settings)


def _gun_axes(quat: np.ndarray) -> np.ndarray:
    return quat_rotate(quat, np.array([0.0, 0.0, 1.0]))


def plate_with_window(cell_mm: float = 50.0) -> trimesh.Trimesh:
    """A 1000 x 700 mm plate (z = 0, facing +z) with a window x 350..650, y 250..450."""
    xs, ys = np.arange(0.0, 1000.1, cell_mm), np.arange(0.0, 700.1, cell_mm)
    vertices = np.array([[x, y, 0.0] for y in ys for x in xs])
    faces, row = [], len(xs)
    for j in range(len(ys) - 1):
        for i in range(len(xs) - 1):
            cx, cy = xs[i] + 0.5 * cell_mm, ys[j] + 0.5 * cell_mm
            if 350 < cx < 650 and 250 < cy < 450:
                continue
            a = j * row + i
            faces += [[a, a + 1, a + row + 1], [a, a + row + 1, a + row]]
    return trimesh.Trimesh(vertices, np.array(faces))


def test_the_script_reads_back_and_plays_its_passes():
    raster = _raster("flat_panel")
    script = parse_stroke_script(raster.toml(("a header line",)))
    assert script.segments == raster.script.segments
    assert script.start_mm == raster.script.start_mm
    assert script.hand.drift_mm == 0.0 and script.hand.noise_mm == 0.0
    painted = [s for s in script.segments if s.trigger]
    assert len(painted) == len(raster.passes) == 8  # 700 mm / 100 mm: a pass on each edge
    # The first pass on the y = 0 edge, the last on the y = 700 edge, 100 mm apart.
    ys = [s.to_mm[1] for s in painted]
    np.testing.assert_allclose(ys, np.arange(0.0, 701.0, 100.0), atol=1e-9)
    # Each pass overruns both edges by the overrun along x.
    xs = sorted({s.to_mm[0] for s in painted})
    assert xs == [-120.0, 1120.0]


def test_the_passes_alternate_direction_and_keep_the_gun_roll():
    for name in ("flat_panel", "curved_panel"):
        raster = _raster(name)
        travel = np.array([p.pos_mm[-1, 0] - p.pos_mm[0, 0] for p in raster.passes])
        assert np.all(np.sign(travel[1:]) == -np.sign(travel[:-1])), name
        quats = np.concatenate([p.quat for p in raster.passes])
        x_axes = quat_rotate(quats, np.array([1.0, 0.0, 0.0]))
        assert np.all(x_axes[:, 0] > 0.7), name  # the gun's x axis along +x on every pass
        steps = quat_angle_rad(quats[1:], quats[:-1])
        assert np.degrees(steps).max() < 45.0, name  # no wrist flip from pass to pass
        ends = np.array([[p.quat[0], p.quat[-1]] for p in raster.passes])
        assert np.all(np.sum(ends[1:, 0] * ends[:-1, 1], axis=1) > 0), name  # continuous signs


def test_the_gun_follows_the_curved_panel_at_the_standoff_against_its_normal():
    raster = _raster("curved_panel")
    operator = SimulatedOperator(parse_stroke_script(raster.toml()))
    pos, quat = operator.scripted_pos_mm, operator.scripted_quat
    gun_on = operator.samples.trigger_value > 0.5
    shell = load_workpiece("curved_panel").patches[0]
    rel = pos - np.asarray(shell.centre_mm)
    radius = np.hypot(rel[:, 0], rel[:, 2])
    theta = np.degrees(np.arctan2(rel[:, 0], rel[:, 2]))
    over = gun_on & (np.abs(theta) < 40.0) & (pos[:, 1] >= 0.0) & (pos[:, 1] <= 700.0)
    assert over.sum() > 5000  # most of the painting time
    assert np.abs(radius[over] - shell.radius_mm - 250.0).max() < 2.0
    normal = np.stack((rel[:, 0], np.zeros(len(rel)), rel[:, 2]), axis=1) / radius[:, None]
    angle = np.degrees(np.arccos(np.clip(-np.sum(_gun_axes(quat) * normal, axis=1), -1, 1)))
    assert angle[over].max() < 2.0
    # The passes are arcs: a few moves each, at the TCP speed (no stop at every vertex).
    assert max(len(p.pos_mm) for p in raster.passes) < 12
    speed = np.linalg.norm(np.diff(pos, axis=0), axis=1) * operator.rate_hz
    assert np.percentile(speed[over[:-1]], 5) > 0.9 * 400.0


def test_a_window_splits_the_passes_and_the_gun_is_off_over_it():
    mesh = plate_with_window()
    raster = generate_raster("window", mesh, np.ones(len(mesh.faces), bool), SETTINGS)
    operator = SimulatedOperator(parse_stroke_script(raster.toml()))
    pos, quat = operator.scripted_pos_mm, operator.scripted_quat
    gun_on = operator.samples.trigger_value > 0.5
    axes = _gun_axes(quat)
    hit = pos - (pos[:, 2] / axes[:, 2])[:, None] * axes  # where the gun axis meets z = 0
    inside = (hit[:, 0] > 350) & (hit[:, 0] < 650) & (hit[:, 1] > 250) & (hit[:, 1] < 450)
    assert inside.sum() > 100  # the gun does pass over the window ...
    assert not np.any(gun_on & inside)  # ... with the gun off
    split = [p for p in raster.passes if not p.gun_on.all()]
    assert [p.offset_mm for p in split] == [300.0, 400.0]  # the passes that cross the window
    near = gun_on & (np.abs(hit[:, 1] - 300.0) < 1.0) & (hit[:, 0] > 300) & (hit[:, 0] < 700)
    assert hit[near, 0].min() < 352.0 and hit[near, 0].max() > 648.0  # on up to the window


def test_a_box_gets_one_raster_per_face_and_the_routes_keep_out_of_it():
    raster = _raster("box")
    assert [g.name for g in raster.groups] == ["+z", "+y", "-y", "+x", "-x"]
    operator = SimulatedOperator(parse_stroke_script(raster.toml()))
    pos = operator.scripted_pos_mm
    inside = np.all((pos > [-1.0, -1.0, -301.0]) & (pos < [601.0, 401.0, 1.0]), axis=1)
    assert not inside.any()
    # Every side's passes stand off its face along its normal.
    for p in raster.passes:
        axis = _gun_axes(p.quat[p.gun_on.argmax()])
        group_axis = {"+x": [1, 0, 0], "-x": [-1, 0, 0], "+y": [0, 1, 0], "-y": [0, -1, 0]}
        if p.group in group_axis:
            assert -axis @ np.array(group_axis[p.group]) > 0.999
    only_top = _raster("box", RasterSettings(**{**SETTINGS.__dict__, "groups": ("+z",)}))
    assert [g.name for g in only_top.groups] == ["+z"]


def test_default_pitch_and_overrun_follow_the_brush():
    table = load_brush_table()
    assert default_pitch_mm(table.get(2), 250.0) == 100.0  # the demo raster's pitch
    assert default_pitch_mm(table.get(1), 250.0) == 60.0
    assert default_pitch_mm(table.get(2), 200.0) == 80.0  # the footprint narrows nearer
    assert default_overrun_mm(table.get(2), 250.0) == 120.0  # 3 sigma
    stripe = _stripe(table.get(2), "y")
    assert _ripple(stripe, 100.0) <= RIPPLE_LIMIT < _ripple(stripe, 110.0)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"pitch_mm": 0.0}, "--pitch-mm 0: must be a number > 0"),
        ({"pitch_mm": -5.0}, "--pitch-mm -5: must be a number > 0"),
        ({"standoff_mm": float("nan")}, "--standoff-mm nan: must be a number > 0"),
        ({"speed_mm_s": 0.0}, "--speed-mm-s 0: must be a number > 0"),
        ({"overrun_mm": -1.0}, "--overrun-mm -1: must be a number >= 0"),
    ],
)
def test_bad_settings_are_refused(change, message):
    with pytest.raises(InvalidInputError, match=message):
        RasterSettings(**{**SETTINGS.__dict__, **change})


def test_a_direction_along_the_normal_is_refused_with_the_choices():
    direction = tuple(parse_direction("0,0.1,1").tolist())  # 5.7 deg from the normal +z
    settings = RasterSettings(**{**SETTINGS.__dict__, "direction": direction})
    with pytest.raises(InvalidInputError, match=r"main painting normal.*x, y or DX,DY,DZ"):
        _raster("flat_panel", settings)
    for text in ("z", "1,2", "0,0,0", "a,b,c"):
        with pytest.raises(InvalidInputError, match="--direction"):
            parse_direction(text)
    np.testing.assert_allclose(parse_direction("3,4,0"), [0.6, 0.8, 0.0])


def test_an_unknown_face_group_lists_the_parts_groups():
    settings = RasterSettings(**{**SETTINGS.__dict__, "groups": ("-z",)})
    with pytest.raises(InvalidInputError, match=r"its groups: \+z, \+y, -y, \+x, -x"):
        _raster("box", settings)


def test_without_overrun_the_passes_end_at_the_edges():
    settings = RasterSettings(**{**SETTINGS.__dict__, "overrun_mm": 0.0, "direction": (0, 1, 0)})
    raster = _raster("flat_panel", settings)
    assert len(raster.passes) == 11  # 1000 mm across at a 100 mm pitch
    for p in raster.passes:
        assert sorted(p.pos_mm[[0, -1], 1].tolist()) == [0.0, 700.0]
        assert p.gun_on.all()
