"""Hand-written wire encoder and fast paths: byte-identical to protobuf, same decisions as before.

The references are protobuf itself (``egm_pb2`` messages built field by field, then
``SerializeToString``) and the codec's detailed checks (``_check_feedback``,
``_check_correction``, ``_check_path_correction``, ``_decode_feedback``, ``_decode_command``:
the validation that ran on every message before the fast paths existed). Every outcome is
compared: the value, or the error's type, field and message.
"""

import math
from collections.abc import Callable

import pytest
from egm_strategies import angles, commands, feedbacks, finite, joints6, optional, poses, uint32
from hypothesis import given, settings
from hypothesis import strategies as st

from egm_bridge import (
    DEFAULT_SETTINGS,
    CartesianPose,
    CodecSettings,
    EgmFieldError,
    MciState,
    MessageType,
    RobotFeedback,
    SensorCommand,
    codec,
    decode_robot_feedback,
    decode_sensor_command,
    encode_robot_feedback,
    encode_sensor_command,
)
from egm_bridge.proto import egm_pb2
from egm_bridge.wire_format import read_plain_robot, read_plain_sensor, varint

# ----------------------------------------------------------------------------- references


def _pb_pose(pose: CartesianPose, target: egm_pb2.EgmPose) -> None:
    target.pos.x, target.pos.y, target.pos.z = pose.pos_mm
    o = target.orient
    o.u0, o.u1, o.u2, o.u3 = pose.quat
    if pose.euler_deg is not None:
        target.euler.x, target.euler.y, target.euler.z = pose.euler_deg


def _pb_robot(feedback: RobotFeedback) -> egm_pb2.EgmRobot:
    """The protobuf message of a feedback (the codec's former serialiser, field by field)."""
    msg = egm_pb2.EgmRobot()
    msg.header.seqno = feedback.seqno
    msg.header.tm = feedback.tm_ms
    msg.header.mtype = egm_pb2.EgmHeader.MSGTYPE_DATA
    sec, usec = divmod(feedback.unix_time_us, 1_000_000)
    for part, joints, pose, external in (
        (msg.feedBack, feedback.joints_deg, feedback.pose, feedback.external_joints_deg),
        (
            msg.planned,
            feedback.planned_joints_deg,
            feedback.planned_pose,
            feedback.planned_external_joints_deg,
        ),
    ):
        part.joints.joints.extend(joints)
        _pb_pose(pose, part.cartesian)
        if external:
            part.externalJoints.joints.extend(external)
        part.time.sec = sec
        part.time.usec = usec
    msg.motorState.state = 1 if feedback.motors_on else 2
    msg.mciState.state = int(feedback.mci_state)
    msg.mciConvergenceMet = feedback.convergence_met
    msg.rapidExecState.state = 2 if feedback.rapid_running else 1
    if feedback.measured_force:
        msg.measuredForce.fcActive = True
        msg.measuredForce.force.extend(feedback.measured_force)
    msg.utilizationRate = feedback.utilization_pct
    if feedback.move_index is not None:
        msg.moveIndex = feedback.move_index
    if feedback.rapid_from_robot:
        msg.RAPIDfromRobot.dnum.extend(feedback.rapid_from_robot)
    return msg


def _pb_header(command: SensorCommand, header: egm_pb2.EgmHeader) -> None:
    header.mtype = int(command.mtype)
    if command.seqno is not None:
        header.seqno = command.seqno
    if command.tm_ms is not None:
        header.tm = command.tm_ms


