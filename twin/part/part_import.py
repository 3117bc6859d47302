"""``twin part import``: a mesh file into a part folder, whole or not at all.

The folder (``part.toml`` and ``mesh.stl`` in mm, docs/architecture.md §5) is built in a
temporary folder beside the destination and renamed into place, so a failed import leaves
nothing behind and a reader never sees half a folder. An existing destination is replaced only
when asked (``force``) and only when it is a part folder (or empty): the old folder is renamed
aside, the new one renamed in, the old one removed.
"""

import os
import shutil
import uuid
from dataclasses import dataclass
from pathlib import Path

from twin.exceptions import InvalidInputError
from twin.files import write_text_atomic
from twin.part.definition import (
    DEFAULT_TARGET_UM,
    DEFAULT_WOBJ,
    PartDefinition,
    mesh_definition,
)
from twin.part.mesh_checks import check_mesh
from twin.part.mesh_file import read_mesh_file, write_mesh_stl
from twin.part.part_file import (
    MESH_FILE,
    PART_FILE,
    PartFile,
    check_part_name,
    check_target_um,
    part_file_text,
)
from twin.part.resolve import is_builtin_part
from twin.pose import Pose
from twin.units import LENGTH_UNITS_MM


@dataclass(frozen=True)
class ImportRequest:
    """What to import and where.

    Attributes:
        source: the mesh file.
        name: the part name ([a-z0-9_]+, not a built-in part's).
        units: the source file's units (mm, m, in).
        out: the part folder to write.
        wobj: the work object in the robot base frame.
        target_um: NDFT of the part's coating spec [um].
        force: replace an existing part folder at ``out``.

    """

    source: Path
    name: str
    units: str
    out: Path
    wobj: Pose = DEFAULT_WOBJ
    target_um: float = DEFAULT_TARGET_UM
    force: bool = False


def import_part(request: ImportRequest) -> PartDefinition:
    """Import ``request.source`` into the part folder ``request.out``; its definition.

    Raises:
        InvalidInputError: a bad name, units or target; ``out`` exists (without ``force``, or
            it is not a part folder).
        FileFormatError: the mesh fails a check of :mod:`twin.part.mesh_checks` (naming the
            file and the face or vertex).
        OSError: a file cannot be read or written.

    """
    name = check_part_name(request.name, "--name")
    if is_builtin_part(name):
        raise InvalidInputError(f"--name {name!r}: that is a built-in part's name")
    if request.units not in LENGTH_UNITS_MM:
        raise InvalidInputError(
            f"--units {request.units!r}: expected one of {', '.join(LENGTH_UNITS_MM)}"
        )
    target_um = check_target_um(request.target_um, "--target-um")
    out = request.out
    _check_destination(out, request.force)
    vertices, faces = read_mesh_file(request.source)
    checked = check_mesh(vertices, faces, request.units, str(request.source))
    part = PartFile(
        name, Path(MESH_FILE), request.source.name, request.units, target_um, request.wobj
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = _new_folder(out, "tmp")
    try:
        write_mesh_stl(staging / MESH_FILE, checked.vertices_mm, checked.faces)
        write_text_atomic(staging / PART_FILE, part_file_text(part))
        _move_into_place(staging, out, request.force)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return mesh_definition(
        name,
        checked.vertices_mm,
        checked.faces,
        wobj=request.wobj,
        target_um=target_um,
        folder=out,
        warnings=checked.warnings,
    )


def _check_destination(out: Path, force: bool) -> None:
    """Refuse an existing ``out`` unless ``force`` and it is a part folder or empty."""
    if not (out.exists() or out.is_symlink()):
        return
    if not force:
        raise InvalidInputError(f"-o {out}: exists; --force replaces a part folder")
    if not out.is_dir() or (any(out.iterdir()) and not (out / PART_FILE).is_file()):
        raise InvalidInputError(
            f"-o {out}: exists and is not a part folder (no {PART_FILE}); not replaced"
        )


def _new_folder(out: Path, kind: str) -> Path:
    """A new, uniquely named hidden folder beside ``out`` (the umask's mode, as ``mkdir``)."""
    folder = out.parent / f".{out.name}.{os.getpid()}.{uuid.uuid4().hex[:12]}.{kind}"
    folder.mkdir()
    return folder


def _move_into_place(staging: Path, out: Path, force: bool) -> None:
    """Rename ``staging`` to ``out`` (an existing ``out`` renamed aside first, then removed)."""
    if not (force and out.exists()):
        os.rename(staging, out)
        return
    aside = _new_folder(out, "old")
    os.rename(out, aside / out.name)
    try:
        os.rename(staging, out)
    except OSError:
        os.rename(aside / out.name, out)
        raise
    finally:
        shutil.rmtree(aside, ignore_errors=True)
