"""Replay a whole Recording into a :class:`SessionLog`: robot, gun, path, paint, scalars, events.

The recording's TCP path (work object) is painted onto the part with :mod:`twin.paint` in
keyframes; at every keyframe the part colours, the path so far and the DFT statistics are
logged. The robot follows the recording: its joints when it has them (online recordings),
otherwise the closed-form IK solution nearest to the previous display tick (offline ones) for
the scene's gun, so the gun drawn in the booth follows the painted path (a recording made with
another tool logs a warning); a pose without a solution inside the joint limits keeps the last
configuration and logs a reach warning. Display rates are bounded so that a long recording
stays a small file:

* robot and gun at ``display_rate_hz`` (default 25 Hz);
* part colours, path and DFT statistics every ``keyframe_s`` (default 0.5 s, at most
  :data:`MAX_KEYFRAMES` keyframes);
* the path decimated to at most :data:`MAX_PATH_POINTS` points;
* TCP speed and standoff at full resolution (one column each).
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from twin.compare.events import brush_events
from twin.paint import (
    BrushTable,
    Deposition,
    MeshSurface,
    PaintScore,
    Workpiece,
    load_brush_table,
)
from twin.paint.coating_spec import spec_for_part
from twin.paint.score import COVERAGE_FRACTION_OF_TARGET
from twin.part import PartDefinition, as_definition
from twin.pose import Pose
from twin.robot import RobotModel, booth_scene, get_variant, load_robot, nearest_ik
from twin.rotations import quat_rotate
from twin.teach.recording import Recording
from twin.units import deg_to_rad, m_to_mm
from twin.viewer.session import SessionLog

FloatArray = NDArray[np.float64]

DEFAULT_DISPLAY_RATE_HZ = 25.0
DEFAULT_KEYFRAME_S = 0.5
MAX_KEYFRAMES = 120
MAX_PATH_POINTS = 5000


@dataclass(frozen=True)
class ReplayResult:
    """What a replay painted and logged.

    Attributes:
        deposition: the paint on the part after the whole recording.
        score: its score at the target DFT.
        keyframes: number of DFT keyframes logged.
        display_ticks: number of robot/gun poses logged.
        reach_warnings: display ticks whose pose had no IK solution within the limits.

    """

    deposition: Deposition
    score: PaintScore
    keyframes: int
    display_ticks: int
    reach_warnings: int


def tcp_speed_mm_s(t_s: FloatArray, pos_mm: FloatArray) -> FloatArray:
    """TCP speed [mm/s] per sample (backward difference; the first sample copies the second)."""
    if t_s.size < 2:
        return np.zeros(t_s.size)
    dt = np.diff(t_s)
    step = np.linalg.norm(np.diff(pos_mm, axis=0), axis=1)
    speed = np.divide(step, dt, out=np.full(dt.shape, np.nan), where=dt > 0)
    return np.r_[speed[0], speed]


def _mesh_standoff_mm(mesh: MeshSurface, pos_mm: FloatArray, axis: FloatArray) -> FloatArray:
    """Distance [mm] along the spray axis to the first face it meets, either side (NaN: none)."""
    face = mesh.rays.first_faces(pos_mm, axis)
    hit = np.flatnonzero(face >= 0)
    normal = mesh.face_normals[face[hit]]
    corner = mesh.vertices_mm[mesh.faces[face[hit], 0]]
    along = np.einsum("ij,ij->i", axis[hit], normal)
    across = np.einsum("ij,ij->i", corner - pos_mm[hit], normal)
    distance = np.full(pos_mm.shape[0], np.nan)
    distance[hit] = np.divide(across, along, out=np.full(hit.size, np.nan), where=along != 0)
    return distance


def standoff_mm(workpiece: Workpiece, pos_mm: FloatArray, axis: FloatArray) -> FloatArray:
    """Distance [mm] along the spray axis from the TCP to the part's surface (NaN on a miss)."""
    if workpiece.mesh is not None:
        return _mesh_standoff_mm(workpiece.mesh, pos_mm, axis)
    best = np.full(pos_mm.shape[0], np.inf)
    for patch in workpiece.patches:
        hit, fi, fj = patch.ray_cell_coords(pos_mm, axis)
        n1, n2 = patch.shape
        i, j = np.rint(fi).astype(np.int64), np.rint(fj).astype(np.int64)
        inside = hit & (i >= 0) & (i < n1) & (j >= 0) & (j < n2)
        centres = patch.cell_grid()[0]
        k = np.flatnonzero(inside)
        along = np.einsum("ij,ij->i", centres[i[k], j[k]] - pos_mm[k], axis[k])
        best[k] = np.minimum(best[k], along)
    return np.where(np.isfinite(best), best, np.nan)