def _pb_sensor(command: SensorCommand) -> egm_pb2.EgmSensor | egm_pb2.EgmSensorPathCorr:
    """The protobuf message of a command (the codec's former serialiser, field by field)."""
    if command.mtype == MessageType.PATH_CORRECTION:
        corr_msg = egm_pb2.EgmSensorPathCorr()
        _pb_header(command, corr_msg.header)
        if command.path_corr_mm is not None:
            pos = corr_msg.pathCorr.pos
            pos.x, pos.y, pos.z = command.path_corr_mm
        if command.path_corr_age_ms is not None:
            corr_msg.pathCorr.age = command.path_corr_age_ms
        return corr_msg
    msg = egm_pb2.EgmSensor()
    _pb_header(command, msg.header)
    planned = msg.planned
    if command.joints_deg is not None:
        planned.joints.joints.extend(command.joints_deg)
    if command.pose is not None:
        _pb_pose(command.pose, planned.cartesian)
    if command.external_joints_deg is not None:
        planned.externalJoints.joints.extend(command.external_joints_deg)
    if command.joint_speed_deg_s is not None:
        msg.speedRef.joints.joints.extend(command.joint_speed_deg_s)
    if command.cartesian_speed is not None:
        msg.speedRef.cartesians.value.extend(command.cartesian_speed)
    if command.external_joint_speed_deg_s is not None:
        msg.speedRef.externalJoints.joints.extend(command.external_joint_speed_deg_s)
    if command.rapid_dnum is not None:
        msg.RAPIDtoRobot.dnum.extend(command.rapid_dnum)
    if command.rapid_digital is not None:
        msg.RAPIDtoRobot.digVal = command.rapid_digital
    return msg


def _outcome(func: Callable[[], object]) -> object:
    """The value ``func`` returns, or what identifies the EgmFieldError it raises."""
    try:
        return func()
    except EgmFieldError as error:
        return (type(error), error.field, str(error))


def _detailed_encode_robot(feedback: RobotFeedback, limits: CodecSettings) -> bytes:
    codec._check_feedback(feedback, limits.quat_norm_tolerance)
    data = _pb_robot(feedback).SerializeToString()
    codec._check_size("datagram", len(data), limits)
    return data


def _detailed_encode_sensor(command: SensorCommand, limits: CodecSettings) -> bytes:
    if command.mtype == MessageType.PATH_CORRECTION:
        codec._check_path_correction(command)
    else:
        codec._check_correction(command, limits.quat_norm_tolerance)
    data = _pb_sensor(command).SerializeToString()
    codec._check_size("datagram", len(data), limits)
    return data


def _detailed_decode_robot(data: bytes, limits: CodecSettings) -> RobotFeedback:
    codec._check_size("datagram", len(data), limits)
    msg = codec._parse(egm_pb2.EgmRobot, data, "EgmRobot")
    return codec._decode_feedback(msg, limits.quat_norm_tolerance)


def _detailed_decode_sensor(data: bytes, limits: CodecSettings) -> SensorCommand:
    codec._check_size("datagram", len(data), limits)
    msg = codec._parse(egm_pb2.EgmSensor, data, "EgmSensor")
    return codec._decode_command(msg, data, limits.quat_norm_tolerance)


def _assert_robot_decoding_as_before(data: bytes, limits: CodecSettings) -> None:
    expected = _outcome(lambda: _detailed_decode_robot(data, limits))
    assert _outcome(lambda: decode_robot_feedback(data, limits)) == expected


def _assert_sensor_decoding_as_before(data: bytes, limits: CodecSettings) -> None:
    expected = _outcome(lambda: _detailed_decode_sensor(data, limits))
    assert _outcome(lambda: decode_sensor_command(data, limits)) == expected


LIMITS = st.sampled_from([DEFAULT_SETTINGS, CodecSettings(1e-3, 300), CodecSettings(1.5, 1024)])

# ----------------------------------------------------------------------------- strategies

