"""Thesis Fig. 4.3(a): the per-slice mean restitution that the unbounded study plots for U1 is
Σe/count over the collisions with their contact point in each slice (docs/physics.md §4.4)."""
import numpy as np
import pytest

from granflow.analysis.collisions import CollisionProfiles
from granflow.reproduction.unbounded import slice_e_figure


def test_slice_e_figure_plots_the_per_slice_collision_mean(tmp_path):
    L = (1.0, 1.0, 2.0)
    cp = CollisionProfiles(4, L, 0.1, shear_rate=2.0)
    # slice k (width 0.5) holds collisions with e = 0.90 + 0.01 k and 0.92 + 0.01 k, in two windows
    # of 1 and 3 collisions per slice: exact mean per slice (0.90 + 3 * 0.92)/4 + 0.01 k
    zs = np.array([0.25, 0.75, 1.25, 1.75])
    k = np.arange(4)
    cp.compute(zs, np.ones(4), 0.90 + 0.01 * k, 1.0)
    cp.compute(np.repeat(zs, 3), np.ones(12), np.repeat(0.92 + 0.01 * k, 3), 1.0)
    z, e, overall = slice_e_figure(cp, tmp_path / "e.png", 0.942)
    assert z == pytest.approx([0.125, 0.375, 0.625, 0.875], abs=1e-12)
    assert e == pytest.approx((0.90 + 3 * 0.92) / 4 + 0.01 * k, abs=1e-12)
    assert overall == pytest.approx(np.mean((0.90 + 3 * 0.92) / 4 + 0.01 * k), abs=1e-12)
    assert (tmp_path / "e.png").stat().st_size > 5_000
