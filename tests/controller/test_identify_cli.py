"""``twin controller identify`` and ``--profile``; ``twin teach online --egm-log``; ``twin egm
listen --log``: the commands, each end to end."""

import json
import math
import subprocess
import threading

import numpy as np
import pytest

from egm_bridge import SensorCommand, SensorEndpoint
from tests.commands.twin_process import PROCESS_TIMEOUT_S, interrupt, running_twin, twin_command
from tests.teach.conftest import script_text
from twin.cli import main
from twin.controller.config import MeasuredResponse
from twin.controller.identification import identify
from twin.controller.profile_file import MotionProfile, read_profile, write_profile
from twin.controller.synthetic_log import excitation_deg, first_order_log
from twin.teach import EgmLogger, read_egm_log, write_egm_log

TICK = 0.004
HOME_DEG = np.array((0.0, 0.0, 0.0, 0.0, 30.0, 0.0))
# Online teaching moves for the identification: wait for the program's TRAPs, take control,
# start recording, four strokes at four speeds, stop.
MOVES = """
[[segment]]
kind = "dwell"
duration_s = 1.0
[[segment]]
kind = "dwell"
duration_s = 0.3
press = ["grip"]
[[segment]]
kind = "dwell"
duration_s = 0.2
press = ["menu"]
[[segment]]
kind = "line"
to_mm = [150, 0, -80]
speed_mm_s = 250
[[segment]]
kind = "line"
to_mm = [150, 150, -80]
speed_mm_s = 350
[[segment]]
kind = "line"
to_mm = [0, 150, 0]
speed_mm_s = 200
[[segment]]
kind = "line"
to_mm = [0, 0, 0]
speed_mm_s = 400
[[segment]]
kind = "dwell"
duration_s = 0.3
press = ["menu"]
"""


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _synthetic_log(tmp_path, name="log.csv"):
    rng = np.random.default_rng(11)
    log = first_order_log(excitation_deg(rng, 5000, TICK), TICK, 0.032, 2.5, 0.01, rng)
    return write_egm_log(tmp_path / name, log)


def test_identify_prints_the_figures_and_writes_the_profile(tmp_path, capsys):
    log = _synthetic_log(tmp_path)
    out_path = tmp_path / "new" / "profile.toml"
    code, out, _ = _run(capsys, "controller", "identify", str(log), "-o", str(out_path), "--json")
    assert code == 0
    summary = json.loads(out)
    assert summary["model"] == "first_order" and summary["output"] == str(out_path)
    assert summary["dead_time_ms"] == pytest.approx(32.0, rel=0.10)
    assert summary["lp_filter_hz"] == pytest.approx(2.5, rel=0.10)
    assert summary["rms_residual_deg"] == pytest.approx(0.01, rel=0.1)
    assert [g["name"] for g in summary["groups"]] == ["arm", "wrist"]
    profile = read_profile(out_path)
    arm = profile.egm["arm_response"]
    assert isinstance(arm, MeasuredResponse) and arm.lp_filter_hz == math.inf
    assert arm.dead_time_s == pytest.approx(0.032, rel=0.10)
    assert profile.fit["log"] == "log.csv"
    code, out, _ = _run(capsys, "controller", "identify", str(log))
    assert code == 0 and out.splitlines()[0].split()[:4] == [
        "group",
        "model",
        "dead_time_ms",
        "lp_filter_hz",
    ]
    assert "first_order" in out.splitlines()[2]


@pytest.mark.parametrize(
    ("line_no", "row", "message"),
    [
        (2, "t_s,j1,j2", "header"),
        (4, "0.004," + ",".join(["nan"] * 12), "not finite"),
        (6, "0.001," + ",".join(["0"] * 12), "time must increase"),
    ],
)
def test_identify_bad_logs_exit_2_with_the_line(tmp_path, capsys, line_no, row, message):
    lines = _synthetic_log(tmp_path).read_text().splitlines()
    lines[line_no - 1] = row
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    code, _, err = _run(capsys, "controller", "identify", str(bad))
    assert code == 2
    assert f"bad.csv:{line_no}: " in err and message in err


def test_the_controller_still_needs_a_program(tmp_path, capsys):
    # (tests/controller/test_controller_cli.py runs ``twin controller --program ...`` as before)
    with pytest.raises(SystemExit) as info:
        main(["controller", "--out-dir", str(tmp_path)])
    assert info.value.code == 2
    assert "the following arguments are required: --program" in capsys.readouterr().err


