"""A rerun 0.41 session log written to an ``.rrd`` file (headless: it never starts a viewer).

Entities (world in mm, z up; the work object carries its transform, so the part and the paths
are logged in work-object coordinates):

    world                        view coordinates (right-handed, z up)
    world/robot/<body>           body transforms on the timeline; geoms static as children
    world/booth/<geom>           static geoms of the world body (floor, stand)
    world/wobj                   static Transform3D T_world_wobj
    world/wobj/part              static Mesh3D geometry; vertex_colors (DFT) on the timeline
                                 (a mesh part: its own triangles, twin.viewer.mesh_part_display)
    world/wobj/tcp_path          LineStrips3D coloured by brush (also device_path)
    world/wobj/tcp               the gun: a point coloured by brush and an arrow along the spray
    plots/<name>                 Scalars, styled once (static) with SeriesLines
    events                       TextLog: recording start/stop, brush changes, reach warnings,
                                 controller errors

Time is the ``sim_time`` timeline (a duration in seconds); rerun's own ``log_time`` and
``log_tick`` timelines are disabled. Static data hides timed data of the *same* component
(docs/architecture.md §11), so static logs carry only geometry and styles; colours and poses are
timed. The file is written atomically when the log is closed
(:func:`twin.files.write_bytes_atomic`).
"""

import os
from pathlib import Path
from types import TracebackType

import mujoco
import numpy as np
import rerun as rr
from numpy.typing import ArrayLike, NDArray

from twin.exceptions import InvalidInputError
from twin.files import write_bytes_atomic
from twin.paint import Workpiece
from twin.pose import Pose
from twin.robot import RobotModel
from twin.rotations import quat_rotate
from twin.teach.recording_events import brush_switches
from twin.units import m_to_mm
from twin.viewer.colormap import NOT_PAINTED_RGB, brush_colors, dft_colors
from twin.viewer.geometry import body_name, geom_visuals, xyzw
from twin.viewer.mesh_part_display import MeshPartDisplay, mesh_part_display
from twin.viewer.workpiece_mesh import DEFAULT_DISPLAY_CELL_MM, DisplayMesh, display_mesh

FloatArray = NDArray[np.float64]

TIMELINE = "sim_time"
APPLICATION_ID = "paint_twin"
WORLD = "world"
ROBOT = "world/robot"
BOOTH = "world/booth"
WOBJ = "world/wobj"
PART = "world/wobj/part"
TCP = "world/wobj/tcp"
EVENTS = "events"
PATH_KINDS = ("tcp", "device")
SCALARS: dict[str, tuple[str, tuple[int, int, int]]] = {
    "tcp_speed_mm_s": ("TCP speed [mm/s]", (31, 119, 230)),
    "standoff_mm": ("standoff [mm]", (245, 130, 20)),
    "dft_mean_um": ("mean DFT [um]", (40, 170, 60)),
    "dft_cv": ("DFT CV", (150, 80, 200)),
    "coverage_pct": ("coverage [%]", (220, 50, 120)),
    "in_band_10_pct": ("in band +-10 % [%]", (20, 180, 190)),
    "egm_round_trip_ms": ("EGM round trip [ms]", (120, 120, 120)),
    "utilization_pct": ("utilisation [%]", (200, 160, 20)),
}
"""Known scalar series: name -> (label, colour). Other names are plotted with rerun's style."""
EVENT_LEVELS = ("TRACE", "DEBUG", "INFO", "WARN", "ERROR", "CRITICAL")
PATH_RADIUS_MM = 1.5
TCP_RADIUS_MM = 8.0
SPRAY_ARROW_MM = 120.0


def path_entity(kind: str) -> str:
    """Entity of a path kind (``tcp`` or ``device``).

    Raises:
        InvalidInputError: unknown kind.

    """
    if kind not in PATH_KINDS:
        raise InvalidInputError(f"path kind {kind!r}: expected one of {PATH_KINDS}")
    return f"{WOBJ}/{kind}_path"


def brush_strips(pos_mm: FloatArray, brush: NDArray[np.int64]) -> tuple[list, NDArray[np.uint8]]:
    """Split a path into strips of constant brush (sharing the switch points) and their colours."""
    if pos_mm.shape[0] == 0:
        return [], np.zeros((0, 3), np.uint8)
    starts = np.union1d(0, np.flatnonzero(brush_switches(brush)))  # a strip starts at sample 0
    ends = np.r_[starts[1:] + 1, pos_mm.shape[0]]
    ends = np.minimum(ends, pos_mm.shape[0])
    strips = [pos_mm[s:e] for s, e in zip(starts, ends, strict=True)]
    return strips, brush_colors(brush[starts])


