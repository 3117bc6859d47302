"""The flat-patch fast path: groups split into clusters of hits, each convolved on its own."""

import numpy as np
import pytest

from tests.paint.conftest import DOWN
from twin.paint.planar_convolution import PlanarConvolver, hit_clusters
from twin.paint.projection import surface_rate_mm_s
from twin.paint.spray_region import outline_directions
from twin.paint.workpieces import flat_panel
from twin.rotations import quat_to_matrix

H = 250.0


def test_hit_clusters_split_where_the_gap_exceeds_the_kernel_width():
    fi = np.array([5.0, 300.0, 6.0, 301.0, 7.0, 150.0])
    fj = np.array([1.0, 1.0, 90.0, 2.0, 3.0, 2.0])
    clusters = hit_clusters(fi, fj, 100.0, 50.0)
    assert [c.tolist() for c in clusters] == [[0, 4], [2], [5], [1, 3]]
    together = hit_clusters(fi, fj, 1000.0, 1000.0)
    assert len(together) == 1 and together[0].tolist() == list(range(6))


def test_far_apart_stroke_ends_are_convolved_per_cluster_like_the_direct_law(brushes):
    """Two columns of nodes at opposite ends of a panel (a raster's stroke ends, one attitude)."""
    part = flat_panel()
    (patch,) = part.patches
    brush = brushes.get(2)
    rng = np.random.default_rng(3)
    y = np.linspace(60.0, 640.0, 20)
    x = np.concatenate((np.full(20, 40.0), np.full(20, 960.0))) + rng.uniform(-3.0, 3.0, 40)
    pos = np.column_stack((x, np.tile(y, 2), np.full(40, H - 0.6)))
    rot = np.tile(quat_to_matrix(DOWN), (40, 1, 1))
    dt = rng.uniform(0.01, 0.03, 40)
    grid = np.zeros(patch.shape)
    left = PlanarConvolver(patch).deposit(brush, pos, rot, outline_directions(brush, rot), dt, grid)
    # One FFT over the whole panel would cost more than the direct law; two small ones do not.
    assert left.size == 0
    centres, normals, _ = patch.cell_grid()
    expected = sum(
        dt[e] * surface_rate_mm_s(centres, normals, pos[e], rot[e], brush) for e in range(40)
    )
    assert np.abs(grid - expected).max() <= 5e-3 * expected.max()
    assert grid.sum() == pytest.approx(expected.sum(), rel=1e-3)
