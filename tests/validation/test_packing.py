"""Dense packings: Lubachevsky–Stillinger compression and the crystal-plus-fluid start."""
from __future__ import annotations

import math

import freud
import numpy as np
import pytest
from scipy.spatial import cKDTree

from granflow.assembly import initial_state
from granflow.builders.packing import fcc_slab, packing
from granflow.builders.shear_cell import start_fluid_phi
from granflow.config import load_case
from granflow.engine import check_no_overlap

pytestmark = pytest.mark.slow


def _q6(points, box, n_neighbours=12):
    """Per-particle Steinhardt Q6 over the 12 nearest neighbours (freud)."""
    ql = freud.order.Steinhardt(6)
    ql.compute((box, points), neighbors={"num_neighbors": n_neighbours})
    return ql.particle_order


def test_packing_reaches_060_without_overlap_and_has_a_split_second_peak():
    """N = 9679 compressed to φ = 0.60 in a periodic box: no overlap, and g(r) shows the split
    second peak of a dense random packing (maxima near √3 σ and 2σ, a dip between them)."""
    N, phi = 9679, 0.60
    L = np.ones(3)
    sigma = (6 * phi / (math.pi * N)) ** (1 / 3)
    r = packing(N, L, sigma, np.random.default_rng(2))
    check_no_overlap(r, L, sigma * (1 - 1e-9))
    assert N * math.pi * sigma ** 3 / 6 == pytest.approx(0.60, rel=1e-12)
    rdf = freud.density.RDF(bins=150, r_max=2.5 * sigma)
    rdf.compute((freud.box.Box.cube(1.0), r - 0.5))
    x = rdf.bin_centers / sigma
    g = rdf.rdf

    def peak(lo, hi):
        sel = (x > lo) & (x < hi)
        return g[sel].max()

    first_sub, dip, second_sub = peak(1.65, 1.8), g[(x > 1.8) & (x < 1.95)].min(), peak(1.95, 2.1)
    assert first_sub > 1.15 * dip and second_sub > 1.15 * dip
    assert g[(x > 1.0) & (x < 1.03)].max() > 4  # the contact peak of a dense packing


def test_packing_reaches_063():
    N, phi = 4000, 0.63
    L = np.ones(3)
    sigma = (6 * phi / (math.pi * N)) ** (1 / 3)
    r = packing(N, L, sigma, np.random.default_rng(3))
    check_no_overlap(r, L, sigma * (1 - 1e-9))


@pytest.mark.parametrize("orientation", ["100", "111"])
def test_fcc_slab_has_the_q6_of_fcc(orientation):
    """Interior sites of an fcc slab have Q6 = 0.5745 (the fcc value, docs/physics.md §6) within 0.005."""
    L = (1.0, 1.0)
    sigma = 0.0378
    sites, phi, nn = fcc_slab(L, sigma, 0.1, 0.4, 0.62, orientation)
    assert nn > sigma and 0.55 < phi < 0.70
    box = freud.box.Box(1.0, 1.0, 2.0)
    q6 = _q6(sites - [0.5, 0.5, 1.0], box)
    inner = (sites[:, 2] > 0.1 + 2 * nn) & (sites[:, 2] < sites[:, 2].max() - 2 * nn)
    assert inner.sum() > 500
    assert np.mean(q6[inner]) == pytest.approx(0.5745, abs=0.005)


def test_crystal_fluid_start_of_db7():
    """DB7's start: an fcc (100) slab in 0.26 ≤ z ≤ 0.45 and a compressed fluid, overlapping
    nothing (each other, the hemispheres, the plates)."""
    case = load_case("DB7")
    r, v, omega, inv_mass, box, info, _ = initial_state(case, np.random.default_rng(7))
    sigma = case.sigma
    N = case.N
    assert len(r) == N + 800 and np.all(inv_mass[N:] == 0)
    assert info["crystal_sites"] == 4536 and info["crystal_phi"] == pytest.approx(0.659, abs=1e-3)
    assert 0.45 < info["fluid_phi"] < 0.52
    # the geometry alone gives the fluid φ the built start reports (the fluid-density
    # calibration of the dense study solves this for the mean φ)
    ini = case.initial
    assert info["fluid_phi"] == pytest.approx(start_fluid_phi(
        N, case.L, sigma, ini.crystal_z, ini.crystal_phi, ini.crystal_orientation), rel=1e-12)
    mob = r[:N]
    assert mob[:, 2].min() >= sigma / 2 * (1 - 1e-9) and mob[:, 2].max() <= 0.5 - sigma / 2 * (
        1 - 1e-9)
    pts = r.copy()
    pts[:, 2] += 1.0  # non-periodic z: pad
    tree = cKDTree(np.c_[np.mod(pts[:, :2], 1.0), pts[:, 2]], boxsize=[1.0, 1.0, 10.0])
    pairs = tree.query_pairs(sigma * (1 - 1e-9), output_type="ndarray")
    # only hemisphere–hemisphere pairs may be closer than σ (none are, for an irregular wall)
    assert not np.any((pairs[:, 0] < N) | (pairs[:, 1] < N))
    crystal = mob[:info["crystal_sites"]]
    q6 = _q6(crystal - [0.5, 0.5, 0.35], freud.box.Box(1.0, 1.0, 2.0))
    mid = (crystal[:, 2] > 0.3) & (crystal[:, 2] < 0.39)
    assert np.mean(q6[mid]) == pytest.approx(0.5745, abs=0.005)
