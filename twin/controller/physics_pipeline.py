"""Programmed motion's physics in a worker thread, in order, a little behind the controller.

Without an EGM link nothing reads the measured joints tick by tick: the programmed path gives
the references, the paint gun needs the measured TCP only when the film is read. So a lockstep
program run queues its ticks here and MuJoCo steps them in a worker thread (``mujoco.rollout``
releases the interpreter lock) while the controller runs RAPID and plans the next moves. The
worker steps the same MjData in the order the ticks were queued, so the measured joints are
bit for bit those of stepping each tick at once; :meth:`PhysicsPipeline.collect` hands them
over, with the times and brushes queued alongside, whenever the controller needs them.
"""

import weakref
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
from numpy.typing import NDArray

from twin.controller.physics import ArmPhysics

FloatArray = NDArray[np.float64]
# Queued ticks are handed to the worker in jobs of at least this many (fewer hand-overs).
_JOB_TICKS = 1024


class PhysicsPipeline:
    """Ticks of programmed motion queued for one :class:`ArmPhysics`, stepped by one worker.

    Not thread-safe: one owner (the controller's tick loop, under its lock) queues and
    collects. While work is queued, nothing else may step or read the physics' MjData.
    """

    def __init__(self, physics: ArmPhysics) -> None:
        """Queue ticks for ``physics``; the worker thread starts with the first job."""
        self._physics = physics
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="irc5-physics")
        # A controller dropped without shutdown() must not leave its worker thread behind.
        weakref.finalize(self, self._worker.shutdown, wait=False)
        self._jobs: list[tuple[Future[FloatArray], FloatArray, NDArray[np.int64]]] = []
        self._refs: list[FloatArray] = []
        self._speeds: list[FloatArray] = []
        self._times: list[FloatArray] = []
        self._brushes: list[NDArray[np.int64]] = []
        self._queued = 0

    @property
    def idle(self) -> bool:
        """True when nothing is queued or being stepped."""
        return not self._jobs and not self._queued

    def add(
        self,
        q_ref_rad: FloatArray,
        speed_ref_rad_s: FloatArray,
        times_s: FloatArray,
        brushes: NDArray[np.int64],
    ) -> None:
        """Queue ticks: references ``(n, 6)`` [rad], speeds [rad/s], end times [s], brushes."""
        self._refs.append(q_ref_rad)
        self._speeds.append(speed_ref_rad_s)
        self._times.append(times_s)
        self._brushes.append(brushes)
        self._queued += q_ref_rad.shape[0]
        if self._queued >= _JOB_TICKS:
            self._submit()

    def collect(self) -> tuple[FloatArray, FloatArray, NDArray[np.int64]] | None:
        """Step everything queued and wait: (end times [s], measured joints [rad], brushes).

        Returns None when nothing was queued since the last call. The physics' MjData is the
        controller's again afterwards.
        """
        self._submit()
        if not self._jobs:
            return None
        jobs, self._jobs = self._jobs, []
        measured = [future.result() for future, _, _ in jobs]
        return (
            np.concatenate([times for _, times, _ in jobs]),
            np.concatenate(measured),
            np.concatenate([brushes for _, _, brushes in jobs]),
        )

    def close(self) -> None:
        """Finish the queued work and stop the worker."""
        self.collect()
        self._worker.shutdown(wait=True)

    def _submit(self) -> None:
        if not self._queued:
            return
        refs, speeds = np.concatenate(self._refs), np.concatenate(self._speeds)
        times, brushes = np.concatenate(self._times), np.concatenate(self._brushes)
        for queue in (self._refs, self._speeds, self._times, self._brushes):
            queue.clear()
        self._queued = 0
        future = self._worker.submit(self._physics.step_ticks, refs, speeds)
        self._jobs.append((future, times, brushes))
