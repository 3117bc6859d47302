"""The automatic raster of any part: passes sliced from its mesh, written as a stroke script.

docs/raster.md has the definitions (direction, pitch, standoff, overrun, approach, face groups).
"""

from twin.part.raster.brush_defaults import default_overrun_mm, default_pitch_mm
from twin.part.raster.face_groups import AXES, FaceGroup, face_groups
from twin.part.raster.passes import RasterPass
from twin.part.raster.raster import Raster, generate_raster
from twin.part.raster.settings import RasterSettings, parse_direction

__all__ = [
    "AXES",
    "FaceGroup",
    "Raster",
    "RasterPass",
    "RasterSettings",
    "default_overrun_mm",
    "default_pitch_mm",
    "face_groups",
    "generate_raster",
    "parse_direction",
]
