"""A hand-written protobuf wire encoder of the EGM messages, and a reader of their usual layout.

Produces exactly the bytes ``egm_pb2.<Message>(...).SerializeToString()`` gives for the same
content, at a fraction of the cost: the schema is proto2 (``egm.proto``), so every set field is
written, fields come in field-number order, and repeated doubles are NOT packed (each value is
its own ``tag, 8-byte little-endian double`` pair). Tags and fixed blocks are precomputed
``struct`` layouts; varints (``seqno``, ``tm``, clock, lengths) are built per message.

The encoders take values the codec has already validated (counts, ranges, finiteness); they do
no checking of their own. The readers (``read_plain_*``, at the end) only ever see datagrams
protobuf has already parsed. Wire tags used below are ``(field_number << 3) | wire_type`` with wire
type 0 = varint, 1 = 64-bit, 2 = length-delimited.
"""

import functools
import struct
from collections.abc import Sequence

from egm_bridge.messages import CartesianPose, RobotFeedback, SensorCommand

_BYTE = tuple(bytes((value,)) for value in range(0x80))
# One unpacked repeated-double element, or a single double field: tag byte, double.
_TAG_DOUBLE = struct.Struct("<Bd")

# EgmJoints as field 1 of its parent (tag 0x0A, 54 bytes): six ``0x09 <double>`` pairs.
_JOINTS6 = struct.Struct("<2B" + "Bd" * 6)
# EgmPose as field 2 of its parent (tag 0x12): pos (field 1, 27 bytes), orient (field 2,
# 36 bytes) and optionally euler (field 3, 27 bytes).
_POSE_QUAT = struct.Struct("<2B" + "2B" + "Bd" * 3 + "2B" + "Bd" * 4)
_POSE_QUAT_EULER = struct.Struct("<2B" + "2B" + "Bd" * 3 + "2B" + "Bd" * 4 + "2B" + "Bd" * 3)
_POSE_QUAT_BYTES = 2 + 27 + 2 + 36
_POSE_QUAT_EULER_BYTES = _POSE_QUAT_BYTES + 2 + 27
# EgmRobot fields 4 motorState, 5 mciState, 6 mciConvergenceMet, 8 rapidExecState.
_ROBOT_STATES = struct.Struct("<3BB3BBBB3BB")
# EgmCartesian as field 1 of EgmPathCorr (tag 0x0A, 27 bytes).
_CARTESIAN = struct.Struct("<2B" + "Bd" * 3)

_MTYPE_DATA = 2
_MOTORS_ON, _MOTORS_OFF = 1, 2
_RAPID_STOPPED, _RAPID_RUNNING = 1, 2


def varint(value: int) -> bytes:
    """Encode a non-negative integer as a protobuf base-128 varint (low 7-bit groups first)."""
    if value < 0x80:
        return _BYTE[value]
    b0 = (value & 0x7F) | 0x80
    if value < 0x4000:
        return bytes((b0, value >> 7))
    b1 = ((value >> 7) & 0x7F) | 0x80
    if value < 0x200000:
        return bytes((b0, b1, value >> 14))
    b2 = ((value >> 14) & 0x7F) | 0x80
    if value < 0x10000000:
        return bytes((b0, b1, b2, value >> 21))
    b3 = ((value >> 21) & 0x7F) | 0x80
    if value < 0x800000000:  # 5 bytes: the rest of uint32, Unix seconds until the year 3058
        return bytes((b0, b1, b2, b3, value >> 28))
    out = bytearray((b0, b1, b2, b3))
    value >>= 28
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


_LENGTHS = tuple(varint(length) for length in range(2048))


def _length(length: int) -> bytes:
    """``varint(length)`` of a submessage length (looked up: EGM datagrams are short)."""
    return _LENGTHS[length] if length < 2048 else varint(length)


def _field(tag: bytes, body: bytes) -> bytes:
    """A length-delimited field: tag, varint length, body."""
    return tag + _length(len(body)) + body


def _repeated_doubles(tag: int, values: Sequence[float]) -> bytes:
    """Unpacked repeated doubles: one ``tag, double`` pair per value."""
    pack = _TAG_DOUBLE.pack
    return b"".join([pack(tag, value) for value in values])


def _joints6(values: Sequence[float]) -> bytes:
    """An EgmJoints of 6 values as field 1 of its parent."""
    j1, j2, j3, j4, j5, j6 = values
    return _JOINTS6.pack(0x0A, 54, 9, j1, 9, j2, 9, j3, 9, j4, 9, j5, 9, j6)


