"""Parts to paint: built-in parts, part folders and mesh files; import, checks, masks, info.

``--part`` of every command is resolved here (:func:`part_definition`, :func:`load_part`): a
built-in part's name, a part folder (``part.toml`` + ``mesh.stl``, docs/architecture.md §5) or
a mesh file. ``twin part import`` writes a folder (:func:`import_part`), ``twin part info``
reports on one (:func:`part_info`).
"""

from twin.paint import DEFAULT_MESH_CELL_MM
from twin.part.definition import (
    DEFAULT_TARGET_UM,
    DEFAULT_WOBJ,
    PartDefinition,
)
from twin.part.info import PartInfo, mesh_cell_count, part_info
from twin.part.mesh_checks import MAX_TRIANGLES
from twin.part.mesh_file import MESH_SUFFIXES, read_mesh_file
from twin.part.paint_mask import painted_faces
from twin.part.part_file import PART_FILE, PART_FORMAT, read_part_file
from twin.part.part_import import ImportRequest, import_part
from twin.part.resolve import (
    as_definition,
    is_builtin_part,
    load_part,
    part_definition,
    unknown_part_message,
)

__all__ = [
    "DEFAULT_MESH_CELL_MM",
    "DEFAULT_TARGET_UM",
    "DEFAULT_WOBJ",
    "MAX_TRIANGLES",
    "MESH_SUFFIXES",
    "PART_FILE",
    "PART_FORMAT",
    "ImportRequest",
    "PartDefinition",
    "PartInfo",
    "as_definition",
    "import_part",
    "is_builtin_part",
    "load_part",
    "mesh_cell_count",
    "painted_faces",
    "part_definition",
    "part_info",
    "read_mesh_file",
    "read_part_file",
    "unknown_part_message",
]
