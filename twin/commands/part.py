"""``twin part``: bring a CAD mesh in as a part, and report on a part.

- ``twin part import FILE --name NAME --units mm|m|in [--wobj X,Y,Z,Q1,Q2,Q3,Q4]
  [--target-um N] -o DIR [--force] [--json]`` reads STL (ASCII or binary), OBJ, PLY or
  glTF/GLB, converts it to mm and writes the part folder ``DIR`` (``part.toml`` and
  ``mesh.stl``, docs/architecture.md §5) whole or not at all; the mesh's coordinates are taken
  as the work-object frame, the painted side is the side the face normals point to.
- ``twin part info PART [--cell-mm C] [--json]`` prints a mesh part's triangles, area, bounds,
  whether it is watertight, the share of faces whose normals disagree with their neighbours
  and its surface cells at the cell size (default 5 mm).

Exit 0 on success, 2 on bad input (what and where: the file, the face or vertex index); what
still lets the part be used (degenerate faces dropped, inconsistent normals) is a warning on
stderr.
"""

import argparse
import sys
from pathlib import Path
from typing import Any

from twin.commands.output import EXIT_OK, add_json_flag, format_table, print_json
from twin.commands.part_option import PART_HELP, PART_METAVAR, resolve_part
from twin.commands.pose_option import POSE_EPILOG, add_pose_argument, parse_pose

UNITS = ("mm", "m", "in")


def register(subparsers: Any) -> None:
    """Add ``twin part`` and its subcommands."""
    parser = subparsers.add_parser("part", help="import a CAD mesh as a part; report on a part")
    sub = parser.add_subparsers(dest="part_command", required=True, metavar="SUBCOMMAND")

    imp = sub.add_parser(
        "import",
        help="a mesh file (STL, OBJ, PLY, glTF/GLB) -> a part folder",
        description="Import a mesh file as a part folder (part.toml + mesh.stl in mm).",
        epilog=POSE_EPILOG,
    )
    imp.add_argument("file", metavar="FILE", help="the mesh: .stl, .obj, .ply, .gltf or .glb")
    imp.add_argument("--name", required=True, help="part name ([a-z0-9_]+)")
    imp.add_argument("--units", required=True, choices=UNITS, help="the file's length units")
    add_pose_argument(
        imp,
        "--wobj",
        "the part's work object in the robot base frame (default: the flat panel's, "
        "1200,500,300,0.5,0.5,-0.5,-0.5)",
    )
    imp.add_argument(
        "--target-um", type=float, default=None, help="NDFT of its coating spec [um] (default 30)"
    )
    imp.add_argument("-o", "--output", required=True, metavar="DIR", help="part folder to write")
    imp.add_argument("--force", action="store_true", help="replace an existing part folder")
    add_json_flag(imp)
    imp.set_defaults(handler=run_import)

    info = sub.add_parser(
        "info",
        help="triangles, area, bounds, watertight, normals and cells of a mesh part",
        description="Report on a mesh part (a part folder or a mesh file).",
    )
    info.add_argument("part", metavar=PART_METAVAR, help=PART_HELP)
    info.add_argument(
        "--cell-mm",
        type=float,
        default=None,
        help="cell size of the cell count [mm] (default: a mesh part's, 5)",
    )
    add_json_flag(info)
    info.set_defaults(handler=run_info)


def run_import(args: argparse.Namespace) -> int:
    """Handler of ``twin part import``."""
    from twin.part import DEFAULT_TARGET_UM, DEFAULT_WOBJ, ImportRequest, import_part, part_info

    request = ImportRequest(
        source=Path(args.file),
        name=args.name,
        units=args.units,
        out=Path(args.output),
        wobj=DEFAULT_WOBJ if args.wobj is None else parse_pose(args.wobj, "--wobj"),
        target_um=DEFAULT_TARGET_UM if args.target_um is None else args.target_um,
        force=args.force,
    )
    definition = import_part(request)
    for warning in definition.warnings:
        print(f"twin part: warning: {args.file}: {warning}", file=sys.stderr)
    facts = {"folder": str(request.out), **part_info(definition).to_dict()}
    facts["wobj"] = definition.wobj.to_dict()
    _print(args, facts)
    return EXIT_OK


def run_info(args: argparse.Namespace) -> int:
    """Handler of ``twin part info``."""
    from twin.part import DEFAULT_MESH_CELL_MM, part_info

    definition = resolve_part(args.part, "part")
    cell_mm = DEFAULT_MESH_CELL_MM if args.cell_mm is None else args.cell_mm
    facts = part_info(definition, cell_mm).to_dict()
    facts["wobj"] = definition.wobj.to_dict()
    _print(args, facts)
    return EXIT_OK


def _print(args: argparse.Namespace, facts: dict[str, Any]) -> None:
    if args.json:
        print_json(facts)
        return
    rows = []
    for key, value in facts.items():
        if key == "bounds_mm":
            value = " .. ".join("(" + ", ".join(f"{v:g}" for v in c) + ")" for c in value)
        elif key == "wobj":
            value = ",".join(f"{v:g}" for v in (*value["pos_mm"], *value["quat"]))
        rows.append((key, value))
    print(format_table(("item", "value"), rows))
