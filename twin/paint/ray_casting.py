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

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

SEGMENT_END_MM = 0.01
# Rays per embree call of one thread: large enough that the GIL-free loop dominates.
THREAD_RAYS = 1 << 15
RAY_THREADS = max(1, min(2, os.cpu_count() or 1))
MM_PER_M = 1000.0


@cache
def _pool() -> ThreadPoolExecutor:
    """The threads every embree scene shares (embree's queries are thread-safe)."""
    return ThreadPoolExecutor(RAY_THREADS, thread_name_prefix="embree")


class RayEngine(Protocol):
    """Ray queries against one triangle mesh (work-object frame, mm)."""

    name: str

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
    """Embree's BVH over the mesh (``embreex``), queried from up to ``RAY_THREADS`` threads."""

    name = "embree"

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

    def _run(self, origins_mm: FloatArray, dirs: FloatArray, call: Callable) -> list:
        """Apply ``call(origins32, dirs32, rows)`` to slices of the rays, in threads."""
        origins = np.ascontiguousarray(origins_mm - self._centre, dtype=np.float32)
        directions = np.ascontiguousarray(dirs, dtype=np.float32)
        slices = [slice(s, s + THREAD_RAYS) for s in range(0, origins.shape[0], THREAD_RAYS)]
        if RAY_THREADS < 2 or len(slices) < 2:
            return [call(origins[s], directions[s], s) for s in slices]
        return list(_pool().map(lambda s: call(origins[s], directions[s], s), slices))

    def blocked(
        self, origins_mm: FloatArray, dirs: FloatArray, lengths_mm: FloatArray
    ) -> BoolArray:
        """Segments that meet a face before their end (embree's any-hit query)."""
        ends = np.maximum(lengths_mm - SEGMENT_END_MM, 0.0).astype(np.float32)
        parts = self._run(
            origins_mm,
            dirs,
            lambda o, d, s: self._scene.run(o, d, dists=ends[s], query="OCCLUDED") == 0,
        )
        return np.concatenate(parts) if parts else np.zeros(0, dtype=bool)

    def first_faces(self, origins_mm: FloatArray, dirs: FloatArray) -> IntArray:
        """The first face each ray (R, 3) meets, -1 for none."""
        parts = self._run(origins_mm, dirs, lambda o, d, s: self._scene.run(o, d))
        return np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)


class MujocoRays:
    """MuJoCo's ray casting (``mj_multiRay``: one origin, many directions) on the mesh as a geom."""

    name = "mujoco"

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
