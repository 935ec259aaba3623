"""Steady uniform shear flow of a dilute inelastic binary mixture under Lees–Edwards against
Grad's theory of docs/physics.md §8.8 (Montanero & Garzó, Physica A 310, 17 (2002)): the
temperature ratio T_1/T_2, the reduced temperature T* and the kinetic shear stress.

The runs: N = 2000 smooth spheres, 50:50, φ = 0.02 (the mean free path is 5.9 small diameters,
the box 6.3 of them), constant restitution, shear rate 1, started from Maxwellians at the
theory's partial temperatures on the shear profile; 30 collisions per particle to settle, then
250 windows of one collision per particle, each followed by a measurement with the peculiar
velocities C = v − a (z − H/2) x̂ (``species_temperatures``, which also removes the drift).

What the theory gets right and what it does not (docs/physics.md §8.8, measured over three
seeds): the temperature ratio within 0.3–2.5 % (Grad's γ a little high throughout), the
kinetic shear stress P_xz/(n k T) within 1 %; but the temperature itself comes out 5–9 % below
Grad's at α = 0.9 and 10–12 % below at α = 0.8, for one species as for the mixtures. Grad's
distribution (a Maxwellian times a quadratic) underestimates the cooling rate of the sheared
gas: at φ = 0.01 the measured a* = a/ν exceeds Grad's by 2 % (α = 0.9) and 4.5 % (α = 0.8) while the
measured P*_xz agrees to 0.2 %, and T ∝ 1/a*². So T* is compared relative to a one-species run
at the same φ and α, where that common error cancels to 1.4 % on average (single runs within
4 %), and the one-species deficit is asserted to stay the size recorded here, so the test
notices if it grows.

Checked by hand to fail when the physics breaks (scratch runs, not part of the suite): in a
plain periodic box (no Lees–Edwards velocity jump at the z faces) carrying the same initial
profile, the shear decays and the gas cools, T*/theory 0.47 after the 30 collisions per
particle of settling and 0.27 after 50 more, γ/theory 2.9; temperatures from lab-frame
velocities (profile not subtracted) give T*/theory 1.21 and γ/theory 1.23; the theory with the
masses swapped is off from the measured γ by 37–78 %, which the swapped-mass assertion below
checks in every run.
"""
import math

import numpy as np
import pytest

from granflow.analysis import species_temperatures
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine
from granflow.state import new_particles
from granflow.theory.mixture_shear import uniform_shear_mixture
from tests.conftest import make_law

pytestmark = pytest.mark.slow

PHI = 0.02
N = 2000
SHEAR = 1.0
FRACTIONS = [0.5, 0.5]
#: (size ratio σ_1/σ_2, mass ratio m_1/m_2, α): equal sizes with mass ratio 4, and size ratio
#: 2 at equal material density (mass ratio 8), each at α = 0.9 and 0.8
CASES = [(1.0, 4.0, 0.9), (2.0, 8.0, 0.9), (1.0, 4.0, 0.8), (2.0, 8.0, 0.8)]
#: measured γ/γ_theory, seeds 1, 2, 3 (seed 1 is the suite's): (1, 4, 0.9) 0.987, 0.983, 0.981;
#: (2, 8, 0.9) 0.992, 0.986, 0.992; (1, 4, 0.8) 0.976, 0.975, 0.993; (2, 8, 0.8) 0.990, 1.003,
#: 0.991 (a run's standard error 0.5–0.8 %, from ten blocks). Grad's γ is 1–2 % high on the
#: whole, beyond the noise: the closure leaves out the non-Gaussian part of each species'
#: distribution, and Montanero & Garzó (2002) report agreement with DSMC to a few per cent.
#: 4 %: the largest deviation (2.5 %) plus two standard errors.
TOL_GAMMA = 0.04
#: measured (T*/T*_theory)_mixture / (T*/T*_theory)_one species, same seeds: (1, 4, 0.9) 0.996,
#: 0.963, 0.979; (2, 8, 0.9) 1.022, 0.987, 0.996; (1, 4, 0.8) 0.970, 0.984, 0.985; (2, 8, 0.8)
#: 0.976, 0.990, 0.980 (mean 0.986; each ratio's standard error about 0.8 %). What the
#: relative check tests: the mixture's T* differs from a one-species gas of the mean mass and
#: diameter σ_12 by −11 %, +18 %, −4 % and +26 % in these cases. 5 %.
TOL_T_RELATIVE = 0.05
#: measured one-species T*/T*_theory at φ = 0.02, seeds 1, 2, 3: α = 0.9 0.929, 0.948, 0.945;
#: α = 0.8 0.904, 0.904, 0.900 (at φ = 0.0025–0.04 and N = 1000–8000 within 0.93–0.97 and
#: 0.90–0.92). The bands are these values ± 3 %, not 1 ± a tolerance, because the deficit is
#: Grad's (docs/physics.md §8.8), not noise.
SINGLE_TYPE_T_RATIO = {0.9: 0.94, 0.8: 0.90}
#: measured P*_xz/theory (kinetic, in units of n k T), same seeds: (1, 4, 0.9) 1.001, 1.002,
#: 1.006; (2, 8, 0.9) 1.010, 1.007, 1.008; (1, 4, 0.8) 1.003, 1.008, 1.006; (2, 8, 0.8) 1.000,
#: 1.004, 1.002. 3 %.
TOL_PXZ = 0.03


