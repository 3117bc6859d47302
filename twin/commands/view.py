"""``twin view``: open an ``.rrd`` session in rerun's viewer, or build one from a recording.

* ``twin view FILE.rrd`` checks the file and starts rerun's own viewer (``rerun FILE.rrd``); with
  no display (Linux without ``DISPLAY`` or ``WAYLAND_DISPLAY``) it says so and exits 2.
* ``twin view REC.csv --part flat_panel [-o out.rrd] [--png dft.png]`` replays the recording
  with :mod:`twin.paint` into an ``.rrd`` file (headless; ``--open`` then opens it).
* ``--snapshot out.png`` also renders a still of the booth offscreen with MuJoCo
  (:mod:`twin.viewer.snapshot`): the robot posed by IK at the last sample with the gun on (the
  middle one if it never is), the part coloured by DFT and the TCP path. MuJoCo picks its OpenGL
  backend when first imported, so this command sets ``MUJOCO_GL=egl`` (unless it is set)
  before importing anything that imports MuJoCo; EGL needs ``libegl1 libgl1-mesa-dri``.

A file of a result folder whose run did not finish writing it (or whose files changed since) is
refused, exit 2 (:func:`twin.result_folder.check_result_file`, docs/architecture.md §5).
"""

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from twin.commands.output import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    add_json_flag,
    format_table,
    output_file,
    print_json,
    refuse_overwriting_inputs,
)
from twin.commands.part_option import add_part_argument, resolve_part

if TYPE_CHECKING:
    from twin.part import PartDefinition
    from twin.teach.recording import Recording
    from twin.viewer import ReplayResult

DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``twin view``."""
    from twin.viewer.snapshot import (  # no MuJoCo
        DEFAULT_HEIGHT_PX,
        DEFAULT_WIDTH_PX,
        SnapshotCamera,
    )

    parser = subparsers.add_parser(
        "view",
        help="open a session .rrd in rerun's viewer, or build one from a recording",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("file", metavar="FILE", help="a session .rrd, or a recording CSV v1")
    add_part_argument(parser, None, "the part to replay a recording on (recordings only)")
    parser.add_argument("-o", "--out", help="the .rrd to write (default: FILE with .rrd)")
    parser.add_argument("--png", help="also write the final DFT map with its colour scale here")
    parser.add_argument(
        "--target-um",
        type=float,
        default=None,
        help="target DFT [um] (default: the part's coating spec NDFT)",
    )
    parser.add_argument("--open", action="store_true", help="open the built .rrd in the viewer")
    parser.add_argument(
        "--snapshot",
        metavar="PNG",
        help="also render a still of robot, painted part and path offscreen (MUJOCO_GL=egl)",
    )
    parser.add_argument(
        "--snapshot-size",
        type=_size_px,
        default=(DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX),
        metavar="WxH",
        help=f"snapshot size [px] (default {DEFAULT_WIDTH_PX}x{DEFAULT_HEIGHT_PX})",
    )
    parser.add_argument(
        "--azimuth",
        type=float,
        default=SnapshotCamera.azimuth_deg,
        help=f"snapshot camera heading [deg] (0 looks along world +x; "
        f"default {SnapshotCamera.azimuth_deg:g})",
    )
    parser.add_argument(
        "--elevation",
        type=float,
        default=SnapshotCamera.elevation_deg,
        help=f"snapshot camera pitch [deg] (negative looks down; "
        f"default {SnapshotCamera.elevation_deg:g})",
    )
    add_json_flag(parser)
    parser.set_defaults(handler=_view)


def _size_px(text: str) -> tuple[int, int]:
    """``WxH`` [px] as (width, height)."""
    width, sep, height = text.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit() and int(width) > 0 and int(height) > 0):
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected WIDTHxHEIGHT in pixels, e.g. 1000x700"
        )
    return int(width), int(height)


def _view(args: argparse.Namespace) -> int:
    from twin.result_folder import check_result_file

    path = Path(args.file)
    check_result_file(path)  # a result folder's file only when its run wrote the folder whole
    if path.suffix.lower() == ".rrd":
        if args.snapshot:
            print(
                "twin view: error: --snapshot renders a recording (REC.csv --part P), not an .rrd",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
        return _open(path)
    if args.part is None:
        print(
            "twin view: error: a recording needs --part (e.g. --part flat_panel)", file=sys.stderr
        )
        return EXIT_BAD_INPUT
    out = Path(args.out) if args.out else path.with_suffix(".rrd")
    code = _build(args, path, out)
    return _open(out) if code == EXIT_OK and args.open else code


def has_display() -> bool:
    """Whether a window can be opened (always on macOS and Windows; X11/Wayland on Linux)."""
    if not sys.platform.startswith("linux"):
        return True
    return any(os.environ.get(name) for name in DISPLAY_VARIABLES)


def rerun_binary() -> str | None:
    """Rerun's viewer executable: next to this Python (the virtualenv), else on PATH."""
    beside = Path(sys.executable).with_name("rerun")
    return str(beside) if beside.is_file() else shutil.which("rerun")


