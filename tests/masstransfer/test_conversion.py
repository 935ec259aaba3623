"""Quasi-steady conversion march under the random-pore law (Bhatia & Perlmutter 1980)."""
import numpy as np
import pytest

from granflow.masstransfer.conversion import RandomPoreLaw, kinetic_conversion, march_conversion
from granflow.masstransfer.particle import ParticleProblem


def _problem(shape="sphere", e=0.0, phi=0.05, ne=8):
    return ParticleProblem.from_groups(shape, e, phi, 1, 2.0, 1.0, n_elements=ne, domain_nt=12)


@pytest.mark.parametrize("psi", [0.0, 4.0])
def test_kinetic_regime_matches_random_pore_closed_form(psi):
    h = march_conversion(_problem(), RandomPoreLaw(psi), dx_step=0.05, dw_step=0.25)
    # Phi = 0.05: C ~ C_b everywhere, X = 1 - exp(-tau (1 + psi tau / 4))
    assert np.max(np.abs(h.X_mean - kinetic_conversion(h.tau, psi))) < 2e-3
    tb = {0.0: np.log(100.0), 4.0: 1.7034450721513545}[psi]
    assert h.burnout_tau == pytest.approx(tb, rel=3e-3)


def test_diffusion_control_slows_and_eccentricity_speeds_burnout():
    law = RandomPoreLaw(4.0)
    kw = dict(dx_step=0.08, dw_step=0.4, x_end=0.9)
    sph = march_conversion(_problem("sphere", 0.0, 3.0, 8), law, **kw)
    pro = march_conversion(_problem("prolate", 0.9, 3.0, 8), law, **kw)
    kin = march_conversion(_problem("sphere", 0.0, 0.05, 8), law, **kw)
    assert sph.burnout_tau > 1.5 * kin.burnout_tau
    assert pro.burnout_tau < sph.burnout_tau
    # the conversion profile is non-uniform under diffusion control: the surface converts first
    tau, Xd, Xs = sph.snapshots[len(sph.snapshots) // 2]
    assert Xs.mean() > Xd.min() + 0.1
