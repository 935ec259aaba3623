"""Tier 3: elastic hard spheres against the Carnahan–Starling equation of state and the Enskog
collision frequency; energy conservation; no overlap ever."""
import math

import numpy as np
import pytest

from granflow.config import load_case
from granflow.engine import check_no_overlap
from granflow.simulation import Simulation
from granflow.theory import carnahan_starling

pytestmark = pytest.mark.slow


def _run(phi, cpp=200, N=4000, seed=7):
    case = load_case("elastic-demo").with_overrides(
        [f"particles.phi={phi}", f"particles.N={N}", f"initial.seed={seed}",
         f"run.collisions_per_particle={cpp}"])
    sim = Simulation(case, None, progress=False)
    summary = sim.run()
    return case, sim, summary


@pytest.mark.parametrize("phi", [0.1, 0.3, 0.45])
def test_equation_of_state_and_collision_rate(phi):
    """Z within 1.5 % of CS, Z = 1 + 4φ g0; collision rate within 2 % of 4 n σ² g0 √(πT)."""
    case, sim, s = _run(phi)
    g0 = float(carnahan_starling(phi))
    Z_cs = 1 + 4 * phi * g0
    assert s["Z"] == pytest.approx(Z_cs, rel=0.015), (s["Z"], Z_cs)
    n = case.N / np.prod(case.L)
    f_c = 4 * n * case.sigma ** 2 * g0 * math.sqrt(math.pi * s["T"])
    assert s["collision_rate"] == pytest.approx(f_c, rel=0.02), (s["collision_rate"], f_c)
    assert s["mean_e"] == 1.0
    # no overlap at the end (the kernel checks every prediction during the run)
    check_no_overlap(sim.engine.positions(), case.L, case.sigma)


def test_energy_drift_over_a_million_collisions():
    """Relative drift of the kinetic energy below 1e-9 over 10^6 collisions."""
    case, sim, s = _run(0.3, cpp=500)
    assert s["production_collisions"] >= 1_000_000
    assert s["energy_drift"] < 1e-9
    check_no_overlap(sim.engine.positions(), case.L, case.sigma)