def _pose(pose: CartesianPose) -> bytes:
    """An EgmPose (pos, orient and, when set, euler) as field 2 of its parent."""
    x, y, z = pose.pos_mm
    u0, u1, u2, u3 = pose.quat
    euler = pose.euler_deg
    if euler is None:
        return _POSE_QUAT.pack(
            0x12, _POSE_QUAT_BYTES,
            0x0A, 27, 0x09, x, 0x11, y, 0x19, z,
            0x12, 36, 0x09, u0, 0x11, u1, 0x19, u2, 0x21, u3,
        )  # fmt: skip
    ex, ey, ez = euler
    return _POSE_QUAT_EULER.pack(
        0x12, _POSE_QUAT_EULER_BYTES,
        0x0A, 27, 0x09, x, 0x11, y, 0x19, z,
        0x12, 36, 0x09, u0, 0x11, u1, 0x19, u2, 0x21, u3,
        0x1A, 27, 0x09, ex, 0x11, ey, 0x19, ez,
    )  # fmt: skip


@functools.lru_cache(maxsize=4)
def _seconds_varint(sec: int) -> bytes:
    """``varint(sec)`` of ``EgmClock.sec``, memoised: it changes once every 250 messages."""
    return varint(sec)


def _header(mtype: int, seqno: int | None, tm_ms: int | None) -> bytes:
    """An EgmHeader as field 1 of its parent (seqno and tm only when set)."""
    seq = b"" if seqno is None else b"\x08" + varint(seqno)
    tm = b"" if tm_ms is None else b"\x10" + varint(tm_ms)
    return b"".join((b"\x0a", _BYTE[len(seq) + len(tm) + 2], seq, tm, b"\x18", _BYTE[mtype]))


def robot_bytes(feedback: RobotFeedback) -> bytes:
    """Serialise a validated ``RobotFeedback`` as an ``EgmRobot`` (``mtype = MSGTYPE_DATA``).

    Empty optional sequences are not sent, like None (``feedBack.externalJoints``,
    ``planned.externalJoints``, ``measuredForce``, ``RAPIDfromRobot``).
    """
    sec, usec = divmod(feedback.unix_time_us, 1_000_000)
    sec_bytes = _seconds_varint(sec)
    usec_bytes = varint(usec)
    clock = (b"\x22", _BYTE[len(sec_bytes) + len(usec_bytes) + 2], b"\x08", sec_bytes, b"\x10")
    time_field = b"".join((*clock, usec_bytes))
    measured = _joints6(feedback.joints_deg) + _pose(feedback.pose)
    if feedback.external_joints_deg:
        measured += _field(b"\x1a", _repeated_doubles(0x09, feedback.external_joints_deg))
    planned = _joints6(feedback.planned_joints_deg) + _pose(feedback.planned_pose)
    if feedback.planned_external_joints_deg:
        planned += _field(b"\x1a", _repeated_doubles(0x09, feedback.planned_external_joints_deg))
    states = _ROBOT_STATES.pack(
        0x22, 2, 0x08, _MOTORS_ON if feedback.motors_on else _MOTORS_OFF,
        0x2A, 2, 0x08, int(feedback.mci_state),
        0x30, 1 if feedback.convergence_met else 0,
        0x42, 2, 0x08, _RAPID_RUNNING if feedback.rapid_running else _RAPID_STOPPED,
    )  # fmt: skip
    parts = [
        _header(_MTYPE_DATA, feedback.seqno, feedback.tm_ms),
        b"\x12",
        _length(len(measured) + len(time_field)),
        measured,
        time_field,
        b"\x1a",
        _length(len(planned) + len(time_field)),
        planned,
        time_field,
        states,
    ]
    if feedback.measured_force:
        parts.append(
            _field(b"\x4a", b"\x08\x01" + _repeated_doubles(0x11, feedback.measured_force))
        )
    parts.append(_TAG_DOUBLE.pack(0x51, feedback.utilization_pct))
    if feedback.move_index is not None:
        parts.append(b"\x58" + varint(feedback.move_index))
    if feedback.rapid_from_robot:
        parts.append(_field(b"\x6a", _repeated_doubles(0x11, feedback.rapid_from_robot)))
    return b"".join(parts)


