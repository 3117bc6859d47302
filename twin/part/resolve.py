"""Where a part named on the command line comes from: a built-in name, a part folder or a mesh.

``--part`` of every command takes one string (it travels as such between processes, e.g. to
``twin controller``), resolved in this order:

1. a built-in part's name (:data:`twin.paint.WORKPIECES`);
2. a folder holding ``part.toml`` (``twin part import`` writes one; docs/architecture.md §5);
3. a mesh file (.stl, .obj, .ply, .gltf, .glb) in mm, at the default work object
   (:data:`twin.part.definition.DEFAULT_WOBJ`) with the default target, every face painted.

A folder named like a built-in part is reached with a path (``./box``).
"""

import re
from pathlib import Path

from twin.exceptions import FileFormatError, InvalidInputError
from twin.paint import WORKPIECES, Workpiece
from twin.part.definition import PartDefinition, builtin_definition, mesh_definition
from twin.part.mesh_checks import check_mesh
from twin.part.mesh_file import MESH_SUFFIXES, is_mesh_file, read_mesh_file
from twin.part.paint_mask import painted_faces
from twin.part.part_file import PART_FILE, read_part_file

MESH_UNITS = "mm"
"""The units of a mesh file given directly (import it with ``--units`` for others)."""


def unknown_part_message(spec: str) -> str:
    """What ``--part`` accepts, for an unknown part ``spec``."""
    return (
        f"unknown workpiece {spec!r}; known: {', '.join(WORKPIECES)}; or a part folder (a "
        f"folder with {PART_FILE}, as `twin part import` writes) or a mesh file in mm "
        f"({', '.join(MESH_SUFFIXES)})"
    )


def is_builtin_part(spec: str) -> bool:
    """Whether ``spec`` names a built-in part."""
    return spec in WORKPIECES


def part_definition(spec: str) -> PartDefinition:
    """Resolve ``spec`` (module docstring) into its definition.

    Raises:
        InvalidInputError: none of the three (the message lists the built-in parts and says
            what a folder or a mesh file must be).
        FileFormatError: a malformed ``part.toml``, mesh file or label file (naming it).
        OSError: a file cannot be read.

    """
    if is_builtin_part(spec):
        return builtin_definition(spec)
    path = Path(spec)
    if path.is_dir():
        if not (path / PART_FILE).is_file():
            raise InvalidInputError(f"{unknown_part_message(spec)}: {path} has no {PART_FILE}")
        return _folder_definition(path)
    if path.is_file() and is_mesh_file(path):
        vertices, faces = read_mesh_file(path)
        checked = check_mesh(vertices, faces, MESH_UNITS, str(path))
        return mesh_definition(
            _name_of(path),
            checked.vertices_mm,
            checked.faces,
            warnings=checked.warnings,
        )
    raise InvalidInputError(unknown_part_message(spec))


def as_definition(part: "str | PartDefinition") -> PartDefinition:
    """``part`` itself when it is a definition, else :func:`part_definition` of the string.

    Raises:
        InvalidInputError, FileFormatError, OSError: as :func:`part_definition`.

    """
    return part if isinstance(part, PartDefinition) else part_definition(part)


def load_part(spec: str, cell_mm: float | None = None) -> Workpiece:
    """The workpiece of part ``spec`` (a name, a folder or a mesh file), meshed at ``cell_mm``.

    ``cell_mm`` None: the part's default cell (2 mm built-in, 5 mm mesh).

    Raises:
        InvalidInputError, FileFormatError, OSError: as :func:`part_definition`.

    """
    return part_definition(spec).workpiece(cell_mm)


def _folder_definition(folder: Path) -> PartDefinition:
    part = read_part_file(folder)
    if is_builtin_part(part.name):
        raise FileFormatError(
            str(folder / PART_FILE), None, f"name {part.name!r} is a built-in part's"
        )
    vertices, faces = read_mesh_file(part.mesh)
    checked = check_mesh(vertices, faces, MESH_UNITS, str(part.mesh))  # mesh.stl is in mm
    painted = painted_faces(part.masks, checked.vertices_mm, checked.faces) if part.masks else None
    return mesh_definition(
        part.name,
        checked.vertices_mm,
        checked.faces,
        wobj=part.wobj,
        target_um=part.target_um,
        painted_faces=painted,
        folder=folder,
        warnings=checked.warnings,
    )


def _name_of(path: Path) -> str:
    """A part name made from a mesh file's name (``Car Door.stl`` -> ``car_door``)."""
    name = re.sub(r"[^a-z0-9_]+", "_", path.stem.lower()).strip("_") or "part"
    return f"{name}_mesh" if is_builtin_part(name) else name
