"""Kinetic theory of binary hard-sphere mixtures against granflow runs: the collision rate of
each species pair (Enskog with BMCSL contact values), the partial pair correlations at contact
(BMCSL), and the temperature ratio of an inelastic mixture in homogeneous cooling
(Garzó & Dufty 1999). docs/physics.md §4.6, §5.1, §8.7."""
import json
import math

import numpy as np
import pytest

from granflow._core import codes
from granflow.analysis import PairCollisionRates, PartialRDF, species_temperatures
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.config import Case
from granflow.engine import Engine
from granflow.frame import Frame, FrameBox
from granflow.io.run_folder import RunFolder
from granflow.simulation import Simulation
from granflow.state import new_particles
from granflow.theory.mixture import (
    bmcsl_contact_values,
    enskog_collision_rates,
    hcs_temperature_ratio,
)
from tests.conftest import make_law

pytestmark = pytest.mark.slow

DIAMETERS = np.array([1.4, 1.0])  # large, small
MASSES = np.array([2.0, 1.0])  # not 1.4³: neither the rates' form nor g_ij assume a density
FRACTIONS = [0.5, 0.5]
#: measured ν_st/ν_Enskog (N = 2000, 100 collisions per particle after 15 of equilibration):
#: φ = 0.2: LL 1.006, LS 1.006, SS 1.008; φ = 0.3: LL 0.996, LS 1.011, SS 0.988 (standard
#: errors 0.5–0.7 %; another start, equilibrated for 30 collisions per particle: 0.999, 1.002,
#: 0.992 and 0.999, 1.009, 0.982). Enskog's molecular chaos misses the velocity correlations
#: of a dense fluid, which shift the rates by one or two per cent at φ = 0.3, and the BMCSL
#: contact values are about 1 % off for the like pairs (the pressure test,
#: test_mixture_eos.py): 3 % covers both with two standard errors to spare.
TOL_RATE = 0.03
#: measured g_st(σ_st⁺)/BMCSL from a quadratic fit over 0.15 σ_st of 100 frames: φ = 0.2: LL
#: 1.023, LS 1.014, SS 1.008; φ = 0.3: LL 0.996, LS 1.002, SS 0.998 (fit standard errors
#: 0.8–2.3 %, largest for the small–small pairs, whose shell holds the fewest pairs near
#: contact; the other start above: 0.988, 1.005, 0.999 and 1.012, 1.008, 0.964). 5 %: the
#: BMCSL error (≈ 1 %) plus the extrapolation's bias and two standard errors.
TOL_CONTACT = 0.05


def _elastic_mixture(phi, N=2000, seed=None):
    rng = np.random.default_rng(int(phi * 100) if seed is None else seed)
    species = np.arange(N) % 2
    diam, mass = DIAMETERS[species], MASSES[species]
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / phi) ** (1 / 3))
    v = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    v -= np.sum(mass[:, None] * v, 0) / mass.sum()
    eng = Engine(new_particles(random_positions(N, L, diam, rng), v, np.zeros((N, 3)), 1.0 / mass,
                               radius=diam / 2), make_box(L), make_law(e0=1.0))
    return eng, species, L