def sensor_bytes(command: SensorCommand) -> bytes:
    """Serialise a validated ``MSGTYPE_CORRECTION`` command as an ``EgmSensor``.

    Optional sequences are sent whenever they are not None, even when empty (an empty
    submessage, as protobuf writes a touched one).
    """
    joints = command.joints_deg
    pose = command.pose
    if joints is None:
        planned = _pose(pose)
    elif pose is None:
        planned = _joints6(joints)
    else:
        planned = _joints6(joints) + _pose(pose)
    if command.external_joints_deg is not None:
        planned += _field(b"\x1a", _repeated_doubles(0x09, command.external_joints_deg))
    parts = [
        _header(int(command.mtype), command.seqno, command.tm_ms),
        b"\x12",
        _length(len(planned)),
        planned,
    ]
    speed = b""
    if command.joint_speed_deg_s is not None:
        speed = _joints6(command.joint_speed_deg_s)
    if command.cartesian_speed is not None:
        speed += _field(b"\x12", _repeated_doubles(0x09, command.cartesian_speed))
    if command.external_joint_speed_deg_s is not None:
        speed += _field(b"\x1a", _repeated_doubles(0x09, command.external_joint_speed_deg_s))
    if speed:
        parts.append(_field(b"\x1a", speed))
    if command.rapid_dnum is not None or command.rapid_digital is not None:
        rapid = (
            b"" if command.rapid_digital is None else b"\x08" + _BYTE[bool(command.rapid_digital)]
        )
        if command.rapid_dnum is not None:
            rapid += _repeated_doubles(0x11, command.rapid_dnum)
        parts.append(_field(b"\x22", rapid))
    return b"".join(parts)


def path_correction_bytes(command: SensorCommand) -> bytes:
    """Serialise a validated ``MSGTYPE_PATH_CORRECTION`` command as an ``EgmSensorPathCorr``."""
    x, y, z = command.path_corr_mm
    corr = _CARTESIAN.pack(0x0A, 27, 0x09, x, 0x11, y, 0x19, z) + b"\x10"
    corr += varint(command.path_corr_age_ms)
    return _header(int(command.mtype), command.seqno, command.tm_ms) + _field(b"\x12", corr)


# ----------------------------------------------------------------------------- reading
#
# The codec's decoders always parse a datagram with protobuf first; that parser decides whether
# the bytes are a well-formed message. When, in addition, every byte of the datagram that is not
# a value (tags, lengths) is exactly where the canonical layout of the usual message puts it,
# each field once and nothing else, the numbers are read here straight from the bytes (one mask
# comparison, one ``struct`` unpack): the same values protobuf's parser produced. The header and
# clock submessages are skipped (the codec takes their integers from the parsed message). Any
# other datagram (other fields, Euler angles, other order or lengths) gets None, and the codec
# reads the parsed message instead.


class _Layout:
    """A whole datagram as a run of constant bytes (tags, lengths), each followed by one item.

    Args:
        items: ``(constant bytes, item)`` pairs; an item is the ``struct`` code of a value
            (``"d"``, ``"B"``) or ``"<n>x"`` for ``n`` skipped bytes.
    """

    def __init__(self, items: Sequence[tuple[bytes, str]]) -> None:
        self._struct = struct.Struct("<" + "".join(f"{len(c)}x{item}" for c, item in items))
        self.size = self._struct.size
        template = b"".join(c + bytes(struct.calcsize(item)) for c, item in items)
        mask = b"".join(b"\xff" * len(c) + bytes(struct.calcsize(item)) for c, item in items)
        self._expected = int.from_bytes(template, "little")
        self._mask = int.from_bytes(mask, "little")

    def read(self, data: bytes) -> tuple | None:
        """The values when ``data`` has this layout (length and every constant byte), else None."""
        if len(data) != self.size or int.from_bytes(data, "little") & self._mask != self._expected:
            return None
        return self._struct.unpack(data)


def _doubles(prefix: bytes, tags: bytes) -> list[tuple[bytes, str]]:
    """A submessage field of doubles: ``prefix`` (its tag and length), one double per tag."""
    return [(prefix + tags[:1], "d")] + [(bytes((tag,)), "d") for tag in tags[1:]]


def _field_items(tag: int, items: list[tuple[bytes, str]], size: int) -> list[tuple[bytes, str]]:
    """``items`` (``size`` bytes) as the body of a length-delimited field ``tag``."""
    (first, item), *rest = items
    return [(bytes((tag,)) + varint(size) + first, item), *rest]


_JOINTS_ITEMS = _doubles(b"\x0a\x36", b"\x09" * 6)
_POSE_ITEMS = _doubles(b"\x12\x43\x0a\x1b", b"\x09\x11\x19") + _doubles(
    b"\x12\x24", b"\x09\x11\x19\x21"
)
_JOINTS_POSE_BYTES = 56 + 2 + _POSE_QUAT_BYTES
# EgmRobot fields 4, 5, 6, 8 (one-byte enum and bool values) and 10 utilizationRate.
_STATES_ITEMS = [
    (b"\x22\x02\x08", "B"),
    (b"\x2a\x02\x08", "B"),
    (b"\x30", "B"),
    (b"\x42\x02\x08", "B"),
    (b"\x51", "d"),
]
# Closed proto2 enums: an unknown number would not set the field, so only these are read here.
_MOTOR_STATES = (0, _MOTORS_ON, _MOTORS_OFF)
_MCI_STATES = (0, 1, 2, 3)
_RAPID_STATES = (0, _RAPID_STOPPED, _RAPID_RUNNING)


