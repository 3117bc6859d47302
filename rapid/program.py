r"""The paint-program generator: already-reduced targets and moves -> RAPID module text.

Input is what the teaching pipeline decided (positions in mm in the work object, quaternions,
confdata from the robot's IK, brush per move, speeds in mm/s, zones); this module only formats.
Layout of a generated program (docs/architecture.md §10)::

    MODULE Paint
      ! header comments (generator, source, tolerances)
      PERS tooldata tGun := [...];
      PERS wobjdata wobjPart := [...];
      CONST speeddata vPaint350 := [350,500,5000,1000];
      CONST speeddata vTravel := [800,500,5000,1000];
      CONST robtarget p1 := [...];
      PROC main()
        ConfL \Off;
        SingArea \Wrist;
        Stroke1;
        ...
      ENDPROC
      PROC Stroke1()
        ! Stroke1: brush 1, ...
        MoveJ p1, vTravel, z50, tGun \WObj:=wobjPart;
        MoveL p2, vTravel, fine, tGun \WObj:=wobjPart;
        SetBrush 1;
        PaintL p3, vPaint350, z5, tGun \WObj:=wobjPart;
        PaintC p4, p5, vPaint350, fine, tGun \WObj:=wobjPart;
        WaitTime 1.2;
        ...
      ENDPROC
    ENDMODULE

Speeds are named by role: ``vPaint<v>`` for painting moves (a brush on), ``vTravel`` for the
others (``vTravel<v>`` when a program has more than one travel speed). A circular move
(``MoveC``/``PaintC``) names its circle point before its end point; targets are numbered
``p1`` ... ``pN`` in program order, circle points included. A move with a wait is followed by
``WaitTime`` (the robot stands at its stop point; a Paint move's gun sprays on meanwhile).

With ``routines`` (one per stroke: ``Stroke1`` ... ``StrokeN``, each opened by its comment),
``main`` runs the prologue and calls them in order. Above ``max_module_lines`` the routines go
into part modules ``Paint2``, ``Paint3``... with their targets (a program without routines gets
one ``PROC PaintPart2()`` per part; a routine too long for one module continues in
``Stroke3_2``, ...); ``main`` in the first module calls them in order.

Two styles: ``paint`` (RobotWare Paint: ``PaintL``/``PaintC`` with ``SetBrush``, the brush of
each routine set at its first Paint move) and ``io`` (no RobotWare Paint: ``MoveL``/``MoveC``
instead of ``PaintL``/``PaintC``, and the gun switched by
``SetDO`` on a digital output after the stop point where it changes, or, with a
:class:`Trigger`, by ``TriggL`` with ``TriggIO`` data that set the output a distance or a time
before the move's end: the gun opens before the stroke's first point and closes before its last;
after a move with a wait it closes with ``SetDO`` once the wait is over).
"""

import math
from dataclasses import dataclass

from rapid.exceptions import RapidGenerateError
from rapid.lexer import is_identifier
from rapid.literals import format_literal, format_num
from rapid.predefined import PREDEFINED_DATA, SPEED_V_LEAX_MM_S, SPEED_V_REAX_DEG_S
from rapid.values import make_record

GENERATOR_NAME = "paint-twin rapid.program"
GENERATOR_VERSION = "1"
DEFAULT_MAX_MODULE_LINES = 5000
MOVE_INSTRUCTIONS = ("MoveJ", "MoveL", "MoveC", "PaintL", "PaintC")
CIRCULAR_INSTRUCTIONS = ("MoveC", "PaintC")
PAINT_INSTRUCTIONS = ("PaintL", "PaintC")
IO_INSTRUCTIONS = {"PaintL": "MoveL", "PaintC": "MoveC"}
"""What the ``io`` style runs instead of a Paint move."""
STYLES = ("paint", "io")
TRIGGER_ON_NAME = "trGunOn"
TRIGGER_OFF_NAME = "trGunOff"
INDENT = "  "
UNUSED_AXES = (9e9,) * 6
_ZONE_NAMES = frozenset(["FINE"] + [n for n, (t, _) in PREDEFINED_DATA.items() if t == "zonedata"])


