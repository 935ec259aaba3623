"""Species-aware order and pair correlations of spheres of several sizes: a rock-salt lattice of
two species (exact bond counts and Q6 values) and a hard-sphere binary fluid from the engine
(partial g_st peaks at σ_st, contact values against BMCSL)."""
import itertools
import math

import numpy as np
import pytest

from granflow.analysis import PartialRDF, Steinhardt
from granflow.frame import Frame, FrameBox

#: docs/physics.md §6 table: Q6 of fcc (12 neighbours) and of sc = octahedron (6)
Q6_FCC = 0.57452
Q6_SC = 0.35355


def rock_salt(n=4, sigma_a=1.0, sigma_b=2 ** 0.5 - 1):
    """Species 0 (σ_a = 1) on an fcc lattice of nearest-neighbour distance 1, species 1 (σ_b)
    on its octahedral holes (the NaCl structure). The a–b distance is a/2 = 1/√2: with
    σ_b = √2 − 1, σ_ab = 1/√2 exactly (contact), and the b–b distance 1 is far beyond σ_b.
    Returns (frame, species, diameters per particle)."""
    a = 2 ** 0.5  # cubic cell edge for a nearest-neighbour distance 1
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array(list(itertools.product(range(n), repeat=3)), float)
    fcc = ((cells[:, None, :] + basis[None]) * a).reshape(-1, 3)
    holes = fcc + np.array([0.5 * a, 0.0, 0.0])
    r = np.vstack([fcc, holes]) + 1e-3
    L = np.full(3, n * a)
    sp = np.r_[np.zeros(len(fcc), int), np.ones(len(holes), int)]
    d = np.where(sp == 0, sigma_a, sigma_b)
    return Frame(FrameBox(L), np.mod(r, L)), sp, d


@pytest.mark.parametrize("backend", ["freud", "scipy"])
def test_rock_salt_per_pair_cutoff_and_per_species_order(backend):
    """Rock salt, cut at 1.2 σ_ij: species 0 with like bonds is a perfect fcc, Q6 = 0.57452;
    species 1 has no like bond within 1.2 σ_bb; with all bonds species 1 sees its 6 octahedral
    neighbours, Q6 = 0.35355 (sc), and species 0 has 12 + 6 bonds. One cut-off of 1.2 × the
    mean σ (0.85, below the a–a distance 1) loses every a–a bond and reads the lattice as sc.
    All to 1e-4."""
    fr, sp, d = rock_salt()
    n = len(sp) // 2
    like = Steinhardt(d.mean(), l=(4, 6), diameters=d, species=sp, backend=backend).compute(fr)
    assert like.n_bonds_species.tolist() == [12 * n, 0]
    assert like.Q_species[0, 1] == pytest.approx(Q6_FCC, abs=1e-4)
    assert np.all(np.isnan(like.Q_species[1]))
    # the global invariants: every sphere of 0 has 12 + 6 bonds, every sphere of 1 has 6
    assert like.n_bonds == 18 * n + 6 * n
    both = Steinhardt(d.mean(), l=(6,), diameters=d, species=sp, species_bonds="all",
                      backend=backend).compute(fr)
    assert both.n_bonds_species.tolist() == [18 * n, 6 * n]
    assert both.Q_species[1, 0] == pytest.approx(Q6_SC, abs=1e-4)
    assert both.Q[0] == pytest.approx(like.Q[1], abs=1e-12)  # the global Q6 does not depend on it
    mean_cut = Steinhardt(d.mean(), l=(6,), backend=backend).compute(fr)  # 1.2 σ̄ for all pairs
    assert mean_cut.n_bonds == 2 * 6 * n
    assert mean_cut.Q[0] == pytest.approx(Q6_SC, abs=1e-4)


def test_one_size_diameters_give_the_single_cutoff_bonds(rng):
    """All diameters equal σ: the per-pair cut-off 1.2 σ_ij is the one cut-off 1.2σ; the same
    bonds and invariants (to 1e-12) on a random configuration."""
    L = np.full(3, 8.0)
    r = rng.random((500, 3)) * L
    fr = Frame(FrameBox(L, le_offset=1.7, shear_rate=0.5), r)
    a = Steinhardt(0.9, average="particles").compute(fr)
    b = Steinhardt(0.9, average="particles", diameters=np.full(500, 0.9)).compute(fr)
    assert a.n_bonds == b.n_bonds > 0
    np.testing.assert_allclose(a.Q, b.Q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.W_hat, b.W_hat, rtol=0, atol=1e-12)


