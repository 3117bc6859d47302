"""Ray casting against a workpiece's triangle mesh: first hits and blocked segments.

Two engines answer the same questions for rays in the work-object frame [mm]
(docs/architecture.md §9, "meshes"): :class:`EmbreeRays` (Intel Embree through ``embreex``,
single precision, the mesh shifted to its bounding-box centre so the coordinates stay small)
and :class:`MujocoRays` (MuJoCo's own ``mj_multiRay`` on a model holding the mesh as a geom,
built with ``mujoco.MjSpec``, in metres). Faces are two-sided for both: a ray is blocked by the
back of a face as much as by its front. A segment is blocked when something lies on it closer
than ``length - SEGMENT_END_MM`` (the segment ends on the cell it paints, whose own face must not
block it).
"""

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

SEGMENT_END_MM = 0.01
MM_PER_M = 1000.0


class RayEngine(Protocol):
    """Ray queries against one triangle mesh (work-object frame, mm)."""

    name: str
    thread_safe: bool

    def blocked(
        self, origins_mm: FloatArray, dirs: FloatArray, lengths_mm: FloatArray
    ) -> BoolArray:
        """Whether each segment ``origin + t dir`` (0 < t < length - SEGMENT_END_MM) meets a face.

        Args:
            origins_mm: segment starts (R, 3) [mm].
            dirs: unit directions (R, 3).
            lengths_mm: segment lengths (R,) [mm].

        """
        ...


class EmbreeRays:
    """Embree's BVH over the mesh (``embreex``); its queries may run in several threads."""

    name = "embree"
    thread_safe = True

    def __init__(self, vertices_mm: FloatArray, faces: IntArray) -> None:
        """Build the scene (vertices (V, 3) [mm], faces (F, 3))."""
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        low, high = vertices_mm.min(axis=0), vertices_mm.max(axis=0)
        self._centre = 0.5 * (low + high)
        self._scene = rtcore_scene.EmbreeScene()
        TriangleMesh(
            scene=self._scene,
            vertices=np.ascontiguousarray(vertices_mm - self._centre, dtype=np.float32),
            indices=np.ascontiguousarray(faces, dtype=np.int32),
        )

    def _shifted(self, origins_mm: FloatArray, dirs: FloatArray) -> tuple[NDArray, NDArray]:
        return (
            np.ascontiguousarray(origins_mm - self._centre, dtype=np.float32),
            np.ascontiguousarray(dirs, dtype=np.float32),
        )

    def blocked(
        self, origins_mm: FloatArray, dirs: FloatArray, lengths_mm: FloatArray
    ) -> BoolArray:
        """Segments that meet a face before their end (embree's any-hit query)."""
        if origins_mm.shape[0] == 0:
            return np.zeros(0, dtype=bool)
        ends = np.maximum(lengths_mm - SEGMENT_END_MM, 0.0).astype(np.float32)
        origins, directions = self._shifted(origins_mm, dirs)
        return self._scene.run(origins, directions, dists=ends, query="OCCLUDED") == 0

    def first_faces(self, origins_mm: FloatArray, dirs: FloatArray) -> IntArray:
        """The first face each ray (R, 3) meets, -1 for none."""
        if origins_mm.shape[0] == 0:
            return np.zeros(0, dtype=np.int64)
        return self._scene.run(*self._shifted(origins_mm, dirs)).astype(np.int64)


class MujocoRays:
    """MuJoCo's ray casting (``mj_multiRay``: one origin, many directions) on the mesh as a geom."""

    name = "mujoco"
    thread_safe = False  # one MjData serves every query: kept to one thread

    def __init__(self, vertices_mm: FloatArray, faces: IntArray) -> None:
        """Compile a model whose world body holds the mesh (vertices (V, 3) [mm], faces (F, 3))."""
        import mujoco

        self._mujoco = mujoco
        spec = mujoco.MjSpec()
        mesh = spec.add_mesh()
        mesh.name = "workpiece"
        mesh.uservert = (np.asarray(vertices_mm, float) / MM_PER_M).ravel().tolist()
        mesh.userface = np.asarray(faces, np.int64).ravel().tolist()
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        geom = spec.worldbody.add_geom()
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = "workpiece"
        geom.contype = geom.conaffinity = 0  # rays only: no convex hull (a flat part has none)
        self._model = spec.compile()
        self._data = mujoco.MjData(self._model)
        mujoco.mj_kinematics(self._model, self._data)

    def blocked(
        self, origins_mm: FloatArray, dirs: FloatArray, lengths_mm: FloatArray
    ) -> BoolArray:
        """Segments that meet a face before their end: one ``mj_multiRay`` per run of one origin."""
        count = origins_mm.shape[0]
        blocked = np.zeros(count, dtype=bool)
        if count == 0:
            return blocked
        starts = np.flatnonzero(np.r_[True, np.any(origins_mm[1:] != origins_mm[:-1], axis=1)])
        ends = np.r_[starts[1:], count]
        cutoff_m = float(lengths_mm.max()) / MM_PER_M
        for first, stop in zip(starts.tolist(), ends.tolist(), strict=True):
            n = stop - first
            geom = np.zeros(n, np.int32)
            dist_m = np.zeros(n)
            self._mujoco.mj_multiRay(
                self._model,
                self._data,
                origins_mm[first] / MM_PER_M,
                np.ascontiguousarray(dirs[first:stop]).ravel(),
                None,
                1,
                -1,
                geom,
                dist_m,
                None,
                n,
                cutoff_m,
            )
            limit_mm = lengths_mm[first:stop] - SEGMENT_END_MM
            blocked[first:stop] = (geom >= 0) & (dist_m * MM_PER_M < limit_mm)
        return blocked