@dataclass(frozen=True)
class Target:
    """A robtarget: TCP pose in the work object [mm], quaternion (w, x, y, z), confdata."""

    pos_mm: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    confdata: tuple[int, int, int, int]


@dataclass(frozen=True)
class Move:
    """One motion instruction to ``target``.

    Attributes:
        instruction: ``"MoveJ"``, ``"MoveL"``, ``"MoveC"``, ``"PaintL"`` or ``"PaintC"``.
        target: where the move ends.
        speed_mm_s: TCP speed [mm/s] (becomes a named CONST speeddata).
        zone: predefined zonedata name (``"fine"``, ``"z5"``...).
        brush: brush active during a PaintL/PaintC (``SetBrush`` is emitted when it changes);
            None for MoveJ/MoveL/MoveC.
        via: the circle point of a MoveC/PaintC; None for the others.
        wait_s: a ``WaitTime`` after the move [s] (0: none); only after a stop point. The gun
            stays as the move left it: after a Paint move with a brush on, it sprays on while
            the robot stands.

    """

    instruction: str
    target: Target
    speed_mm_s: float
    zone: str
    brush: int | None = None
    via: Target | None = None
    wait_s: float = 0.0

    @property
    def paints(self) -> bool:
        """True when the move sprays (a Paint move with a brush on): its speed is a paint speed."""
        return bool(self.brush)


@dataclass(frozen=True)
class Routine:
    """A PROC of the program (one stroke): its name, the comment lines opening it, its moves."""

    name: str
    comment: tuple[str, ...]
    moves: tuple[Move, ...]


@dataclass(frozen=True)
class Trigger:
    r"""The ``io`` style's gun trigger: the output is set ``offset`` before the move's end.

    Attributes:
        offset: distance [mm] or, with ``time``, time [s] before the end of the move.
        time: the offset is a time (``TriggIO ... \Time``).

    """

    offset: float
    time: bool = False


@dataclass(frozen=True)
class ToolSpec:
    """The gun's tooldata: TCP relative to tool0 [mm, quaternion], mass [kg], centre of gravity."""

    name: str
    pos_mm: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    mass_kg: float
    cog_mm: tuple[float, float, float]


@dataclass(frozen=True)
class WobjSpec:
    """The work object: user frame in the robot base frame [mm, quaternion] (object frame = id)."""

    name: str
    pos_mm: tuple[float, float, float]
    quat: tuple[float, float, float, float]


@dataclass(frozen=True)
class ProgramSpec:
    """Everything the generator needs.

    Attributes:
        module_name: name of the first module (and the file stem by convention).
        header: comment lines for the top of each module (without ``!``).
        tool: tooldata of the gun.
        wobj: work object.
        moves: the motion instructions ``main`` runs itself, in order.
        v_ori_deg_s: orientation speed of every generated speeddata [deg/s].
        max_module_lines: above this, split into part modules.
        routines: the routines ``main`` calls after its own moves, in order.
        style: ``"paint"`` (PaintL/SetBrush) or ``"io"`` (MoveL, the gun on ``gun_signal``).
        gun_signal: the ``io`` style's digital output that opens the gun.
        trigger: the ``io`` style's trigger offset (None: ``SetDO`` at the stop points).

    """

    module_name: str
    header: tuple[str, ...]
    tool: ToolSpec
    wobj: WobjSpec
    moves: tuple[Move, ...]
    v_ori_deg_s: float = 500.0
    max_module_lines: int = DEFAULT_MAX_MODULE_LINES
    routines: tuple[Routine, ...] = ()
    style: str = "paint"
    gun_signal: str = "doGunOn"
    trigger: Trigger | None = None

    @property
    def all_moves(self) -> tuple[Move, ...]:
        """Every move in program order: ``main``'s own, then each routine's."""
        return self.moves + tuple(m for r in self.routines for m in r.moves)


@dataclass(frozen=True)
class GeneratedModule:
    """One module of a generated program: its name and full text (ends with a newline)."""

    name: str
    text: str