def _open(path: Path) -> int:
    from twin.viewer.rrd import read_rrd_summary

    summary = read_rrd_summary(path)  # FileFormatError (exit 2) for a bad file
    if not has_display():
        print(
            f"twin view: error: no display available ({' / '.join(DISPLAY_VARIABLES)} not set); "
            f"{path} is fine ({len(summary.entities)} entities): open it on a machine with a "
            f"display with `rerun {path}`",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    binary = rerun_binary()
    if binary is None:
        print("twin view: error: rerun's viewer executable was not found", file=sys.stderr)
        return EXIT_BAD_INPUT
    return subprocess.run([binary, str(path)], check=False).returncode


def _build(args: argparse.Namespace, recording_path: Path, out: Path) -> int:
    if args.snapshot:  # MUJOCO_GL must be set before MuJoCo's first import (twin.teach has it)
        from twin.viewer.snapshot import require_offscreen_gl

        require_offscreen_gl()  # and a missing OpenGL backend is reported before the replay
    from twin.paint import score_table_rows
    from twin.teach.recording import read_recording
    from twin.viewer import SessionLog, log_recording, write_dft_png

    outputs = {"--out": out, "--png": args.png, "--snapshot": args.snapshot}
    for option, path in outputs.items():
        refuse_overwriting_inputs(path, option, {"recording": recording_path})
    recording = read_recording(recording_path)
    part = resolve_part(args.part, "view")
    output_file(out, "--out")
    for option, path in (("--png", args.png), ("--snapshot", args.snapshot)):
        if path:
            output_file(path, option)
    with SessionLog(out) as session:
        result = log_recording(session, recording, part, target_um=args.target_um)
    if args.png:
        score = result.score
        write_dft_png(
            args.png,
            result.deposition.workpiece,
            result.deposition.dft_um,
            score.target_dft_um,
            subtitle=f"mean {score.dft_mean_um:.1f} µm, CV {score.dft_cv:.2f}, "
            f"coverage {score.coverage_pct:.1f} %",
        )
    facts = {
        "rrd": str(out),
        "png": args.png,
        "samples": len(recording),
        "keyframes": result.keyframes,
        "display_ticks": result.display_ticks,
        "reach_warnings": result.reach_warnings,
    }
    if args.snapshot:
        facts.update(_snapshot(args, recording, result, part))
    if args.json:
        print_json({**facts, "score": result.score.to_dict()})
    else:
        print(
            format_table(
                ("item", "value"), [(k, v if v is not None else "-") for k, v in facts.items()]
            )
        )
        print()
        print(format_table(("metric", "value"), score_table_rows(result.score)))
        print(f"\nview it with: twin view {out}")
    return EXIT_OK


def _snapshot(
    args: argparse.Namespace,
    recording: "Recording",
    result: "ReplayResult",
    part: "PartDefinition",
) -> dict[str, object]:
    """Render the still of ``--snapshot``; returns its facts (path, pose time and source)."""
    from twin.robot import get_variant
    from twin.viewer.snapshot import (
        SnapshotCamera,
        recording_joints_rad,
        render_snapshot,
        snapshot_sample,
    )

    index = snapshot_sample(recording.brush)
    q_rad = recording_joints_rad(recording, index)
    t_s = float(recording.t_s[index])
    if q_rad is None:
        pose = "home (no IK solution inside the joint limits)"
    else:
        pose = "recorded joints" if recording.joints_deg is not None else "closed-form IK"
    width_px, height_px = args.snapshot_size
    render_snapshot(
        args.snapshot,
        result.deposition.workpiece,
        result.deposition.dft_um,
        target_um=result.score.target_dft_um,
        q_rad=q_rad,
        tcp_path_mm=recording.pos_mm,
        tcp_brush=recording.brush,
        wobj=recording.meta.wobj,
        scene=part.scene,
        part=part.geometry,
        variant=get_variant(recording.meta.robot),
        width_px=width_px,
        height_px=height_px,
        camera=SnapshotCamera(azimuth_deg=args.azimuth, elevation_deg=args.elevation),
    )
    return {"snapshot": args.snapshot, "snapshot_t_s": round(t_s, 3), "snapshot_pose": pose}