def test_steinhardt_species_errors_name_what_is_allowed():
    with pytest.raises(ValueError, match="r_max .* or diameters"):
        Steinhardt(1.0, r_max=1.2, diameters=[1.0, 1.0])
    with pytest.raises(ValueError, match="species_bonds must be 'like' or 'all'"):
        Steinhardt(1.0, species=[0, 1], species_bonds="unlike")
    with pytest.raises(ValueError, match="cutoff = 0"):
        Steinhardt(1.0, diameters=[1.0], cutoff=0)
    fr, sp, d = rock_salt(n=3)
    with pytest.raises(ValueError, match="give species"):
        _ = Steinhardt(1.0, diameters=d).compute(fr).Q_species


@pytest.fixture(scope="module")
def binary_fluid():
    """An elastic 50:50 binary hard-sphere fluid (σ 1.4 and 1, masses 2 and 1), N = 1000 at
    φ = 0.3, relaxed for 30 collisions per particle from a random insertion; 8 frames 2
    collisions per particle apart."""
    from granflow.box import make_box
    from granflow.builders.initial import maxwellian_velocities, random_positions
    from granflow.engine import Engine
    from granflow.state import new_particles
    from tests.conftest import make_law

    rng = np.random.default_rng(11)
    N, phi = 1000, 0.3
    sp = np.arange(N) % 2
    diam = np.where(sp == 0, 1.4, 1.0)
    mass = np.where(sp == 0, 2.0, 1.0)
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / phi) ** (1 / 3))
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    eng = Engine(new_particles(r, v, np.zeros((N, 3)), 1.0 / mass, radius=diam / 2),
                 make_box(L), make_law(e0=1.0))
    eng.advance(np.inf, max_collisions=30 * N // 2)
    frames = []
    for _ in range(8):
        eng.advance(np.inf, max_collisions=2 * N // 2)
        eng.stream_all()
        frames.append(Frame(FrameBox(L), np.mod(eng.in_id_order(eng.positions()), L)))
    return frames, sp, diam, L


def test_partial_rdf_peaks_at_the_pair_contact_distance(binary_fluid):
    """Every g_st is 0 below σ_st (no overlap), has its largest value in the first bin above
    σ_st (hard-sphere fluid: the contact peak), the contact values lie within 10 % of BMCSL
    (8 frames of 500 spheres per species; the run-length tests of docs/physics.md §5.1 get
    1–2 %), and g_st → 1 over [3, 4] within 5 %."""
    from granflow.theory.mixture import bmcsl_contact_values

    frames, sp, _, L = binary_fluid
    prdf = PartialRDF([1.4, 1.0], sp, r_max=4.2, bins=210)
    for f in frames:
        prdf.compute(f)
    x, w = prdf.bin_centers, prdf.bin_edges[1] - prdf.bin_edges[0]
    contact, _ = prdf.contact_values()
    chi = bmcsl_contact_values(0.3, [1.4, 1.0], [0.5, 0.5])
    for a, b in ((0, 0), (0, 1), (1, 1)):
        sig = prdf.contact_distances[a, b]
        g = prdf.rdf[a, b]
        assert np.all(g[prdf.bin_edges[1:] <= sig * (1 - 1e-9)] == 0)
        assert x[np.argmax(g)] == pytest.approx(sig + w / 2, abs=w)
        assert contact[a, b] == pytest.approx(chi[a, b], rel=0.10)
    far = prdf.large_r_mean((3.0, 4.0))
    np.testing.assert_allclose(far, 1.0, atol=0.05)


def test_per_species_order_of_the_fluid_is_that_of_a_few_random_bonds(binary_fluid):
    """In the disordered fluid the like-bond Q6 of each species is small (< 0.2; a few hundred
    random bonds give ~N_b^(-1/2): measured 0.05 and 0.09), far from fcc 0.575; each sphere of
    the small species has fewer like bonds within 1.2 σ_ss than one of the large has within
    1.2 σ_LL (the large spheres fill more of the volume: φ_L/φ_S = 1.4³)."""
    frames, sp, diam, _ = binary_fluid
    st = Steinhardt(diam.mean(), l=(6,), diameters=diam, species=sp).compute(frames[-1])
    assert np.all(st.Q_species[:, 0] < 0.2)
    per_sphere = st.n_bonds_species / np.bincount(sp)
    assert per_sphere[0] > per_sphere[1] > 0.5


def test_partial_rdf_between_walls_of_an_ideal_gas_is_one(rng):
    """Two species placed uniformly between walls at z = 0 and 6 (no images in z): with the
    wall-cut shells every g_st is 1 over [0.5, 2.8] within 3 % (N = 3000, 10 frames; the
    standard error of a bin is about 1 %), where shells of the full sphere volume would fall
    by the fraction of the shell outside the gap (up to r/(2H) ≈ 23 % at r = 2.8)."""
    L = np.array([12.0, 12.0, 6.0])
    sp = np.r_[np.zeros(1000, int), np.ones(2000, int)]
    prdf = PartialRDF([1.2, 0.8], sp, r_max=2.8, bins=14)
    for _ in range(10):
        r = rng.random((3000, 3)) * L
        prdf.compute(Frame(FrameBox(L, (True, True, False), walls=(0.0, 6.0)), r))
    sel = prdf.bin_centers > 0.5
    np.testing.assert_allclose(prdf.rdf[:, :, sel], 1.0, atol=0.03)
    assert np.allclose(prdf.rdf, np.transpose(prdf.rdf, (1, 0, 2)), equal_nan=True)


def test_bmcsl_scaled_contact_limits_and_virial():
    """One size: the Carnahan–Starling g0 (1e-12); a lognormal sample: the σ_ij³-weighted mean
    of the N × N BMCSL contact values without the diagonal (1e-12), whose virial with the
    diagonal's O(1/N) weight added back is the BMCSL Z (1e-12)."""
    from granflow.theory import (
        bmcsl_compressibility,
        bmcsl_contact_values,
        bmcsl_scaled_contact,
        carnahan_starling,
        mixture_moments,
    )

    assert bmcsl_scaled_contact(0.35, np.full(50, 1.3)) == pytest.approx(
        float(carnahan_starling(0.35)), rel=1e-12)
    d = np.random.default_rng(2).lognormal(0.0, 0.25, 300)
    x = np.full(300, 1 / 300)
    g = bmcsl_contact_values(0.3, d, x)
    s3 = ((d[:, None] + d[None, :]) / 2) ** 3
    off = ~np.eye(300, dtype=bool)
    assert bmcsl_scaled_contact(0.3, d) == pytest.approx(
        (s3 * g)[off].sum() / s3[off].sum(), rel=1e-12)
    n, _ = mixture_moments(0.3, d, x)
    assert 1 + 2 * np.pi / 3 * n * (s3 * g).mean() == pytest.approx(
        bmcsl_compressibility(0.3, d, x), rel=1e-12)


def test_contact_scaled_rdf_of_an_ideal_gas_is_one(rng):
    """Uniform random centres of lognormal spheres (δ = 0.3): g(x) = 1 over x in [0.3, 2.5]
    within 4 % (N = 2000, 10 frames, Lees–Edwards images), while the ideal count of one mean
    σ³ in place of ⟨σ_ij³⟩ would be off by ⟨σ_ij³⟩/σ̄³ − 1 ≈ 21 %."""
    from granflow.analysis import ContactScaledRDF

    d = np.exp(rng.normal(0.0, 0.3, 2000))
    L = np.full(3, 20.0)
    a = ContactScaledRDF(d, x_max=2.5, bins=25)
    for k in range(10):
        a.compute(Frame(FrameBox(L, le_offset=3.0 * k, shear_rate=0.3), rng.random((2000, 3)) * L))
    sel = a.bin_centers > 0.3
    np.testing.assert_allclose(a.rdf[sel], 1.0, atol=0.04)
    assert a.mean_pair_cube / np.mean(d) ** 3 - 1 > 0.15


@pytest.mark.slow  # 60 000 collisions of a polydisperse fluid
def test_contact_scaled_rdf_of_a_polydisperse_fluid_against_bmcsl():
    """Elastic lognormal spheres (δ = 0.2, N = 800, φ = 0.3) after 100 collisions per sphere,
    25 frames 4 collisions per sphere apart: g(x) is 0 below x = 1 and peaks in the first bin
    above it; its contact value ḡ is within 6 % of BMCSL for the sample (measured +2.6 %,
    standard error 1.5 %)."""
    from granflow.analysis import ContactScaledRDF
    from granflow.config import Case
    from granflow.theory import bmcsl_scaled_contact
    from tests.unit.test_size_distribution import case_text

    c = Case.from_toml(case_text(N=800, phi=0.3))
    from granflow.assembly import initial_state, make_engine

    eng = make_engine(c, initial_state(c, np.random.default_rng(3)))
    d = c.diameters()
    a = ContactScaledRDF(d, x_max=2.5, bins=125)
    eng.advance(np.inf, max_collisions=50 * 800)
    L = np.asarray(c.L)
    for _ in range(25):
        eng.advance(np.inf, max_collisions=2 * 800)
        eng.stream_all()
        a.compute(Frame(FrameBox(L), np.mod(eng.in_id_order(eng.positions()), L)))
    x = a.bin_centers
    assert np.all(a.rdf[a.bin_edges[1:] <= 1 - 1e-9] == 0)
    assert x[np.argmax(a.rdf)] == pytest.approx(1.01, abs=0.02)
    g, err = a.contact_value()
    assert g == pytest.approx(bmcsl_scaled_contact(0.3, d), rel=0.06)