def speed_name(speed_mm_s: float, role: str, travel_speeds: int = 1) -> str:
    """Name of the CONST speeddata of a TCP speed by its role (``"paint"`` or ``"travel"``).

    ``vPaint350``, ``vPaint12_5``; ``vTravel``, or ``vTravel800`` when the program has
    ``travel_speeds`` > 1 of them.
    """
    number = format_num(speed_mm_s).replace(".", "_").replace("-", "m").replace("+", "")
    if role == "travel":
        return "vTravel" if travel_speeds == 1 else "vTravel" + number
    return "vPaint" + number


def generate_program(spec: ProgramSpec) -> tuple[GeneratedModule, ...]:
    """Turn a program description into module texts (first module holds ``main``).

    Raises:
        RapidGenerateError: invalid names, unknown zone, non-positive speed, a brush on a
            MoveJ/MoveL/MoveC or none on a Paint move, a circle point missing on a
            MoveC/PaintC or given to another move, no moves, a first move that paints, an
            unknown style, an ``io`` gun switch the style cannot place (after a fly-by
            point without a trigger, or a trigger on a MoveJ or a circular move), or a negative
            wait or one after a fly-by point.

    """
    _validate(spec)
    tool_name, tool_decl = _tool(spec.tool)
    wobj_name, wobj_decl = _wobj(spec.wobj)
    moves = spec.all_moves
    roles = sorted({("paint" if m.paints else "travel", m.speed_mm_s) for m in moves})
    travel_speeds = sum(1 for role, _ in roles if role == "travel")
    names = {key: speed_name(key[1], key[0], travel_speeds) for key in roles}
    speed_decls = [
        f"CONST speeddata {names[role, v]} := "
        + format_literal(
            make_record("speeddata", v, spec.v_ori_deg_s, SPEED_V_LEAX_MM_S, SPEED_V_REAX_DEG_S)
        )
        + ";"
        for role, v in sorted(roles, key=lambda key: (key[0] == "travel", key[1]))
    ]
    target_decls: list[list[str]] = []  # robtargets per move (circle point, end point)
    point_names: list[list[str]] = []  # per move its point names
    count = 0
    for move in moves:
        points = [] if move.via is None else [move.via]
        decls, names_of_move = [], []
        for target in [*points, move.target]:
            count += 1
            names_of_move.append(f"p{count}")
            decls.append(f"CONST robtarget p{count} := {_robtarget(target)};")
        target_decls.append(decls)
        point_names.append(names_of_move)
    body = _statements(spec, names, point_names, f"{tool_name} \\WObj:={wobj_name};")
    header = [f"! Generated by {GENERATOR_NAME} {GENERATOR_VERSION}"]
    header += [f"! {_comment(line)}".rstrip() for line in spec.header]
    data = [d for d in (tool_decl, wobj_decl) if d] + speed_decls + _trigger_decls(spec)
    prologue = ["ConfL \\Off;", "SingArea \\Wrist;", *_io_prologue(spec)]
    own = len(spec.moves)
    routines: list[tuple[str, list[str], int, int]] = []
    lo = own
    for routine in spec.routines:
        comment = [f"! {_comment(line)}".rstrip() for line in routine.comment]
        routines.append((routine.name, comment, lo, lo + len(routine.moves)))
        lo += len(routine.moves)
    calls = [f"{name};" for name, _, _, _ in routines]
    main_statements = prologue + _flat(body[:own]) + calls
    procs = [("main", main_statements)]
    procs += [(name, comment + _flat(body[a:b])) for name, comment, a, b in routines]
    single = 2 + len(header) + len(data) + sum(map(len, target_decls))
    single += sum(2 + len(statements) for _, statements in procs)
    if single <= spec.max_module_lines:
        text = _module(spec.module_name, header, data + _flat(target_decls), procs)
        return (GeneratedModule(spec.module_name, text),)
    return _split(spec, header, data, prologue, target_decls, body, routines)


