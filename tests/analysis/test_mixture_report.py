"""``granflow analyse`` of a binary mixture under Lees–Edwards shear: the species-aware parts of
analysis.json and report.html against their definitions and against theory."""
import json

import numpy as np
import pytest

from granflow.cli import main as cli_main
from granflow.config import Case
from tests.helpers import BINARY_SPECIES, sheared_cube_case

MIX = sheared_cube_case("mix-report-test", "N = 500\nphi = 0.3\n" + BINARY_SPECIES, 0.5,
                        "equilibrate_collisions_per_particle = 30\ncollisions_per_particle = 120\n", seed=3)


@pytest.fixture(scope="module")
def mixture_report(tmp_path_factory):
    from granflow.assembly import default_sample_interval
    from granflow.simulation import Simulation

    c = Case.from_toml(MIX)
    c = c.with_overrides([f"run.frame_interval={3 * default_sample_interval(c)}"])
    out = tmp_path_factory.mktemp("mix") / "run"
    Simulation(c, out, progress=False).run()
    assert cli_main(["analyse", str(out)]) == 0
    return out, json.loads((out / "analysis.json").read_text()), c


@pytest.mark.slow  # a whole run and its analysis
def test_species_profiles_add_up_to_the_mixture(mixture_report):
    """φ_s(z) summed over the species is φ(z) in every slice (JSON round-off, 1e-12: φ is
    linear in the frames); Σ_s n_s T_s/Σ_s n_s of the time means is T(z) within 2 % (exact in
    each frame, but the mean of a ratio over 19 frames is not the ratio of the means:
    measured −0.5 to +0.4 %); the species' mean φ_s are N_s π σ_s³/(6V) (1e-9: every sphere is in
    some slice); the two species share the imposed u_x = γ(z − H/2) (slope within 10 %)."""
    out, res, case = mixture_report
    sp = res["species_profiles"]
    assert sp["names"] == ["large", "small"]
    phi_s = np.array(sp["species_phi"])
    np.testing.assert_allclose(phi_s.sum(0), sp["phi"], rtol=1e-12, atol=0)
    n_s = np.array(sp["species_particles_per_slice"])
    T_s = np.array(sp["species_temperature"])
    np.testing.assert_allclose(np.nansum(n_s * T_s, 0) / n_s.sum(0), sp["temperature"],
                               rtol=0.02)
    V = float(np.prod(case.L))
    for k, d in enumerate((1.4, 1.0)):
        assert sp["phi_mean"][k] == pytest.approx(250 * np.pi * d ** 3 / 6 / V, rel=1e-9)
        slope = np.polyfit(sp["z"], np.array(sp["species_ux"])[k], 1)[0]
        assert slope == pytest.approx(1.0, rel=0.10)


