"""What a part is: its name, mesh (or none: a built-in part), placement, coating target and mask.

A built-in part (``flat_panel``, ``box``, ``curved_panel``, ``angle_bracket``) keeps its
analytic workpiece and its booth scene's work object; a mesh part (a part folder or a mesh file)
has a triangle mesh in mm in its work-object frame and is placed, in the flat-panel booth
(``scene.xml``), in place of the scene's own part (:mod:`twin.robot.booth`).
"""

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from twin.paint import (
    DEFAULT_CELL_MM,
    DEFAULT_MESH_CELL_MM,
    Workpiece,
    load_workpiece,
    mesh_workpiece,
)
from twin.paint.coating_spec import CoatingSpec, spec_for_part
from twin.pose import Pose
from twin.robot import DEFAULT_SCENE, PartGeometry, booth_scene, load_robot

if TYPE_CHECKING:
    import trimesh

DEFAULT_WOBJ = Pose((1200.0, 500.0, 300.0), (0.5, 0.5, -0.5, -0.5))
"""The work object of a mesh part given without one: the flat panel's (``scene.xml``'s ``wobj``
frame, the part's +z facing the robot)."""
DEFAULT_TARGET_UM = 30.0
"""NDFT [um] of a mesh part given without one (as most built-in parts)."""


@dataclass(frozen=True, eq=False)
class PartDefinition:
    """A resolved part (``twin.part.part_definition``).

    Attributes:
        name: the part name (also the name in scores).
        target_um: NDFT of its coating spec [um].
        scene: the booth scene file under ``assets/irb52`` that holds it.
        mesh: the triangle mesh [mm, work-object frame], None for a built-in part.
        placement: a mesh part's work object in the robot base frame (None: the scene's).
        painted_faces: per face of ``mesh``, whether it is painted (None: all, or built-in).
        folder: the part folder it was read from (None: built-in or a mesh file).
        warnings: what the mesh checks found that still lets the part be used.

    """

    name: str
    target_um: float
    scene: str
    mesh: "trimesh.Trimesh | None" = None
    placement: Pose | None = None
    painted_faces: NDArray[np.bool_] | None = None
    folder: Path | None = None
    warnings: tuple[str, ...] = ()

    @cached_property
    def wobj(self) -> Pose:
        """The work object in the robot base frame (mm + quaternion)."""
        if self.placement is not None:
            return self.placement
        return load_robot(self.scene).T_base_wobj()

    @property
    def geometry(self) -> PartGeometry | None:
        """The mesh for the booth scene (None: a built-in part, which its scene holds)."""
        if self.mesh is None:
            return None
        return PartGeometry(
            self.name, np.asarray(self.mesh.vertices), np.asarray(self.mesh.faces), self.wobj
        )

    def coating_spec(self, target_um: float | None = None) -> CoatingSpec:
        """The coating spec the part is painted to, with NDFT ``target_um`` when given.

        Raises:
            InvalidInputError: ``target_um`` is not a finite number > 0.

        """
        if self.mesh is None:
            return spec_for_part(self.name, target_um)
        return spec_for_part(self.name, self.target_um if target_um is None else target_um)

    def resolved_target_um(self, target_um: float | None = None) -> float:
        """``target_um`` when given, else the part's NDFT [um]."""
        return self.coating_spec(target_um).ndft_um

    def workpiece(self, cell_mm: float | None = None) -> Workpiece:
        """The workpiece to paint, meshed at ``cell_mm`` [mm] (None: the part's default cell).

        Raises:
            InvalidInputError: a cell size that is not > 0 or gives too many cells.

        """
        if self.mesh is None:
            return load_workpiece(self.name, DEFAULT_CELL_MM if cell_mm is None else cell_mm)
        return mesh_workpiece(
            self.name,
            np.asarray(self.mesh.vertices),
            np.asarray(self.mesh.faces),
            cell_mm=DEFAULT_MESH_CELL_MM if cell_mm is None else cell_mm,
            painted_faces=self.painted_faces,
        )


def builtin_definition(name: str) -> PartDefinition:
    """The definition of the built-in part ``name`` (a key of ``twin.paint.WORKPIECES``)."""
    return PartDefinition(name, spec_for_part(name).ndft_um, booth_scene(name))


def mesh_definition(
    name: str,
    vertices_mm: NDArray[np.float64],
    faces: NDArray[np.int64],
    *,
    wobj: Pose = DEFAULT_WOBJ,
    target_um: float = DEFAULT_TARGET_UM,
    painted_faces: NDArray[np.bool_] | None = None,
    folder: Path | None = None,
    warnings: tuple[str, ...] = (),
) -> PartDefinition:
    """The definition of a mesh part (checked arrays, see :mod:`twin.part.mesh_checks`)."""
    import trimesh  # here: importing it takes a second, and a built-in part needs no mesh

    mesh = trimesh.Trimesh(vertices_mm, faces, process=False)
    return PartDefinition(
        name,
        target_um,
        DEFAULT_SCENE,
        mesh=mesh,
        placement=wobj,
        painted_faces=painted_faces,
        folder=folder,
        warnings=warnings,
    )