quat_poses = st.builds(
    CartesianPose,
    st.tuples(finite, finite, finite),
    st.sampled_from([(1.0, 0.0, 0.0, 0.0), (0.5, 0.5, 0.5, 0.5), (0.0, 0.6, 0.0, -0.8)]),
)
# The usual feedback (what the controller sends every tick): no optional parts.
plain_feedbacks = st.builds(
    RobotFeedback,
    seqno=uint32,
    tm_ms=uint32,
    joints_deg=joints6,
    planned_joints_deg=joints6,
    pose=quat_poses,
    planned_pose=quat_poses,
    unix_time_us=st.integers(min_value=0, max_value=4_000_000_000_000_000),
    motors_on=st.booleans(),
    mci_state=st.sampled_from(MciState),
    rapid_running=st.booleans(),
    convergence_met=st.booleans(),
    utilization_pct=st.floats(min_value=0.0, max_value=100.0),
)
# The usual command: joints and/or a quaternion pose, seqno and tm or not.
plain_commands = st.builds(
    SensorCommand,
    seqno=optional(uint32),
    tm_ms=optional(uint32),
    joints_deg=optional(joints6),
    pose=st.one_of(quat_poses, poses()),
)
# Sequences that may be empty (sent as an empty submessage by the sensor, not at all by the
# controller).
maybe_empty = optional(st.lists(angles, max_size=6).map(tuple))


@st.composite
def corrections_with_empty_parts(draw: st.DrawFn) -> SensorCommand:
    return SensorCommand(
        seqno=draw(optional(uint32)),
        tm_ms=draw(optional(uint32)),
        joints_deg=draw(optional(joints6)),
        pose=draw(poses()),
        external_joints_deg=draw(maybe_empty),
        external_joint_speed_deg_s=draw(maybe_empty),
        rapid_dnum=draw(maybe_empty),
        rapid_digital=draw(optional(st.booleans())),
    )


def _replaced(value: object, draw: st.DrawFn, changes: dict[str, st.SearchStrategy]) -> object:
    """``value`` (a frozen dataclass) with one or two fields replaced by drawn values."""
    fields = {name: getattr(value, name) for name in type(value).__slots__}
    for name in draw(st.lists(st.sampled_from(sorted(changes)), min_size=1, max_size=2)):
        fields[name] = draw(changes[name])
    return type(value)(**fields)


@st.composite
def feedbacks_with_empty_parts(draw: st.DrawFn) -> RobotFeedback:
    changes = {"external_joints_deg": maybe_empty, "measured_force": maybe_empty}
    return _replaced(draw(feedbacks()), draw, {**changes, "rapid_from_robot": maybe_empty})


# Values on either side of every check: counts, ranges, finiteness, quaternion norm.
edgy_floats = st.one_of(
    angles, st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -0.0])
)
edgy_uint = st.sampled_from([-1, 0, 2**32 - 1, 2**32])


@st.composite
def edgy_values(draw: st.DrawFn, count: int, resize: bool = True) -> tuple[float, ...]:
    """``count`` values (sometimes one more or one less), one of them perhaps edgy."""
    size = draw(st.sampled_from([count, count, count, count - 1, count + 1])) if resize else count
    values = [float(v) for v in draw(st.lists(angles, min_size=size, max_size=size))]
    if values and draw(st.booleans()):
        values[draw(st.integers(0, len(values) - 1))] = draw(edgy_floats)
    return tuple(values)


@st.composite
def edgy_quats(draw: st.DrawFn, resize: bool = True) -> tuple[float, ...]:
    """A quaternion of norm 1, just inside or just outside the tolerance, or zero."""
    scale = draw(st.sampled_from([1.0, 1.0 + 9e-5, 1.0 - 9e-5, 1.0 + 2e-4, 1.0 - 2e-4, 0.0]))
    quat = [0.5 * scale] * 4
    if draw(st.booleans()):
        quat[draw(st.integers(0, 3))] = draw(edgy_floats)
    size = draw(st.sampled_from([4, 4, 4, 3, 5])) if resize else 4
    return tuple([*quat, 0.0][:size])


@st.composite
def edgy_poses(draw: st.DrawFn, resize: bool = True) -> CartesianPose:
    kind = draw(st.sampled_from(["none", "none", "none", "valid", "edgy"]))
    euler = {"none": None, "valid": (10.0, 20.0, 30.0)}.get(kind)
    if kind == "edgy":
        euler = draw(edgy_values(3, resize))
    return CartesianPose(draw(edgy_values(3, resize)), draw(edgy_quats(resize)), euler)


def _edgy_lists(max_size: int) -> st.SearchStrategy:
    return optional(st.lists(edgy_floats, max_size=max_size).map(tuple))