@pytest.mark.slow  # a whole run and its analysis
def test_partial_rdf_and_pair_collisions_against_theory(mixture_report):
    """The partial contact values at σ_st (1.4, 1.2, 1.0) lie within 20 % of the equilibrium
    BMCSL values (measured +9, +11, +0.3 %: 19 frames of 500 spheres, and a sheared inelastic
    fluid, whose contact values exceed the elastic ones; docs/physics.md §5.1 gets 1–2 % from
    long elastic runs), the collision rate of each species pair within 10 % of Enskog with
    BMCSL (§4.6; measured +3, +2, −2.5 %), and the per-pair dissipation profiles add up, slice by slice, to
    the profile of all collisions recorded by the run's own collision observer (1e-9)."""
    from granflow.analysis import CollisionProfiles

    out, res, _ = mixture_report
    pr = res["partial_rdf"]
    np.testing.assert_allclose(pr["contact_distances"], [[1.4, 1.2], [1.2, 1.0]], rtol=1e-12)
    np.testing.assert_allclose(pr["contact"], pr["bmcsl"], rtol=0.20)
    pc = res["pair_collisions"]
    np.testing.assert_allclose(pc["rates"], pc["rates_enskog"], rtol=0.10)
    assert pc["pairs"] == ["large–large", "large–small", "small–small"]
    total = CollisionProfiles.load(out / "collision_profiles.json")
    np.testing.assert_allclose(np.sum(pc["dissipation_rate"], 0), total.dissipation_rate,
                               rtol=1e-9)
    np.testing.assert_allclose(np.sum(pc["collisions"], 0), total.collisions, rtol=0)
    assert sum(pc["dissipation_share"]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.slow  # a whole run and its analysis
def test_mixture_page_shows_species_and_says_where_the_mean_diameter_stays(mixture_report):
    """The page has the species section (its tables name both species), every mixture figure
    it lists exists as a PNG, the per-species Q6 of the sheared fluid is far below fcc (< 0.3),
    no total g(r) at one σ is drawn for the mixture, and the kinetic theory of one size is
    declined with the reason."""
    out, res, _ = mixture_report
    html = (out / "report.html").read_text()
    assert "id='sizes'" in html and "id='mean-sigma'" in html
    for name in ("large–small", "data-species='large'", "data-species='small'"):
        assert name in html
    for key in ("profiles_species", "partial_rdf", "q6_species", "collisions_pairs"):
        rel = res["figures"][key]
        assert (out / rel).read_bytes()[:4] == b"\x89PNG" and f"src='{rel}'" in html
    assert "rdf" not in res["figures"]
    q6 = res["steinhardt_last_frame"]["Q_species"]
    assert all(q[1] < 0.3 for q in q6)  # l = 4, 6, 8, 10: index 1 is Q6
    assert res["theory"]["applicable"] is False and "mixture" in res["theory"]["reason"]


@pytest.mark.slow  # a whole run and its diffusion analysis
def test_diffusion_report_per_species(tmp_path):
    """An elastic periodic binary (σ 1.4 : 1, m_L/m_S = 2, φ = 0.1, N = 500, 100 collisions per
    sphere): the MSD of the whole mixture is the number-weighted mean of the species' MSD, so
    D_z = Σ_s x_s D_s,z (1e-9); D_L/D_S is the Chapman–Enskog ratio of docs/physics.md (7.3.1)
    within 15 % (measured +6 %; a short run, the long one of §7.3 gets +0.5 %) and each D_s
    (mean of the three directions, ±5 %) lies between −5 % and +30 % of its first
    approximation (measured +13 % and +7 %; §7.3: higher Sonine terms and correlated
    collisions raise D)."""
    from granflow.assembly import default_sample_interval
    from granflow.report import analyse_diffusion
    from granflow.simulation import Simulation

    text = (MIX.replace('kind = "lees-edwards"\nshear_rate = 1.0', 'kind = "periodic"')
            .replace("phi = 0.3", "phi = 0.1").replace("e0 = 0.9", "e0 = 1.0")
            .replace("temperature = 0.5", "temperature = 1.0")
            .replace("collisions_per_particle = 120", "collisions_per_particle = 100")
            .replace("equilibrate_collisions_per_particle = 30",
                     "equilibrate_collisions_per_particle = 10"))
    c = Case.from_toml(text)
    dt = 0.25 * default_sample_interval(c)  # about half a mean free time
    c = c.with_overrides([f"run.sample_interval={dt}", f"run.frame_interval={dt}"])
    out = tmp_path / "run"
    Simulation(c, out, progress=False).run()
    d = analyse_diffusion(out)
    assert d["species"] == ["large", "small"] and d["source_msd"] == "frames"
    Ds = np.array(d["D_species_msd"])
    assert d["D_msd"][2] == pytest.approx(0.5 * Ds[0, 2] + 0.5 * Ds[1, 2], rel=1e-9)
    th = np.array(d["D_species_enskog"])
    mean = Ds.mean(axis=1)
    assert mean[0] / mean[1] == pytest.approx(th[0] / th[1], rel=0.15)
    assert np.all(mean / th > 0.95) and np.all(mean / th < 1.30)
    assert (out / d["figures"]["msd_species"]).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow  # a whole run and its analysis
def test_report_of_a_size_distribution_uses_the_pair_contact_distances(tmp_path):
    """An elastic periodic lognormal fluid (δ = 0.2, N = 400, φ = 0.3): the report's g is
    taken against r/σ_ij and its contact value agrees with BMCSL for the sample within 8 %
    and with the value the run's own pressure implies through the virial within 8 % (two
    measurements of one number: collisions and structure; measured +3.4 % and +2.6 % from 7
    frames, standard error 4 %), no g0 of one size is offered, and the kinetic theory of one
    size is declined."""
    from granflow.simulation import Simulation
    from tests.unit.test_size_distribution import case_text

    text = case_text(N=400, phi=0.3).replace(
        "time = 1.0", "collisions_per_particle = 150\nequilibrate_collisions_per_particle = 50")
    c = Case.from_toml(text)
    out = tmp_path / "run"
    Simulation(c, out, progress=False).run()
    assert cli_main(["analyse", str(out)]) == 0
    res = json.loads((out / "analysis.json").read_text())
    sr = res["scaled_rdf"]
    assert sr["contact"] == pytest.approx(sr["bmcsl"], rel=0.08)
    assert sr["contact"] == pytest.approx(sr["from_pressure"], rel=0.08)
    assert "rdf" not in res and "partial_rdf" not in res
    assert res["sizes"]["polydispersity"] == pytest.approx(0.2, abs=0.05)
    assert res["theory"]["applicable"] is False and "size distribution" in res["theory"]["reason"]
    html = (out / "report.html").read_text()
    assert "id='scaled-rdf'" in html and "id='mean-sigma'" in html
    assert (out / res["figures"]["scaled_rdf"]).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow  # three short runs
def test_pair_profiles_survive_a_resume(tmp_path):
    """A mixture run stopped after 22 samples (3 windows into production) and resumed writes
    the same pair_collisions.json (counts and per-pair dissipation profiles, window by window)
    as the run without a stop, to the last digit."""
    from granflow.simulation import Simulation

    c = Case.from_toml(MIX.replace("N = 500", "N = 300").replace(
        "collisions_per_particle = 120", "collisions_per_particle = 40"))
    Simulation(c, tmp_path / "a", progress=False).run()
    part = Simulation(c, tmp_path / "b", progress=False).run(max_samples=22)
    assert part["status"] == "interrupted"
    Simulation.resume(tmp_path / "b", progress=False).run()
    a = json.loads((tmp_path / "a" / "pair_collisions.json").read_text())
    b = json.loads((tmp_path / "b" / "pair_collisions.json").read_text())
    assert len(a["pair_profiles"]["profiles"]) == 3 and a["duration"]
    assert a == b


def test_coarsened_collision_profiles_keep_their_means(rng):
    """300 random windows merged two by two until at most 128 remain: the same Γ*, D, mean e
    and counts (1e-12), the total duration kept, fewer windows."""
    from granflow.analysis import CollisionProfiles

    a = CollisionProfiles(6, (4.0, 4.0, 6.0), 1.0, shear_rate=0.5)
    for _ in range(300):
        n = rng.integers(0, 20, 6).astype(float)
        a.add_window(rng.random(6) * n, rng.random(6) * n, n, float(rng.random() + 0.1))
    before = (a.gamma_star, a.dissipation_rate, a.mean_e, a.collisions, a.duration)
    while a.n_windows > 128:
        a.coarsen()
    assert a.n_windows == 75
    for x, y in zip(before, (a.gamma_star, a.dissipation_rate, a.mean_e, a.collisions,
                             a.duration), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-12)
