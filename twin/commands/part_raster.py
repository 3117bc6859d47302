"""``twin part raster``: the automatic raster of a part, as a stroke script.

``twin part raster PART --pitch-mm P --standoff-mm S --speed-mm-s V [--direction x|y|DX,DY,DZ]
[--brush N] -o STROKES.toml`` slices PART (a built-in name, a part folder or a mesh file in mm;
a folder's paint mask leaves its faces out) with planes P apart, puts the gun S from the surface
against its normal, joins the passes boustrophedon and writes a stroke script the simulated
operator plays (``twin teach offline --tracker sim:STROKES.toml --part PART``). The definitions
are in docs/raster.md. Pitch, standoff and overrun default to brush N's (of the bundled table or
``--brushes``), the speed to the one that lays the part's target film, F / (p NDFT) (400 mm/s
on the flat panel). Exit 0 when the script was written, 2 on bad input.
"""

import argparse
import math
from pathlib import Path
from typing import Any

from twin.commands.output import EXIT_OK, add_json_flag, format_table, output_file, print_json
from twin.commands.part_option import PART_HELP, PART_METAVAR

DEFAULT_BRUSH = 2


def add_parser(subparsers: Any) -> None:
    """Add ``raster`` to the ``twin part`` group's subparsers."""
    parser = subparsers.add_parser(
        "raster",
        help="generate the raster of a part as a stroke script (gun against the normals)",
        description=(
            "Slice PART with parallel planes (the passes run along --direction and lie "
            "--pitch-mm apart across it), offset the cuts along the surface normals by "
            "--standoff-mm, point the gun against the normal, join the passes boustrophedon "
            "with approach and retract moves and write a stroke script for "
            "`twin teach offline --tracker sim:STROKES.toml` (docs/raster.md)."
        ),
    )
    parser.add_argument("part", metavar=PART_METAVAR, help=PART_HELP)
    parser.add_argument(
        "--pitch-mm", type=float, help="distance between passes [mm] (default: the brush's)"
    )
    parser.add_argument(
        "--standoff-mm", type=float, help="gun to surface [mm] (default: the brush's standoff)"
    )
    parser.add_argument(
        "--speed-mm-s",
        type=float,
        help="TCP speed along the passes [mm/s] (default: the speed that lays the part's "
        "target film, F / (pitch x NDFT))",
    )
    parser.add_argument(
        "--direction",
        default="x",
        help="pass direction: x, y or DX,DY,DZ in the work-object frame (default x)",
    )
    parser.add_argument(
        "--brush", type=int, default=DEFAULT_BRUSH, help=f"brush number (default {DEFAULT_BRUSH})"
    )
    parser.add_argument("--brushes", help="brush table TOML (default: bundled)")
    parser.add_argument(
        "--overrun-mm",
        type=float,
        help="gun-on run past the part's edge [mm] (default: the footprint's reach along the pass)",
    )
    parser.add_argument(
        "--approach-mm",
        type=float,
        default=100.0,
        help="approach and retract along the normal, gun off [mm] (default 100)",
    )
    parser.add_argument(
        "--roll-deg",
        type=float,
        default=0.0,
        help="gun turned about its axis [deg] from TCP x along the pass (default 0; 180 points "
        "TCP x against it, the same on every pass)",
    )
    parser.add_argument(
        "--groups",
        help="face groups to paint, e.g. +z or +z,+y (default: every group with painted faces)",
    )
    parser.add_argument("-o", "--output", required=True, help="stroke script TOML to write")
    add_json_flag(parser)
    parser.set_defaults(handler=run)


def _part_mesh(definition: Any) -> Any:
    """The part's mesh with its painted faces (a built-in part's from its patches)."""
    import numpy as np

    from twin.part.builtin_mesh import PartMesh, builtin_mesh

    if definition.mesh is None:
        return builtin_mesh(definition.name)
    painted = definition.painted_faces
    if painted is None:
        painted = np.ones(len(definition.mesh.faces), dtype=bool)
    return PartMesh(definition.name, definition.mesh, painted)