def _flat(groups: list[list[str]]) -> list[str]:
    return [s for lines in groups for s in lines]


def _statements(
    spec: ProgramSpec,
    speed_names: dict[tuple[str, float], str],
    point_names: list[list[str]],
    tool_wobj: str,
) -> list[list[str]]:
    """The statements of each move (brush or gun switch, then the move), in program order."""
    moves = spec.all_moves
    starts = set()
    index = len(spec.moves)
    for routine in spec.routines:
        starts.add(index)
        index += len(routine.moves)
    body: list[list[str]] = []
    brush: int | None = None
    gun = False
    for i, move in enumerate(moves):
        points = ", ".join(point_names[i])
        lines: list[str] = []
        instruction = move.instruction
        trigger = None
        if spec.style == "io":
            instruction = IO_INSTRUCTIONS.get(instruction, instruction)
            on = gun if move.brush is None else move.brush != 0
            # After a wait the gun switches at the stop point (a trigger would switch it early).
            waited = i > 0 and moves[i - 1].wait_s > 0
            if on != gun and (spec.trigger is None or waited):
                if i > 0 and moves[i - 1].zone.upper() != "FINE":
                    raise RapidGenerateError(
                        f"move {i + 1}: the gun switches after a fly-by point (style io needs "
                        "a stop point there, or a trigger offset)"
                    )
                lines.append(f"SetDO {spec.gun_signal}, {int(on)};")
            gun = on
            following = moves[i + 1].brush if i + 1 < len(moves) else None
            switches = following is not None and (following != 0) != gun
            if spec.trigger is not None and switches and move.wait_s == 0:
                trigger = TRIGGER_OFF_NAME if gun else TRIGGER_ON_NAME
                if instruction != "MoveL":
                    raise RapidGenerateError(
                        f"move {i + 1}: the gun trigger needs a linear move (MoveL), not "
                        f"{instruction}"
                    )
        else:
            if i in starts:
                brush = None
            if move.brush is not None and move.brush != brush:
                lines.append(f"SetBrush {move.brush};")
                brush = move.brush
        speed = speed_names["paint" if move.paints else "travel", move.speed_mm_s]
        if trigger is not None:
            lines.append(f"TriggL {points}, {speed}, {trigger}, {move.zone}, {tool_wobj}")
        else:
            lines.append(f"{instruction} {points}, {speed}, {move.zone}, {tool_wobj}")
        if move.wait_s > 0:
            lines.append(f"WaitTime {format_num(move.wait_s)};")
        body.append(lines)
    return body


def _trigger_decls(spec: ProgramSpec) -> list[str]:
    if spec.style != "io" or spec.trigger is None:
        return []
    return [f"VAR triggdata {TRIGGER_ON_NAME};", f"VAR triggdata {TRIGGER_OFF_NAME};"]


def _io_prologue(spec: ProgramSpec) -> list[str]:
    if spec.style != "io":
        return []
    lines = [f"SetDO {spec.gun_signal}, 0;"]
    if spec.trigger is not None:
        offset = format_num(spec.trigger.offset)
        time = " \\Time" if spec.trigger.time else ""
        for name, value in ((TRIGGER_ON_NAME, 1), (TRIGGER_OFF_NAME, 0)):
            lines.append(f"TriggIO {name}, {offset}{time} \\DOp:={spec.gun_signal}, {value};")
    return lines


