"""Workpieces as surface cells in the work-object frame, with their MJCF bodies.

Frames and conventions: docs/architecture.md §9.

Each workpiece is a list of analytic patches meshed at about ``cell_mm``; the cells of all
patches are concatenated (patch by patch, row-major within a patch) into flat arrays:
``centres_mm (N, 3)``, ``normals (N, 3)``, ``areas_mm2 (N,)``, ``paint_mask (N,)`` ("to be
painted"), ``patch_index (N,)``. The MJCF fragment ``assets/workpieces/<name>.xml`` (a body named
``workpiece`` whose frame is the work-object frame) draws the same part in the scene.
A mesh part (:func:`twin.paint.mesh_surface.mesh_workpiece`) has no patches: its cells are the
sub-triangles of a triangle mesh (``Workpiece.mesh``), and it always evaluates occlusion.

Parts:
    flat_panel: 1000 x 700 mm, painted face z = 0 facing +z (x 0..1000, y 0..700).
    box: 600 x 400 x 300 mm, top face z = 0; painted: top and the four sides (not the bottom).
    curved_panel: convex cylinder segment, axis along y through (400, *, -600), R 600 mm,
        arc -40..40 deg about +z, y 0..700 mm, apex at z = 0.
    angle_bracket: concave L: floor z = 0 (x 0..600, y 0..400) and a 200 mm wall at
        x 600..603 facing the floor; painted: floor and the wall's inner face. The wall's outer
        face and top are part cells (they catch and block paint) but are not to be painted.
        Occlusion is evaluated for this part (``concave = True``).
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint.surfaces import CELL_BYTES, MAX_CELLS, CylinderPatch, PlanarPatch, SurfacePatch
from twin.paths import asset_path

if TYPE_CHECKING:
    from twin.paint.mesh_surface import MeshSurface

DEFAULT_CELL_MM = 2.0
X = (1.0, 0.0, 0.0)
Y = (0.0, 1.0, 0.0)
Z = (0.0, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class Workpiece:
    """A part to paint: named patches meshed into cells in the work-object frame [mm].

    Attributes:
        name: the part name (also the MJCF asset name).
        patches: the meshed surface patches, in cell order (none for a mesh part).
        concave: whether one part of the surface can shadow another (enables occlusion).
        mesh: the triangle mesh of a mesh part (None for the analytic parts).

    """

    name: str
    patches: tuple[SurfacePatch, ...]
    concave: bool = False
    mesh: "MeshSurface | None" = None

    def __post_init__(self) -> None:
        count = self.cell_count  # from the patches' shapes or the faces' splits: no cell yet
        if count > MAX_CELLS:
            if self.mesh is None:
                cell_mm = min(p.cell_mm for p in self.patches)
                advice = (
                    f"use a cell size of at least {cell_mm * math.sqrt(count / MAX_CELLS):.2g} mm"
                )
            else:
                cell_mm, least_mm = self.mesh.cell_mm, self.mesh.least_cell_mm(MAX_CELLS)
                advice = (
                    f"the mesh has {self.mesh.faces.shape[0]:,} faces, more than that"
                    if least_mm is None
                    else f"use a cell size of at least {least_mm:.2g} mm"
                )
            raise InvalidInputError(
                f"workpiece {self.name}: cell size {cell_mm:g} mm would give {count:,} cells "
                f"(about {_gigabytes(count)}); the limit is {MAX_CELLS:,} cells (about "
                f"{_gigabytes(MAX_CELLS)}): {advice}"
            )

    @cached_property
    def _grids(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if self.mesh is not None:
            return self.mesh.centres_mm, self.mesh.normals
        grids = [p.cell_grid() for p in self.patches]
        return (
            np.concatenate([g[0].reshape(-1, 3) for g in grids]),
            np.concatenate([g[1].reshape(-1, 3) for g in grids]),
        )

    @property
    def centres_mm(self) -> NDArray[np.float64]:
        """Cell centres (N, 3) [mm]."""
        return self._grids[0]

    @property
    def normals(self) -> NDArray[np.float64]:
        """Unit outward normals (N, 3)."""
        return self._grids[1]

    @cached_property
    def areas_mm2(self) -> NDArray[np.float64]:
        """Cell areas (N,) [mm^2] (without building the centres and normals)."""
        if self.mesh is not None:
            return self.mesh.areas_mm2
        return np.repeat([p.cell_area_mm2 for p in self.patches], np.diff(self.patch_offsets))

    @cached_property
    def patch_offsets(self) -> NDArray[np.int64]:
        """Index of each patch's first cell, plus the total count (len(patches) + 1,)."""
        sizes = [p.shape[0] * p.shape[1] for p in self.patches]
        return np.concatenate(([0], np.cumsum(sizes))).astype(np.int64)

    @cached_property
    def patch_index(self) -> NDArray[np.int64]:
        """Patch number of each cell (N,) (empty for a mesh part: it has no patches)."""
        return np.repeat(np.arange(len(self.patches)), np.diff(self.patch_offsets))

    @cached_property
    def paint_mask(self) -> NDArray[np.bool_]:
        """Whether each cell is to be painted (N,)."""
        if self.mesh is not None:
            return self.mesh.paint_mask
        painted = np.array([p.painted for p in self.patches], dtype=bool)
        return painted[self.patch_index]

    @property
    def cell_count(self) -> int:
        """Number of cells N."""
        return int(self.patch_offsets[-1]) if self.mesh is None else self.mesh.cell_count

    @property
    def cell_face(self) -> NDArray[np.int64] | None:
        """The mesh face of every cell (N,) of a mesh part; None for an analytic part."""
        return None if self.mesh is None else self.mesh.cell_face

    def cell_values(
        self, values: ArrayLike, name: str = "dft_um", finite: bool = True
    ) -> NDArray[np.float64]:
        """Return ``values`` as a float64 array of one value per cell (N,).

        Args:
            values: per-cell values (film thickness, colours' source, ...).
            name: the argument's name for the error message.
            finite: also require every value to be finite.

        Raises:
            InvalidInputError: not one value per cell, or (``finite``) a NaN or infinity.
        """
        array = np.asarray(values, dtype=np.float64)
        if array.shape != (self.cell_count,):
            raise InvalidInputError(
                f"{name}: shape {array.shape}, expected one value per cell "
                f"({self.cell_count},) of {self.name}"
            )
        if finite and not np.all(np.isfinite(array)):
            raise InvalidInputError(f"{name}: every value must be finite")
        return array

    @property
    def painted_area_mm2(self) -> float:
        """Total area of the cells to be painted [mm^2]."""
        return float(self.areas_mm2[self.paint_mask].sum())

    @property
    def mjcf_path(self) -> Path:
        """The MJCF fragment drawing this part (``assets/workpieces/<name>.xml``).

        Raises:
            AssetNotFoundError: the fragment is missing.
            InvalidInputError: a mesh part (the scene builds it from its mesh).

        """
        if self.mesh is not None:
            raise InvalidInputError(
                f"workpiece {self.name} is a mesh part: it has no MJCF fragment"
            )
        return asset_path("workpieces", f"{self.name}.xml")

    def ray_hits(self, origins_mm: ArrayLike, dirs: ArrayLike) -> NDArray[np.bool_]:
        """Whether each ray (N, 3) meets the front face of some patch within its bounds.

        A mesh part: whether the first face the ray meets faces it (its painted side).
        """
        if self.mesh is not None:
            return self.mesh.ray_hits(origins_mm, dirs)
        origins = np.asarray(origins_mm, float)
        hits = np.zeros(origins.shape[:-1], dtype=bool)
        for patch in self.patches:
            hit, fi, fj = patch.ray_cell_coords(origins, dirs)
            n1, n2 = patch.shape
            hits |= hit & (fi >= -0.5) & (fi <= n1 - 0.5) & (fj >= -0.5) & (fj <= n2 - 0.5)
        return hits