def test_teach_online_egm_log_identifies_the_twins_own_motion_law(tmp_path, capsys):
    script = tmp_path / "moves.toml"
    script.write_text(script_text(MOVES, start="[0, 0, 0]"))
    log = tmp_path / "egm.csv"
    code, out, _ = _run(
        capsys,
        "teach",
        "online",
        "--controller",
        "twin://",
        "--tracker",
        f"sim:{script}",
        "--egm-log",
        str(log),
        "-o",
        str(tmp_path / "rec.csv"),
        "--json",
    )
    assert code == 0
    summary = json.loads(out)
    assert summary["egm_log"] == str(log) and summary["egm_log_rows"] > 800
    assert read_egm_log(log).meta.commands == "pose"
    code, out, _ = _run(capsys, "controller", "identify", str(log), "--json")
    assert code == 0
    fit = json.loads(out)
    # The twin's law: 20 ms, 6 Hz, Kp 20 (the thesis profile). The log's feedback is the
    # measured joints, which follow the planned ones through MuJoCo's position servo with a
    # little lag of its own; with the planned joints the fit gives the law's values to 0.1 %
    # (tests/controller/test_profile_file.py). Within 15 %, every group:
    for group in fit["groups"]:
        assert group["model"] == "egm_law"
        assert group["dead_time_ms"] == pytest.approx(20.0, rel=0.15)
        assert group["lp_filter_hz"] == pytest.approx(6.0, rel=0.15)
        assert group["kp"] == pytest.approx(20.0, rel=0.15)
        assert group["rms_residual_deg"] < 0.02


def _serve_sensor(sensor: SensorEndpoint, cmd: np.ndarray, logger: EgmLogger) -> None:
    """Answer every feedback with ``cmd`` at its controller time until the controller stops."""
    while (feedback := sensor.receive(timeout_s=5.0)) is not None:
        command = SensorCommand.for_joints(cmd[min(round(feedback.tm_ms / 4), len(cmd) - 1)])
        logger.feedback(feedback)
        logger.command(command)
        sensor.send(command)


def test_the_controller_runs_with_the_profile(tmp_path):
    arm = MeasuredResponse(dead_time_s=0.060, lp_filter_hz=4.0, kp=10.0)
    profile = write_profile(
        tmp_path / "p.toml", MotionProfile({"arm_response": arm, "wrist_response": arm})
    )
    cmd = HOME_DEG + excitation_deg(np.random.default_rng(3), 1500, TICK, amplitude_deg=3.0)
    logger = EgmLogger()
    with SensorEndpoint("127.0.0.1", 0) as sensor:
        host, port = sensor.address
        server = threading.Thread(target=_serve_sensor, args=(sensor, cmd, logger))
        server.start()
        argv = ["controller", "--program", "egm-joint", "--sensor", f"{host}:{port}"]
        argv += ["--profile", str(profile), "--duration-s", "6", "--out-dir", str(tmp_path)]
        done = subprocess.run(
            twin_command(*argv, "--json"),
            capture_output=True,
            text=True,
            timeout=PROCESS_TIMEOUT_S,
            check=False,
        )
        server.join()
    assert done.returncode == 0, done.stderr
    result = identify(logger.log("test"))
    # the profile's response, through MuJoCo's servo (see the test above): within 15 %
    for group in result.groups:
        assert group.dead_time_s == pytest.approx(arm.dead_time_s, rel=0.15)
        assert group.lp_filter_hz == pytest.approx(arm.lp_filter_hz, rel=0.15)
        assert group.kp == pytest.approx(arm.kp, rel=0.15)


def test_egm_listen_logs_the_stream_it_answers(tmp_path):
    log = tmp_path / "listen.csv"
    # The listener runs until Ctrl-C, so a slow start of the streamer cannot end it early.
    with running_twin(
        "egm", "listen", "--port", "0", "--reply-hold", "--log", str(log), cwd=tmp_path
    ) as listen:
        assert listen.stdout is not None
        first = listen.stdout.readline()  # "listening on HOST:PORT"
        address = first.split()[-1]
        stream = subprocess.run(
            twin_command("egm", "stream", "--sensor", address, "--duration-s", "1", "--json"),
            capture_output=True,
            text=True,
            timeout=PROCESS_TIMEOUT_S,
            check=False,
        )
        interrupt(listen)
    assert stream.returncode == 0 and listen.returncode == 0
    streamed = json.loads(stream.stdout)
    rows = read_egm_log(log)
    # one row per feedback with a command before it; the listener answers the newest feedback
    # of each drain, so a few feedbacks share a command (as in test_stream_to_listen_with_replies)
    assert rows.meta.commands == "joint"
    assert streamed["sent"] // 2 <= len(rows) <= streamed["sent"]
    # the hold command is the joints of an earlier feedback: the newest of its drain, so under
    # load (several feedbacks per drain) one some rows back; two feedbacks can share a
    # millisecond of ``tm`` and the logger keeps the first, so a few commands hold a feedback
    # that is not in the log. The feedbacks the commands hold never go back in time.
    same = np.all(np.abs(rows.cmd_deg[:, None, :] - rows.fb_deg[None, :, :]) < 1e-4, axis=2)
    earlier = np.tril(same, k=-1)[1:]
    held = earlier.any(axis=1)
    assert held.mean() >= 0.9
    held_row = np.where(earlier, np.arange(len(rows)), -1).max(axis=1)[held]
    assert np.all(np.diff(held_row) >= 0)
