"""Configuration of the virtual controller: EGM motion data, the UDPUC device, clocks and the servo.

The defaults are the thesis profile of docs/architecture.md §6 (Kp 20, LP filter 6 Hz, ramp 0.1 s,
MaxSpeedDeviation 50 deg/s, CondTime 10 s, RampInTime 0.05 s, UDPUC device ``EGMsensor`` on port
6510). Values ABB does not document are named settings here, never constants in the code.

The External Motion Interface Data of a robot's MOC configuration (:class:`ExtMotionData`) maps
onto :class:`EgmMotionConfig` through the profile of its motion level (:class:`MotionLevel`,
:data:`MOTION_PROFILES`: the dead time and the filter default of Raw, Filtering and path
correction, each with its source; docs/architecture.md §12).
"""

import math
from dataclasses import dataclass, field, replace
from enum import IntEnum

from twin.controller.signals import DEFAULT_SIGNALS, SignalSpec
from twin.exceptions import InvalidInputError
from twin.robot.booth import PartGeometry
from twin.robot.variants import DEFAULT_VARIANT

EGM_TICK_S = 0.004
PHYSICS_STEP_S = 0.002
JOINT_GROUP_AXES: dict[str, tuple[int, ...]] = {"arm": (1, 2, 3), "wrist": (4, 5, 6)}
"""The joint groups a measured response covers (axes, 1-based): ``arm_response``,
``wrist_response`` of :class:`EgmMotionConfig`."""


@dataclass(frozen=True)
class MeasuredResponse:
    r"""One joint group's EGM response as system identification measured it.

    The motion law of docs/architecture.md §6 with these values in place of the lag, the
    gain ``Kp`` and the filter bandwidth (the program's ``\LpFilter`` included: they describe
    the response as measured); ``PosCorrGain``, the ramps and the speed limit still apply.

    Attributes:
        dead_time_s: command-to-motion lag [s] (the twin runs whole 4 ms ticks).
        lp_filter_hz: bandwidth of the speed filter [Hz]; ``inf`` = none (a first-order
            response).
        kp: position gain [1/s].

    """

    dead_time_s: float
    lp_filter_hz: float
    kp: float

    def __post_init__(self) -> None:
        _check_range("dead_time_s", self.dead_time_s, 0.0, 10.0)
        _check_range("lp_filter_hz", self.lp_filter_hz, 1e-3, math.inf)
        _check_range("kp", self.kp, 1e-6, 1.0 / EGM_TICK_S)