def _split(
    spec: ProgramSpec,
    header: list[str],
    data: list[str],
    prologue: list[str],
    target_decls: list[list[str]],
    body: list[list[str]],
    routines: list[tuple[str, list[str], int, int]],
) -> tuple[GeneratedModule, ...]:
    budget = spec.max_module_lines - (len(header) + 4)
    if budget < 4:
        raise RapidGenerateError(
            f"max_module_lines {spec.max_module_lines} is too small for a part module"
        )
    own = len(spec.moves)
    modules: list[tuple[list[str], list[tuple[str, list[str]]]]] = []  # (targets, procs)
    calls: list[str] = []
    for lo, hi in _chunks(target_decls, body, 0, own, budget, 0):
        proc = f"{spec.module_name}Part{len(modules) + 2}"
        modules.append((_flat(target_decls[lo:hi]), [(proc, _flat(body[lo:hi]))]))
        calls.append(f"{proc};")
    used = budget + 1  # no module open for the routines yet
    for name, comment, a, b in routines:
        for k, (lo, hi) in enumerate(_chunks(target_decls, body, a, b, budget, len(comment))):
            proc = name if k == 0 else f"{name}_{k + 1}"
            statements = (comment if k == 0 else []) + _flat(body[lo:hi])
            decls = _flat(target_decls[lo:hi])
            cost = 2 + len(statements) + len(decls)
            if used + cost > budget + 2:
                modules.append(([], []))
                used = 0
            modules[-1][0].extend(decls)
            modules[-1][1].append((proc, statements))
            used += cost
            calls.append(f"{proc};")
    parts = [
        GeneratedModule(
            f"{spec.module_name}{k}", _module(f"{spec.module_name}{k}", header, targets, procs)
        )
        for k, (targets, procs) in enumerate(modules, start=2)
    ]
    main_text = _module(spec.module_name, header, data, [("main", prologue + calls)])
    main_lines = main_text.count("\n")
    if main_lines > spec.max_module_lines:
        raise RapidGenerateError(
            f"the main module needs {main_lines} lines (> max_module_lines "
            f"{spec.max_module_lines}); raise the limit"
        )
    return (GeneratedModule(spec.module_name, main_text), *parts)


def _chunks(
    target_decls: list[list[str]],
    body: list[list[str]],
    lo: int,
    hi: int,
    budget: int,
    first_extra: int,
) -> list[tuple[int, int]]:
    """Split moves ``lo:hi`` into runs of at most ``budget`` lines (targets + statements each)."""
    chunks: list[tuple[int, int]] = []
    start, used = lo, first_extra
    for i in range(lo, hi):
        cost = len(target_decls[i]) + len(body[i])
        if used + cost > budget and i > start:
            chunks.append((start, i))
            start, used = i, 0
        used += cost
    if hi > start:
        chunks.append((start, hi))
    return chunks


def _module(
    name: str, header: list[str], data: list[str], procs: list[tuple[str, list[str]]]
) -> str:
    lines = [f"MODULE {name}"]
    lines += [INDENT + h for h in header]
    lines += [INDENT + d for d in data]
    for proc, statements in procs:
        lines.append(f"{INDENT}PROC {proc}()")
        lines += [INDENT * 2 + s for s in statements]
        lines.append(f"{INDENT}ENDPROC")
    lines.append("ENDMODULE")
    return "\n".join(lines) + "\n"


def _robtarget(target: Target) -> str:
    return format_literal(
        make_record("robtarget", target.pos_mm, target.quat, target.confdata, UNUSED_AXES)
    )


def _tool(tool: ToolSpec) -> tuple[str, str]:
    tool0 = PREDEFINED_DATA["TOOL0"][1]
    record = make_record(
        "tooldata",
        True,
        (tool.pos_mm, tool.quat),
        (tool.mass_kg, tool.cog_mm, (1, 0, 0, 0), 0, 0, 0),
    )
    if tool.name.upper() == "TOOL0":
        if record.get("tframe") != tool0.get("tframe"):
            raise RapidGenerateError(
                "tool0 is predefined with an identity TCP; name the gun's tool"
            )
        return "tool0", ""
    return tool.name, f"PERS tooldata {tool.name} := {format_literal(record)};"


def _wobj(wobj: WobjSpec) -> tuple[str, str]:
    wobj0 = PREDEFINED_DATA["WOBJ0"][1]
    record = make_record(
        "wobjdata", False, True, "", (wobj.pos_mm, wobj.quat), ((0, 0, 0), (1, 0, 0, 0))
    )
    if wobj.name.upper() == "WOBJ0":
        if record != wobj0:
            raise RapidGenerateError("wobj0 is predefined as the base frame; name the work object")
        return "wobj0", ""
    return wobj.name, f"PERS wobjdata {wobj.name} := {format_literal(record)};"


