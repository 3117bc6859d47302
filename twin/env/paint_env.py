"""The paint environment :class:`PaintTwinEnv`: paint a part with the virtual IRC5's gun.

The ids, the registration and the baselines: :mod:`twin.env`.
"""

from dataclasses import replace
from typing import ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from twin.controller import EGM_TICK_S
from twin.env.config import BOX, FLAT_PANEL, PaintEnvConfig
from twin.env.gun import ControllerGun, GunStep
from twin.env.paint_state import PaintState, PaintTracker
from twin.env.target import DOWN_AXIS, DOWN_QUAT, propose, spray_axis, spray_quat
from twin.exceptions import InvalidInputError, TwinError
from twin.part import part_definition
from twin.robot import booth_scene
from twin.validation import finite_vector

FloatArray = NDArray[np.float64]
TASKS: dict[str, PaintEnvConfig] = {"flat_panel": FLAT_PANEL, "box": BOX}
FLAT_PANEL_ID = "PaintTwin/FlatPanel-v0"
BOX_ID = "PaintTwin/Box-v0"
ACTION_SIZE = 6
START_ATTEMPTS = 50
"""Random start positions tried before reset gives up (each must be clear of singularities)."""
DFT_MAP_MAX = 3.0
"""The DFT map observation saturates at this multiple of the target film."""
POS_OBS_MAX = 2.0
VEL_OBS_MAX = 4.0


