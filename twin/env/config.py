"""Settings of the painting environment (:mod:`twin.env`): the task, its limits and its reward.

All lengths are in the work-object frame [mm] (docs/architecture.md §9: the painted face at z = 0
facing +z); the gun's spray axis points along -z of the work object when it is not tilted.
"""

from dataclasses import dataclass

from twin.exceptions import InvalidInputError

Box3 = tuple[tuple[float, float, float], tuple[float, float, float]]
MAX_TICKS_PER_STEP = 100
"""At most 0.4 s per step: one reference per step must come well within EGM's 1 s CommTimeout."""


@dataclass(frozen=True)
class PaintEnvConfig:
    """One painting task on the virtual controller.

    Attributes:
        part: the part: a built-in name of :mod:`twin.paint` (``flat_panel``, ``box``), a part
            folder or a mesh file (:mod:`twin.part`; its DFT map is one x-y map).
        scene: scene file under ``assets/irb52`` that holds this part.
        cell_mm: paint cell size of the environment's deposition [mm] (coarser than the
            2 mm of a rehearsal: the reward is evaluated every step).
        map_shape: (rows, cols) of the coarse DFT map per surface patch in the observation.
        brush: brush number the gun sprays with when the action switches it on.
        target_um: target dry-film thickness [um] (None: the part's coating spec NDFT).
        band_fraction: in-band means ``|DFT - target| <= band_fraction * target``.
        ticks_per_step: 4 ms controller ticks per environment step.
        episode_steps: steps before the episode is truncated.
        max_speed_mm_s: TCP speed [mm/s] of an action component of 1 (per axis).
        max_rate_deg_s: tilt rate [deg/s] of an angular action component of 1.
        max_tilt_deg: largest angle between the spray axis and the work object's -z [deg].
        workspace_mm: (min, max) corners the TCP target is clipped into [mm].
        keep_out_mm: (min, max) corners of a box the TCP target may not enter (None = none) [mm].
        start_min_mm: lower corner of the random start position [mm].
        start_max_mm: upper corner of the random start position [mm].
        goal_in_band_pct: the episode ends (terminated) once this share of the part is in band.
        overspray_weight: reward per 1 % of the part's target film volume sprayed off the part.
        time_penalty_per_s: reward lost per second of controller time.
        hold_penalty: reward lost per step whose target was held (unreachable, near a
            singularity or joint limit, keep-out box, tilt limit).
        fault_penalty: reward lost once when the controller stops with an error.

    """

    part: str = "flat_panel"
    scene: str = "scene.xml"
    cell_mm: float = 10.0
    map_shape: tuple[int, int] = (16, 12)
    brush: int = 2
    target_um: float | None = None
    band_fraction: float = 0.2
    ticks_per_step: int = 10
    episode_steps: int = 1000
    max_speed_mm_s: float = 500.0
    max_rate_deg_s: float = 45.0
    max_tilt_deg: float = 45.0
    workspace_mm: Box3 = ((-300.0, -300.0, 100.0), (1300.0, 1000.0, 600.0))
    keep_out_mm: Box3 | None = None
    start_min_mm: tuple[float, float, float] = (-200.0, -200.0, 200.0)
    start_max_mm: tuple[float, float, float] = (1200.0, 900.0, 300.0)
    goal_in_band_pct: float = 95.0
    overspray_weight: float = 1.0
    time_penalty_per_s: float = 0.5
    hold_penalty: float = 0.1
    fault_penalty: float = 10.0

    def __post_init__(self) -> None:
        positive = ("cell_mm", "target_um", "band_fraction", "max_speed_mm_s", "max_rate_deg_s")
        for name in positive:
            if getattr(self, name) is not None and not getattr(self, name) > 0:
                raise InvalidInputError(f"{name} = {getattr(self, name)!r}: must be > 0")
        if not 1 <= self.ticks_per_step <= MAX_TICKS_PER_STEP or self.episode_steps < 2:
            raise InvalidInputError(
                f"ticks_per_step = {self.ticks_per_step}, episode_steps = {self.episode_steps}: "
                f"allowed 1 .. {MAX_TICKS_PER_STEP} ticks per step and at least 2 steps"
            )
        if self.brush < 1:
            raise InvalidInputError(f"brush = {self.brush!r}: the spraying brush must be >= 1")
        if len(self.map_shape) != 2 or min(self.map_shape) < 1:
            raise InvalidInputError(f"map_shape = {self.map_shape!r}: expected (rows, cols) >= 1")
        if not 0 < self.max_tilt_deg < 170:
            raise InvalidInputError(f"max_tilt_deg = {self.max_tilt_deg!r}: allowed (0, 170)")
        if not 0 < self.goal_in_band_pct <= 100:
            raise InvalidInputError(f"goal_in_band_pct = {self.goal_in_band_pct!r}: (0, 100]")
        for name in ("overspray_weight", "time_penalty_per_s", "hold_penalty", "fault_penalty"):
            if not getattr(self, name) >= 0:
                raise InvalidInputError(f"{name} = {getattr(self, name)!r}: must be >= 0")
        boxes = [
            ("workspace_mm", self.workspace_mm),
            ("start", (self.start_min_mm, self.start_max_mm)),
        ]
        if self.keep_out_mm is not None:
            boxes.append(("keep_out_mm", self.keep_out_mm))
        for name, (low, high) in boxes:
            if (
                len(low) != 3
                or len(high) != 3
                or any(a >= b for a, b in zip(low, high, strict=True))
            ):
                raise InvalidInputError(f"{name}: min {low} must be below max {high} on x, y and z")
        lo, hi = self.workspace_mm
        inside = all(
            lo[i] <= self.start_min_mm[i] and self.start_max_mm[i] <= hi[i] for i in range(3)
        )
        if not inside:
            raise InvalidInputError(
                f"start box {self.start_min_mm} .. {self.start_max_mm} leaves the workspace "
                f"{lo} .. {hi}"
            )


FLAT_PANEL = PaintEnvConfig(target_um=30.0)
"""The flat panel (1000 x 700 mm) standing in front of the robot (``scene.xml``).

The task paints 30 um, not the panel's 25 um NDFT: brush 2's raster at 25 um would need
514 mm/s, beyond the action's 500 mm/s (``max_speed_mm_s``).
"""

BOX = PaintEnvConfig(
    part="box",
    scene="scene_box.xml",
    map_shape=(8, 6),
    max_tilt_deg=100.0,
    workspace_mm=((-350.0, -350.0, -250.0), (950.0, 750.0, 600.0)),
    keep_out_mm=((-100.0, -100.0, -400.0), (700.0, 500.0, 100.0)),
    start_min_mm=(-100.0, -100.0, 200.0),
    start_max_mm=(700.0, 500.0, 300.0),
)
"""The 600 x 400 x 300 mm box on its pallet (``scene_box.xml``): top and four sides painted."""