def _gigabytes(cells: int) -> str:
    return f"{cells * CELL_BYTES / 1e9:,.1f} GB of memory"


def flat_panel(
    cell_mm: float = DEFAULT_CELL_MM, size_mm: tuple[float, float] = (1000.0, 700.0)
) -> Workpiece:
    """The flat panel (default 1000 x 700 mm), painted face z = 0 facing +z."""
    face = PlanarPatch("face", (0.0, 0.0, 0.0), X, Y, size_mm[0], size_mm[1], cell_mm)
    return Workpiece("flat_panel", (face,))


def box(cell_mm: float = DEFAULT_CELL_MM) -> Workpiece:
    """The 600 x 400 x 300 mm box: top at z = 0 and four sides (bottom not meshed)."""
    lx, ly, lz = 600.0, 400.0, 300.0
    patches = (
        PlanarPatch("top", (0.0, 0.0, 0.0), X, Y, lx, ly, cell_mm),
        PlanarPatch("side_x_plus", (lx, 0.0, -lz), Y, Z, ly, lz, cell_mm),
        PlanarPatch("side_x_minus", (0.0, 0.0, -lz), Z, Y, lz, ly, cell_mm),
        PlanarPatch("side_y_plus", (0.0, ly, -lz), Z, X, lz, lx, cell_mm),
        PlanarPatch("side_y_minus", (0.0, 0.0, -lz), X, Z, lx, lz, cell_mm),
    )
    return Workpiece("box", patches)


def curved_panel(cell_mm: float = DEFAULT_CELL_MM) -> Workpiece:
    """The convex cylinder segment (R 600 mm, -40..40 deg, 700 mm long), apex at z = 0."""
    shell = CylinderPatch("shell", (400.0, 0.0, -600.0), 600.0, -40.0, 40.0, 700.0, cell_mm)
    return Workpiece("curved_panel", (shell,))


def angle_bracket(cell_mm: float = DEFAULT_CELL_MM) -> Workpiece:
    """The concave L bracket: floor z = 0 and a wall at x = 600 facing it (occlusion on)."""
    lx, ly, height, thick = 600.0, 400.0, 200.0, 3.0
    patches = (
        PlanarPatch("floor", (0.0, 0.0, 0.0), X, Y, lx, ly, cell_mm),
        PlanarPatch("wall_inner", (lx, 0.0, 0.0), Z, Y, height, ly, cell_mm),
        PlanarPatch("wall_outer", (lx + thick, 0.0, 0.0), Y, Z, ly, height, cell_mm, False),
        PlanarPatch("wall_top", (lx, 0.0, height), X, Y, thick, ly, cell_mm, False),
    )
    return Workpiece("angle_bracket", patches, concave=True)


WORKPIECES: dict[str, Callable[[float], Workpiece]] = {
    "flat_panel": flat_panel,
    "box": box,
    "curved_panel": curved_panel,
    "angle_bracket": angle_bracket,
}


def load_workpiece(name: str, cell_mm: float = DEFAULT_CELL_MM) -> Workpiece:
    """Build the named workpiece meshed at ``cell_mm`` [mm].

    Raises:
        InvalidInputError: unknown name (the message lists the known parts).

    """
    try:
        builder = WORKPIECES[name]
    except KeyError:
        raise InvalidInputError(
            f"unknown workpiece {name!r}; known: {', '.join(WORKPIECES)}"
        ) from None
    return builder(cell_mm)