@dataclass(frozen=True)
class EgmMotionConfig:
    r"""External Motion Interface data (MOC ``EGMdata``) plus the per-run RAPID arguments.

    Attributes:
        kp: position gain ``Kp`` [1/s] (ABB range 0..20).
        pos_corr_gain: ``PosCorrGain`` (0..1) multiplying the position term.
        lp_filter_hz: low-pass bandwidth of the speed command [Hz].
        max_speed_deviation_deg_s: ``\\MaxSpeedDeviation`` [deg/s] on the correction speed;
            when one joint exceeds it every joint is scaled by the same ratio.
        ramp_in_time_s: ``\\RampInTime`` [s] of ``EGMRunX``.
        ramp_out_time_s: ``RampOutTime`` [s] used by ``EGM_STOP_RAMP_DOWN`` (the default ramp time).
        cond_time_s: ``\\CondTime`` [s] the convergence bands must hold before ``EGMRunX`` ends.
        joint_band_deg: convergence band per joint [deg] (joint mode).
        pos_band_mm: convergence band of the TCP position [mm] (pose mode).
        orient_band_deg: convergence band of the TCP orientation [deg] (pose mode).
        comm_timeout_s: sensor silence [s] that raises 41822 and ends EGM (unverified default).
        command_lag_s: command-to-motion dead time [s]: the motion level's (20 ms for
            Filtering, :data:`MOTION_PROFILES`).
        max_pos_deviation_deg: ``MaxPosDeviation`` [deg]: a reference this far from the position
            is "input out of bounds" (motors off, RAPID stopped).
        max_pos_deviation_mm: the same bound on the TCP position in pose mode [mm].
        arm_response: axes 1-3 as system identification measured them (None: the values
            above); their lag, ``Kp`` and filter replace ``command_lag_s``, ``kp`` and
            ``lp_filter_hz`` (and the program's ``\\LpFilter``) for those axes.
        wrist_response: the same for axes 4-6.

    """

    kp: float = 20.0
    pos_corr_gain: float = 1.0
    lp_filter_hz: float = 6.0
    max_speed_deviation_deg_s: float = 50.0
    ramp_in_time_s: float = 0.05
    ramp_out_time_s: float = 0.1
    cond_time_s: float = 10.0
    joint_band_deg: float = 0.5
    pos_band_mm: float = 1.0
    orient_band_deg: float = 0.5
    comm_timeout_s: float = 1.0
    command_lag_s: float = 0.020
    max_pos_deviation_deg: float = 180.0
    max_pos_deviation_mm: float = 1000.0
    arm_response: MeasuredResponse | None = None
    wrist_response: MeasuredResponse | None = None

    def __post_init__(self) -> None:
        _check_range("kp", self.kp, 0.0, 20.0)
        _check_range("pos_corr_gain", self.pos_corr_gain, 0.0, 1.0)
        _check_range("lp_filter_hz", self.lp_filter_hz, 1e-3, 1000.0)
        for name in (
            "max_speed_deviation_deg_s",
            "joint_band_deg",
            "pos_band_mm",
            "orient_band_deg",
            "comm_timeout_s",
            "max_pos_deviation_deg",
            "max_pos_deviation_mm",
        ):
            _check_range(name, getattr(self, name), 1e-9, float("inf"))
        for name in ("ramp_in_time_s", "ramp_out_time_s", "cond_time_s", "command_lag_s"):
            _check_range(name, getattr(self, name), 0.0, float("inf"))

    def joint_law(self, tick_s: float) -> tuple[list[float], list[float], list[int]]:
        """Per joint: the speed filter's coefficient ``alpha``, ``Kp`` and the lag [ticks].

        ``alpha = 1 - exp(-2 pi f_LP tick)`` (docs/architecture.md §6); a measured response
        gives its group's values, the unit's values the others'.
        """
        alphas, gains, lags = [], [], []
        responses = {"arm": self.arm_response, "wrist": self.wrist_response}
        for group, axes in JOINT_GROUP_AXES.items():
            measured = responses[group]
            lag_s, kp, lp_hz = (
                (self.command_lag_s, self.kp, self.lp_filter_hz)
                if measured is None
                else (measured.dead_time_s, measured.kp, measured.lp_filter_hz)
            )
            alphas += [1.0 - math.exp(-2.0 * math.pi * lp_hz * tick_s)] * len(axes)
            gains += [kp] * len(axes)
            lags += [round(lag_s / tick_s)] * len(axes)
        return alphas, gains, lags


class MotionLevel(IntEnum):
    """``ext_motion_level`` of EXT_MOTION_DATA (RobotStudio's *Level*).

    0 Raw and 2 path correction as public configurations write them; 1 Filtering as RobotStudio
    numbers it (ABB's filtered profile leaves the attribute out: Filtering is the default).
    """

    RAW = 0
    FILTERING = 1
    PATH_CORRECTION = 2

    @property
    def label(self) -> str:
        """The level's name as RobotStudio shows it: Raw, Filtering, Path correction."""
        return {0: "Raw", 1: "Filtering", 2: "Path correction"}[self.value]


@dataclass(frozen=True)
class MotionProfile:
    """What a motion level means for the twin's EGM motion model.

    Attributes:
        level: the motion level.
        dead_time_s: command-to-motion dead time [s] (``EgmMotionConfig.command_lag_s``).
        lp_filter_hz: the low-pass bandwidth [Hz] when the motion data does not set one.
        source: where the numbers come from.

    """

    level: MotionLevel
    dead_time_s: float
    lp_filter_hz: float
    source: str


ABB_DEFAULT_FILTER_HZ = 20.0
"""``ext_motion_filter_bandwidth`` default [Hz] (ABB System parameters manual, as quoted in
ros-industrial/abb_libegm issue #64)."""