# What a sender could put in a message (any count, NaN, any quaternion) ...
_WIRE_FEEDBACK_CHANGES = {
    "joints_deg": edgy_values(6),
    "planned_joints_deg": edgy_values(6),
    "pose": edgy_poses(resize=False),
    "planned_pose": edgy_poses(resize=False),
    "utilization_pct": edgy_floats,
    "move_index": optional(uint32),
    "external_joints_deg": _edgy_lists(7),
    "planned_external_joints_deg": _edgy_lists(7),
    "measured_force": _edgy_lists(7),
    "rapid_from_robot": _edgy_lists(41),
}
# ... and what only a caller could (integers out of range, poses of other sizes).
_FEEDBACK_CHANGES = {
    **_WIRE_FEEDBACK_CHANGES,
    "seqno": edgy_uint,
    "tm_ms": edgy_uint,
    "unix_time_us": st.sampled_from([-1, 0]),
    "pose": edgy_poses(),
    "planned_pose": edgy_poses(),
    "mci_state": st.sampled_from([*MciState, 7, 3.0]),
    "move_index": optional(edgy_uint),
}
_WIRE_COMMAND_CHANGES = {
    "mtype": st.sampled_from(MessageType),
    "seqno": optional(uint32),
    "tm_ms": optional(uint32),
    "joints_deg": optional(edgy_values(6)),
    "pose": optional(edgy_poses(resize=False)),
    "joint_speed_deg_s": optional(edgy_values(6)),
    "cartesian_speed": optional(edgy_values(6)),
    "external_joints_deg": _edgy_lists(7),
    "external_joint_speed_deg_s": _edgy_lists(7),
    "rapid_dnum": _edgy_lists(41),
    "path_corr_mm": optional(edgy_values(3, resize=False)),
    "path_corr_age_ms": optional(uint32),
}
_COMMAND_CHANGES = {
    **_WIRE_COMMAND_CHANGES,
    "seqno": optional(edgy_uint),
    "tm_ms": optional(edgy_uint),
    "pose": optional(edgy_poses()),
    "path_corr_mm": optional(edgy_values(3)),
    "path_corr_age_ms": optional(edgy_uint),
}
# Parts a sender could leave out (protobuf then reads defaults).
_ROBOT_PARTS = [
    "header",
    "header.seqno",
    "header.tm",
    "feedBack.joints",
    "feedBack.cartesian.pos",
    "feedBack.cartesian.orient",
    "feedBack.time",
    "feedBack.time.usec",
    "planned",
    "planned.cartesian.orient.u2",
    "planned.time",
    "motorState",
    "mciState",
    "mciConvergenceMet",
    "rapidExecState",
    "utilizationRate",
]
_SENSOR_PARTS = [
    "header",
    "header.mtype",
    "header.seqno",
    "planned",
    "planned.joints",
    "planned.cartesian.pos",
    "planned.cartesian.orient",
    "planned.cartesian.pos.z",
]


def _clear(msg: object, path: str) -> None:
    *parents, leaf = path.split(".")
    for name in parents:
        msg = getattr(msg, name)
    msg.ClearField(leaf)


@st.composite
def robot_datagrams(draw: st.DrawFn) -> bytes:
    """Sent feedback: the usual, with odd values, with a part missing, or with bytes broken."""
    feedback = draw(st.one_of(plain_feedbacks, feedbacks()))
    if draw(st.booleans()):
        feedback = _replaced(feedback, draw, _WIRE_FEEDBACK_CHANGES)
    msg = _pb_robot(feedback)
    for path in draw(st.lists(st.sampled_from(_ROBOT_PARTS), max_size=1)):
        _clear(msg, path)
    data = msg.SerializePartialToString()
    return _mutated(data, draw) if draw(st.integers(0, 3)) == 0 else data