def _comment(text: str) -> str:
    return " ".join(text.split())


def _validate(spec: ProgramSpec) -> None:
    for what, name in (
        ("module", spec.module_name),
        ("tool", spec.tool.name),
        ("work object", spec.wobj.name),
    ):
        predefined_ok = what != "module" and name.upper() in ("TOOL0", "WOBJ0")
        if not is_identifier(name) or (name.upper() in PREDEFINED_DATA and not predefined_ok):
            raise RapidGenerateError(
                f"{what} name {name!r} is not a valid RAPID identifier (a letter, then "
                "letters, digits or _, at most 32 characters, not reserved or predefined)"
            )
    if len(spec.module_name) > 24:
        raise RapidGenerateError(f"module name {spec.module_name!r}: at most 24 characters")
    _validate_layout(spec)
    moves = spec.all_moves
    if not moves:
        raise RapidGenerateError("the program has no moves")
    if moves[0].instruction in PAINT_INSTRUCTIONS:
        raise RapidGenerateError("the first move must be a MoveJ or MoveL approach (paint off)")
    for i, move in enumerate(moves, start=1):
        where = f"move {i} ({move.instruction})"
        if move.instruction not in MOVE_INSTRUCTIONS:
            raise RapidGenerateError(f"{where}: instruction must be one of {MOVE_INSTRUCTIONS}")
        if not (math.isfinite(move.speed_mm_s) and move.speed_mm_s > 0):
            raise RapidGenerateError(f"{where}: speed {move.speed_mm_s} mm/s must be positive")
        if move.zone.upper() not in _ZONE_NAMES:
            raise RapidGenerateError(f"{where}: zone {move.zone!r} is not predefined zonedata")
        painting = move.instruction in PAINT_INSTRUCTIONS
        if painting and move.brush is None:
            raise RapidGenerateError(f"{where}: a Paint move needs a brush number")
        if not painting and move.brush is not None:
            raise RapidGenerateError(f"{where}: only PaintL/PaintC moves carry a brush")
        if (move.instruction in CIRCULAR_INSTRUCTIONS) != (move.via is not None):
            raise RapidGenerateError(f"{where}: a circle point belongs to MoveC/PaintC only")
        if not (math.isfinite(move.wait_s) and move.wait_s >= 0):
            raise RapidGenerateError(f"{where}: wait {move.wait_s} s must be >= 0")
        if move.wait_s > 0 and move.zone.upper() != "FINE":
            raise RapidGenerateError(
                f"{where}: a wait after a fly-by point (zone {move.zone}) would be a corner "
                "path failure; it needs a stop point (fine)"
            )
        if any(c != int(c) for c in move.target.confdata):
            raise RapidGenerateError(f"{where}: confdata {move.target.confdata} must be integers")


def _validate_layout(spec: ProgramSpec) -> None:
    if spec.style not in STYLES:
        raise RapidGenerateError(f"style {spec.style!r}: expected one of {STYLES}")
    if not is_identifier(spec.gun_signal) or spec.gun_signal.upper() in PREDEFINED_DATA:
        raise RapidGenerateError(f"gun signal {spec.gun_signal!r} is not a valid RAPID identifier")
    if spec.trigger is not None:
        if spec.style != "io":
            raise RapidGenerateError("a trigger offset needs style io (PaintL switches the brush)")
        if not (math.isfinite(spec.trigger.offset) and spec.trigger.offset >= 0):
            raise RapidGenerateError(f"trigger offset {spec.trigger.offset}: must be >= 0")
    taken = {"MAIN", spec.module_name.upper()}
    for routine in spec.routines:
        name = routine.name
        if not is_identifier(name) or name.upper() in PREDEFINED_DATA or name.upper() in taken:
            raise RapidGenerateError(
                f"routine name {name!r}: not a valid RAPID identifier, or used twice"
            )
        taken.add(name.upper())
        if not routine.moves:
            raise RapidGenerateError(f"routine {name} has no moves")
