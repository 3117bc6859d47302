"""Fast path for flat patches: deposit = kernel (*) dwell impulses, by FFT.

On a plane, the film left by a gun depends only on the gun's height above the plane and its
orientation relative to the plane; moving the gun parallel to the plane shifts it. Nodes are
grouped by (height, relative orientation) quantised to ``HEIGHT_STEP_MM`` / ``ANGLE_STEP_DEG``
(the representative pose is the quantisation centre; the hit point stays exact, so only the
footprint shape is approximated, by well under 1 %). The nodes left ungrouped (a gun whose
attitude wobbles from sample to sample) are grouped a second time in coarser bins
(``COARSE_HEIGHT_STEP_MM`` / ``COARSE_ANGLE_STEP_DEG``) with the group's dwell-weighted mean
pose as the representative, so the shape errors of the members (a fraction of a percent) have
both signs and average out. A group of at least ``MIN_GROUP_NODES`` nodes is split into
clusters of hit points whose kernel windows do not overlap (the stroke ends of a raster on
both sides of a panel are two clusters, not one FFT over the whole panel); for each cluster
whose direct evaluation would cost more than the FFTs, the dwell times are spread bilinearly
onto the cell grid at the spray-axis hit points and convolved (FFT, no wrap-around) with the
group's projection-law kernel, evaluated once on cell offsets. Smaller groups and cones that do not
close on the plane are returned to the caller for direct evaluation (the exact reference,
``DepositionSettings(planar_fast_path=False)``). The patch must not be shadowed by other
surfaces (convex parts only).
"""

import math

import numpy as np
from numpy.typing import NDArray

from twin.paint.brushes import Brush
from twin.paint.projection import surface_rate_mm_s
from twin.paint.spray_region import MARGIN_CELLS, outline_directions
from twin.paint.surfaces import PlanarPatch
from twin.rotations import matrix_to_quat, quat_normalize, quat_to_matrix
from twin.units import deg_to_rad

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

HEIGHT_STEP_MM = 0.5
ANGLE_STEP_DEG = 0.25
MIN_GROUP_NODES = 32
# Cost of one padded FFT cell (three real 2-D FFTs) in direct cell evaluations (measured ~2.6).
FFT_CELL_COST = 3.0
ANGLE_STEP_RAD = float(deg_to_rad(ANGLE_STEP_DEG))
# Second pass over the nodes left ungrouped (a wobbling gun): coarser bins, mean pose.
COARSE_HEIGHT_STEP_MM = 2.0
COARSE_ANGLE_STEP_DEG = 1.0
COARSE_ANGLE_STEP_RAD = float(deg_to_rad(COARSE_ANGLE_STEP_DEG))


def fast_length(n: int) -> int:
    """Smallest 5-smooth integer (2^a 3^b 5^c) >= n, a fast FFT length."""
    best = 1 << max(0, (n - 1).bit_length())
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            p = p35
            while p < n:
                p *= 2
            best = min(best, p)
            p35 *= 3
        p5 *= 5
    return best


def _split(coord: FloatArray, members: IntArray, gap: float) -> list[IntArray]:
    """``members`` split where their sorted ``coord`` jumps by more than ``gap`` (index order)."""
    order = members[np.argsort(coord[members], kind="stable")]
    cuts = np.flatnonzero(np.diff(coord[order]) > gap) + 1
    if cuts.size == 0:
        return [members]
    return [np.sort(part) for part in np.split(order, cuts)]


def hit_clusters(fi: FloatArray, fj: FloatArray, gap_i: float, gap_j: float) -> list[IntArray]:
    """Clusters of points (continuous cell coords) separated by more than the gaps, per axis.

    The points are split along i, then each part along j; every cluster lists its indices in
    increasing order, and a single cluster is ``arange(n)``.
    """
    clusters = []
    for part in _split(fi, np.arange(fi.size), gap_i):
        clusters += _split(fj, part, gap_j)
    return clusters


def _canonical_quat(q: FloatArray) -> FloatArray:
    """Sign-fix quaternions so their largest-magnitude component is positive."""
    big = np.take_along_axis(q, np.argmax(np.abs(q), axis=1)[:, None], axis=1)
    return np.where(big < 0, -q, q)


