"""Quasi-steady conversion march: the random-pore law (Bhatia & Perlmutter 1980) and the ash-layer and
elutriation shrinking-core laws (Levenspiel 1999, ch. 25)."""
import numpy as np
import pytest

from granflow.masstransfer.conversion import (
    AshLayer,
    Elutriation,
    RandomPoreLaw,
    core_effectiveness,
    film_biot,
    kinetic_conversion,
    march_conversion,
    shrinking_core_times,
)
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


# ------------------------------------------------------------- shrinking-core laws (ash layer, elutriation)
# Closed forms: Levenspiel, Chemical Reaction Engineering (3rd ed. 1999), ch. 25; docs/physics.md §11.4.
# tau in t M_C k C_b/rho_C0; tolerance 1e-3 relative in tau(X) over X = 0.02 ... 0.99.

INF = float("inf")


def _sphere(phi, sh=None, ratio=1.0):
    return ParticleProblem.from_groups("sphere", 0.0, phi, 1, sh, ratio)


def _rel_err(h, closed):
    return float(np.max(np.abs(h.tau[1:] / closed[1:] - 1.0)))


@pytest.mark.parametrize("law", [AshLayer(INF, "front"), Elutriation("front")])
def test_reaction_control_is_one_minus_cube_root(law):
    h = march_conversion(_sphere(2.0), law)
    assert h.burnout_tau == pytest.approx(2.0 * (1 - 0.01 ** (1 / 3)), rel=1e-3)
    assert _rel_err(h, 2.0 * (1 - np.cbrt(1 - h.X_mean))) < 1e-3


def test_ash_diffusion_control():
    dash = 1e-7
    h = march_conversion(_sphere(1.0), AshLayer(dash, "front"))
    y = 1 - h.X_mean
    assert _rel_err(h, (1.0 / (6 * dash)) * (1 - 3 * np.cbrt(y) ** 2 + 2 * y)) < 1e-3


def test_film_control_constant_size_and_stokes_shrinking_particle():
    prob = _sphere(1.0, 2.0, 1e6)  # Bi = (Sh/2)(D_b/D_e) = 1e-6
    assert film_biot(prob) == pytest.approx(1e-6, rel=1e-12)
    ha = march_conversion(prob, AshLayer(INF, "front"))
    he = march_conversion(prob, Elutriation("front"))
    assert _rel_err(ha, ha.X_mean / (3 * 1e-6)) < 1e-3
    assert _rel_err(he, (1 - np.cbrt(1 - he.X_mean) ** 2) / (2 * 1e-6)) < 1e-3
    assert np.all(ha.particle_radius == 1.0) and np.allclose(he.particle_radius, he.core_radius)


@pytest.mark.parametrize("elutriation", [False, True])
def test_mixed_control_times_add(elutriation):
    prob = _sphere(3.0, 4.0, 2.0)  # Bi = 1
    law = Elutriation("front") if elutriation else AshLayer(0.3, "front")
    h = march_conversion(prob, law)
    parts = shrinking_core_times(h.X_mean, 3.0, film_biot(prob), 0.3, elutriation)
    assert _rel_err(h, sum(parts)) < 1e-3
    # each resistance matters: dropping any one of them misses by far more than the tolerance
    for p in parts:
        if np.any(p[1:] > 0):
            assert _rel_err(h, sum(parts) - p) > 0.05


def test_porous_core_limits():
    # Phi -> infinity: the reaction zone is a thin front, k_s = sqrt(k D_e)
    h = march_conversion(_sphere(1e4), AshLayer(INF, "porous"))
    assert _rel_err(h, 1e4 * (1 - np.cbrt(1 - h.X_mean))) < 1e-3
    # Phi -> 0, no film or ash resistance: uniform first-order burning, X = 1 - exp(-tau)
    h = march_conversion(_sphere(1e-3), Elutriation())
    assert np.max(np.abs(h.X_mean - kinetic_conversion(h.tau))) < 1e-6
    assert core_effectiveness(np.array([1e-4, 2.0])) == pytest.approx([1 - 1e-8 / 15, 0.80597], rel=1e-5)


def test_ash_shell_of_film_diffusivity_is_the_bare_core_film():
    # Sh = 2 (unbounded film, D_b) around an ash shell with D_ash = D_b: the shell and the film are one
    # film from r_c to infinity, which is the shrinking particle's Sh = 2 film
    prob = _sphere(3.0, 2.0, 1.0)
    ha = march_conversion(prob, AshLayer(1.0), dx_step=0.05)
    he = march_conversion(prob, Elutriation(), dx_step=0.05)
    assert np.allclose(ha.tau, he.tau, rtol=1e-9)
    slower = march_conversion(prob, AshLayer(0.25), dx_step=0.05)
    assert slower.burnout_tau > 1.2 * he.burnout_tau


def test_shrinking_core_laws_reject_what_they_do_not_model():
    with pytest.raises(ValueError, match="sphere"):
        march_conversion(ParticleProblem.from_groups("prolate", 0.8, 1.0, 1, None), AshLayer())
    with pytest.raises(ValueError, match="first-order"):
        march_conversion(ParticleProblem.from_groups("sphere", 0.0, 1.0, 0.5, None), Elutriation())
    with pytest.raises(ValueError, match="core"):
        AshLayer(1.0, "grain")


def test_conversion_variants_page_is_its_json_rebuilt(tmp_path):
    import shutil
    from pathlib import Path

    from granflow.masstransfer.particle_studies import study_conversion_variants

    docs = Path(__file__).resolve().parents[2] / "docs" / "reproduction" / "masstransfer"
    shutil.copy(docs / "conversion_variants.json", tmp_path / "conversion_variants.json")
    study_conversion_variants(tmp_path, from_json=True)
    assert (tmp_path / "conversion_variants.md").read_text() == (docs / "conversion_variants.md").read_text()