@st.composite
def sensor_datagrams(draw: st.DrawFn) -> bytes:
    """Sent commands: the usual, with odd values, with a part missing, or with bytes broken."""
    command = draw(commands())
    if draw(st.booleans()):
        command = _replaced(command, draw, _WIRE_COMMAND_CHANGES)
    msg = _pb_sensor(command)
    if isinstance(msg, egm_pb2.EgmSensor):
        for path in draw(st.lists(st.sampled_from(_SENSOR_PARTS), max_size=1)):
            _clear(msg, path)
    data = msg.SerializePartialToString()
    return _mutated(data, draw) if draw(st.integers(0, 3)) == 0 else data


def _mutated(data: bytes, draw: st.DrawFn) -> bytes:
    """``data`` with a few bytes changed, inserted or removed."""
    out = bytearray(data)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["set", "insert", "delete", "truncate"]))
        at = draw(st.integers(0, max(0, len(out) - 1)))
        if kind == "set" and out:
            out[at] = draw(st.integers(0, 255))
        elif kind == "insert":
            out.insert(at, draw(st.integers(0, 255)))
        elif kind == "delete" and out:
            del out[at]
        else:
            del out[at:]
    return bytes(out)


# ----------------------------------------------------------------------------- encoder bytes


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.one_of(feedbacks(), plain_feedbacks, feedbacks_with_empty_parts()))
def test_robot_bytes_equal_protobuf(feedback: RobotFeedback) -> None:
    assert encode_robot_feedback(feedback) == _pb_robot(feedback).SerializeToString()


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.one_of(commands(), corrections_with_empty_parts()))
def test_sensor_bytes_equal_protobuf(command: SensorCommand) -> None:
    assert encode_sensor_command(command) == _pb_sensor(command).SerializeToString()


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.integers(min_value=0, max_value=2**64 - 1))
def test_varint_equals_protobuf(value: int) -> None:
    clock = egm_pb2.EgmClock(sec=value, usec=0).SerializeToString()
    assert b"\x08" + varint(value) + b"\x10\x00" == clock


# ----------------------------------------------------------------------------- same decisions


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.data(), LIMITS)
def test_robot_encoding_decides_as_the_detailed_checks(
    data: st.DataObject, limits: CodecSettings
) -> None:
    feedback = _replaced(data.draw(plain_feedbacks), data.draw, _FEEDBACK_CHANGES)
    expected = _outcome(lambda: _detailed_encode_robot(feedback, limits))
    assert _outcome(lambda: encode_robot_feedback(feedback, limits)) == expected


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.data(), LIMITS)
def test_sensor_encoding_decides_as_the_detailed_checks(
    data: st.DataObject, limits: CodecSettings
) -> None:
    command = _replaced(
        data.draw(st.one_of(commands(), plain_commands)), data.draw, _COMMAND_CHANGES
    )
    expected = _outcome(lambda: _detailed_encode_sensor(command, limits))
    assert _outcome(lambda: encode_sensor_command(command, limits)) == expected


@settings(max_examples=400, deadline=None, derandomize=True)
@given(robot_datagrams(), LIMITS)
def test_robot_decoding_decides_as_the_detailed_checks(data: bytes, limits: CodecSettings) -> None:
    _assert_robot_decoding_as_before(data, limits)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(sensor_datagrams(), LIMITS)
def test_sensor_decoding_decides_as_the_detailed_checks(data: bytes, limits: CodecSettings) -> None:
    _assert_sensor_decoding_as_before(data, limits)


_BYTE_EDITS = (0x00, 0x01, 0x02, 0x03, 0x7F, 0x80, 0xFF)


def test_every_single_byte_change_of_a_feedback_decides_as_before(make_feedback) -> None:
    data = encode_robot_feedback(make_feedback(seqno=300, tm_ms=70_000))
    assert read_plain_robot(data) is not None
    for at in range(len(data)):
        for value in {*_BYTE_EDITS, data[at] ^ 0x01, data[at] ^ 0x80}:
            _assert_robot_decoding_as_before(
                data[:at] + bytes((value,)) + data[at + 1 :], DEFAULT_SETTINGS
            )


