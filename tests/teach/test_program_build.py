import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rapid
from twin.cli import main
from twin.exceptions import InvalidInputError
from twin.pose import Pose
from twin.robot import confdata, get_variant, inverse_kinematics
from twin.teach import read_recording
from twin.teach.program_build import (
    BuildConfig,
    RobotKinematics,
    UnreachableTargetError,
    _to_base,
    build_program,
    rapid_identifier,
    write_program,
)

GOLDEN = Path(__file__).resolve().parents[1] / "golden" / "rapid"
RECORDINGS = ["flat_panel_continuous", "box_point_to_point"]
BRUSHES = frozenset({0, 1, 2, 3, 4})


@pytest.fixture(scope="module")
def panel():
    return read_recording(GOLDEN / "flat_panel_continuous.csv")


@pytest.fixture(scope="module")
def panel_program(panel):
    return build_program(panel, BuildConfig(), brushes=BRUSHES, source="panel.csv")


@pytest.mark.parametrize("name", RECORDINGS)
def test_golden_programs_line_by_line(tmp_path, capsys, name):
    out = tmp_path / f"{name}.mod"
    assert main(["rapid", "build", str(GOLDEN / f"{name}.csv"), "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["output"] == [str(out)]
    got = out.read_text().splitlines()
    want = (GOLDEN / f"{name}.mod").read_text().splitlines()
    for number, (g, w) in enumerate(zip(got, want, strict=False), start=1):
        assert g == w, f"{name}.mod line {number} differs:\n got: {g}\nwant: {w}"
    assert len(got) == len(want)
    assert main(["rapid", "lint", str(GOLDEN / f"{name}.mod")]) == 0


def test_program_parses_back_to_its_targets(panel, panel_program):
    module = panel_program.modules[0]
    assert rapid.lint_sources([("p.mod", module.text)], panel_program.lint_config) == []
    tree = rapid.parse_module(module.text, "p.mod")
    parsed = [
        rapid.value_from_expr(d.init, "robtarget", (), d.name)
        for d in tree.data
        if d.type_name == "robtarget"
    ]
    in_order = [t for m in panel_program.moves for t in (m.via, m.target) if t is not None]
    arcs = int(np.count_nonzero([m.via is not None for m in panel_program.moves]))
    strokes = len(panel_program.strokes)
    assert len(panel_program.targets) == panel_program.kept.size + 2 * strokes
    assert len(parsed) == len(in_order) == len(panel_program.targets) + arcs
    for value, target in zip(parsed, in_order, strict=True):
        np.testing.assert_allclose(value.get("trans").values, target.pos_mm, rtol=5e-6, atol=5e-4)
        np.testing.assert_allclose(value.get("rot").values, target.quat, atol=5e-6)
        assert value.get("robconf").values == target.confdata
    # kept targets are recording samples (after the 5-sample pre-filter, within the noise)
    kept_pos = np.array([t.pos_mm for t in panel_program.kept_targets])
    assert np.max(np.abs(kept_pos - panel.pos_mm[panel_program.kept])) < 1.5
    # the raster's arcs are its gun-off turns between strokes: travel now, no circle points
    plan = panel_program.plan
    assert np.any(plan.via[~plan.paint] >= 0) and arcs == 0
    assert not np.any(plan.via[plan.paint] >= 0)


def test_confdata_comes_from_an_ik_solution(panel, panel_program):
    variant = get_variant(panel.meta.robot)
    kin = RobotKinematics(variant, _tool(panel))
    for target in panel_program.targets[::9]:
        base_pos, base_quat = _to_base(
            panel.meta.wobj, np.array([target.pos_mm]), np.array([target.quat])
        )
        pose = Pose(tuple(base_pos[0]), tuple(base_quat[0]))
        solutions = inverse_kinematics(pose, variant, kin.tool)
        assert target.confdata in {confdata(s.q_rad, variant) for s in solutions}


def _tool(recording):
    from twin.robot import Tool

    return Tool(recording.meta.tool_name, recording.meta.tool, 5.0)


def test_brush_events_speeds_and_zones(panel, panel_program):
    moves = panel_program.moves
    kept = panel_program.kept
    assert moves[0].instruction == "MoveJ" and moves[-1].brush == 0
    events = np.flatnonzero(np.diff(panel.brush)) + 1
    assert set(events.tolist()) <= set(kept.tolist())
    painted = [m for m in moves if m.brush]
    # one paint level: the 400 mm/s cruise with its ramps absorbed (within the 5 % film error)
    assert {m.speed_mm_s for m in painted} == {400.0}
    assert {m.speed_mm_s for m in moves if not m.brush} == {800.0}
    # per stroke: travel, in to the first point (fine), the painted points, the retract; the
    # golden raster stops at every brush switch (cosine ramps to rest): fine there only
    first = 0
    for stroke in panel_program.strokes:
        routine = moves[first : first + stroke.moves]
        first += stroke.moves
        assert [m.instruction for m in routine[:2]] == [stroke.travel, "MoveL"]
        assert routine[1].zone == "fine" and routine[-2].zone == "fine"
        assert all(m.zone != "fine" for m in routine[2:-2])
        assert {m.brush for m in routine[2:-1]} == {2} and routine[-1].brush == 0
        lo, hi = stroke.samples
        assert panel.brush[lo] == 2 and panel.brush[hi] == 0 and panel.brush[hi - 1] == 2


def test_point_to_point_keeps_every_point_at_its_taught_speed():
    box = read_recording(GOLDEN / "box_point_to_point.csv")
    built = build_program(box, BuildConfig(tol_mm=50, tol_deg=30), brushes=BRUSHES)
    painted = np.flatnonzero(box.brush[:-1] != 0)  # each taught stroke: its two points
    assert built.kept.tolist() == sorted({*painted.tolist(), *(painted + 1).tolist()})
    kept_pos = [t.pos_mm for t in built.kept_targets]
    np.testing.assert_allclose(kept_pos, box.pos_mm[built.kept], atol=5e-3)
    # stroke 2 (440 mm/s) is split 18 mm after its start, where a joint limits the speed
    assert [s.targets for s in built.strokes] == [4, 5, 4, 4]
    assert sum(built.split_points) == 1
    # each stroke's length over the time between its clicks, in levels of 5 mm/s within 5 %
    taught = np.linalg.norm(box.pos_mm[painted + 1] - box.pos_mm[painted], axis=1) / (
        box.t_s[painted + 1] - box.t_s[painted]
    )
    speeds = np.array([stroke.speeds_mm_s for stroke in built.strokes])  # one each
    assert np.all(np.abs(taught / speeds[:, 0] - 1.0) <= 0.05)
    assert speeds[:, 0].tolist() == [270.0, 440.0, 245.0, 205.0]
    fast = build_program(box, BuildConfig(speed_mm_s=450), brushes=BRUSHES)
    assert {m.speed_mm_s for m in fast.moves if m.brush} == {450.0}


def test_long_recording_splits_into_modules(tmp_path, capsys):
    out = tmp_path / "Panel.mod"
    args = ["rapid", "build", str(GOLDEN / "flat_panel_continuous.csv"), "-o", str(out)]
    assert main([*args, "--max-module-lines", "40", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    files = sorted(tmp_path.glob("*.mod"))
    assert len(files) >= 3 and Path(summary["output"][0]) == out
    assert {f.name for f in files} == {Path(p).name for p in summary["output"]}
    assert all(f.read_text().count("\n") <= 40 for f in files)
    assert main(["rapid", "lint", *map(str, files)]) == 0


def _write_csv(tmp_path, text: str) -> Path:
    path = tmp_path / "rec.csv"
    path.write_text(text)
    return path


def _panel_text(edit) -> str:
    lines = (GOLDEN / "flat_panel_continuous.csv").read_text().splitlines()[:400]
    edit(lines)
    return "\n".join(lines) + "\n"


def _set_cell(lines, line_no, column, value):
    cells = lines[line_no - 1].split(",")
    cells[column] = value
    lines[line_no - 1] = ",".join(cells)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda ls: _set_cell(ls, 120, 3, "abc"), "rec.csv:120: non-numeric cell"),
        (lambda ls: _set_cell(ls, 130, 8, "9"), "sample 127 (t = 0.508 s): unknown brush 9"),
        (
            lambda ls: _set_cell(ls, 200, 3, "3000"),
            "sample 197 (t = 0.788 s, pos_mm = (136.6, 70.0, 3000.0) in the work object) is not",
        ),
    ],
)
def test_bad_recordings_exit_2_and_leave_no_file(tmp_path, capsys, edit, message):
    source = _write_csv(tmp_path, _panel_text(edit))
    out = tmp_path / "Paint.mod"
    code = main(
        ["rapid", "build", str(source), "-o", str(out), "--brush-table", str(_table(tmp_path))]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["brushes.toml", "rec.csv"]


def _table(tmp_path) -> Path:
    path = tmp_path / "brushes.toml"
    path.write_text("[brushes.1]\nflow_ml_min = 1\n[brushes.2]\nflow_ml_min = 2\n")
    return path


@dataclass(frozen=True)
class _FailingAt(RobotKinematics):
    """The robot's kinematics with no IK solution from target ``index`` on."""

    index: int = 0

    def ik_path(self, pos_mm, quat, seeds_deg=None):
        q, conf, _ = super().ik_path(pos_mm[: self.index], quat[: self.index], seeds_deg)
        return q, conf, self.index


def test_unreachable_target_names_the_sample(panel, panel_program):
    robot = RobotKinematics(get_variant(panel.meta.robot), _tool(panel))
    first = panel_program.strokes[0].targets
    for index, message in (
        (0, r"the approach point of stroke 1 \(100 mm before sample 50\)"),
        (first - 1, r"the retract point of stroke 1 \(100 mm after sample 800\)"),
        (first + 2, r"sample 1783 \(t = 7\.132 s\)"),  # stroke 2 is one straight move
    ):
        kin = _FailingAt(robot.variant, robot.tool, index=index)
        with pytest.raises(UnreachableTargetError, match=message + " is not reachable"):
            build_program(panel, BuildConfig(), kinematics=kin, brushes=BRUSHES)
    # near the edge of the reach the approach and retract come closer (here: 25 % of 5000 mm)
    far = build_program(panel, BuildConfig(approach_mm=5000), brushes=BRUSHES)
    approach = np.subtract(far.targets[0].pos_mm, far.kept_targets[0].pos_mm)
    assert 1249.0 < np.linalg.norm(approach) < 1251.0
    with pytest.raises(InvalidInputError, match="unknown brush 2"):
        build_program(panel, BuildConfig(), brushes=frozenset({0, 1}))


def test_syntax_error_and_unwritable_output(tmp_path, capsys):
    bad = tmp_path / "Bad.mod"
    bad.write_text("MODULE Bad\n  PROC main()\n    MoveL p1 v100;\n  ENDPROC\nENDMODULE\n")
    assert main(["rapid", "lint", str(bad)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"{bad}:3:14: syntax: expected ',' or ';'")
    assert main(["rapid", "lint", str(GOLDEN / "box_point_to_point.mod"), "--brush-max", "1"]) == 1
    assert "brush-range" in capsys.readouterr().out
    (tmp_path / "blocker").write_text("a file where the output folder would be\n")
    out = tmp_path / "blocker" / "Paint.mod"
    assert main(["rapid", "build", str(GOLDEN / "box_point_to_point.csv"), "-o", str(out)]) == 2
    assert f"--output {out}: cannot create the folder" in capsys.readouterr().err
    assert (tmp_path / "blocker").is_file()


def test_write_program_removes_partial_output(tmp_path, panel_program):
    blocker = tmp_path / "Paint2.mod"
    blocker.mkdir()  # the second module cannot be written
    built = build_program(
        read_recording(GOLDEN / "flat_panel_continuous.csv"),
        BuildConfig(max_module_lines=60),
        brushes=BRUSHES,
    )
    with pytest.raises(OSError):
        write_program(tmp_path / "Paint.mod", built)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Paint2.mod"]


def test_config_and_identifier_checks():
    with pytest.raises(InvalidInputError, match="prefilter"):
        BuildConfig(prefilter="median")
    with pytest.raises(InvalidInputError, match="zone"):
        BuildConfig(zone="z7")
    with pytest.raises(InvalidInputError, match="travel_speed_mm_s"):
        BuildConfig(travel_speed_mm_s=0)
    assert rapid_identifier("paint gun #2", "t") == "paint_gun__2"
    assert rapid_identifier("2nd gun", "t") == "t2nd_gun"
    assert rapid_identifier("tool0", "t") == "ttool0"


def test_lint_json_output(capsys):
    files = [str(GOLDEN / f"{name}.mod") for name in RECORDINGS]
    assert main(["rapid", "lint", *files, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report == {"ok": True, "files": files, "problems": []}
    assert main(["rapid", "lint", files[1], "--brush-max", "1", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert not report["ok"] and {p["rule"] for p in report["problems"]} == {"brush-range"}
    assert all(p["file"] == files[1] and p["line"] > 0 for p in report["problems"])


def test_online_recording_keeps_the_robots_own_branch(panel, panel_program):
    from dataclasses import replace

    from twin.teach import Recording

    n = 300
    variant = get_variant(panel.meta.robot)
    tool = _tool(panel)
    base_pos, base_quat = _to_base(panel.meta.wobj, panel.pos_mm[:1], panel.quat[:1])
    solutions = inverse_kinematics(Pose(tuple(base_pos[0]), tuple(base_quat[0])), variant, tool)
    default_conf = panel_program.kept_targets[0].confdata
    other = next(s for s in solutions if confdata(s.q_rad, variant) != default_conf)
    joints = np.tile(np.rad2deg(other.q_rad), (n, 1))
    online = Recording(
        replace(panel.meta, mode="online_continuous"),
        panel.t_s[:n].copy(),
        panel.pos_mm[:n].copy(),
        panel.quat[:n].copy(),
        panel.brush[:n].copy(),
        joints,
    )
    built = build_program(online, BuildConfig(), brushes=BRUSHES)
    assert built.kept_targets[0].confdata == confdata(other.q_rad, variant) != default_conf


class _JointsAreTcp:
    """A kinematics whose TCP [mm] is its first three joints: MoveJ runs straight."""

    def tcp_mm(self, q_deg):
        return np.asarray(q_deg)[:, :3]


def test_joint_travel_is_safe_checks_the_sampled_joint_interpolation():
    from twin.teach.program_build import joint_travel_is_safe

    plane = ((np.zeros(3), np.array([0.0, 0.0, 1.0])),)  # the part below z = 0
    start = np.array([0.0, 0.0, 100.0, 0.0, 0.0, 0.0])
    level = np.array([300.0, 0.0, 100.0, 0.0, 0.0, 0.0])
    assert joint_travel_is_safe(_JointsAreTcp(), start, level, plane, 50)
    low = np.array([300.0, 0.0, 20.0, 0.0, 0.0, 0.0])  # ends 20 mm above the part
    assert not joint_travel_is_safe(_JointsAreTcp(), start, low, plane, 50)


def test_raster_travel_is_joint_moves_that_stay_off_the_panel(panel, panel_program):
    variant = get_variant(panel.meta.robot)
    kin = RobotKinematics(variant, _tool(panel))
    assert [s.travel for s in panel_program.strokes] == ["MoveJ"] * 5
    # the swept TCP of each MoveJ between strokes stays 50 mm or more in front of the panel
    targets = panel_program.targets
    first = 0
    for stroke in panel_program.strokes[:-1]:
        retract, approach = targets[first + stroke.moves - 1], targets[first + stroke.moves]
        first += stroke.moves
        pos, quat = _to_base(
            panel.meta.wobj,
            np.array([retract.pos_mm, approach.pos_mm]),
            np.array([retract.quat, approach.quat]),
        )
        q, _, failed = kin.ik_path(pos, quat)
        assert failed is None
        tcp = kin.tcp_mm(q[0] + np.linspace(0, 1, 50)[:, None] * (q[1] - q[0]))
        local = panel.meta.wobj.inverse().apply(tcp)
        painted_z = float(np.median(panel.pos_mm[panel.brush == 2, 2]))  # the gun looks down
        assert np.all(local[:, 2] >= painted_z + 49.0)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 3), min_size=2, max_size=40))
def test_stroke_runs_cover_every_spraying_segment_once(brushes):
    from twin.teach.program_build import stroke_runs

    brush = np.array(brushes, dtype=np.int64)
    kept = np.arange(brush.size)
    runs = stroke_runs(brush, kept)
    covered = [j for lo, hi in runs for j in range(lo, hi)]
    assert len(covered) == len(set(covered))  # disjoint
    on = [j for j in range(brush.size - 1) if brush[j] != 0]
    if on:
        assert covered == on  # every segment that sprays, in order, and nothing else
        for lo, hi in runs:
            assert brush[lo] != 0 and (hi == brush.size - 1 or brush[hi] == 0)
    else:
        assert runs == [(0, brush.size - 1)]  # never sprays: one stroke with the gun off


def _arc_stroke(panel):
    """A half circle of radius 250 mm on the panel at 400 mm/s, the gun standing before/after."""
    from twin.teach import Recording

    dt_s, stand = 0.004, 50
    theta = np.linspace(-np.pi / 2, np.pi / 2, round(np.pi * 250 / 400 / dt_s))
    arc = np.column_stack(
        (500 + 250 * np.cos(theta), 350 + 250 * np.sin(theta), np.full(theta.size, 250.0))
    )
    pos = np.vstack((np.repeat(arc[:1], stand, 0), arc, np.repeat(arc[-1:], stand, 0)))
    brush = np.zeros(pos.shape[0], dtype=np.int64)
    brush[stand : stand + theta.size - 1] = 2
    quat = np.tile(panel.quat[0], (pos.shape[0], 1))
    return Recording(panel.meta, np.arange(pos.shape[0]) * dt_s, pos, quat, brush, None)


def test_an_arc_stroke_is_one_paintc_in_its_routine_and_runs(panel):
    from twin.rehearsal.program_check import check_program

    recording = _arc_stroke(panel)
    built = build_program(recording, BuildConfig(), brushes=BRUSHES)
    text = built.modules[0].text
    # approach, in, the arc (circle point p3 declared before its end p4), retract
    assert [m.instruction for m in built.moves] == ["MoveJ", "MoveL", "PaintC", "PaintL"]
    assert "    PaintC p3, p4, vPaint400, fine, paint_gun \\WObj:=wobjPart;\n" in text
    assert [s.targets for s in built.strokes] == [5] and [s.moves for s in built.strokes] == [4]
    assert "! Stroke1: brush 2, 783 mm at 400 mm/s;" in text  # along the arc, not its chord
    via = np.array(built.moves[2].via.pos_mm)
    assert abs(np.linalg.norm(via[:2] - (500.0, 350.0)) - 250.0) < 1.0
    check = check_program(built, recording, "flat_panel")
    assert check.completed and check.corner_path_warnings == 0
    io = build_program(recording, BuildConfig(style="io"), brushes=BRUSHES)
    assert "    MoveC p3, p4, vPaint400, fine, paint_gun \\WObj:=wobjPart;\n" in io.modules[0].text
    # TriggL is linear: with a trigger offset the arc is planned as straight moves
    trig = build_program(recording, BuildConfig(style="io", trigger_offset_mm=10), brushes=BRUSHES)
    assert all(m.via is None for m in trig.moves) and "TriggL" in trig.modules[0].text