MOTION_PROFILES: dict[MotionLevel, MotionProfile] = {
    MotionLevel.RAW: MotionProfile(
        MotionLevel.RAW,
        0.050,
        ABB_DEFAULT_FILTER_HZ,
        "dead time: about 50 ms measured at the Raw level (ros-industrial/abb_libegm issue #111);"
        " filter: the bandwidth default (abb_libegm issue #64), which Raw instances also set",
    ),
    MotionLevel.FILTERING: MotionProfile(
        MotionLevel.FILTERING,
        0.020,
        ABB_DEFAULT_FILTER_HZ,
        "dead time: ABB's EGM application manual states a 10-20 ms command-to-motion lag"
        " (discussed in ros-industrial/abb_libegm issue #49); the twin takes 20 ms;"
        " filter: the bandwidth default (abb_libegm issue #64)",
    ),
    MotionLevel.PATH_CORRECTION: MotionProfile(
        MotionLevel.PATH_CORRECTION,
        0.020,
        ABB_DEFAULT_FILTER_HZ,
        "the twin's own: no public measurement; the Filtering numbers (the twin runs no EGM"
        " path correction, so only guidance with a level-2 motion data uses them)",
    ),
}


@dataclass(frozen=True)
class ExtMotionData:
    """One EXT_MOTION_DATA instance of MOC.cfg (External Motion Interface Data).

    The defaults are RobotWare's for an attribute the instance leaves out.

    Attributes:
        name: the instance name ``EGMSetupUC`` refers to (``EGMdata``).
        level: ``ext_motion_level`` (default Filtering).
        ramp_time_s: ``ramp_time``, Default Ramp Time [s] (0.5 s in RobotWare 7; the RobotWare 6
            default is not in public material).
        kp: ``ext_motion_Kp``, Default Proportional Position Gain [1/s] (ABB default 5, 0..20).
        filter_bandwidth_hz: ``ext_motion_filter_bandwidth`` [Hz]; None = the level's default.

    """

    name: str
    level: MotionLevel = MotionLevel.FILTERING
    ramp_time_s: float = 0.5
    kp: float = 5.0
    filter_bandwidth_hz: float | None = None

    def motion_config(
        self,
        base: EgmMotionConfig | None = None,
        profiles: dict[MotionLevel, MotionProfile] = MOTION_PROFILES,
    ) -> EgmMotionConfig:
        """``base`` (the built-in defaults) with this motion data and its level's profile.

        Sets ``kp``, ``lp_filter_hz``, ``ramp_out_time_s`` and ``command_lag_s`` (the level's
        dead time); the other fields (the RAPID arguments' defaults) stay as ``base`` has them.

        Raises:
            InvalidInputError: a value is out of the range :class:`EgmMotionConfig` allows.

        """
        profile = profiles[self.level]
        bandwidth = self.filter_bandwidth_hz
        return replace(
            base or EgmMotionConfig(),
            kp=self.kp,
            lp_filter_hz=profile.lp_filter_hz if bandwidth is None else bandwidth,
            ramp_out_time_s=self.ramp_time_s,
            command_lag_s=profile.dead_time_s,
        )


@dataclass(frozen=True)
class UdpUcConfig:
    """The UDPUC device of SIO.cfg: name and the sensor's address (the PC is the server).

    Attributes:
        name: the device name ``EGMSetupUC`` must give (``EGMsensor``).
        host: ``RemoteAdress``: where the sensor listens.
        port: ``RemotePortNumber``: the sensor's UDP port.

    """

    name: str = "EGMsensor"
    host: str = "127.0.0.1"
    port: int = 6510

    def __post_init__(self) -> None:
        if not self.name or not self.host:
            raise InvalidInputError("UDPUC device: name and host must not be empty")
        _check_range("UDPUC port", self.port, 1, 65535)

    @property
    def address(self) -> tuple[str, int]:
        """``(host, port)`` of the sensor."""
        return (self.host, self.port)


