"""Continuous size distributions, ``[particles] size_distribution``: the sample, the case it
resolves to, and runs of a polydisperse periodic fluid."""
import math

import numpy as np
import pytest

from granflow.assembly import initial_state, make_engine
from granflow.config import Case, sample_diameters
from granflow.engine import check_no_overlap
from granflow.errors import ConfigError

CASE = """name = "poly"
[particles]
N = {N}
phi = {phi}
density = 2.0
size_distribution = {{kind = "{kind}", mean = 1.0, polydispersity = {delta}, seed = 4}}
[box]
shape = "cube"
[boundary]
kind = "periodic"
[collision]
restitution = "constant"
e0 = {e0}
mu = 0.0
[initial]
kind = "random"
temperature = 1.0
[run]
time = 1.0
"""


def case_text(N=400, phi=0.3, kind="lognormal", delta=0.2, e0=1.0):
    return CASE.format(N=N, phi=phi, kind=kind, delta=delta, e0=e0)


@pytest.mark.parametrize("kind, kurtosis", [("uniform", 1.8), ("lognormal", 3.67)])
def test_sample_has_the_requested_mean_and_polydispersity(kind, kurtosis):
    """N = 20000 at δ = 0.2: the sample mean within 5 standard errors (δ/√N relative) of the
    requested mean, and std/mean within 5 standard errors of δ (δ √((κ − 1)/(4N)), κ the
    kurtosis: 1.8 uniform, 3.67 lognormal at δ = 0.2); largest first, the same for one seed.
    The uniform sample lies in [1 − √3 δ, 1 + √3 δ]."""
    N, delta = 20000, 0.2
    d = sample_diameters(kind, 1.0, delta, N, seed=7)
    assert d.shape == (N,) and np.all(np.diff(d) <= 0) and np.all(d > 0)
    assert np.mean(d) == pytest.approx(1.0, abs=5 * delta / math.sqrt(N))
    assert np.std(d) / np.mean(d) == pytest.approx(
        delta, abs=5 * delta * math.sqrt((kurtosis - 1) / (4 * N)))
    assert np.array_equal(d, sample_diameters(kind, 1.0, delta, N, seed=7))
    assert not np.array_equal(d, sample_diameters(kind, 1.0, delta, N, seed=8))
    if kind == "uniform":
        assert d.max() <= 1 + math.sqrt(3) * delta and d.min() >= 1 - math.sqrt(3) * delta


def test_case_resolves_to_its_sample_and_round_trips():
    """The case's diameters are the sample; σ is its mean, the cube side gives
    φ = Σ π σ_i³/(6V) exactly, masses ρ_s π σ_i³/6, one species; the resolved case reads back
    equal (same config id)."""
    c = Case.from_toml(case_text())
    d = c.diameters()
    assert np.array_equal(d, sample_diameters("lognormal", 1.0, 0.2, 400, 4))
    assert c.sized and not c.mixture and c.sigma == pytest.approx(np.mean(d), rel=1e-12)
    assert np.sum(math.pi * d ** 3 / 6) / np.prod(c.L) == pytest.approx(0.3, rel=1e-12)
    assert np.allclose(c.masses(), 2.0 * math.pi * d ** 3 / 6, rtol=1e-12)
    assert c.mass == pytest.approx(np.mean(c.masses()), rel=1e-12)
    assert np.all(c.species_of_particles() == 0) and c.species_counts() == [400]
    again = Case.from_toml(c.to_toml())
    assert again == c and again.config_id() == c.config_id()


@pytest.mark.parametrize("replace, message", [
    (('kind = "lognormal"', 'kind = "gamma"'), "kind = 'gamma': not allowed; expected 'uniform'"),
    (("mean = 1.0", "mean = -1.0"), "mean = -1.0: not allowed; expected the mean diameter > 0"),
    (("polydispersity = 0.2", "polydispersity = 0.7"), "polydispersity = 0.7: not allowed"),
    (("seed = 4", "seed = -1"), "seed = -1: not allowed; expected an integer ≥ 0"),
    (("seed = 4", "seed = 4, width = 2"), "unknown key 'width' in [particles] size_distribution"),
    ((", polydispersity = 0.2", ""), "missing key 'polydispersity'"),
    (('kind = "random"', 'kind = "fcc"'), "spheres of many sizes have no crystal start"),
    (("density = 2.0", 'density = 2.0\nspecies = [{name = "a", diameter = 1.0, fraction = 1.0}]'),
     "give one of them"),
])
def test_size_distribution_errors_name_field_value_and_what_is_allowed(replace, message):
    text = case_text()
    assert replace[0] in text
    with pytest.raises(ConfigError) as err:
        Case.from_toml(text.replace(*replace))
    assert message in str(err.value)


def test_polydisperse_periodic_fluid_runs_without_overlap_and_conserves_energy():
    """N = 400 lognormal δ = 0.2 at φ = 0.35 (compressed from 0.25), e = 1: per-particle radii
    and masses in the engine, no overlap after 20 collisions per particle, kinetic energy
    conserved to 1e-10 relative."""
    c = Case.from_toml(case_text(phi=0.35))
    st = initial_state(c, np.random.default_rng(5))
    d = c.diameters()
    assert np.array_equal(st.radius, d / 2) and np.allclose(st.inv_mass, 1 / c.masses())
    eng = make_engine(c, st)
    e0 = eng.kinetic_energy()
    eng.advance(np.inf, max_collisions=20 * 400 // 2)
    eng.stream_all()
    assert eng.collisions == 4000
    check_no_overlap(eng.in_id_order(eng.positions()), c.L, d * (1 - 1e-9))
    assert eng.kinetic_energy() == pytest.approx(e0, rel=1e-10)


@pytest.mark.slow  # a whole run
def test_run_of_a_polydisperse_case_gives_the_bmcsl_pressure(tmp_path):
    """A whole elastic run (N = 400, lognormal δ = 0.2, φ = 0.3): Z within 2 % of BMCSL for the
    sample's diameters (each sphere a component of fraction 1/N), energy conserved."""
    from granflow.simulation import Simulation
    from granflow.theory import bmcsl_compressibility

    text = case_text().replace("time = 1.0", "collisions_per_particle = 150\n"
                                             "equilibrate_collisions_per_particle = 20")
    c = Case.from_toml(text)
    out = Simulation(c, tmp_path / "run").run()
    d = c.diameters()
    Z_theory = bmcsl_compressibility(0.3, d, np.full(len(d), 1 / len(d)))
    assert out["Z"] == pytest.approx(Z_theory, rel=0.02)
    assert out["energy_drift"] < 1e-9
