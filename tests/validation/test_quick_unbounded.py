"""A quick reproduction of the unbounded study (the thesis's U1 and U10, docs/reproduction/
unbounded): fewer particles in a smaller cube of the same φ, σ, law and shear rate, run long
enough for the steady state. T* is checked against Lun et al.'s kinetic theory at the run's own
dissipation-equivalent restitution e_eff (the law e(V_n) averaged over the collisions of a
Maxwellian at the measured T and anisotropy, docs/physics.md §8.6), D*_z (MSD) and the mean e
against the thesis.

Tolerances: the full study (9679 particles, 10 + 120 s) has T*/theory(e_eff, CS) − 1 = −1.2 %
(U1) and +6.4 % (U10), D*_z = 0.761 (U1) and 0.0916 (U10) against the thesis's 0.765 and
0.0958. The quick runs are allowed 4 % about the full study's T* deviation and 6 % (U1) and
10 % (U10, a 2000-particle cube of 13 σ, whose finite-size deficit in D is a few per cent) about
the thesis's D*. What a broken code gives instead (one-off runs of the U1 configuration here):
elastic collisions (e0 = 1) heat the flow without bound, T* = 14 after 2 + 3 s against the
theory's 3.49 (+300 %); MSD on the wrapped positions (unwrapping switched off) gives
D*_z = 1.30 (+70 % against 0.765); a Lees–Edwards image that moves the particle but drops its
velocity jump of γH (one line of ``wrap_through_face`` removed) fails all four tests: T* +281 %
(U1) and +179 % (U10) off the theory, D*_z 1.37 (U1) and 0.122 (U10). The correct run gives T*
−1.6 % off the theory and D*_z = 0.763.
"""
from __future__ import annotations

import pytest

from granflow.simulation import Simulation
from granflow.theory import T_star, collision_averages
from tests.helpers import small_unbounded_case

pytestmark = pytest.mark.slow

#: measured/theory(e_eff, CS) − 1 of T* in the full study, and the thesis's D*_z (MSD)
FULL_T_DEVIATION = {"U1": -0.012, "U10": +0.064}
THESIS_D = {"U1": 0.765, "U10": 0.0958}
D_TOLERANCE = {"U1": 0.06, "U10": 0.10}
T_TOLERANCE = 0.04


@pytest.fixture(scope="module", params=[("U1", 2000, 5.0, 20.0), ("U10", 2000, 3.0, 6.0)],
                ids=["U1", "U10"])
def quick_run(request):
    name, N, eq, prod = request.param
    case = small_unbounded_case(name, N, eq, prod)
    return name, case, Simulation(case, None, progress=False).run()


def theory_at_own_e_eff(case, s):
    """T* of the theory (CS g0) at the e_eff of the law at the run's measured T and T_x/T_z."""
    law = case.collision
    T = s["T_star"] * (case.sigma * case.shear_rate) ** 2
    av = collision_averages(T, case.sigma, case.shear_rate, law.e0, law.V0, law.alpha,
                            (s["T_x"] / s["T_z"], 1.0, 1.0))
    return float(T_star(case.particles.phi, av["e_eff"], g0="cs")), av


def test_temperature_against_theory_at_the_runs_e_eff(quick_run):
    name, case, s = quick_run
    theory, av = theory_at_own_e_eff(case, s)
    deviation = s["T_star"] / theory - 1
    assert abs(deviation - FULL_T_DEVIATION[name]) < T_TOLERANCE, (s["T_star"], theory)
    # the measured mean e is the law's collision average at the measured T (full study: 3e-4)
    assert s["mean_e"] == pytest.approx(av["mean_e"], abs=0.001)


def test_diffusion_and_mean_e_against_the_thesis(quick_run):
    name, case, s = quick_run
    assert s["D_star_msd_z"] == pytest.approx(THESIS_D[name], rel=D_TOLERANCE[name])
    if name == "U1":
        assert s["mean_e"] == pytest.approx(0.942, abs=0.002)