@pytest.fixture(scope="module", params=[0.2, 0.3], ids=lambda p: f"phi{p}")
def elastic_run(request):
    """N = 2000 elastic spheres, 50:50, size ratio 1.4, mass ratio 2, at φ: 15 collisions per
    particle of equilibration, then 100 windows of one collision per particle, each counted per
    species pair and followed by a frame for the partial g(r) near contact (r < 2.2, bins of
    0.02); every tenth frame also goes to a coarse g(r) out to r = 6.5 = 4.6 σ_L, for its
    large-r limit (the pairs out there cost most of the histogram time)."""
    phi = request.param
    eng, species, L = _elastic_mixture(phi)
    N = len(species)
    eng.advance(np.inf, max_collisions=15 * N // 2)
    kT = 2 * eng.kinetic_energy() / (3 * N)  # k T [J]: elastic, conserved
    rates = PairCollisionRates(2, float(np.prod(L)))
    prdf = PartialRDF(DIAMETERS, species, r_max=2.2, bins=110)
    far = PartialRDF(DIAMETERS, species, r_max=6.5, bins=65)
    window = np.zeros((2, 2))

    def tally(buf, n):
        pair = buf.kind[:n] == codes.EVENT_PAIR  # buffer i, j are slots; ids map them
        window[:] += rates.histogram(species[eng.ids[buf.i[:n][pair]]],
                                     species[eng.ids[buf.j[:n][pair]]])

    for k in range(100):
        window[:] = 0.0
        t0 = eng.time
        eng.advance(np.inf, max_collisions=N // 2, on_events=tally)
        rates.add_window(window.copy(), eng.time - t0)
        frame = Frame(FrameBox(L), eng.in_id_order(eng.positions()))
        prdf.compute(frame)
        if k % 10 == 0:
            far.compute(frame)
    assert 2 * eng.kinetic_energy() / (3 * N) == pytest.approx(kT, rel=1e-9)
    return phi, kT, rates, (prdf, far), L


def test_collision_rates_per_pair_match_enskog_bmcsl(elastic_run):
    """ν_st = n_s n_t σ_st² χ_st √(8π k T/μ_st) (halved for like pairs) with BMCSL χ_st: each of
    LL, LS, SS within 3 % (see TOL_RATE), and the total within 2 %."""
    phi, kT, rates, _, _ = elastic_run
    theory = enskog_collision_rates(phi, DIAMETERS, FRACTIONS, MASSES, kT)
    ratio = rates.rates / theory
    print(f"phi {phi}: nu/nu_Enskog LL {ratio[0, 0]:.4f} LS {ratio[0, 1]:.4f} "
          f"SS {ratio[1, 1]:.4f}; sem {np.diag(rates.rates_sem / theory)}")
    assert np.allclose(ratio, 1.0, atol=TOL_RATE), ratio
    assert np.triu(rates.rates).sum() == pytest.approx(np.triu(theory).sum(), rel=0.02)
    # the rates must tell the pairs apart: unlike pairs collide about twice as often as
    # like ones here, so a mislabelled species would fail by far more than the tolerance
    assert theory[0, 1] / theory[1, 1] > 1.5


def test_partial_contact_values_match_bmcsl(elastic_run):
    """g_st(σ_st⁺) extrapolated from the freud histogram within 5 % of BMCSL (TOL_CONTACT), and
    g_st → 1 beyond 3 large diameters (the mean over [3σ_L, 4.6 σ_L] within 1.5 %: the
    oscillations left at 3σ_L are below 1 % at φ = 0.3)."""
    phi, _, _, (prdf, far_rdf), _ = elastic_run
    g, err = prdf.contact_values()
    want = bmcsl_contact_values(phi, DIAMETERS, FRACTIONS)
    far = far_rdf.large_r_mean((3 * DIAMETERS[0], 6.5))
    print(f"phi {phi}: g/g_BMCSL {np.round(g / want, 4).tolist()} (err "
          f"{np.round(err / want, 4).tolist()}), far {np.round(far, 4).tolist()}")
    assert np.allclose(g / want, 1.0, atol=TOL_CONTACT), (g, want)
    assert np.allclose(far, 1.0, atol=0.015), far
    # the contact values differ by pair (LL above SS), beyond the tolerance
    assert want[0, 0] / want[1, 1] > 1 + TOL_CONTACT


MIX_CASE = """name = "{name}"
[particles]
N = {N}
phi = {phi}
species = [{{name = "one", diameter = {d1}, density = {rho1}, fraction = 0.5}},
           {{name = "two", diameter = 1.0, fraction = 0.5}}]
[box]
shape = "cube"
[boundary]
kind = "periodic"
[collision]
restitution = "constant"
e0 = {e0}
[initial]
kind = "random"
temperature = 1.0
seed = {seed}
[run]
{run}
"""


def test_run_records_pair_collision_rates(tmp_path):
    """A whole run of an elastic mixture case (N = 600, φ = 0.3, 150 collisions per particle):
    the summary's pair_collision_rates within 4 % of the Enskog–BMCSL rates it reports beside
    them (a smaller, shorter run than above: about 1.5 % standard error a pair), and
    pair_collisions.json reads back as the same rates."""
    text = MIX_CASE.format(name="mix-rates", N=600, phi=0.3, d1=1.4, rho1=0.7289, e0=1.0,
                           seed=0, run="collisions_per_particle = 150\n"
                                       "equilibrate_collisions_per_particle = 20")
    out = Simulation(Case.from_toml(text), tmp_path / "run").run()
    nu = np.asarray(out["pair_collision_rates"])
    th = np.asarray(out["pair_collision_rates_enskog"])
    print("run: nu/nu_Enskog", np.round(nu / th, 4).tolist())
    assert np.allclose(nu / th, 1.0, atol=0.04), nu / th
    back = PairCollisionRates.from_state_dict(
        json.loads((tmp_path / "run" / "pair_collisions.json").read_text()))
    np.testing.assert_allclose(back.rates, nu, rtol=1e-12)


#: the homogeneous cooling runs: (size ratio, material density of species 1 relative to 2)
#: giving mass ratio 4 at equal size and mass ratio 8 at size ratio 2
HCS_CASES = [(1.0, 4.0), (2.0, 1.0)]
#: measured ⟨γ⟩/γ_theory per seed (N = 2000, φ = 0.1, α = 0.8, frames between 8 and 20
#: collisions per particle): equal size, m1/m2 = 4 (γ = 1.341): 1.007, 0.973, 0.981, 1.031;
#: size ratio 2, m1/m2 = 8 (γ = 1.358): 1.028, 0.987, 0.955, 1.002. The mean of the four seeds
#: 0.998 and 0.993. A run's γ fluctuates by ±3 % (1000 spheres a species); the theory keeps
#: Maxwellians (no Sonine correction, a few per cent at α = 0.8; Garzó & Dufty 1999; the MD of
#: Dahl et al. 2002 agrees with it at low density) and molecular chaos. 5 % on the mean of four.
TOL_HCS = 0.05


@pytest.mark.parametrize("size_ratio, density_ratio", HCS_CASES)
def test_homogeneous_cooling_temperature_ratio(tmp_path, size_ratio, density_ratio):
    """An inelastic binary mixture (constant e = 0.8) cooling freely in a periodic box, N = 2000
    at φ = 0.1, from equipartition: T_1/T_2 from the stored velocities of each species relaxes
    within about 6 collisions per particle to the Garzó–Dufty value (Enskog, BMCSL χ_st) and
    stays there while the gas cools. The mean over the frames between 8 and 20 collisions per
    particle (before clusters grow), averaged over four seeds, within 5 % (TOL_HCS); and far
    from equipartition (γ - 1 is 34–36 %), so γ = 1 would fail."""
    phi, e0, N = 0.1, 0.8, 2000
    means = []
    for seed in range(1, 5):
        text = MIX_CASE.format(name="mix-hcs", N=N, phi=phi, d1=size_ratio, rho1=density_ratio,
                               e0=e0, seed=seed,
                               run="equilibrate_collisions_per_particle = 0\n"
                                   "collisions_per_particle = 25\nsample_interval = 0.25\n"
                                   "frame_interval = 0.25")
        case = Case.from_toml(text)
        Simulation(case, tmp_path / f"run{seed}").run()
        sp, m = case.species_of_particles(), case.masses()
        with RunFolder.open(tmp_path / f"run{seed}") as rf:
            t_obs, coll = rf.observable("collisions")
            gam = []
            for fr in rf.frames("all"):
                per_particle = 2 * np.interp(fr.time, t_obs, coll) / N
                if 8 <= per_particle <= 20:
                    T = species_temperatures(fr.velocities, m, sp)
                    gam.append(T[0] / T[1])
        assert len(gam) >= 20
        means.append(np.mean(gam))
    first = [int(np.argmax(sp == s)) for s in (0, 1)]
    theory = hcs_temperature_ratio(phi, case.diameters()[first], FRACTIONS, m[first], e0)
    print(f"size {size_ratio}, m1/m2 {m[first][0] / m[first][1]:.1f}: gamma theory {theory:.4f},"
          f" runs {np.round(np.array(means) / theory, 4).tolist()}, mean "
          f"{np.mean(means) / theory:.4f}")
    assert theory > 1.3
    assert np.mean(means) == pytest.approx(theory, rel=TOL_HCS)


def test_pair_collision_counts_resume_and_add_up(tmp_path):
    """A sheared (Lees–Edwards, e = 0.9) mixture case run straight and run in two parts with a
    checkpoint between: the same pair-collision rates bit for bit; and the counts per species
    pair add up to the run's production collisions."""
    text = MIX_CASE.format(name="mix-le", N=300, phi=0.3, d1=1.4, rho1=0.7289, e0=0.9, seed=3,
                           run="collisions_per_particle = 60\n"
                               "equilibrate_collisions_per_particle = 10")
    text = text.replace('kind = "periodic"', 'kind = "lees-edwards"\nshear_rate = 1.0')
    case = Case.from_toml(text)
    a = Simulation(case, tmp_path / "a", progress=False).run()
    partial = Simulation(case, tmp_path / "b", progress=False).run(max_samples=10)
    assert partial["status"] == "interrupted"
    b = Simulation.resume(tmp_path / "b", progress=False).run()
    assert a["pair_collision_rates"] == b["pair_collision_rates"]
    rates = PairCollisionRates.from_state_dict(
        json.loads((tmp_path / "a" / "pair_collisions.json").read_text()))
    assert np.triu(rates.counts).sum() == a["production_collisions"]