@dataclass(frozen=True)
class ServoConfig:
    """Motion-system settings of the virtual arm.

    Attributes:
        joint_max_speed_deg_s: per-joint speed limits [deg/s] (the robot variant's,
            docs/architecture.md §8).
        tcp_accel_mm_s2: path acceleration of programmed moves [mm/s^2] (approximation: one
            value for every move; joint moves use it on their effective path length).
        safe_zone_min_mm: lower corner of an optional static safe box for the TCP in base [mm].
        safe_zone_max_mm: upper corner of that box [mm]; both None = no safe zone.
        prefetch_s: how long before a fly-by move decides on its corner path the program
            goes on to the next instruction [s] (the twin's choice; ABB: "some time before"
            the zone, docs/architecture.md §10); a wait longer than this between two fly-by
            moves turns the first point into a stop point (50024).

    """

    joint_max_speed_deg_s: tuple[float, ...] = DEFAULT_VARIANT.max_speed_deg_s
    tcp_accel_mm_s2: float = 10000.0
    safe_zone_min_mm: tuple[float, float, float] | None = None
    safe_zone_max_mm: tuple[float, float, float] | None = None
    prefetch_s: float = 0.1

    def __post_init__(self) -> None:
        if len(self.joint_max_speed_deg_s) != 6 or min(self.joint_max_speed_deg_s) <= 0:
            raise InvalidInputError("joint_max_speed_deg_s: expected 6 positive speeds [deg/s]")
        _check_range("tcp_accel_mm_s2", self.tcp_accel_mm_s2, 1e-6, float("inf"))
        _check_range("prefetch_s", self.prefetch_s, EGM_TICK_S, 10.0)
        if (self.safe_zone_min_mm is None) != (self.safe_zone_max_mm is None):
            raise InvalidInputError("safe zone: give both safe_zone_min_mm and safe_zone_max_mm")
        if self.safe_zone_min_mm is not None and self.safe_zone_max_mm is not None:
            lo, hi = self.safe_zone_min_mm, self.safe_zone_max_mm
            if any(a >= b for a, b in zip(lo, hi, strict=True)):
                raise InvalidInputError(f"safe zone: min {lo} must be below max {hi} on every axis")


@dataclass(frozen=True)
class ControllerConfig:
    """Everything that configures one virtual controller.

    Attributes:
        egm: EGM motion data (thesis profile).
        udpuc: the sensor device.
        signals: the I/O signals (the built-in ones; ``--config`` adds EIO.cfg's).
        servo: joint limits, accelerations, safe zone.
        lockstep: True = simulated time, each tick waits for the sensor's reply.
        lockstep_reply_timeout_s: how long a lockstep tick waits for the reply [s].
        lockstep_spin_s: how long of that wait it polls before sleeping [s] (0 = sleep at
            once): a sensor in another process answers sooner than waking up takes.
        lockstep_sensor_lost_s: None = the sensor answers before each tick or not at all (a
            loop that steps it and then the controller; the silent-tick rule). A time [s]: the
            sensor is a process of its own (``twin controller``): the first reply is awaited
            without limit, later ones this long, then the sensor counts as gone and the ticks
            keep the wall clock's pace until it answers again (docs/architecture.md §6).
        brush_lag_s: set-point lag of the paint gun after a brush switch [s].
        scene: scene file under ``assets/irb52`` (``scene.xml`` = flat panel).
        part: a mesh part in the scene in place of its own, at the part's work object (None:
            the scene as it is; a controller that paints a mesh part puts it there itself).
        seed: seed of every random draw of the controller.
        realtime_priority: 0 = normal scheduling; 1..99 = the real-time tick thread asks the
            OS for SCHED_FIFO at this priority (Linux, needs the privilege; refused = normal).

    """

    egm: EgmMotionConfig = field(default_factory=EgmMotionConfig)
    udpuc: UdpUcConfig = field(default_factory=UdpUcConfig)
    signals: tuple[SignalSpec, ...] = DEFAULT_SIGNALS
    servo: ServoConfig = field(default_factory=ServoConfig)
    lockstep: bool = True
    lockstep_reply_timeout_s: float = 0.1
    lockstep_spin_s: float = 0.0005
    lockstep_sensor_lost_s: float | None = None
    brush_lag_s: float = 0.05
    scene: str = "scene.xml"
    part: PartGeometry | None = None
    seed: int = 0
    realtime_priority: int = 0

    def __post_init__(self) -> None:
        _check_range("realtime_priority", self.realtime_priority, 0, 99)
        _check_range("lockstep_reply_timeout_s", self.lockstep_reply_timeout_s, 0.0, 60.0)
        _check_range("lockstep_spin_s", self.lockstep_spin_s, 0.0, 0.01)
        if self.lockstep_sensor_lost_s is not None:
            _check_range("lockstep_sensor_lost_s", self.lockstep_sensor_lost_s, 0.001, 600.0)
        _check_range("brush_lag_s", self.brush_lag_s, 0.0, 10.0)


def _check_range(name: str, value: float, low: float, high: float) -> None:
    if not (low <= value <= high):
        raise InvalidInputError(f"{name} = {value!r}: allowed {low:g} .. {high:g}")