@pytest.mark.parametrize("kind", ["joints", "pose", "both"])
def test_every_single_byte_change_of_a_command_decides_as_before(kind: str) -> None:
    pose = CartesianPose((1.0, 2.0, 3.0), (0.5, 0.5, 0.5, 0.5))
    command = SensorCommand(
        seqno=200,
        tm_ms=5,
        joints_deg=(1.0, 2.0, 3.0, 4.0, 5.0, 6.0) if kind != "pose" else None,
        pose=pose if kind != "joints" else None,
    )
    data = encode_sensor_command(command)
    assert read_plain_sensor(data) is not None
    for at in range(len(data)):
        for value in {*_BYTE_EDITS, data[at] ^ 0x01, data[at] ^ 0x80}:
            _assert_sensor_decoding_as_before(
                data[:at] + bytes((value,)) + data[at + 1 :], DEFAULT_SETTINGS
            )


# ----------------------------------------------------------------------------- fast paths used


@settings(max_examples=100, deadline=None, derandomize=True)
@given(plain_feedbacks)
def test_usual_feedback_takes_the_byte_reader(feedback: RobotFeedback) -> None:
    data = encode_robot_feedback(feedback)
    assert read_plain_robot(data) is not None
    assert decode_robot_feedback(data) == feedback


@settings(max_examples=100, deadline=None, derandomize=True)
@given(optional(joints6), optional(quat_poses), optional(uint32), optional(uint32))
def test_usual_correction_takes_the_byte_reader(
    joints: tuple[float, ...] | None,
    pose: CartesianPose | None,
    seqno: int | None,
    tm_ms: int | None,
) -> None:
    if joints is None and pose is None:
        return
    command = SensorCommand(seqno=seqno, tm_ms=tm_ms, joints_deg=joints, pose=pose)
    data = _pb_sensor(command).SerializeToString()
    assert read_plain_sensor(data) is not None
    assert decode_sensor_command(data) == command


@pytest.mark.parametrize(
    "edit",
    [
        lambda m: m.planned.time.ClearField("usec"),
        lambda m: m.feedBack.time.ClearField("sec"),
        lambda m: setattr(m.planned.time, "sec", m.planned.time.sec + 1),
        lambda m: [part.time.ClearField("usec") for part in (m.feedBack, m.planned)],
        lambda m: [part.time.ClearField("sec") for part in (m.feedBack, m.planned)],
    ],
)
def test_clock_of_both_parts_is_checked(make_feedback, edit) -> None:
    msg = egm_pb2.EgmRobot.FromString(encode_robot_feedback(make_feedback()))
    edit(msg)
    data = msg.SerializePartialToString()
    _assert_robot_decoding_as_before(data, DEFAULT_SETTINGS)
    if msg.IsInitialized():
        assert read_plain_robot(data) is None
    else:
        with pytest.raises(EgmFieldError):
            decode_robot_feedback(data)


def test_bytes_that_only_look_laid_out_are_read_as_protobuf_reads_them() -> None:
    # A header of 135 bytes (2-byte length 0x87 0x01: an unknown field fills it) whose last
    # byte, with the 70 bytes after it, looks like ``planned`` with a pose to a reader that took
    # the length to be one byte. Protobuf reads those 70 bytes as unknown fields and a
    # ``planned`` without joints or pose: the datagram must be refused as before.
    pose = encode_sensor_command(SensorCommand.for_pose(CartesianPose((1, 2, 3), (1, 0, 0, 0))))
    planned = pose[pose.index(b"\x12\x45") :]
    payload = bytes(129) + planned[:1]
    header = b"\x18\x03\x7a" + varint(len(payload)) + payload
    data = b"\x0a" + varint(len(header)) + header + planned[1:]
    assert varint(len(header)) == b"\x87\x01"
    msg = egm_pb2.EgmSensor.FromString(data)
    assert msg.header.mtype == 3
    assert not msg.planned.HasField("joints") and not msg.planned.HasField("cartesian")
    _assert_sensor_decoding_as_before(data, DEFAULT_SETTINGS)
    with pytest.raises(EgmFieldError, match="planned"):
        decode_sensor_command(data)
