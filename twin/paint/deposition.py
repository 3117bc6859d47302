"""Streaming spray deposition: dry-film thickness per cell from (t_s, TCP pose, brush) samples.

``Deposition(workpiece, brushes)`` accumulates; call :meth:`Deposition.add` with one sample or
arrays of samples (time [s], TCP position [mm] and quaternion (w, x, y, z) in the work object,
brush number, 0 = off). Samples are buffered and evaluated in batches; reading ``dft_um``,
``volumes``, ``timing`` or calling ``score`` first evaluates what is pending. The path between two
samples is interpolated and resampled (:mod:`twin.paint.sampling`), every node deposits
``dt * rate`` by the projection law (:mod:`twin.paint.projection`) on the cells its footprint
support can reach (:mod:`twin.paint.spray_region`), with occlusion for concave parts
(:mod:`twin.paint.occlusion`); a mesh part's cells take :mod:`twin.paint.mesh_deposition` (with
occlusion by ray casting). Flat patches of convex parts take an exact-to-discretisation fast
path (:mod:`twin.paint.planar_convolution`); their nodes are kept (per patch and brush) until the
film is read or ``DepositionSettings.max_deferred_nodes`` pile up, so a stream fed in small
batches is grouped and convolved as one.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.paint.accounting import SprayTiming, VolumeAccount
from twin.paint.brushes import BRUSH_OFF, Brush, BrushTable
from twin.paint.gun_samples import GunSamples
from twin.paint.mesh_deposition import MESH_OCCLUSION_ENGINES, MeshDeposition
from twin.paint.occlusion import visible_mask
from twin.paint.planar_convolution import PlanarConvolver
from twin.paint.sampling import SprayNodes, spray_nodes
from twin.paint.score import PaintScore, compute_score
from twin.paint.spray_region import cell_bounds, outline_directions
from twin.paint.surfaces import PlanarPatch
from twin.paint.windowed_rate import WindowedRate
from twin.paint.workpieces import Workpiece
from twin.pose import Pose
from twin.rotations import quat_to_matrix
from twin.units import mm3_to_ml, mm_to_um
from twin.validation import DEFAULT_QUAT_TOLERANCE

FloatArray = NDArray[np.float64]

DEFAULT_MAX_STEP_FRACTION = 0.15
DEFAULT_BATCH_SAMPLES = 4096
OCCLUSION_BLOCK_NODES = 32
DEFAULT_MAX_DEFERRED_NODES = 1 << 16


@dataclass(frozen=True)
class DepositionSettings:
    """Numerical settings of the deposition.

    Attributes:
        max_step_fraction: the hit point moves at most this fraction of the footprint's smallest
            support semi-axis (3 sigma for a Gaussian) between evaluations.
        batch_samples: samples buffered before they are evaluated.
        planar_fast_path: use the convolution fast path on flat patches of convex parts.
        max_deferred_nodes: flat-patch nodes kept for one convolution (until the film is read)
            before they are deposited anyway; 1 deposits every batch at once.
        mesh_occlusion: how a mesh part decides which lit cells the gun sees: ``"embree"`` or
            ``"mujoco"`` ray casting, or the analytic parts' ``"depth_buffer"``.

    """

    max_step_fraction: float = DEFAULT_MAX_STEP_FRACTION
    batch_samples: int = DEFAULT_BATCH_SAMPLES
    planar_fast_path: bool = True
    max_deferred_nodes: int = DEFAULT_MAX_DEFERRED_NODES
    mesh_occlusion: str = "embree"

    def __post_init__(self) -> None:
        if not 0 < self.max_step_fraction <= 1:
            raise InvalidInputError(
                f"max_step_fraction = {self.max_step_fraction}: must be in (0, 1]"
            )
        if self.batch_samples < 1:
            raise InvalidInputError(f"batch_samples = {self.batch_samples}: must be >= 1")
        if self.max_deferred_nodes < 1:
            raise InvalidInputError(f"max_deferred_nodes = {self.max_deferred_nodes}: must be >= 1")
        if self.mesh_occlusion not in MESH_OCCLUSION_ENGINES:
            raise InvalidInputError(
                f"mesh_occlusion = {self.mesh_occlusion!r}: must be one of "
                f"{', '.join(MESH_OCCLUSION_ENGINES)}"
            )


class Deposition:
    """Accumulates dry-film thickness on a workpiece from a stream of gun samples."""

    def __init__(
        self,
        workpiece: Workpiece,
        brushes: BrushTable,
        settings: DepositionSettings | None = None,
    ) -> None:
        """Start an empty (unpainted) session on ``workpiece`` with the brush table."""
        self.workpiece = workpiece
        self.brushes = brushes
        self.settings = settings or DepositionSettings()
        top = max(brushes.brushes) + 1
        self._step_mm = np.ones(top)
        self._standoff_mm = np.ones(top)
        for number, brush in brushes.brushes.items():
            self._step_mm[number] = self.settings.max_step_fraction * brush.support_min_semi_axis_mm
            self._standoff_mm[number] = brush.standoff_mm
        self._dft_mm = np.zeros(workpiece.cell_count)
        self._windows = [WindowedRate(p) for p in workpiece.patches]
        self._mesh = (
            None
            if workpiece.mesh is None
            else MeshDeposition(workpiece.mesh, self.settings.mesh_occlusion)
        )
        fast = self.settings.planar_fast_path and not workpiece.concave
        self._convolvers = {
            k: PlanarConvolver(p)
            for k, p in enumerate(workpiece.patches)
            if fast and isinstance(p, PlanarPatch)
        }
        self._deferred: dict[
            tuple[int, Brush], list[tuple[FloatArray, FloatArray, FloatArray]]
        ] = {}
        self._deferred_count = 0
        self._pending: list[tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64]]] = []
        self._pending_count = 0
        self._rows: list[tuple[float, ...]] = []
        self._last: tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64]] | None = None
        self._first_t_s: float | None = None
        self._samples = 0
        self._triggers = 0
        self._sprayed_mm3 = 0.0
        self._solids_mm3 = 0.0
        self._depositable_mm3 = 0.0
        self._gun_on_s = 0.0
        self._off_part_s = 0.0

    # ------------------------------------------------------------------ input
    def add(self, t_s: ArrayLike, pos_mm: ArrayLike, quat: ArrayLike, brush: ArrayLike) -> None:
        """Add one sample (scalar t, (3,), (4,), int) or N samples ((N,), (N, 3), (N, 4), (N,)).

        ``brush`` applies from this sample until the next one.

        Raises:
            InvalidInputError: wrong shapes, non-finite values, non-unit quaternions, time going
                backwards, or a brush that is neither 0 nor in the table; nothing is added.

        """
        if np.ndim(t_s) == 0 and np.ndim(brush) == 0:
            self._add_one(t_s, pos_mm, quat, brush)
            return
        t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
        pos = np.asarray(pos_mm, dtype=np.float64)
        q = np.asarray(quat, dtype=np.float64)
        b_raw = np.atleast_1d(np.asarray(brush))
        n = t.shape[0]
        if pos.shape == (3,) and q.shape == (4,):
            pos, q = pos[None, :], q[None, :]
        if t.ndim != 1 or pos.shape != (n, 3) or q.shape != (n, 4):
            raise InvalidInputError(
                f"add: expected t_s (N,), pos_mm (N, 3), quat (N, 4), brush (N,); got shapes "
                f"{np.shape(t_s)}, {np.shape(pos_mm)}, {np.shape(quat)}, {np.shape(brush)}"
            )
        if b_raw.shape != (n,):
            raise InvalidInputError(f"add: brush shape {b_raw.shape}, expected ({n},)")
        for name, arr in (("t_s", t), ("pos_mm", pos), ("quat", q)):
            if not np.isfinite(arr).all():
                bad = np.argwhere(~np.isfinite(arr))
                raise InvalidInputError(f"add: {name} of sample {bad[0][0]} is not finite")
        norm = np.linalg.norm(q, axis=1)
        bad_q = np.flatnonzero(np.abs(1.0 - norm) > DEFAULT_QUAT_TOLERANCE)
        if bad_q.size:
            raise InvalidInputError(
                f"add: quat of sample {bad_q[0]} has norm {norm[bad_q[0]]:.9g}; "
                "it must be a unit quaternion (w, x, y, z)"
            )
        b = b_raw.astype(np.int64)
        if np.any(b != b_raw):
            raise InvalidInputError("add: brush numbers must be integers")
        self.brushes.check_numbers(b)
        previous_t = self._latest_t()
        back = np.flatnonzero(np.diff(np.r_[previous_t if previous_t is not None else t[0], t]) < 0)
        if back.size:
            raise InvalidInputError(f"add: time goes backwards at sample {back[0]}")
        self._pack_rows()
        self._pending.append((t, pos, q / norm[:, None], b))
        self._pending_count += n
        if self._pending_count >= self.settings.batch_samples:
            self._evaluate()

    def _add_one(
        self, t_s: ArrayLike, pos_mm: ArrayLike, quat: ArrayLike, brush: ArrayLike
    ) -> None:
        """One sample, validated with plain floats (the 4 ms tick of the virtual controller)."""
        try:
            t = float(t_s)  # type: ignore[arg-type]
            pos = [float(v) for v in pos_mm]  # type: ignore[union-attr]
            q = [float(v) for v in quat]  # type: ignore[union-attr]
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"add: expected t_s, pos_mm (3,), quat (4,): {exc}") from exc
        if len(pos) != 3 or len(q) != 4:
            raise InvalidInputError(
                f"add: expected t_s, pos_mm (3,), quat (4,), brush; got {len(pos)} position and "
                f"{len(q)} quaternion values"
            )
        for name, values in (("t_s", [t]), ("pos_mm", pos), ("quat", q)):
            if not all(math.isfinite(v) for v in values):
                raise InvalidInputError(f"add: {name} of sample 0 is not finite")
        norm = math.sqrt(sum(v * v for v in q))
        if abs(1.0 - norm) > DEFAULT_QUAT_TOLERANCE:
            raise InvalidInputError(
                f"add: quat of sample 0 has norm {norm:.9g}; "
                "it must be a unit quaternion (w, x, y, z)"
            )
        number = int(brush)  # type: ignore[arg-type]
        if number != brush:
            raise InvalidInputError("add: brush numbers must be integers")
        if number != BRUSH_OFF and number not in self.brushes.brushes:
            self.brushes.get(number)
        previous = self._latest_t()
        if previous is not None and t < previous:
            raise InvalidInputError(
                f"add: time goes backwards at sample 0 ({t} s after {previous} s)"
            )
        self._rows.append((t, *pos, *(v / norm for v in q), float(number)))
        self._pending_count += 1
        if self._pending_count >= self.settings.batch_samples:
            self._evaluate()

    def _pack_rows(self) -> None:
        """Move single samples added one by one into the pending batches (keeping order)."""
        if self._rows:
            rows = np.array(self._rows)
            self._rows.clear()
            self._pending.append(
                (rows[:, 0], rows[:, 1:4], rows[:, 4:8], rows[:, 8].astype(np.int64))
            )

    def add_pose(self, t_s: float, pose: Pose, brush: int) -> None:
        """Add one sample given as a :class:`twin.pose.Pose` (``T_wobj_tcp``).

        Raises:
            InvalidInputError: as :meth:`add`.

        """
        self.add(t_s, pose.pos, pose.q, brush)

    def _latest_t(self) -> float | None:
        if self._rows:
            return self._rows[-1][0]
        if self._pending:
            return float(self._pending[-1][0][-1])
        return None if self._last is None else float(self._last[0][-1])

    def flush(self) -> None:
        """Evaluate every pending sample now (the film is complete afterwards)."""
        self._evaluate()
        self._deposit_deferred()

    def _evaluate(self) -> None:
        """Turn the pending samples into nodes and deposit them (flat patches: defer them)."""
        self._pack_rows()
        if not self._pending:
            return
        t, pos, q, b = (np.concatenate(parts) for parts in zip(*self._pending, strict=True))
        self._pending.clear()
        self._pending_count = 0
        if self._first_t_s is None:
            self._first_t_s = float(t[0])
        self._samples += t.shape[0]
        prev_brush = BRUSH_OFF if self._last is None else int(self._last[3][-1])
        self._triggers += int(np.count_nonzero((b != BRUSH_OFF) & (np.r_[prev_brush, b[:-1]] == 0)))
        if self._last is not None:
            t, pos, q, b = (
                np.concatenate((a, c)) for a, c in zip(self._last, (t, pos, q, b), strict=True)
            )
        self._last = (t[-1:], pos[-1:], q[-1:], b[-1:])
        dt = np.diff(t)
        on = b[:-1] != BRUSH_OFF
        self._gun_on_s += float(dt[on].sum())
        nodes = spray_nodes(t, pos, q, b, self._step_mm, self._standoff_mm)
        self._deposit(nodes)
        if self._deferred_count >= self.settings.max_deferred_nodes:
            self._deposit_deferred()

    # ------------------------------------------------------------- deposition
    def _deposit(self, nodes: SprayNodes) -> None:
        if len(nodes) == 0:
            return
        rot = quat_to_matrix(nodes.quat)
        axis = rot[:, :, 2]
        off_part = ~self.workpiece.ray_hits(nodes.pos_mm, axis)
        self._off_part_s += float(nodes.dt_s[off_part].sum())
        for number in np.unique(nodes.brush):
            brush = self.brushes.get(int(number))
            sel = nodes.brush == number
            dt = nodes.dt_s[sel]
            self._sprayed_mm3 += brush.flow_mm3_s * float(dt.sum())
            self._solids_mm3 += brush.solids_rate_mm3_s * float(dt.sum())
            self._depositable_mm3 += brush.deposit_rate_mm3_s * float(dt.sum())
            self._deposit_brush(brush, nodes.pos_mm[sel], rot[sel], dt)

    def _deposit_brush(
        self, brush: Brush, pos: FloatArray, rot: FloatArray, dt: FloatArray
    ) -> None:
        if self._mesh is not None:
            self._mesh.deposit(brush, pos, rot, dt, self._dft_mm)
            return
        if self.workpiece.concave:
            dirs = outline_directions(brush, rot)
            bounds = [cell_bounds(p, pos, dirs) for p in self.workpiece.patches]
            self._deposit_occluded(brush, pos, rot, dt, bounds)
            return
        dirs = None
        for k in range(len(self.workpiece.patches)):
            if k in self._convolvers:
                self._deferred.setdefault((k, brush), []).append((pos, rot, dt))
                self._deferred_count += pos.shape[0]
                continue
            if dirs is None:
                dirs = outline_directions(brush, rot)
            self._deposit_direct(k, brush, pos, rot, dirs, dt)

    def _deposit_deferred(self) -> None:
        """Deposit the flat-patch nodes kept so far: convolution, direct for the rest."""
        offsets = self.workpiece.patch_offsets
        for (k, brush), parts in self._deferred.items():
            pos, rot, dt = (np.concatenate(c) for c in zip(*parts, strict=True))
            dirs = outline_directions(brush, rot)
            grid = self._dft_mm[offsets[k] : offsets[k + 1]].reshape(
                self.workpiece.patches[k].shape
            )
            todo = self._convolvers[k].deposit(brush, pos, rot, dirs, dt, grid)
            if todo.size:
                self._deposit_direct(k, brush, pos[todo], rot[todo], dirs[todo], dt[todo])
        self._deferred.clear()
        self._deferred_count = 0

    def _deposit_direct(
        self,
        k: int,
        brush: Brush,
        pos: FloatArray,
        rot: FloatArray,
        dirs: FloatArray,
        dt: FloatArray,
    ) -> None:
        """Evaluate nodes cell by cell on patch ``k`` (windows around each footprint)."""
        patch = self.workpiece.patches[k]
        offsets = self.workpiece.patch_offsets
        grid = self._dft_mm[offsets[k] : offsets[k + 1]].reshape(patch.shape)
        bounds = cell_bounds(patch, pos, dirs)
        for chunk in self._windows[k].films(brush, pos, rot, dt, bounds):
            w1, w2 = chunk.film_mm.shape[1:]
            corners = zip(chunk.i0.tolist(), chunk.j0.tolist(), strict=True)
            for e, (i0, j0) in enumerate(corners):
                grid[i0 : i0 + w1, j0 : j0 + w2] += chunk.film_mm[e]

    def _deposit_occluded(
        self,
        brush: Brush,
        pos: FloatArray,
        rot: FloatArray,
        dt: FloatArray,
        bounds: list[NDArray[np.int64]],
    ) -> None:
        cell_mm = float(np.sqrt(np.median(self.workpiece.areas_mm2)))
        offsets = self.workpiece.patch_offsets
        h = brush.standoff_mm
        for first in range(0, pos.shape[0], OCCLUSION_BLOCK_NODES):
            block = np.arange(first, min(first + OCCLUSION_BLOCK_NODES, pos.shape[0]))
            parts = []
            for k, patch in enumerate(self.workpiece.patches):
                n2 = patch.shape[1]
                for chunk in self._windows[k].films(
                    brush, pos[block], rot[block], dt[block], bounds[k][block], keep_geometry=True
                ):
                    lit = chunk.film_mm > 0
                    e, a, b = np.nonzero(lit)
                    cell = offsets[k] + (chunk.i0[e] + a) * n2 + chunk.j0[e] + b
                    local = chunk.local_mm[:, lit]  # type: ignore[index]
                    facing = chunk.facing_mm[e, a]  # type: ignore[index]
                    parts.append((chunk.nodes[e], cell, chunk.film_mm[lit], *local, facing))
            if not parts:
                continue
            columns = zip(*parts, strict=True)
            node, cell, film, lx, ly, axial, facing = (np.concatenate(c) for c in columns)
            distance = np.sqrt(lx * lx + ly * ly + axial * axial)
            scale = h / axial
            seen = visible_mask(
                node, lx * scale, ly * scale, distance, facing / distance, axial, h, cell_mm
            )
            self._dft_mm += np.bincount(cell[seen], weights=film[seen], minlength=self._dft_mm.size)

    # ----------------------------------------------------------------- output
    @property
    def dft_mm(self) -> FloatArray:
        """Dry-film thickness per cell (N,) [mm] (a copy)."""
        self.flush()
        return self._dft_mm.copy()

    @property
    def dft_um(self) -> FloatArray:
        """Dry-film thickness per cell (N,) [um] (a copy)."""
        return mm_to_um(self.dft_mm)

    @property
    def volumes(self) -> VolumeAccount:
        """Sprayed, depositable and deposited volumes so far [ml]."""
        self.flush()
        return VolumeAccount(
            sprayed_ml=float(mm3_to_ml(self._sprayed_mm3)),
            sprayed_solids_ml=float(mm3_to_ml(self._solids_mm3)),
            depositable_ml=float(mm3_to_ml(self._depositable_mm3)),
            deposited_ml=float(
                mm3_to_ml(np.einsum("i,i->", self._dft_mm, self.workpiece.areas_mm2))
            ),
        )

    @property
    def timing(self) -> SprayTiming:
        """Cycle time, gun-on time, off-part time and trigger count so far."""
        self.flush()
        last = self._latest_t()
        cycle = 0.0 if last is None or self._first_t_s is None else last - self._first_t_s
        return SprayTiming(
            cycle_time_s=cycle,
            gun_on_s=self._gun_on_s,
            gun_on_off_part_s=self._off_part_s,
            triggers=self._triggers,
            samples=self._samples,
        )

    def score(
        self,
        target_um: float,
        *,
        path_points: int | None = None,
        reach_violations: int = 0,
        singularity_events: int = 0,
        egm_stops: int = 0,
        seed: int | None = None,
    ) -> PaintScore:
        """The paint-quality score (docs/architecture.md §5) for a target DFT [um].

        ``path_points`` defaults to the number of samples added; the robot-side counts
        (reach violations, singularity events, EGM stops) come from the caller.

        Raises:
            InvalidInputError: ``target_um`` is not > 0 or a count is negative.

        """
        timing = self.timing
        return compute_score(
            workpiece=self.workpiece,
            dft_um=self.dft_um,
            volumes=self.volumes,
            timing=timing,
            target_um=target_um,
            brush_table=self.brushes.name,
            path_points=timing.samples if path_points is None else path_points,
            reach_violations=reach_violations,
            singularity_events=singularity_events,
            egm_stops=egm_stops,
            seed=seed,
        )


def deposit_recording(
    recording: GunSamples,
    workpiece: Workpiece,
    brushes: BrushTable,
    settings: DepositionSettings | None = None,
) -> Deposition:
    """Replay a whole recorded gun path (a recording, any :class:`GunSamples`) onto ``workpiece``.

    Raises:
        InvalidInputError: the path uses a brush that is not in the table, or its arrays are
            malformed (as :meth:`Deposition.add`).

    """
    deposition = Deposition(workpiece, brushes, settings)
    deposition.add(recording.t_s, recording.pos_mm, recording.quat, recording.brush)
    deposition.flush()
    return deposition
