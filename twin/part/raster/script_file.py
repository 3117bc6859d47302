"""A stroke script as TOML text (``twin/teach/stroke_script.py`` reads it back).

Lengths are written to the micrometre, quaternion components to 1e-8; each segment may carry a
comment line above it.
"""

from collections.abc import Mapping, Sequence

from twin.teach.stroke_script import SCRIPT_FORMAT, StrokeScript


def _number(value: float, decimals: int) -> str:
    return repr(round(float(value), decimals) + 0.0)  # + 0.0: no "-0.0"


def _vector(values: Sequence[float], decimals: int) -> str:
    return "[" + ", ".join(_number(v, decimals) for v in values) + "]"


def _string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def stroke_script_toml(
    script: StrokeScript, header: Sequence[str] = (), notes: Mapping[int, str] | None = None
) -> str:
    """The TOML text of ``script``: ``header`` as comment lines, ``notes[i]`` above segment i.

    The top-level presses, dropouts and tracker work object are not written (a generated raster
    has none: they stay at their defaults).
    """
    notes = notes or {}
    hand = script.hand
    lines = [f"# {line}".rstrip() for line in header]
    lines += [
        f"format = {_string(SCRIPT_FORMAT)}",
        f"name = {_string(script.name)}",
        f"rate_hz = {_number(script.rate_hz, 6)}",
        f"seed = {script.seed}",
        f"speed_mm_s = {_number(script.speed_mm_s, 6)}",
        f"ramp_s = {_number(script.ramp_s, 6)}",
        f"press_hold_s = {_number(script.press_hold_s, 6)}",
        f"start_mm = {_vector(script.start_mm, 3)}",
        f"start_quat = {_vector(script.start_quat, 8)}",
        "",
        "[hand]",
        *(f"{key} = {_number(getattr(hand, key), 6)}" for key in hand.__dataclass_fields__),
    ]
    for i, segment in enumerate(script.segments):
        lines.append("")
        if i in notes:
            lines.append(f"# {notes[i]}")
        lines += ["[[segment]]", f"kind = {_string(segment.kind)}"]
        if segment.via_mm is not None:
            lines.append(f"via_mm = {_vector(segment.via_mm, 3)}")
        if segment.to_mm is not None:
            lines.append(f"to_mm = {_vector(segment.to_mm, 3)}")
        if segment.quat is not None:
            lines.append(f"quat = {_vector(segment.quat, 8)}")
        if segment.speed_mm_s is not None:
            lines.append(f"speed_mm_s = {_number(segment.speed_mm_s, 6)}")
        if segment.duration_s is not None:
            lines.append(f"duration_s = {_number(segment.duration_s, 6)}")
        if segment.trigger:
            on = "true" if segment.trigger == 1.0 else _number(segment.trigger, 6)
            lines.append(f"trigger = {on}")
        if segment.press:
            lines.append("press = [" + ", ".join(_string(b) for b in segment.press) + "]")
        if segment.press_after_s is not None:
            lines.append(f"press_after_s = {_number(segment.press_after_s, 6)}")
    return "\n".join(lines) + "\n"
