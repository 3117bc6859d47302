"""The built-in parts as meshes: the analytic parts' area, bounds, painted side and faces."""

import numpy as np
import pytest

from twin.exceptions import InvalidInputError
from twin.paint import WORKPIECES, CylinderPatch, PlanarPatch, load_workpiece
from twin.part.builtin_mesh import (
    CHORD_TOLERANCE_MM,
    builtin_mesh,
    cylinder_segments,
    patch_triangles,
)


def _outline_points(patch) -> np.ndarray:
    """Points on the analytic patch's outline (its bounds are the patch's)."""
    if isinstance(patch, PlanarPatch):
        o, e1, e2 = (np.asarray(v, float) for v in (patch.origin_mm, patch.e1, patch.e2))
        return np.array(
            [
                o + a * patch.length1_mm * e1 + b * patch.length2_mm * e2
                for a in (0, 1)
                for b in (0, 1)
            ]
        )
    assert isinstance(patch, CylinderPatch)
    theta = np.radians(np.linspace(patch.theta_min_deg, patch.theta_max_deg, 20001))
    ring = np.asarray(patch.centre_mm) + patch.radius_mm * np.stack(
        (np.sin(theta), 0 * theta, np.cos(theta)), 1
    )
    return np.concatenate((ring, ring + np.array([0.0, patch.length_mm, 0.0])))


@pytest.mark.parametrize("name", list(WORKPIECES))
def test_area_bounds_and_painted_area_equal_the_analytic_part(name):
    part = builtin_mesh(name)
    analytic = load_workpiece(name, 5.0)
    outline = np.concatenate([_outline_points(p) for p in analytic.patches])
    curved = any(isinstance(p, CylinderPatch) for p in analytic.patches)
    rtol = 2e-4 if curved else 1e-12
    assert part.mesh.area == pytest.approx(analytic.areas_mm2.sum(), rel=rtol)
    painted = part.mesh.area_faces[part.painted_faces].sum()
    assert painted == pytest.approx(analytic.painted_area_mm2, rel=rtol)
    np.testing.assert_allclose(part.mesh.bounds, [outline.min(0), outline.max(0)], atol=1e-6)


def _analytic_normals(patch, points: np.ndarray) -> np.ndarray:
    if isinstance(patch, PlanarPatch):
        return np.broadcast_to(patch.normal, points.shape)
    rel = points - np.asarray(patch.centre_mm)
    rel[:, 1] = 0.0
    return rel / np.linalg.norm(rel, axis=1, keepdims=True)


@pytest.mark.parametrize("name", list(WORKPIECES))
def test_face_normals_point_to_the_painted_side(name):
    part = builtin_mesh(name)
    first = 0
    for patch in load_workpiece(name, 5.0).patches:
        vertices, faces = patch_triangles(patch)
        mesh_faces = slice(first, first + len(faces))  # the part's faces, patch by patch
        first += len(faces)
        centres = part.mesh.triangles_center[mesh_faces]
        np.testing.assert_allclose(centres, vertices[faces].mean(axis=1), atol=1e-9)
        dots = np.sum(part.mesh.face_normals[mesh_faces] * _analytic_normals(patch, centres), 1)
        assert dots.min() > 0.9998, patch.name
        assert np.all(part.painted_faces[mesh_faces] == patch.painted)
    assert first == len(part.mesh.faces)


def test_the_angle_brackets_outer_wall_faces_are_not_painted():
    part = builtin_mesh("angle_bracket")
    outward = part.mesh.face_normals[~part.painted_faces]
    assert len(outward) == 4  # the wall's outer face and its top, two triangles each
    assert {tuple(np.round(n, 6)) for n in outward} == {(1.0, 0.0, 0.0), (0.0, 0.0, 1.0)}


def test_the_curved_panels_chords_stay_within_the_tolerance_of_the_arc():
    part = builtin_mesh("curved_panel")
    shell = load_workpiece("curved_panel").patches[0]
    rel = part.mesh.triangles_center - np.asarray(shell.centre_mm)
    gap = shell.radius_mm - np.hypot(rel[:, 0], rel[:, 2])  # at a face centroid: 2/3 of the sagitta
    assert gap.max() < 0.5
    assert gap.max() <= CHORD_TOLERANCE_MM
    assert gap.min() > 0.0
    # The edges of the arc's quads: vertices exactly on the cylinder.
    v = part.mesh.vertices - np.asarray(shell.centre_mm)
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 2]), shell.radius_mm, rtol=1e-12)


def test_a_finer_chord_tolerance_gives_more_faces_and_a_bad_one_is_refused():
    assert cylinder_segments(600.0, 80.0, 0.01) > cylinder_segments(600.0, 80.0, 0.1)
    assert len(builtin_mesh("curved_panel", 0.01).mesh.faces) > len(
        builtin_mesh("curved_panel").mesh.faces
    )
    with pytest.raises(InvalidInputError, match="chord tolerance"):
        builtin_mesh("curved_panel", 0.0)
    with pytest.raises(InvalidInputError, match="known: flat_panel"):
        builtin_mesh("no_such_part")