class SessionLog:
    """Logs a painting session (robot, paths, paint, scalars, events) to an ``.rrd`` file."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        application_id: str = APPLICATION_ID,
        recording_id: str | None = None,
    ) -> None:
        """Start a recording that :meth:`close` writes to ``path`` (atomically)."""
        self.path = Path(path)
        self._rec = rr.RecordingStream(application_id, recording_id=recording_id)
        self._rec.set_log_time_enabled(False)
        self._rec.set_log_tick_enabled(False)
        self._stream = self._rec.binary_stream()
        self._closed = False
        self._mesh: DisplayMesh | MeshPartDisplay | None = None
        self._target_um = 0.0
        self._robot_bodies: tuple[int, ...] = ()
        self._styled: set[str] = set()
        self._rec.log(WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # ----------------------------------------------------------------- context
    def __enter__(self) -> "SessionLog":
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()

    def close(self) -> Path:
        """Flush everything and write the ``.rrd`` file (temp file + rename).

        Raises:
            OSError: the folder does not exist or is not writable.

        """
        if not self._closed:
            data = self._stream.read() or b""
            self._rec.disconnect()
            self._closed = True
            write_bytes_atomic(self.path, data)
        return self.path

    def discard(self) -> None:
        """Stop logging without writing a file."""
        if not self._closed:
            self._rec.disconnect()
            self._closed = True

    def _at(self, t_s: float) -> None:
        self._rec.set_time(TIMELINE, duration=float(t_s))

    # ------------------------------------------------------------------- robot
    def log_robot_model(self, robot: RobotModel, skip: tuple[str, ...] = ("workpiece",)) -> None:
        """Log the scene's geoms once (static): robot bodies and the booth's world geoms."""
        model = robot.model
        bodies: set[int] = set()
        for visual in geom_visuals(model, skip):
            if visual.body_id == 0:
                self._rec.log(f"{BOOTH}/{visual.name}", visual.archetype, static=True)
            else:
                entity = f"{ROBOT}/{body_name(model, visual.body_id)}/{visual.name}"
                self._rec.log(entity, visual.archetype, static=True)
                bodies.add(visual.body_id)
        self._robot_bodies = tuple(sorted(bodies))

    def log_robot_state(self, t_s: float, robot: RobotModel, data: mujoco.MjData) -> None:
        """Log the body transforms of one simulation state (call :meth:`log_robot_model` first)."""
        self._at(t_s)
        for b in self._robot_bodies:
            self._rec.log(
                f"{ROBOT}/{body_name(robot.model, b)}",
                rr.Transform3D(
                    translation=m_to_mm(data.xpos[b]),
                    quaternion=rr.Quaternion(xyzw=xyzw(data.xquat[b])),
                ),
            )

    def log_robot_trajectory(self, t_s: ArrayLike, robot: RobotModel, q_rad: ArrayLike) -> None:
        """Log body transforms for joint positions (T, 6) [rad] at times (T,) [s], as columns.

        Raises:
            InvalidInputError: mismatched shapes.

        """
        t = np.asarray(t_s, dtype=np.float64)
        q = np.asarray(q_rad, dtype=np.float64)
        if t.ndim != 1 or q.shape != (t.size, 6):
            raise InvalidInputError(f"robot trajectory: t_s {t.shape} and q_rad {q.shape}")
        data = robot.make_data()
        pos = np.empty((t.size, len(self._robot_bodies), 3))
        quat = np.empty((t.size, len(self._robot_bodies), 4))
        bodies = list(self._robot_bodies)
        for k in range(t.size):
            robot.set_joint_positions(data, q[k])
            pos[k] = data.xpos[bodies]
            quat[k] = data.xquat[bodies]
        times = [rr.TimeColumn(TIMELINE, duration=t)]
        for i, b in enumerate(bodies):
            self._rec.send_columns(
                f"{ROBOT}/{body_name(robot.model, b)}",
                indexes=times,
                columns=rr.Transform3D.columns(
                    translation=m_to_mm(pos[:, i]), quaternion=xyzw(quat[:, i])
                ),
            )

    # --------------------------------------------------------------- workpiece
    def log_workpiece(
        self,
        workpiece: Workpiece,
        T_world_wobj: Pose,
        target_um: float,
        display_cell_mm: float = DEFAULT_DISPLAY_CELL_MM,
    ) -> DisplayMesh | MeshPartDisplay:
        """Log the work-object frame and the part's mesh geometry (static), unpainted at t = 0.

        An analytic part is shown on blocks of about ``display_cell_mm``
        (:func:`twin.viewer.workpiece_mesh.display_mesh`), a mesh part as its own triangles
        refined to that size within the vertex budget
        (:func:`twin.viewer.mesh_part_display.mesh_part_display`).

        Raises:
            InvalidInputError: ``target_um`` is not > 0 or ``display_cell_mm`` is not > 0.

        """
        dft_colors(0.0, target_um)  # validates the target before anything is logged
        mesh = (
            display_mesh(workpiece, display_cell_mm)
            if workpiece.mesh is None
            else mesh_part_display(workpiece, display_cell_mm)
        )
        self._mesh, self._target_um = mesh, float(target_um)
        self._rec.log(
            WOBJ,
            rr.Transform3D(
                translation=T_world_wobj.pos, quaternion=rr.Quaternion(xyzw=xyzw(T_world_wobj.q))
            ),
            static=True,
        )
        self._rec.log(
            PART,
            rr.Mesh3D(
                vertex_positions=mesh.vertices_mm,
                vertex_normals=mesh.normals,
                triangle_indices=mesh.triangles,
            ),
            static=True,
        )
        self.log_dft(0.0, np.zeros(workpiece.cell_count))
        return mesh

    def log_dft(self, t_s: float, dft_um: ArrayLike) -> None:
        """Colour the part by its film (N,) [um] at ``t_s`` (call :meth:`log_workpiece` first).

        Raises:
            InvalidInputError: no workpiece logged yet, or not one value per cell.

        """
        if self._mesh is None:
            raise InvalidInputError("log_dft: call log_workpiece first")
        colors = dft_colors(self._mesh.vertex_values(np.asarray(dft_um)), self._target_um)
        colors[~self._mesh.painted] = NOT_PAINTED_RGB
        self._at(t_s)
        self._rec.log(PART, rr.Mesh3D.from_fields(vertex_colors=colors))

    # ------------------------------------------------------------------- paths
    def log_path(self, t_s: float, pos_mm: ArrayLike, brush: ArrayLike, kind: str = "tcp") -> None:
        """Log a path so far (M, 3) [mm, work object] as strips coloured by brush, at ``t_s``.

        Raises:
            InvalidInputError: unknown kind or mismatched shapes.

        """
        entity = path_entity(kind)
        pos = np.asarray(pos_mm, dtype=np.float64)
        b = np.asarray(brush, dtype=np.int64)
        if pos.ndim != 2 or pos.shape[1] != 3 or b.shape != (pos.shape[0],):
            raise InvalidInputError(f"log_path: pos_mm {pos.shape} and brush {b.shape}")
        strips, colors = brush_strips(pos, b)
        self._at(t_s)
        self._rec.log(entity, rr.LineStrips3D(strips, colors=colors, radii=PATH_RADIUS_MM))

    def log_tcp_trajectory(
        self, t_s: ArrayLike, pos_mm: ArrayLike, quat: ArrayLike, brush: ArrayLike
    ) -> None:
        """Log the gun (TCP point and spray arrow, coloured by brush) at times (T,), as columns."""
        t = np.asarray(t_s, dtype=np.float64)
        pos = np.asarray(pos_mm, dtype=np.float64).reshape(-1, 3)
        axis = quat_rotate(np.asarray(quat, dtype=np.float64).reshape(-1, 4), (0.0, 0.0, 1.0))
        colors = brush_colors(np.asarray(brush))
        times = [rr.TimeColumn(TIMELINE, duration=t)]
        self._rec.send_columns(
            f"{TCP}/point",
            indexes=times,
            columns=rr.Points3D.columns(
                positions=pos, colors=colors, radii=np.full(t.size, TCP_RADIUS_MM)
            ),
        )
        self._rec.send_columns(
            f"{TCP}/spray",
            indexes=times,
            columns=rr.Arrows3D.columns(origins=pos, vectors=SPRAY_ARROW_MM * axis, colors=colors),
        )

    # ---------------------------------------------------------- scalars, events
    def _style(self, name: str) -> str:
        entity = f"plots/{name}"
        if name not in self._styled:
            label, color = SCALARS.get(name, (name, None))
            style = (
                rr.SeriesLines(names=label, colors=color) if color else rr.SeriesLines(names=label)
            )
            self._rec.log(entity, style, static=True)
            self._styled.add(name)
        return entity

    def log_scalar(self, name: str, t_s: float, value: float) -> None:
        """Log one value of the scalar series ``name`` (see :data:`SCALARS`) at ``t_s``."""
        entity = self._style(name)
        self._at(t_s)
        self._rec.log(entity, rr.Scalars(float(value)))

    def log_scalars(self, name: str, t_s: ArrayLike, values: ArrayLike) -> None:
        """Log a whole scalar series (T,) at times (T,) as one column; NaNs are left out.

        Raises:
            InvalidInputError: mismatched shapes.

        """
        t = np.asarray(t_s, dtype=np.float64)
        v = np.asarray(values, dtype=np.float64)
        if t.ndim != 1 or v.shape != t.shape:
            raise InvalidInputError(f"log_scalars {name}: t_s {t.shape} and values {v.shape}")
        keep = np.isfinite(v)
        entity = self._style(name)
        self._rec.send_columns(
            entity,
            indexes=[rr.TimeColumn(TIMELINE, duration=t[keep])],
            columns=rr.Scalars.columns(scalars=v[keep]),
        )

    def log_event(self, t_s: float, text: str, level: str = "INFO") -> None:
        """Log an event (recording start/stop, brush change, reach warning, controller error).

        Raises:
            InvalidInputError: unknown level (see :data:`EVENT_LEVELS`).

        """
        if level not in EVENT_LEVELS:
            raise InvalidInputError(f"event level {level!r}: expected one of {EVENT_LEVELS}")
        self._at(t_s)
        self._rec.log(EVENTS, rr.TextLog(text, level=level))