def film_stats(workpiece: Workpiece, dft_um: FloatArray, target_um: float) -> dict[str, float]:
    """Keyframe statistics of a film [um]: ``dft_mean_um``, ``dft_cv``, ``coverage_pct``.

    The area-weighted definitions of :mod:`twin.paint.score` over the cells to be painted,
    without its percentiles (which sort every cell and would dominate a replay's time).
    """
    mask = workpiece.paint_mask
    film, area = dft_um[mask], workpiece.areas_mm2[mask]
    total = float(area.sum())
    mean = float(film @ area) / total
    std = float(np.sqrt(max(float((film - mean) ** 2 @ area) / total, 0.0)))
    covered = film >= COVERAGE_FRACTION_OF_TARGET * target_um
    return {
        "dft_mean_um": mean,
        "dft_cv": std / mean if mean > 0 else 0.0,
        "coverage_pct": 100.0 * float(area[covered].sum()) / total,
    }


def _display_indices(t_s: FloatArray, rate_hz: float) -> NDArray[np.int64]:
    """Sample indices at ``rate_hz`` (last sample at or before each tick) plus the last."""
    ticks = np.arange(t_s[0], t_s[-1], 1.0 / rate_hz)
    idx = np.searchsorted(t_s, ticks, side="right") - 1
    return np.unique(np.r_[np.maximum(idx, 0), t_s.size - 1])


def _scene_pose(robot: RobotModel) -> Pose:
    data = robot.make_data()
    pos_m, quat = robot.site_pose_m(data, "base")
    return Pose.from_arrays(m_to_mm(pos_m), quat, "T_world_base")


def _same_pose(a: Pose, b: Pose, tol_mm: float = 1e-3, tol_quat: float = 1e-6) -> bool:
    dq = min(np.abs(a.q - b.q).max(), np.abs(a.q + b.q).max())
    return bool(np.abs(a.pos - b.pos).max() <= tol_mm and dq <= tol_quat)


def _joints_rad(
    recording: Recording, robot: RobotModel, idx: NDArray[np.int64], session: SessionLog
) -> tuple[FloatArray, int]:
    """Joint positions [rad] at the display samples and the number of unreachable ones."""
    if recording.joints_deg is not None:
        return deg_to_rad(recording.joints_deg[idx]), 0
    tool = robot.tool
    if not _same_pose(recording.meta.tool, tool.tframe):
        session.log_event(
            float(recording.t_s[0]),
            f"tool: the recording's TCP {recording.meta.tool_name!r} differs from the scene's "
            f"{tool.name!r}; the robot is shown holding the scene's gun on the recorded path",
            "WARN",
        )
    wobj = recording.meta.wobj
    q = np.empty((idx.size, 6))
    seed = np.asarray(robot.home_q_rad)
    failures = 0
    failing = False
    for k, i in enumerate(idx):
        T_base_tcp = wobj.compose(Pose.from_arrays(recording.pos_mm[i], recording.quat[i]))
        solution = nearest_ik(T_base_tcp, seed, robot.variant, tool)
        if solution is None:
            failures += 1
            if not failing:
                session.log_event(
                    float(recording.t_s[i]),
                    f"reach: TCP pose at t = {recording.t_s[i]:.3f} s has no IK solution inside "
                    "the joint limits (robot held at its last pose)",
                    "WARN",
                )
        else:
            seed = np.asarray(solution.q_rad)
        failing = solution is None
        q[k] = seed
    return q, failures