class PlanarConvolver:
    """Convolution deposition on one flat patch."""

    def __init__(self, patch: PlanarPatch) -> None:
        """Prepare the patch frame and grid."""
        self.patch = patch
        self.frame = patch.frame
        self.origin = np.asarray(patch.origin_mm, float)
        self.d1, self.d2 = patch.cell_size_mm
        self.shape = patch.shape

    def deposit(
        self,
        brush: Brush,
        pos: FloatArray,
        rot: FloatArray,
        dirs: FloatArray,
        dt: FloatArray,
        grid: FloatArray,
    ) -> IntArray:
        """Add the film of the groupable nodes to ``grid`` (n1, n2) [mm].

        Args:
            brush: the active brush.
            pos: TCP positions (E, 3) [mm] in the work object.
            rot: TCP rotation matrices (E, 3, 3).
            dirs: support-outline ray directions (E, K, 3) in the work object.
            dt: node durations (E,) [s].
            grid: this patch's film thickness [mm], updated in place.

        Returns:
            The indices of the nodes left for direct evaluation.

        """
        everything = np.arange(pos.shape[0])
        if pos.shape[0] < MIN_GROUP_NODES:
            return everything
        rel_pos = (pos - self.origin) @ self.frame
        rel_rot = np.matmul(self.frame.T, rot)
        height = rel_pos[:, 2]
        closed = (height > 0) & np.all(dirs @ self.frame[:, 2] < -1e-9, axis=1)
        axis = rel_rot[:, :, 2]
        t = np.where(closed, height / np.where(closed, -axis[:, 2], 1.0), 0.0)
        hit = rel_pos[:, :2] + t[:, None] * axis[:, :2]
        quat = _canonical_quat(matrix_to_quat(rel_rot))
        done = np.zeros(pos.shape[0], dtype=bool)
        closed_nodes = np.flatnonzero(closed)
        for height_step, angle_step_rad, mean_pose in (
            (HEIGHT_STEP_MM, ANGLE_STEP_RAD, False),
            (COARSE_HEIGHT_STEP_MM, COARSE_ANGLE_STEP_RAD, True),
        ):
            cand = closed_nodes[~done[closed_nodes]]
            if cand.size < MIN_GROUP_NODES:
                break
            # A quaternion component moves by half the rotation angle.
            qkey = np.round(quat[cand] / (angle_step_rad / 2.0)).astype(np.int64)
            hkey = np.round(height[cand] / height_step).astype(np.int64)
            uniq, inverse, counts = np.unique(
                np.column_stack((hkey, qkey)), axis=0, return_inverse=True, return_counts=True
            )
            inverse = inverse.reshape(-1)
            for g in np.flatnonzero(counts >= MIN_GROUP_NODES):
                members = cand[inverse == g]
                if mean_pose:  # the dwell-weighted mean pose of the group
                    w = dt[members] / dt[members].sum()
                    group_height = float(w @ height[members])
                    group_quat = quat_normalize(w @ quat[members])
                else:  # the quantisation centre
                    group_height = uniq[g, 0] * height_step
                    group_quat = quat_normalize(uniq[g, 1:] * (angle_step_rad / 2.0))
                done[members] = self._convolve_group(
                    brush, group_height, group_quat, hit[members], dt[members], grid
                )
        return everything[~done]

    def _kernel(
        self, brush: Brush, height: float, quat: FloatArray
    ) -> tuple[FloatArray, int, int] | None:
        """Film rate [mm/s] on cell offsets around the axis hit point, and its half sizes.

        Args:
            brush: the active brush.
            height: gun height above the plane [mm].
            quat: gun orientation relative to the patch frame (w, x, y, z).

        """
        rot = quat_to_matrix(quat)
        axis = rot[:, 2]
        dirs = outline_directions(brush, rot[None])[0]
        if height <= 0 or axis[2] >= -1e-9 or np.any(dirs[:, 2] >= -1e-9):
            return None
        gun = -(height / -axis[2]) * axis
        reach = gun[None, :2] + (height / -dirs[:, 2])[:, None] * dirs[:, :2]
        m1 = math.ceil(np.abs(reach[:, 0]).max() / self.d1) + MARGIN_CELLS
        m2 = math.ceil(np.abs(reach[:, 1]).max() / self.d2) + MARGIN_CELLS
        u = np.arange(-m1, m1 + 1) * self.d1
        v = np.arange(-m2, m2 + 1) * self.d2
        centres = np.zeros((u.size, v.size, 3))
        centres[..., 0] = u[:, None]
        centres[..., 1] = v[None, :]
        normals = np.zeros_like(centres)
        normals[..., 2] = 1.0
        return surface_rate_mm_s(centres, normals, gun, rot, brush), m1, m2

    def _convolve_group(
        self,
        brush: Brush,
        height: float,
        quat: FloatArray,
        hit: FloatArray,
        dt: FloatArray,
        grid: FloatArray,
    ) -> BoolArray:
        """Deposit one group by convolution, cluster by cluster; which members were done.

        A cluster is left (False) when direct evaluation is cheaper; every member is left when
        the kernel's cone does not close on the plane.
        """
        kernel = self._kernel(brush, height, quat)
        if kernel is None:
            return np.zeros(hit.shape[0], dtype=bool)
        k, m1, m2 = kernel
        fi = hit[:, 0] / self.d1 - 0.5
        fj = hit[:, 1] / self.d2 - 0.5
        done = np.zeros(hit.shape[0], dtype=bool)
        spectra: dict[tuple[int, int], NDArray[np.complex128]] = {}
        for members in hit_clusters(fi, fj, 2 * m1 + 2, 2 * m2 + 2):
            done[members] = self._convolve_cluster(
                (k, m1, m2), spectra, fi[members], fj[members], dt[members], grid
            )
        return done

    def _convolve_cluster(
        self,
        kernel: tuple[FloatArray, int, int],
        spectra: dict[tuple[int, int], NDArray[np.complex128]],
        fi: FloatArray,
        fj: FloatArray,
        dt: FloatArray,
        grid: FloatArray,
    ) -> bool:
        """Convolve dwell impulses at cell coords (fi, fj) [s] with the kernel into ``grid``.

        Args:
            kernel: film rate on cell offsets [mm/s] and its half sizes (m1, m2).
            spectra: the kernel's spectra by FFT size, shared by the clusters of a group.
            fi: continuous row coordinates of the hit points.
            fj: continuous column coordinates of the hit points.
            dt: dwell of each hit [s].
            grid: this patch's film thickness [mm], updated in place.

        Returns:
            False (nothing done) when direct evaluation is cheaper than the FFTs.

        """
        k, m1, m2 = kernel
        n1, n2 = self.shape
        i0 = np.floor(fi).astype(np.int64)
        j0 = np.floor(fj).astype(np.int64)
        wi, wj = fi - i0, fj - j0
        a = max(0, int(i0.min()) - m1)
        b = min(n1, int(i0.max()) + 2 + m1)
        c = max(0, int(j0.min()) - m2)
        d = min(n2, int(j0.max()) + 2 + m2)
        if a >= b or c >= d:
            return True  # every hit is beyond the kernel's reach of the patch
        rows, cols = b - a + 2 * m1, d - c + 2 * m2
        size = (fast_length(rows), fast_length(cols))
        if fi.shape[0] * k.size < FFT_CELL_COST * size[0] * size[1]:
            return False
        impulses = np.zeros(rows * cols)
        base_i, base_j = i0 - (a - m1), j0 - (c - m2)
        for di, wdi in ((0, 1.0 - wi), (1, wi)):
            for dj, wdj in ((0, 1.0 - wj), (1, wj)):
                ii, jj = base_i + di, base_j + dj
                ok = (ii >= 0) & (ii < rows) & (jj >= 0) & (jj < cols)
                np.add.at(impulses, ii[ok] * cols + jj[ok], (dt * wdi * wdj)[ok])
        if size not in spectra:
            spectra[size] = np.fft.rfft2(k, size)
        spectrum = np.fft.rfft2(impulses.reshape(rows, cols), size) * spectra[size]
        film = np.fft.irfft2(spectrum, size)[2 * m1 : rows, 2 * m2 : cols]
        grid[a:b, c:d] += np.maximum(film, 0.0)
        return True
