"""The virtual IRC5: a coordinator over its named parts.

The parts, each in its own module: the task (:mod:`~twin.controller.task`: loaded modules and
the RAPID runner), the panel (:mod:`~twin.controller.panel`: motors, speed override), the I/O
(:mod:`~twin.controller.task_io`: signals and RAPID data), the motion
(:mod:`~twin.controller.motion`: move queue, EGM and its exchange, servo physics), the gun
and its paint (:mod:`~twin.controller.gun_paint`) and the clock loops
(:mod:`~twin.controller.loops`: the tick, lockstep and real-time runs, process tuning).

Every public method takes the controller lock, so an HTTP layer (RWS) may call it from its own
threads while the tick loop runs (in real time the loop has its own thread, see :meth:`serve`).
"""

import threading
from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from egm_bridge.messages import MciState, SensorCommand
from egm_bridge.robot_endpoint import RobotEndpoint
from rapid.ast import Module
from rapid.exceptions import RapidRuntimeError
from rapid.runner import RapidRunner
from twin.controller.clocks import LockstepClock, RealtimeClock, TickStats
from twin.controller.config import ControllerConfig
from twin.controller.errors import ControllerStateError
from twin.controller.event_log import CODE_MOTORS_OFF, CODE_MOTORS_ON, EventLog
from twin.controller.gun_paint import GunPaint
from twin.controller.instructions import build_handlers
from twin.controller.loops import ClockLoops
from twin.controller.motion import Motion
from twin.controller.panel import Panel
from twin.controller.path_motion import MotionPlanError, MoveRequest
from twin.controller.physics import ArmPhysics
from twin.controller.programs import ProgramSource, program_modules
from twin.controller.signals import SignalTable
from twin.controller.task import RapidTask
from twin.controller.task_io import RobTarget, TaskIo
from twin.controller.tcp_trace import TcpTrace
from twin.paint.score import PaintScore
from twin.part import PartDefinition, as_definition
from twin.pose import Pose
from twin.robot.tool import DEFAULT_GUN
from twin.units import deg_to_rad, m_to_mm, rad_to_deg

if TYPE_CHECKING:
    from twin.paint.deposition import Deposition
    from twin.teach.recording import Recording

HOME_DEG = (0.0, 0.0, 0.0, 0.0, 30.0, 0.0)