def _run(size_ratio, mass_ratio, alpha, seed=1, windows=250):
    """A sheared mixture (species 1 of diameter size_ratio and mass mass_ratio, species 2 of
    1 and 1): per window (k T_1, k T_2) [J] and the kinetic pressure tensor [Pa], and the
    theory it started from."""
    d = np.array([size_ratio, 1.0])
    m = np.array([mass_ratio, 1.0])
    theory = uniform_shear_mixture(PHI, d, FRACTIONS, m, alpha, SHEAR)
    rng = np.random.default_rng(seed)
    species = np.arange(N) % 2
    diam, mass = d[species], m[species]
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / PHI) ** (1 / 3))
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng) * np.sqrt(theory.kT[species] / mass)[:, None]
    v -= np.sum(mass[:, None] * v, 0) / mass.sum()
    v[:, 0] += SHEAR * (r[:, 2] - L[2] / 2)
    eng = Engine(new_particles(r, v, np.zeros((N, 3)), 1.0 / mass, radius=diam / 2),
                 make_box(L, SHEAR, True), make_law(e0=alpha))
    eng.advance(np.inf, max_collisions=30 * N // 2)
    kT, P = [], []
    for _ in range(windows):
        eng.advance(np.inf, max_collisions=N // 2)
        z = eng.in_id_order(eng.positions())[:, 2]
        C = eng.in_id_order(eng.p.v).copy()
        C[:, 0] -= SHEAR * (z - L[2] / 2)
        C -= np.sum(mass[:, None] * C, 0) / mass.sum()
        kT.append(species_temperatures(C, mass, species))
        P.append((mass[:, None] * C).T @ C / np.prod(L))
    return np.array(kT), np.array(P), theory, (d, m)


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"d{c[0]:g}-m{c[1]:g}-a{c[2]:g}")
def mixture_run(request):
    return request.param, _run(*request.param)


@pytest.fixture(scope="module")
def one_species_runs():
    """One-species runs (the two species equal) at each α of CASES: T*/T*_theory."""
    out = {}
    for alpha in sorted({c[2] for c in CASES}):
        kT, _, theory, _ = _run(1.0, 1.0, alpha)
        out[alpha] = float(kT.mean() / theory.kT_mixture)
    return out


def test_temperature_ratio_matches_grad(mixture_run):
    """γ = T_1/T_2 averaged over the windows within 4 % (TOL_GAMMA) of the theory; the theory
    is 26–58 % from equipartition, and with the masses swapped it is off by far more than the
    tolerance, so neither γ = 1 nor a swapped species would pass."""
    (size_ratio, mass_ratio, alpha), (kT, _, theory, (d, m)) = mixture_run
    gamma = float(np.mean(kT[:, 0] / kT[:, 1]))
    print(f"{size_ratio, mass_ratio, alpha}: gamma {gamma:.4f}, theory "
          f"{theory.temperature_ratio:.4f}, ratio {gamma / theory.temperature_ratio:.4f}")
    assert theory.temperature_ratio > 1.25
    assert gamma == pytest.approx(theory.temperature_ratio, rel=TOL_GAMMA)
    swapped = uniform_shear_mixture(PHI, d, FRACTIONS, m[::-1], alpha, SHEAR).temperature_ratio
    assert abs(gamma / swapped - 1) > 3 * TOL_GAMMA


def test_reduced_temperature_relative_to_one_species(mixture_run, one_species_runs):
    """T* = k T/(m̄ σ_12² a²) over the windows, divided by the theory's, against the same ratio
    of a one-species run at the same φ and α: within 5 % (TOL_T_RELATIVE). The one-species
    ratio itself within 3 % of its recorded value (SINGLE_TYPE_T_RATIO: Grad's own error)."""
    (size_ratio, mass_ratio, alpha), (kT, _, theory, _) = mixture_run
    ratio = float(np.mean(kT @ np.asarray(FRACTIONS)) / theory.kT_mixture)
    one = one_species_runs[alpha]
    print(f"{size_ratio, mass_ratio, alpha}: T*/theory {ratio:.4f}, one species {one:.4f}, "
          f"relative {ratio / one:.4f}; theory T* {theory.T_star:.2f}")
    assert one == pytest.approx(SINGLE_TYPE_T_RATIO[alpha], abs=0.03)
    assert ratio / one == pytest.approx(1.0, abs=TOL_T_RELATIVE)


def test_kinetic_shear_stress_matches_grad(mixture_run):
    """P*_xz = P_xz/(n k T) of the whole mixture (kinetic part, at the measured T) within 3 %
    (TOL_PXZ) of the theory's, and the normal stress difference P*_xx − P*_zz within 5 % (measured
    within 1.5 %). Grad sets P_yy = P_zz; the runs have P*_yy − P*_zz = 0.02–0.04, 6–9 % of
    P*_xx − P*_zz, which is not tested."""
    (size_ratio, mass_ratio, alpha), (kT, P, theory, _) = mixture_run
    Pm = P.mean(axis=0)
    p = np.trace(Pm) / 3
    star = Pm / p
    want = theory.pressure_star
    print(f"{size_ratio, mass_ratio, alpha}: P*_xz {star[0, 2]:.4f} theory {want[0, 2]:.4f}; "
          f"P*_xx-P*_zz {star[0, 0] - star[2, 2]:.4f} theory {want[0, 0] - want[2, 2]:.4f}; "
          f"P*_yy-P*_zz {star[1, 1] - star[2, 2]:.4f}")
    assert star[0, 2] == pytest.approx(want[0, 2], rel=TOL_PXZ)
    assert star[0, 0] - star[2, 2] == pytest.approx(want[0, 0] - want[2, 2], rel=0.05)
