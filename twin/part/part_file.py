"""``part.toml``: a part folder's description (docs/architecture.md §5, "Part folders").

    format = "paint-twin part v1"
    name = "car_door"              # [a-z0-9_]+
    mesh = "mesh.stl"              # relative to the folder (binary STL, mm, work-object frame)
    source = "car_door.stl"        # the file it was imported from (provenance only)
    source_units = "mm"            # mm | m | in
    target_um = 30.0               # the coating spec's NDFT
    [wobj]                         # the work object in the robot base frame
    pos_mm = [1200.0, 500.0, 300.0]
    quat = [0.5, 0.5, -0.5, -0.5]  # (w, x, y, z)
    [[mask]]                       # any number (twin.part.paint_mask)

Every key but ``[[mask]]`` is required; an unknown key is an error (a misspelt mask would
otherwise paint what it should not).
"""

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from twin.exceptions import FileFormatError, InvalidInputError
from twin.part.paint_mask import PaintMask, in_folder, parse_masks
from twin.pose import Pose
from twin.text_input import parse_toml, read_text_file
from twin.units import LENGTH_UNITS_MM

PART_FORMAT = "paint-twin part v1"
PART_FILE = "part.toml"
MESH_FILE = "mesh.stl"
NAME_PATTERN = re.compile(r"[a-z0-9_]+")
_KEYS = ("format", "name", "mesh", "source", "source_units", "target_um", "wobj")


@dataclass(frozen=True)
class PartFile:
    """What ``part.toml`` says.

    Attributes:
        name: the part name ([a-z0-9_]+; also the part name in scores).
        mesh: the mesh file in the folder.
        source: the file the mesh was imported from (provenance).
        source_units: that file's units (mm, m, in).
        target_um: NDFT of the part's coating spec [um].
        wobj: the work object in the robot base frame (mm + quaternion).
        masks: the paint masks (faces not to paint).

    """

    name: str
    mesh: Path
    source: str
    source_units: str
    target_um: float
    wobj: Pose
    masks: tuple[PaintMask, ...] = ()


def check_part_name(name: str, what: str = "name") -> str:
    """Return ``name`` when it is a part name ([a-z0-9_]+).

    Raises:
        InvalidInputError: it is not (naming ``what``).

    """
    if not NAME_PATTERN.fullmatch(name):
        raise InvalidInputError(
            f"{what} {name!r}: a part name is lower-case letters, digits and _ ([a-z0-9_]+)"
        )
    return name


def check_target_um(target_um: float, what: str = "target_um") -> float:
    """Return ``target_um`` when it is a finite number > 0 [um].

    Raises:
        InvalidInputError: it is not.

    """
    if not (isinstance(target_um, int | float) and math.isfinite(target_um) and target_um > 0):
        raise InvalidInputError(f"{what} = {target_um!r}: must be a finite number > 0 [um]")
    return float(target_um)


def read_part_file(folder: Path) -> PartFile:
    """Read ``folder/part.toml``.

    Raises:
        FileFormatError: not a part file (format), a missing or unknown key, a bad value;
            naming the file and the key (TOML syntax errors also the line).
        OSError: the file cannot be read.

    """
    path = folder / PART_FILE
    where = str(path)
    data = parse_toml(read_text_file(path), where)
    if data.get("format") != PART_FORMAT:
        raise FileFormatError(
            where, None, f"format = {data.get('format')!r}, expected {PART_FORMAT!r}"
        )
    missing = [k for k in _KEYS if k not in data]
    unknown = sorted(set(data) - set(_KEYS) - {"mask"})
    if missing or unknown:
        problem = f"missing {', '.join(missing)}" if missing else f"unknown {', '.join(unknown)}"
        raise FileFormatError(where, None, problem)
    try:
        name = check_part_name(_string(data, "name", where))
        target_um = check_target_um(data["target_um"])
        wobj = _wobj(data["wobj"], where)
    except InvalidInputError as exc:
        raise FileFormatError(where, None, str(exc)) from None
    mesh = _string(data, "mesh", where)
    if not in_folder(mesh):
        raise FileFormatError(where, None, f"mesh = {mesh!r}: a file name in the folder")
    units = _string(data, "source_units", where)
    if units not in LENGTH_UNITS_MM:
        raise FileFormatError(
            where, None, f"source_units = {units!r}; expected {', '.join(LENGTH_UNITS_MM)}"
        )
    masks = parse_masks(data.get("mask", []), folder, where)
    source = _string(data, "source", where)
    return PartFile(name, folder / mesh, source, units, target_um, wobj, masks)


def _string(data: dict[str, Any], key: str, where: str) -> str:
    value = data[key]
    if not isinstance(value, str):
        raise FileFormatError(where, None, f"{key} = {value!r}: expected a string")
    return value


def _wobj(value: object, where: str) -> Pose:
    if not isinstance(value, dict) or set(value) != {"pos_mm", "quat"}:
        raise FileFormatError(where, None, "[wobj]: expected exactly pos_mm and quat")
    return Pose.from_dict(value, "wobj")


def part_file_text(part: PartFile) -> str:
    """The ``part.toml`` text of ``part`` (its masks are not written: an import has none)."""
    lines = [
        f"format = {json.dumps(PART_FORMAT)}",
        f"name = {json.dumps(part.name)}",
        f"mesh = {json.dumps(part.mesh.name)}",
        f"source = {json.dumps(part.source)}",
        f"source_units = {json.dumps(part.source_units)}",
        f"target_um = {part.target_um!r}",
        "",
        "[wobj]",
        f"pos_mm = {_numbers(part.wobj.pos_mm)}",
        f"quat = {_numbers(part.wobj.quat)}",
    ]
    return "\n".join(lines) + "\n"


def _numbers(values: tuple[float, ...]) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"