@functools.lru_cache(maxsize=64)
def _sensor_layout(header_bytes: int, planned_bytes: int) -> _Layout | None:
    """EgmSensor: a header, then ``planned`` with joints, a quaternion pose, or both."""
    bodies = {
        56: _JOINTS_ITEMS,
        2 + _POSE_QUAT_BYTES: _POSE_ITEMS,
        _JOINTS_POSE_BYTES: _JOINTS_ITEMS + _POSE_ITEMS,
    }
    if planned_bytes not in bodies or header_bytes >= 0x80:
        return None
    header = [(b"\x0a" + bytes((header_bytes,)), f"{header_bytes}x")]
    return _Layout(header + _field_items(0x12, bodies[planned_bytes], planned_bytes))


@functools.lru_cache(maxsize=64)
def _robot_layout(header_bytes: int, clock_bytes: int) -> _Layout | None:
    """EgmRobot: header; feedBack and planned (joints, quaternion pose, time); the states."""
    # A clock has 4 bytes or more (two tags, two varints): the parts' lengths take 2 bytes.
    if header_bytes >= 0x80 or not 4 <= clock_bytes < 0x80:
        return None
    header = [(b"\x0a" + bytes((header_bytes,)), f"{header_bytes}x")]
    clock = [(b"\x22" + bytes((clock_bytes,)), f"{clock_bytes}x")]
    part = _JOINTS_ITEMS + _POSE_ITEMS + clock
    part_bytes = _JOINTS_POSE_BYTES + 2 + clock_bytes
    measured = _field_items(0x12, part, part_bytes)
    planned = _field_items(0x1A, part, part_bytes)
    return _Layout(header + measured + planned + _STATES_ITEMS)


def read_plain_sensor(data: bytes) -> tuple[tuple | None, tuple | None] | None:
    """Read an ``EgmSensor`` of a header and ``planned`` joints and/or quaternion pose only.

    Returns:
        ``(joints, pose)``: 6 joint values or None, and ``(x, y, z, u0, u1, u2, u3)`` or None;
        None when the datagram is not laid out so (then read the parsed message). The header's
        values are not read here: take them from the parsed message.
    """
    if len(data) < 4 or data[1] + 3 >= len(data):
        return None
    layout = _sensor_layout(data[1], data[data[1] + 3])
    values = None if layout is None else layout.read(data)
    if values is None:
        return None
    if len(values) == 6:
        return values, None
    if len(values) == 7:
        return None, values
    return values[:6], values[6:]


def read_plain_robot(data: bytes) -> tuple | None:
    """Read an ``EgmRobot`` laid out as ``robot_bytes`` writes the usual feedback.

    That is a header, ``feedBack`` and ``planned`` each with 6 joints, a quaternion pose and
    the same ``time``, the four states and ``utilizationRate``, nothing else.

    Returns:
        31 values: measured joints (6), pos (3), quaternion (4), the same 13 planned, then
        ``motorState``, ``mciState``, ``mciConvergenceMet`` (0 or 1), ``rapidExecState`` and
        ``utilizationRate``; None when the datagram is not laid out so. The header's and the
        clock's values are not read here: take them from the parsed message.
    """
    # The clock's length byte follows the header, feedBack's tag and 2-byte length, the joints
    # and pose, and the time tag.
    clock_length_at = 2 + (data[1] if len(data) > 1 else 0) + 3 + _JOINTS_POSE_BYTES + 1
    if clock_length_at >= len(data):
        return None
    clock_bytes = data[clock_length_at]
    layout = _robot_layout(data[1], clock_bytes)
    values = None if layout is None else layout.read(data)
    if values is None:
        return None
    # Both parts carry the same clock (the planned one is not read: it must not differ).
    clock_at = clock_length_at + 1
    planned_clock_at = clock_at + clock_bytes + 3 + _JOINTS_POSE_BYTES + 2
    if (
        data[planned_clock_at : planned_clock_at + clock_bytes]
        != data[clock_at : clock_at + clock_bytes]
        or values[26] not in _MOTOR_STATES
        or values[27] not in _MCI_STATES
        or values[28] > 1
        or values[29] not in _RAPID_STATES
    ):
        return None
    return values