def run(args: argparse.Namespace) -> int:
    """Handle ``twin part raster``; returns the exit code."""
    from twin.commands.output import refuse_overwriting_inputs
    from twin.commands.part_option import resolve_part
    from twin.files import write_text_atomic
    from twin.paint import load_brush_table
    from twin.part.raster import (
        RasterSettings,
        default_overrun_mm,
        default_pitch_mm,
        generate_raster,
        parse_direction,
    )

    refuse_overwriting_inputs(args.output, "-o", {"PART": args.part, "--brushes": args.brushes})
    brush = load_brush_table(args.brushes).get(args.brush)
    definition = resolve_part(args.part, "part raster")
    standoff = brush.standoff_mm if args.standoff_mm is None else args.standoff_mm
    pitch_mm = (
        default_pitch_mm(brush, standoff, args.roll_deg) if args.pitch_mm is None else args.pitch_mm
    )
    speed_mm_s = args.speed_mm_s
    if speed_mm_s is None:  # the speed of the part's target film (a pitch not > 0 is refused)
        film_mm = definition.resolved_target_um() / 1000.0
        flow_mm3_s = brush.deposit_rate_mm3_s
        speed_mm_s = round(flow_mm3_s / (pitch_mm * film_mm), 1) if pitch_mm > 0 else math.nan
    settings = RasterSettings(
        pitch_mm=pitch_mm,
        standoff_mm=standoff,
        speed_mm_s=speed_mm_s,
        direction=tuple(parse_direction(args.direction).tolist()),  # type: ignore[arg-type]
        overrun_mm=(
            default_overrun_mm(brush, standoff, args.roll_deg)
            if args.overrun_mm is None
            else args.overrun_mm
        ),
        approach_mm=args.approach_mm,
        brush=args.brush,
        groups=None if args.groups is None else tuple(g.strip() for g in args.groups.split(",")),
        roll_deg=args.roll_deg,
    )
    part = _part_mesh(definition)
    raster = generate_raster(part.name, part.mesh, part.painted_faces, settings)
    film_um = 1000.0 * brush.deposit_rate_mm3_s / (settings.speed_mm_s * settings.pitch_mm)
    summary = {
        "part": part.name,
        "brush": brush.number,
        "pitch_mm": settings.pitch_mm,
        "standoff_mm": settings.standoff_mm,
        "speed_mm_s": settings.speed_mm_s,
        "direction": list(settings.direction),
        "overrun_mm": settings.overrun_mm,
        "approach_mm": settings.approach_mm,
        "roll_deg": settings.roll_deg,
        "groups": [g.name for g in raster.groups],
        "passes": len(raster.passes),
        "segments": len(raster.script.segments),
        "painted_mm": raster.painted_mm(),
        "dft_estimate_um": film_um,
        "output": str(args.output),
    }
    direction = ", ".join(f"{v:.4g}" for v in settings.direction)
    header = (
        f"Raster of {part.name} written by `twin part raster` (docs/raster.md).",
        f"Brush {brush.number} ({brush.name}), pitch {settings.pitch_mm:g} mm, standoff "
        f"{settings.standoff_mm:g} mm, TCP speed {settings.speed_mm_s:g} mm/s, direction "
        f"({direction}), overrun {settings.overrun_mm:g} mm, approach {settings.approach_mm:g} mm, "
        f"roll {settings.roll_deg:g} deg.",
        f"Face groups {', '.join(summary['groups'])}: {len(raster.passes)} passes; mean film "
        f"estimate F/(v p) = {film_um:.1f} um.",
        f"Run: twin teach offline --tracker sim:{Path(args.output).name} --part {args.part} "
        "-o REC.csv",
    )
    write_text_atomic(output_file(args.output, "-o"), raster.toml(header))
    if args.json:
        print_json(summary)
    else:
        rows = [
            (key, ", ".join(map(str, v)) if isinstance(v, list) else v)
            for key, v in summary.items()
        ]
        print(format_table(("raster", "value"), rows))
    return EXIT_OK