def _log_events(session: SessionLog, recording: Recording) -> None:
    t0, t1 = float(recording.t_s[0]), float(recording.t_s[-1])
    session.log_event(t0, f"recording start ({recording.meta.mode}, {len(recording)} samples)")
    events = brush_events(recording.t_s, recording.brush)
    for t, number in zip(events.t_s, events.brush, strict=True):
        session.log_event(float(t), "brush off" if number == 0 else f"brush {number} on")
    session.log_event(t1, f"recording stop ({t1 - t0:.3f} s)")


def log_recording(
    session: SessionLog,
    recording: Recording,
    part: "str | PartDefinition | Workpiece",
    *,
    target_um: float | None = None,
    brushes: BrushTable | None = None,
    robot: RobotModel | None = None,
    display_rate_hz: float = DEFAULT_DISPLAY_RATE_HZ,
    keyframe_s: float = DEFAULT_KEYFRAME_S,
) -> ReplayResult:
    """Log a whole recording replayed on ``part`` (see the module docstring).

    Args:
        session: the log to write into.
        recording: the recording (TCP poses in the work object).
        part: the part (a built-in name, a part folder or mesh file, or its definition: then
            in its booth) or a workpiece (in the booth of its name).
        target_um: target DFT [um] of the colour scale and the score (None: the part's
            coating spec NDFT).
        brushes: brush table (default ``assets/brushes.toml``).
        robot: the robot scene (default: the booth of the part, the recording's variant).
        display_rate_hz: robot and gun display rate [Hz].
        keyframe_s: interval between DFT keyframes [s].

    Raises:
        InvalidInputError: unknown part, a brush outside the table, bad rates or target.

    """
    brushes = brushes or load_brush_table()
    if isinstance(part, Workpiece):
        workpiece, scene, booth = part, booth_scene(part.name), None
        target_um = spec_for_part(workpiece.name, target_um).ndft_um
    else:
        definition = as_definition(part)
        workpiece, scene, booth = definition.workpiece(), definition.scene, definition.geometry
        target_um = definition.resolved_target_um(target_um)
    if robot is None:
        robot = load_robot(scene, get_variant(recording.meta.robot), booth)
    t, pos, quat, brush = recording.t_s, recording.pos_mm, recording.quat, recording.brush
    duration = float(t[-1] - t[0])
    keyframe_s = max(keyframe_s, duration / MAX_KEYFRAMES)

    session.log_robot_model(robot)
    T_world_wobj = _scene_pose(robot).compose(recording.meta.wobj)
    session.log_workpiece(workpiece, T_world_wobj, target_um)
    _log_events(session, recording)

    idx = _display_indices(t, display_rate_hz)
    q, failures = _joints_rad(recording, robot, idx, session)
    session.log_robot_trajectory(t[idx], robot, q)
    session.log_tcp_trajectory(t[idx], pos[idx], quat[idx], brush[idx])

    axis = quat_rotate(quat, (0.0, 0.0, 1.0))  # the spray leaves along TCP +z
    session.log_scalars("tcp_speed_mm_s", t, tcp_speed_mm_s(t, pos))
    session.log_scalars("standoff_mm", t, standoff_mm(workpiece, pos, axis))

    deposition = Deposition(workpiece, brushes)
    stride = max(1, math.ceil(len(recording) / MAX_PATH_POINTS))
    ends = np.searchsorted(t, np.arange(t[0] + keyframe_s, t[-1], keyframe_s), side="right")
    ends = np.unique(np.r_[ends, t.size])
    start = 0
    for end in ends:
        deposition.add(t[start:end], pos[start:end], quat[start:end], brush[start:end])
        start = end
        t_k = float(t[end - 1])
        session.log_dft(t_k, deposition.dft_um)
        shown = np.unique(np.r_[np.arange(0, end, stride), end - 1])
        session.log_path(t_k, pos[shown], brush[shown])
        for key, value in film_stats(workpiece, deposition.dft_um, target_um).items():
            session.log_scalar(key, t_k, value)
    return ReplayResult(
        deposition=deposition,
        score=deposition.score(target_um, seed=recording.meta.seed),
        keyframes=int(ends.size),
        display_ticks=int(idx.size),
        reach_warnings=failures,
    )