class VirtualController:
    """A virtual IRC5 with one robot (ROB_1) and one RAPID task (T_ROB1)."""

    def __init__(
        self,
        config: ControllerConfig | None = None,
        program: ProgramSource | None = None,
        sensor_address: tuple[str, int] | None = None,
        part: "str | PartDefinition | None" = None,
        home_deg: tuple[float, ...] = HOME_DEG,
    ) -> None:
        """Build the controller; motors on, program loaded but not started.

        Args:
            config: the controller configuration (thesis profile by default).
            program: ``online-teaching``, ``egm-joint``, ``egm-pose``, a ``.mod`` path or
                module text (see :meth:`load_program`).
            sensor_address: where the EGM sensor listens (None = no EGM link).
            part: the part to paint: a built-in name (``flat_panel``, ...), a part folder or a
                mesh file (``twin.part``), or its definition; None for no paint. A mesh part
                is put in the scene at its work object unless ``config.part`` says otherwise.
            home_deg: start joints [deg].

        Raises:
            RapidProgramError: the program cannot be loaded (file:line).
            RapidError: the program does not parse (file:line:col).
            OSError: the EGM socket cannot be opened.

        """
        self.config = config = config or ControllerConfig()
        self._lock = threading.RLock()
        self.events = EventLog()
        self.signals = SignalTable(config.signals)
        self.clock = LockstepClock() if config.lockstep else RealtimeClock()
        definition = None if part is None else as_definition(part)
        self._part = definition
        booth = config.part
        if booth is None and definition is not None:
            booth = definition.geometry
        self.physics = ArmPhysics(config.scene, booth)
        q0 = deg_to_rad(home_deg)
        self.physics.reset(q0)
        link = RobotEndpoint(sensor_address) if sensor_address is not None else None
        part_frame = _site_pose(self.physics, "wobj")
        self.gun = GunPaint(_deposition(definition), DEFAULT_GUN, part_frame, config.brush_lag_s)
        self.deposition = self.gun.deposition
        self.panel = Panel()
        self.task = RapidTask(self.signals, self.events)
        self.io = TaskIo(self.task)
        self.motion = Motion(
            config, self.physics, self.gun, self.panel, self.task, self.events, link, q0
        )
        self.egm, self.path, self.link = self.motion.egm, self.motion.path, link
        self.variant = self.motion.variant
        parts = (self.panel, self.task, self.motion)
        self._loops = ClockLoops(self.clock, self._lock, parts, self.motion_error)
        if program is not None:
            self.load_program(program)

    # ------------------------------------------------------------------ state

    @property
    def runner(self) -> RapidRunner | None:
        """The RAPID runner of T_ROB1's program (None: no program)."""
        return self.task.runner

    @property
    def q_planned(self) -> NDArray[np.float64]:
        """Planned joints of ROB_1 [rad]."""
        return self.motion.q_planned

    @property
    def q_measured(self) -> NDArray[np.float64]:
        """Measured joints of ROB_1 [rad] (waits for physics still stepping behind)."""
        with self._lock:
            self.motion.catch_up()
            return self.motion.q_measured

    @property
    def mci_state(self) -> MciState:
        """State of the EGM motion (stopped, running, error)."""
        return self.motion.mci_state

    def now_s(self) -> float:
        """Controller time [s]."""
        return self.clock.now_s()

    # ------------------------------------------------------------------ program control

    def load_program(self, program: ProgramSource) -> None:
        """Load ``online-teaching``, ``egm-joint``, ``egm-pose``, a ``.mod`` file or module text.

        Module text (:class:`ModuleText`, or several of them: one program) is parsed as it is,
        its messages naming each module's display name (``program.mod``). The program is
        stopped, its pointer at ``main``.

        Raises:
            RapidProgramError, RapidError: the program cannot be loaded (file:line:col).
            InvalidInputError: an unknown program name or a missing file.
            ControllerStateError: the current program is running.

        """
        self.load_modules(program_modules(program))

    def load_modules(self, modules: Sequence[Module], fresh: Collection[str] | None = None) -> None:
        """Make ``modules`` the program of T_ROB1 (stopped, program pointer at ``main``).

        Data start from their declarations, except PERS data of a module that stayed loaded
        and is not named in ``fresh`` (the modules just loaded or replaced; None = all):
        they keep their values (same type and size), as on a real controller.

        Raises:
            ControllerStateError: the current program is running.
            RapidProgramError: the modules do not link (file:line); the task then has no
                program.

        """
        with self._lock:
            self.task.load(modules, build_handlers(self), fresh)

    def start(self) -> None:
        """Start RAPID from the program pointer. Raises ControllerStateError: none, motors off."""
        with self._lock:
            self.task.start(self.clock.now_s(), self.panel.motors_on)

    def stop(self) -> None:
        """Stop RAPID (and the programmed motion; EGM ends with its stop mode)."""
        with self._lock:
            if self.task.stop(self.clock.now_s()):
                self.path.clear()
                if self.egm.running:
                    self.egm.stop(reason="program stopped")

    def reset_pp(self) -> None:
        """Program pointer to main. Raises ControllerStateError: no program, or it runs."""
        with self._lock:
            self.task.reset_pp(self.clock.now_s())

    def rapid_running(self) -> bool:
        """True while the RAPID program runs."""
        with self._lock:
            return self.task.running

    def program_ended(self) -> bool:
        """True when the program ran to its end and its moves are done, or stopped on an error."""
        with self._lock:
            return self.task.program_ended() and self.path.idle()

    # ------------------------------------------------------------------ panel

    def operating_mode(self) -> str:
        """The operating mode as RWS names it (``AUTO``)."""
        return self.panel.operating_mode

    def motors_on(self) -> bool:
        """True when the motors are on."""
        with self._lock:
            return self.panel.motors_on

    def set_motors(self, on: bool) -> None:
        """Switch the motors on or off (off stops RAPID and every motion)."""
        with self._lock:
            if on == self.panel.motors_on:
                return
            self.panel.motors_on = on
            if not on:
                self.stop()
                self.egm.halt("motors off")
                self.path.clear()
            self.events.add(CODE_MOTORS_ON if on else CODE_MOTORS_OFF, "", self.clock.now_s())

    def speed_ratio_pct(self) -> int:
        """Speed override [%] of programmed motion."""
        with self._lock:
            return self.panel.speed_ratio_pct

    def set_speed_ratio_pct(self, pct: int) -> None:
        """Set the speed override [%] (moves planned from now on). Raises InvalidInputError."""
        with self._lock:
            self.panel.set_speed_ratio(pct)

    # ------------------------------------------------------------------ I/O and data

    def get_signal(self, name: str) -> float:
        """Value of signal ``name``. Raises InvalidInputError: no such signal."""
        with self._lock:
            return self.signals.get(name)

    def set_signal(self, name: str, value: float) -> None:
        """Set signal ``name``; an input connected to an interrupt queues its TRAP.

        Raises:
            InvalidInputError: no such signal or a bad value.

        """
        with self._lock:
            self.signals.set(name, value)

    def read_variable(self, name: str, module: str | None = None) -> str:
        """RAPID data ``name`` of T_ROB1 as a literal. Raises KeyError: no program or data."""
        with self._lock:
            return self.io.read_variable(name, module)

    def write_variable(self, name: str, literal: str, module: str | None = None) -> None:
        """Assign a RAPID literal to data ``name`` of T_ROB1.

        Raises:
            KeyError: no program or no such data.
            RapidRuntimeError: the data is a CONST.
            RapidError: malformed literal or wrong type.

        """
        with self._lock:
            self.io.write_variable(name, literal, module)

    def joint_target_deg(self) -> tuple[float, ...]:
        """Measured joints of ROB_1 [deg]."""
        with self._lock:
            return tuple(rad_to_deg(self.q_measured).tolist())

    def rob_target(self, tool: str = "tool0", wobj: str = "wobj0") -> RobTarget:
        """Measured TCP of ``tool`` in ``wobj`` (program data or tool0/wobj0). Raises KeyError."""
        with self._lock:
            return self.io.rob_target(self.q_measured, tool, wobj)

    # ------------------------------------------------------------------ motion

    def motion_error(self, code: int, reason: str, motors_off: bool = False) -> None:
        """Stop every motion and the program with an error event (never a silent clamp)."""
        t = self.clock.now_s()
        self.motion.fail(code, reason, t)
        self.task.stop_on_motion_error(code, reason, t)
        if motors_off and self.panel.motors_on:
            self.panel.motors_on = False
            self.events.add(CODE_MOTORS_OFF, reason, t)

    def queue_move(self, request: MoveRequest) -> None:
        """Plan and queue a programmed move (called by the motion instructions).

        Raises:
            RapidRuntimeError: the target cannot be reached (the error is logged first).

        """
        try:
            self.motion.plan(request, self.clock.now_s())
        except MotionPlanError as exc:
            self.motion_error(exc.code, f"{request.where}: {exc.reason}")
            raise RapidRuntimeError(request.where, exc.reason) from exc

    def apply_sensor_command(self, command: SensorCommand) -> None:
        """Take an EGM sensor command now, as if it came over the link (in-process sensor)."""
        with self._lock:
            fault = self.egm.apply_command(command, self.clock.now_s(), self.q_planned)
            if fault is not None:
                self._loops.egm_fault(fault)

    def select_brush(self, number: int) -> None:
        """``SetBrush``: applies at the next PaintL, or at once when no move is queued (EGM)."""
        self.gun.select(number, self.path.idle(), self.clock.now_s())

    # ------------------------------------------------------------------ running

    def tick(self) -> None:
        """Run one 4 ms controller cycle and wait for the next one (real time; see ``loops``)."""
        self._loops.tick()

    def run(self, max_s: float, until_program_end: bool = True) -> None:
        """Tick until ``max_s`` [s] of controller time pass (or the program ends)."""
        self._loops.run(max_s, until_program_end, self.tick)

    def serve(self, max_s: float = float("inf")) -> threading.Thread:
        """Run the tick loop in its own thread (real-time mode); :meth:`shutdown` ends it."""
        return self._loops.serve(max_s, self.run)

    def shutdown(self) -> None:
        """Stop the tick thread (if any), close the EGM socket and the physics worker."""
        self._loops.stop()
        with self._lock:
            self.motion.close()

    def start_tcp_trace(self) -> None:
        """Keep the measured TCP of every tick from now on (:meth:`tcp_trace`)."""
        with self._lock:
            self.motion.catch_up()
            self.motion.trace = TcpTrace(self.clock.now_s(), self.motion.q_measured, self.gun.tool)

    def tcp_trace(self, source: str) -> "Recording":
        """The TCP trace so far: a recording in the program's work object (its ``source``).

        Raises:
            ControllerStateError: no trace was started.

        """
        with self._lock:
            self.motion.catch_up()
            trace = self.motion.trace
            if trace is None:
                raise ControllerStateError("no TCP trace was started (start_tcp_trace)")
            return trace.recording(source, self.config.seed)

    def tick_stats(self) -> TickStats:
        """Measured tick periods (real time) or the nominal ones (lockstep)."""
        return self.clock.stats()

    def score(self, target_um: float | None = None) -> PaintScore:
        """The paint score (docs/architecture.md §5 keys) so far, for ``target_um`` [um].

        ``target_um`` defaults to the part's coating spec NDFT.

        ``path_points`` counts the programmed targets run; a session without programmed moves
        (EGM guidance only) counts the paint samples instead.

        Raises:
            ControllerStateError: the controller paints no part.

        """
        if self._part is not None:
            target_um = self._part.resolved_target_um(target_um)
        with self._lock:
            self.motion.deposit_paint()
            return self.gun.score(target_um, self.motion.counts, self.config.seed)


def _site_pose(physics: ArmPhysics, site: str) -> Pose:
    """The pose of a MuJoCo site of the scene in the robot base [mm]."""
    pos_m, quat = physics.site_pose(site)
    return Pose(tuple(m_to_mm(pos_m).tolist()), tuple(quat.tolist()))  # type: ignore[arg-type]


def _deposition(part: "PartDefinition | None") -> "Deposition | None":
    """The film of ``part`` with the bundled brushes (None: no part is painted)."""
    if part is None:
        return None
    from twin.paint.brushes import load_brush_table
    from twin.paint.deposition import Deposition

    return Deposition(part.workpiece(), load_brush_table())