class PaintTwinEnv(gymnasium.Env):
    """Paint a part with the gun of the virtual IRC5 (``import twin.env`` registers the ids).

    Ids: ``PaintTwin/FlatPanel-v0`` (task ``flat_panel``: the 1000 x 700 mm panel standing in
    front of the robot) and ``PaintTwin/Box-v0`` (task ``box``: the 600 x 400 x 300 mm box, top
    and four sides). Any :class:`twin.env.config.PaintEnvConfig` field can be overridden as a
    keyword (``gymnasium.make("PaintTwin/FlatPanel-v0", target_um=40.0)``).

    **Robot.** Every reset starts a fresh lockstep :class:`twin.controller.VirtualController`
    running ``egm-pose`` (EGM pose guidance) with the gun at a random start above the part,
    spraying straight down onto it (-z of the work object). Every step the environment, as the
    EGM sensor, sends one TCP pose reference and runs ``ticks_per_step`` (10) controller ticks
    of 4 ms, so a step is 40 ms of controller time; the robot follows through the controller's
    IK, EGM motion law (thesis profile: Kp 20, 6 Hz filter, 20 ms lag, MaxSpeedDeviation
    50 deg/s per joint) and MuJoCo physics, so the measured TCP lags the target (about
    ``v / Kp``, more where a joint needs more than 50 deg/s).

    **Action** ``Box(-1, 1, (6,))``: ``[vx, vy, vz, wx, wy, brush]``. ``v*`` times
    ``max_speed_mm_s`` (500 mm/s) is the TCP target's velocity in the work object; ``wx, wy``
    times ``max_rate_deg_s`` (45 deg/s) turn the spray axis about the work object's x and y
    axes (the rotation about the spray axis is fixed, see :mod:`twin.env.target`); ``brush > 0``
    sprays brush ``brush`` (2, standard) after the gun's 50 ms set-point lag, otherwise off.

    **Limits (documented holds, never a crash).** The target is clipped into ``workspace_mm``
    (``info["clipped"]``, no penalty). A target tilted beyond ``max_tilt_deg`` keeps its axis, a
    target inside ``keep_out_mm`` (box task: the box grown by 100 mm) keeps its position, and a
    target the arm cannot reach on its current IK branch, or that would come near a
    singularity or a joint limit (the warn bands of :mod:`twin.robot.assessment`: |q5| 10 deg,
    |cos q3| 0.05, wrist centre 100 mm from axis 1, 5 deg from a joint limit), is not sent at
    all: the previous target is held. Each of these sets ``info["hold"]`` to the reason and
    costs ``hold_penalty``. If the controller still stops the motion with an error
    (singularity stop, joint limit), the episode terminates with ``info["controller_error"]``
    and ``fault_penalty``.

    **Observation** ``Dict``: ``tcp_pos`` (3,) measured TCP position normalised to the
    workspace box (-1 .. 1 inside it, clipped at +-2); ``tcp_vel`` (3,) measured TCP velocity /
    ``max_speed_mm_s`` (clipped at +-4); ``spray_axis`` (3,) measured unit spray axis in the
    work object; ``target_pos`` (3,) and ``target_axis`` (3,) the TCP target, i.e. the
    reference the controller follows (normalised like ``tcp_pos``); ``gun`` (2,) [spraying
    now, requested]; ``progress`` (2,) [elapsed steps / ``episode_steps``, in-band share of
    the part]; ``dft`` (patches, rows, cols) mean DFT of blocks of cells / target (0 .. 3):
    (1, 16, 12) for the flat panel (rows along x), (5, 8, 6) for the box (patches top, x+,
    x-, y+, y-, rows along each patch's first axis, see :mod:`twin.paint.workpieces`). All
    float32.

    **Reward** (components in ``info["reward_components"]``, they sum to the reward):
    ``paint`` = 100 x the gain in in-band area (``|DFT - 30 um| <= 20 %``) / painted area;
    ``overspray`` = -``overspray_weight`` x 100 x solids that missed the part / the part's
    target film volume; ``time`` = -``time_penalty_per_s`` x 0.04 s; ``hold`` and ``fault`` as
    above. Terminated when ``goal_in_band_pct`` (95 %) of the part is in band or on a
    controller error; truncated after ``episode_steps`` (1000 steps = 40 s; the ids are registered
    with ``max_episode_steps`` 1000 too, so ``gymnasium.make(id, episode_steps=N)`` shortens the
    episode and ``make(..., max_episode_steps=M)`` adds gymnasium's own TimeLimit).

    **Info**: ``reward_components``, ``in_band_pct`` and ``coverage_pct`` (share of the part
    at >= 80 % of the target) [%], ``missed_ml`` (solids that missed the part) and
    ``sprayed_ml`` [ml], ``t_s`` (controller time), ``steps``, ``hold`` (reason or ""),
    ``clipped``, ``controller_error`` (or ""). Attributes ``config``
    (:class:`twin.env.config.PaintEnvConfig`), ``gun`` (:class:`twin.env.gun.ControllerGun`),
    ``paint`` (:class:`twin.env.paint_state.PaintTracker`) and ``step_s`` (controller time per
    step).

    **Randomness**: only the start position, drawn from ``np_random`` at ``reset(seed=...)``;
    ``reset(options={"start_pos_mm": (x, y, z)})`` sets it. Same seed and actions give the
    same observations, bit for bit.

    **Baselines** (seed 0, one episode of 1000 steps = 40 s each; ``benchmarks/env.py``;
    :mod:`twin.env.policies`):

    ==========  ======================  ========  =========
    task        policy                  return    in band %
    ==========  ======================  ========  =========
    FlatPanel   raster                   55.77     91.6
    FlatPanel   random                  -18.91      4.0
    Box         raster (top, 2 sides)    16.54     53.2
    Box         random                  -35.67      2.0
    ==========  ======================  ========  =========

    The raster (flat panel: 9 strokes, pitch 78 mm at 429 mm/s, done after about 670 steps;
    box: 5 strokes on the top, 8 vertical ones on each long side, about 900 steps) then waits
    with the gun off, so its return carries the full time penalty (-20). On the box sides EGM's
    50 deg/s MaxSpeedDeviation cannot keep up with the strokes, so their film is uneven. The
    random policy draws uniform actions.

    **Speed**: 280-360 steps/s (11-14 x real time) on the flat panel, measured with
    ``benchmarks/env.py`` on the shared 2-core machine (load ~2); a step (~3 ms) is half the
    10 controller ticks (EGM law, supervision, MuJoCo), a fifth the deposition on the 10 mm
    grid, and the IK check of the one reference. ``ticks_per_step`` (1 .. 100) trades control
    rate for speed.
    """

    metadata: ClassVar[dict[str, object]] = {"render_modes": []}

    def __init__(
        self, task: str = "flat_panel", render_mode: str | None = None, **overrides: object
    ) -> None:
        """Build the environment of ``task`` (``flat_panel`` or ``box``) with field overrides.

        ``part=`` (a built-in name, a part folder or a mesh file) paints that part instead, in
        its booth unless ``scene=`` says otherwise.

        Raises:
            InvalidInputError: unknown task, unknown or invalid field, or a render mode.

        """
        if task not in TASKS:
            raise InvalidInputError(f"unknown task {task!r}; known: {', '.join(TASKS)}")
        if render_mode is not None:
            raise InvalidInputError(
                f"render_mode {render_mode!r}: this environment does not render"
            )
        unknown = set(overrides) - set(PaintEnvConfig.__dataclass_fields__)
        if unknown:
            raise InvalidInputError(f"unknown PaintEnvConfig fields: {', '.join(sorted(unknown))}")
        if "part" in overrides and "scene" not in overrides:
            overrides["scene"] = booth_scene(str(overrides["part"]))
        self.config: PaintEnvConfig = replace(TASKS[task], **overrides)  # type: ignore[arg-type]
        self.render_mode = None
        cfg = self.config
        part = part_definition(cfg.part)
        self.gun = ControllerGun(cfg.scene, part=part.geometry)
        target_um = part.resolved_target_um(cfg.target_um)
        self.paint = PaintTracker(part, cfg.cell_mm, target_um, cfg.band_fraction, cfg.map_shape)
        self.paint.brushes.get(cfg.brush)
        low, high = (np.array(c, dtype=np.float64) for c in cfg.workspace_mm)
        self._centre_mm, self._half_mm = (low + high) / 2.0, (high - low) / 2.0
        self.step_s = cfg.ticks_per_step * EGM_TICK_S
        self.action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)
        self.observation_space = spaces.Dict(
            {
                "tcp_pos": spaces.Box(-POS_OBS_MAX, POS_OBS_MAX, (3,), dtype=np.float32),
                "tcp_vel": spaces.Box(-VEL_OBS_MAX, VEL_OBS_MAX, (3,), dtype=np.float32),
                "spray_axis": spaces.Box(-1.0, 1.0, (3,), dtype=np.float32),
                "target_pos": spaces.Box(-POS_OBS_MAX, POS_OBS_MAX, (3,), dtype=np.float32),
                "target_axis": spaces.Box(-1.0, 1.0, (3,), dtype=np.float32),
                "gun": spaces.Box(0.0, 1.0, (2,), dtype=np.float32),
                "progress": spaces.Box(0.0, 1.0, (2,), dtype=np.float32),
                "dft": spaces.Box(0.0, DFT_MAP_MAX, self.paint.map_shape, dtype=np.float32),
            }
        )
        self._target_pos = np.zeros(3)
        self._target_axis = DOWN_AXIS.copy()
        self._last: GunStep | None = None
        self._prev: PaintState | None = None
        self._steps = 0
        self._requested = 0
        self._over = True

    # ------------------------------------------------------------------ gymnasium API

    def reset(
        self, *, seed: int | None = None, options: dict[str, object] | None = None
    ) -> tuple[dict[str, NDArray[np.float32]], dict[str, object]]:
        """Start a new episode; ``options={"start_pos_mm": (x, y, z)}`` fixes the start.

        Raises:
            InvalidInputError: a bad or unreachable ``start_pos_mm``, or an unknown option.
            TwinError: no reachable random start was found.

        """
        super().reset(seed=seed)
        options = dict(options or {})
        start = options.pop("start_pos_mm", None)
        if options:
            raise InvalidInputError(f"unknown reset options: {', '.join(sorted(options))}")
        if start is not None:
            pos = finite_vector(start, "start_pos_mm", 3)
            q_deg, reason = self.gun.start_joints_deg(pos, DOWN_QUAT)
            reason = self._outside_workspace(pos) or reason
            if reason:
                raise InvalidInputError(f"start_pos_mm {pos.tolist()}: {reason}")
        else:
            pos, q_deg = self._random_start()
        self.gun.start(q_deg)
        self.paint.reset()
        self._last = self.gun.measure()
        self.paint.add(self._last.t_s, self._last.pos_mm, self._last.quat, self._last.brush)
        self._target_pos = pos.copy()
        self._target_axis = DOWN_AXIS.copy()
        self._prev = self.paint.state()
        self._steps = 0
        self._requested = 0
        self._over = False
        return self._observation(self._last, self._prev, np.zeros(3)), self._info(
            self._prev, {}, "", False, ""
        )

    def step(
        self, action: object
    ) -> tuple[dict[str, NDArray[np.float32]], float, bool, bool, dict[str, object]]:
        """Move the gun for one step (``ticks_per_step`` controller ticks) and paint.

        Raises:
            InvalidInputError: the action is not 6 finite numbers.
            TwinError: the episode is over (call reset).

        """
        if self._over or self._last is None or self._prev is None:
            raise TwinError("the episode is over: call reset() first")
        a = np.clip(
            finite_vector(np.ravel(np.asarray(action, dtype=np.float64)), "action", 6), -1, 1
        )
        cfg = self.config
        move = propose(self._target_pos, self._target_axis, a, cfg, self.step_s)
        holds = [move.hold] if move.hold else []
        quat = spray_quat(move.axis)
        reach = self.gun.check_target(move.pos_mm, quat)
        if reach:
            holds.append(reach)
        else:
            self._target_pos, self._target_axis = move.pos_mm, move.axis
        self._requested = cfg.brush if a[5] > 0 else 0
        samples = self.gun.step(
            self._target_pos, spray_quat(self._target_axis), self._requested, cfg.ticks_per_step
        )
        self.paint.add(samples.t_s, samples.pos_mm, samples.quat, samples.brush)
        state = self.paint.state()
        hold = "; ".join(holds)
        components = self._reward_components(self._prev, state, hold, samples.error)
        reward = float(sum(components.values()))
        velocity = self._velocity_mm_s(self._last, samples)
        self._last, self._prev = samples, state
        self._steps += 1
        in_band_pct = 100.0 * state.in_band_mm2 / self.paint.painted_area_mm2
        terminated = bool(samples.error) or in_band_pct >= cfg.goal_in_band_pct
        truncated = not terminated and self._steps >= cfg.episode_steps
        self._over = terminated or truncated
        observation = self._observation(samples, state, velocity)
        info = self._info(state, components, hold, move.clipped, samples.error)
        return observation, reward, terminated, truncated, info

    def render(self) -> None:
        """No rendering (headless; the rerun viewer shows rehearsals, ``twin view``)."""
        return None

    def close(self) -> None:
        """Shut the controller down."""
        self.gun.close()
        self._over = True

    # ------------------------------------------------------------------ helpers

    def tcp_pos_mm(self, observation: dict[str, NDArray[np.float32]]) -> FloatArray:
        """The measured TCP position [mm] in the work object from an observation."""
        return self._centre_mm + np.asarray(observation["tcp_pos"], np.float64) * self._half_mm

    def target_pos_mm(self, observation: dict[str, NDArray[np.float32]]) -> FloatArray:
        """The TCP target [mm] in the work object (the last reference sent) from an observation."""
        return self._centre_mm + np.asarray(observation["target_pos"], np.float64) * self._half_mm

    def _random_start(self) -> tuple[FloatArray, FloatArray]:
        cfg = self.config
        low, high = np.array(cfg.start_min_mm), np.array(cfg.start_max_mm)
        reasons = []
        for _ in range(START_ATTEMPTS):
            pos = self.np_random.uniform(low, high)
            q_deg, reason = self.gun.start_joints_deg(pos, DOWN_QUAT)
            if not reason:
                return pos, q_deg
            reasons.append(reason)
        raise TwinError(
            f"no start in {cfg.start_min_mm} .. {cfg.start_max_mm} mm clear of singularities "
            f"after {START_ATTEMPTS} draws (last: {reasons[-1]})"
        )

    def _outside_workspace(self, pos_mm: FloatArray) -> str:
        """Why a start position is not allowed (outside the workspace, in the keep-out box)."""
        cfg = self.config
        low, high = cfg.workspace_mm
        if np.any(pos_mm < low) or np.any(pos_mm > high):
            return f"outside the workspace {list(low)} .. {list(high)} mm"
        if cfg.keep_out_mm is not None:
            k_low, k_high = cfg.keep_out_mm
            if np.all((pos_mm > k_low) & (pos_mm < k_high)):
                return f"inside the keep-out box {list(k_low)} .. {list(k_high)} mm"
        return ""

    def _reward_components(
        self, before: PaintState, after: PaintState, hold: str, error: str
    ) -> dict[str, float]:
        cfg = self.config
        gained = (after.in_band_mm2 - before.in_band_mm2) / self.paint.painted_area_mm2
        missed = (after.missed_ml - before.missed_ml) / self.paint.target_volume_ml
        return {
            "paint": 100.0 * gained,
            "overspray": -cfg.overspray_weight * 100.0 * missed,
            "time": -cfg.time_penalty_per_s * self.step_s,
            "hold": -cfg.hold_penalty if hold else 0.0,
            "fault": -cfg.fault_penalty if error else 0.0,
        }

    def _velocity_mm_s(self, before: GunStep, after: GunStep) -> FloatArray:
        pos = np.concatenate((before.pos_mm[-1:], after.pos_mm))
        t = np.concatenate((before.t_s[-1:], after.t_s))
        return (pos[-1] - pos[-2]) / (t[-1] - t[-2])

    def _observation(
        self, samples: GunStep, state: PaintState, velocity_mm_s: FloatArray
    ) -> dict[str, NDArray[np.float32]]:
        cfg = self.config
        pos = (samples.pos_mm[-1] - self._centre_mm) / self._half_mm
        axis = spray_axis(samples.quat[-1])
        target = (self._target_pos - self._centre_mm) / self._half_mm
        in_band = state.in_band_mm2 / self.paint.painted_area_mm2
        return {
            "tcp_pos": np.clip(pos, -POS_OBS_MAX, POS_OBS_MAX).astype(np.float32),
            "tcp_vel": np.clip(
                velocity_mm_s / cfg.max_speed_mm_s, -VEL_OBS_MAX, VEL_OBS_MAX
            ).astype(np.float32),
            "spray_axis": np.clip(axis, -1.0, 1.0).astype(np.float32),
            "target_pos": np.clip(target, -POS_OBS_MAX, POS_OBS_MAX).astype(np.float32),
            "target_axis": np.clip(self._target_axis, -1.0, 1.0).astype(np.float32),
            "gun": np.array(
                [float(samples.brush[-1] != 0), float(self._requested != 0)], dtype=np.float32
            ),
            "progress": np.clip([self._steps / cfg.episode_steps, in_band], 0.0, 1.0).astype(
                np.float32
            ),
            "dft": np.clip(state.dft_map, 0.0, DFT_MAP_MAX).astype(np.float32),
        }

    def _info(
        self,
        state: PaintState,
        components: dict[str, float],
        hold: str,
        clipped: bool,
        error: str,
    ) -> dict[str, object]:
        area = self.paint.painted_area_mm2
        return {
            "reward_components": dict(components),
            "in_band_pct": 100.0 * state.in_band_mm2 / area,
            "coverage_pct": 100.0 * state.covered_mm2 / area,
            "missed_ml": state.missed_ml,
            "sprayed_ml": state.sprayed_ml,
            "t_s": float(self._last.t_s[-1]) if self._last is not None else 0.0,
            "steps": self._steps,
            "hold": hold,
            "clipped": clipped,
            "controller_error": error,
        }
