"""Spray painting: footprints, brush table, workpiece surfaces, deposition and scoring.

The virtual controller streams gun samples into a :class:`Deposition`::

    deposition = Deposition(load_workpiece("flat_panel"), load_brush_table())
    deposition.add(t_s, pos_mm, quat, brush)        # one sample or arrays of samples
    deposition.dft_um; deposition.volumes; deposition.score(target_um=30.0)

Frames (docs/architecture.md §9): the painted face at z = 0 facing +z in the work object; the spray
leaves along the TCP +z axis; a gun painting from above sits at z = 250 mm with quat (0, 1, 0, 0).
"""

from twin.paint.accounting import SprayTiming, VolumeAccount
from twin.paint.brushes import (
    BRUSH_OFF,
    Brush,
    BrushTable,
    load_brush_table,
    parse_brush_table,
)
from twin.paint.deposition import (
    DEFAULT_MAX_STEP_FRACTION,
    Deposition,
    DepositionSettings,
    deposit_recording,
)
from twin.paint.footprints import (
    FOOTPRINT_MODELS,
    CircularBeta,
    CircularGaussian,
    EllipticalDoubleBeta,
    EllipticalGaussian,
    Footprint,
)
from twin.paint.gun_samples import GunSamples
from twin.paint.mesh_surface import DEFAULT_MESH_CELL_MM, MeshSurface, mesh_workpiece
from twin.paint.projection import surface_rate_mm_s
from twin.paint.score import (
    PaintScore,
    compute_score,
    score_table_rows,
)
from twin.paint.surfaces import CylinderPatch, PlanarPatch, SurfacePatch
from twin.paint.workpieces import (
    DEFAULT_CELL_MM,
    WORKPIECES,
    Workpiece,
    load_workpiece,
)

__all__ = [
    "BRUSH_OFF",
    "DEFAULT_CELL_MM",
    "DEFAULT_MAX_STEP_FRACTION",
    "DEFAULT_MESH_CELL_MM",
    "FOOTPRINT_MODELS",
    "WORKPIECES",
    "Brush",
    "BrushTable",
    "CircularBeta",
    "CircularGaussian",
    "CylinderPatch",
    "Deposition",
    "DepositionSettings",
    "EllipticalDoubleBeta",
    "EllipticalGaussian",
    "Footprint",
    "GunSamples",
    "MeshSurface",
    "PaintScore",
    "PlanarPatch",
    "SprayTiming",
    "SurfacePatch",
    "VolumeAccount",
    "Workpiece",
    "compute_score",
    "deposit_recording",
    "load_brush_table",
    "load_workpiece",
    "mesh_workpiece",
    "parse_brush_table",
    "score_table_rows",
    "surface_rate_mm_s",
]
