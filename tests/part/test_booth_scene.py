"""A mesh part in the booth scene (twin.robot.booth): visual and collision geoms at its wobj."""

import mujoco
import numpy as np
import pytest

from tests.part.part_meshes import box_mesh, grid_sheet
from twin.controller import ControllerConfig, VirtualController
from twin.controller.physics import ArmPhysics
from twin.exceptions import FileFormatError, InvalidInputError
from twin.pose import Pose
from twin.robot import PartGeometry, load_robot
from twin.robot.booth import COLLISION_GROUP, collision_pieces

WOBJ = Pose((1000.0, -200.0, 400.0), (1.0, 0.0, 0.0, 0.0))


def _geoms(model: mujoco.MjModel, body: str) -> list[str]:
    body_id = model.body(body).id
    return [model.geom(g).name for g in range(model.ngeom) if model.geom_bodyid[g] == body_id]


def _cabinet() -> PartGeometry:
    """An open box (no top): a concave part whose hull would fill it."""
    box = box_mesh((600.0, 400.0, 300.0))
    keep = box.face_normals[:, 2] < 0.5
    return PartGeometry("cabinet", np.asarray(box.vertices), np.asarray(box.faces)[keep], WOBJ)


def test_the_mesh_replaces_the_scene_s_part_at_its_work_object():
    part = _cabinet()
    robot = load_robot("scene.xml", part=part)
    assert robot.T_base_wobj() == WOBJ
    names = _geoms(robot.model, "workpiece")
    assert "workpiece_panel" not in names and names[0] == "workpiece_visual"
    visual = robot.model.geom("workpiece_visual")
    assert (visual.contype[0], visual.conaffinity[0]) == (0, 0)
    mesh = robot.model.mesh(robot.model.geom_dataid[visual.id])
    assert mesh.vertnum[0] == len(part.vertices_mm)  # the whole mesh, in metres
    collision = [robot.model.geom(n) for n in names[1:]]
    assert collision and all(g.group[0] == COLLISION_GROUP and g.contype[0] == 1 for g in collision)


def test_the_mesh_is_in_metres_and_placed_where_the_work_object_says():
    part = _cabinet()
    robot = load_robot("scene.xml", part=part)
    data = robot.make_data()
    visual = robot.model.geom("workpiece_visual")
    mesh_id = robot.model.geom_dataid[visual.id]
    start = robot.model.mesh_vertadr[mesh_id]
    local = robot.model.mesh_vert[start : start + robot.model.mesh_vertnum[mesh_id]]
    world = data.geom_xpos[visual.id] + local @ data.geom_xmat[visual.id].reshape(3, 3).T
    np.testing.assert_allclose(world.min(axis=0), (0.7, -0.4, 0.25), atol=1e-6)
    np.testing.assert_allclose(world.max(axis=0), (1.3, 0.0, 0.55), atol=1e-6)


def test_collision_pieces_follow_a_concave_part_and_back_a_flat_one():
    part = _cabinet()
    pieces = collision_pieces(part.vertices_mm, part.faces)
    assert len(pieces) > 1  # one hull would fill the cabinet
    vertices, faces = grid_sheet((1000.0, 700.0), (20, 14))
    flat = collision_pieces(vertices, faces)
    assert all(np.ptp(p[:, 2]) == pytest.approx(1.0) for p in flat)  # 1 mm slabs behind z = 0
    assert all(p[:, 2].min() == pytest.approx(-1.0) for p in flat)


def test_the_controller_s_physics_sees_the_part():
    vertices, faces = grid_sheet((1000.0, 700.0), (4, 4))
    part = PartGeometry("sheet", vertices, faces, WOBJ)
    physics = ArmPhysics("scene.xml", part)
    assert "workpiece_visual" in _geoms(physics.model, "workpiece")
    np.testing.assert_allclose(physics.site_pose("wobj")[0], (1.0, -0.2, 0.4))
    controller = VirtualController(ControllerConfig(part=part))
    try:
        assert controller.physics.model.ngeom == physics.model.ngeom
    finally:
        controller.shutdown()


def test_a_scene_without_a_workpiece_body_cannot_take_a_part():
    vertices, faces = grid_sheet((100.0, 100.0), (1, 1))
    with pytest.raises(FileFormatError, match="needs frame 'wobj' and body 'workpiece'"):
        load_robot("irb52.xml", part=PartGeometry("sheet", vertices, faces, WOBJ))


@pytest.mark.parametrize(
    ("vertices", "faces", "message"),
    [
        (np.zeros((3, 2)), np.array([[0, 1, 2]]), "vertices_mm must be"),
        (np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]), "finite"),
        (np.eye(3), np.zeros((0, 3), dtype=int), "F >= 1"),
        (np.eye(3), np.array([[0, 1, 3]]), "face index 3 beyond the 3 vertices"),
    ],
)
def test_bad_geometry_is_refused(vertices, faces, message):
    with pytest.raises(InvalidInputError, match=message):
        PartGeometry("bad", vertices, faces, WOBJ)
