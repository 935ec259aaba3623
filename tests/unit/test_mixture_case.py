"""Mixtures in case files: validation of ``[particles] species``, the start the assembly builds
(periodic and Lees–Edwards), and a whole run's pressure against BMCSL."""
import math

import numpy as np
import pytest

from granflow.assembly import initial_state, make_engine
from granflow.config import Case, builtin_cases
from granflow.errors import ConfigError
from granflow.theory import bmcsl_compressibility

MIX = """name = "mix"
[particles]
N = 600
phi = {phi}
species = [{{name = "large", diameter = 1.4, density = 0.7289, fraction = 0.5}},
           {{name = "small", diameter = 1.0, fraction = 0.5}}]
[box]
shape = "cube"
[boundary]
{boundary}
[collision]
restitution = "constant"
e0 = {e0}
mu = {mu}
beta0 = 0.4
[initial]
kind = "{kind}"
temperature = 1.0
[run]
time = 1.0
"""
PERIODIC = 'kind = "periodic"'
SHEAR = 'kind = "lees-edwards"\nshear_rate = 1.0'


def mix(phi=0.3, boundary=PERIODIC, e0=0.9, mu=0.0, kind="random", replace=()):
    text = MIX.format(phi=phi, boundary=boundary, e0=e0, mu=mu, kind=kind)
    for a, b in replace:
        assert a in text
        text = text.replace(a, b)
    return text


def test_species_resolve_and_round_trip():
    """Counts, per-particle diameters and masses, the number-mean diameter, the cube side from
    φ = N π Σ x_s σ_s³/(6 V), and a resolved case that reads back equal (same config id)."""
    c = Case.from_toml(mix())
    assert c.mixture and c.species_counts() == [300, 300]
    assert c.sigma == pytest.approx(1.2)
    assert c.L[0] ** 3 == pytest.approx(600 * math.pi * (0.5 * 1.4 ** 3 + 0.5) / (6 * 0.3))
    d, m = c.diameters(), c.masses()
    assert np.array_equal(d, np.r_[np.full(300, 1.4), np.full(300, 1.0)])
    assert m[0] == pytest.approx(0.7289 * math.pi * 1.4 ** 3 / 6) and m[-1] == pytest.approx(
        math.pi / 6)  # the small species takes [particles] density = 1
    assert c.mass == pytest.approx(m.mean())
    again = Case.from_toml(c.to_toml())
    assert again == c and again.config_id() == c.config_id()
    # an override re-derives the cube and the mean diameter
    bigger = c.with_overrides(["particles.N=1200"])
    assert bigger.L[0] == pytest.approx(c.L[0] * 2 ** (1 / 3))


def test_one_species_cases_unchanged():
    """Case files without species resolve as before: no species key, one diameter (the
    built-in mixture cases, mixture-*, are the ones that give species)."""
    for name, path in builtin_cases().items():
        c = Case.from_file(path)
        if name.startswith("mixture-"):
            assert c.mixture and len(c.particles.species) == 2
            continue
        assert not c.mixture and "species" not in c.to_dict()["particles"]
        assert np.all(c.diameters() == c.sigma)


@pytest.mark.parametrize("replace, message", [
    ((('fraction = 0.5},', 'fraction = 0.6},'),), r"fractions \[0.6, 0.5\] sum to 1.1"),
    ((('diameter = 1.4', 'diameter = -1.4'),), r"species\[0\] diameter = -1.4: not allowed; "
                                                r"expected a length > 0"),
    ((('density = 0.7289', 'density = "heavy"'),), r"species\[0\] density = 'heavy'"),
    ((('name = "small"', 'name = "large"'),), r"species\[1\] name = 'large': two species"),
    ((('density = 0.7289, ', 'colour = 1, '),), r"unknown key 'colour' in \[particles\] "
                                                r"species\[0\]; allowed: name, diameter"),
    ((('{name = "small", diameter = 1.0, fraction = 0.5}', '{name = "small", fraction = 0.5}'),),
     r"missing key 'diameter' in \[particles\] species\[1\]"),
    ((('N = 600', 'N = 601'),), r"fraction × N = 300.5 spheres; it must be a whole number"),
    ((('fraction = 0.5}]', 'fraction = 0.4}]'),), r"fractions \[0.5, 0.4\] sum to 0.9"),
    ((('shape = "cube"', 'Lx = 20.0\nLy = 20.0\nH = 20.0'),),
     r"phi = 0.3 with species and box \[20.0, 20.0, 20.0\]: the species' diameters fill the box "
     r"to phi = 0.0735"),
    ((('species = [', 'diameter = 2.0\nspecies = ['),), r"diameter = 2.0 with species"),
    ((('kind = "random"', 'kind = "fcc"'),), r"kind = 'fcc' with \[particles\] species: a "
                                              r"mixture has no crystal start"),
    ((('kind = "periodic"', 'kind = "walls"\nshear_rate = 1.0'), ('kind = "random"',
                                                                  'kind = "crystal-fluid"\n'
                                                                  'crystal_z = [5.0, 8.0]')),
     r"kind = 'crystal-fluid' with \[particles\] species: a mixture has no crystal start; it "
     r"starts from 'random', 'packing' or 'file'"),
    ((('species = [{name = "large", diameter = 1.4, density = 0.7289, fraction = 0.5},\n',
       'species = ['),
      ('{name = "small", diameter = 1.0, fraction = 0.5}', '{name = "small", diameter = 1.0, '
                                                          'fraction = 1.0}')),
     r"at least two species"),
])
def test_species_errors_name_field_value_and_what_is_allowed(replace, message):
    """Every bad species entry is a ConfigError naming the field, the value and what is
    allowed."""
    with pytest.raises(ConfigError, match=message):
        Case.from_toml(mix(replace=replace))


@pytest.mark.parametrize("boundary, phi, kind, mu", [
    (PERIODIC, 0.2, "random", 0.0),  # random insertion
    (SHEAR, 0.35, "random", 0.3),  # compression of the mixture from 0.25, rough
    (SHEAR, 0.45, "packing", 0.0),
])
def test_assembly_places_mixtures(boundary, phi, kind, mu):
    """The start of a mixture case: per-particle radii and inverse masses by species, no pair
    closer than (σ_i + σ_j)/2 (all pairs, minimum image), the solid fraction of the case,
    equipartition ⟨m v²⟩/3 = m̄ T in each species (to 20 %, 300 spheres each: the masses differ
    by a factor 2, so equal speeds would fail), zero momentum,
    the Lees–Edwards profile, and an engine that runs."""
    c = Case.from_toml(mix(phi=phi, boundary=boundary, mu=mu, kind=kind))
    st = initial_state(c, np.random.default_rng(3))
    d = c.diameters()
    assert np.array_equal(st.radius, d / 2) and np.allclose(st.inv_mass, 1 / c.masses())
    L = np.asarray(c.L)
    assert np.sum(math.pi * d ** 3 / 6) / np.prod(L) == pytest.approx(phi, rel=1e-9)
    dr = st.r[:, None, :] - st.r[None, :, :]
    dr -= L * np.round(dr / L)
    dist = np.sqrt(np.sum(dr ** 2, -1)) + np.eye(c.N) * 1e9
    assert np.all(dist >= (d[:, None] + d[None, :]) / 2 * (1 - 1e-9))
    m = c.masses()[:, None]
    v = st.v.copy()
    if c.lees_edwards:
        v[:, 0] -= c.shear_rate * (st.r[:, 2] - L[2] / 2)
    assert np.allclose(np.sum(m * v, 0), 0, atol=1e-9)
    for s in (slice(0, 300), slice(300, 600)):
        # k T = m̄ T per species: 900 squares each, 4.7 % standard error
        assert np.mean(np.sum(m[s] * v[s] ** 2, 1)) / 3 == pytest.approx(c.mass, rel=0.2)
    assert np.all(st.omega == 0) == (mu == 0)
    eng = make_engine(c, st)
    assert eng.mixed and eng.largest_diameter == 1.4
    eng.advance(np.inf, max_collisions=5000)
    assert eng.collisions == 5000


@pytest.mark.slow  # a whole run: too slow with numba off
def test_run_of_an_elastic_mixture_case_gives_the_bmcsl_pressure(tmp_path):
    """A whole run of an elastic periodic mixture case at φ = 0.3 (N = 600): summary Z within
    2 % of BMCSL (measured 0.35 % above; a short run), the energy is conserved, and the partial
    temperatures are equal (3 %: about six standard errors of the sample mean)."""
    from granflow.simulation import Simulation

    text = mix(phi=0.3, e0=1.0).replace("time = 1.0", "collisions_per_particle = 150\n"
                                                       "equilibrate_collisions_per_particle = 20")
    c = Case.from_toml(text)
    sim = Simulation(c, tmp_path / "run")
    out = sim.run()
    Z = out["Z"]
    assert Z == pytest.approx(bmcsl_compressibility(0.3, [1.4, 1.0], [0.5, 0.5]), rel=0.02)
    assert out["energy_drift"] < 1e-9
    # equipartition of the elastic fluid: each species' k T_s/m̄ is T (the large spheres are
    # twice as heavy, so an unweighted ⟨C²⟩ would give T_L/T_S = 0.5); the fractions' mean of
    # the partial temperatures is T exactly
    T_s = np.asarray(out["T_species"])
    assert T_s == pytest.approx([out["T"], out["T"]], rel=0.03)
    assert out["temperature_ratio"] == pytest.approx(T_s[0] / T_s[1], rel=1e-12)
    assert 0.5 * T_s.sum() == pytest.approx(out["T"], rel=1e-12)


WALLED = """name = "walled-mix"
[particles]
N = {N}
phi = {phi}
species = [{{name = "large", diameter = 1.5, fraction = 0.5}},
           {{name = "small", diameter = 1.0, fraction = 0.5}}]
[box]
Lx = {Lx}
Ly = {Lx}
H = {H}
[boundary]
kind = "walls"
shear_rate = {gamma}
[walls]
arrangement = "irregular"
count = {count}
seed = 4
[gravity]
g = {g}
{load}
[collision]
restitution = "{law}"
e0 = {e0}
mu = {mu}
beta0 = 0.4
tc = {tc}
[initial]
kind = "random"
temperature = 1.0
[run]
{run}
"""


def walled(N=200, H=12.0, Lx=8.0, gamma=0.0, g=1.0, load="", law="constant", e0=1.0,
           mu=0.0, tc=0.0, count=25, run="time = 1.0"):
    phi = N * math.pi * (0.5 * 1.5 ** 3 + 0.5) / 6 / (Lx * Lx * H)
    return Case.from_toml(WALLED.format(N=N, phi=phi, Lx=Lx, H=H, gamma=gamma, g=g, load=load,
                                        law=law, e0=e0, mu=mu, tc=tc, count=count, run=run))


@pytest.mark.slow  # a compression and 3000 collisions: minutes with numba off
@pytest.mark.parametrize("N, gamma, load, mu", [
    (200, 0.0, "", 0.0),  # random insertion (φ = 0.2), gravity
    (400, 1.0, "[load]\npressure = 2.0", 0.3),  # compressed (φ = 0.41), sheared, loaded, rough
])
def test_assembly_places_mixtures_between_walls(N, gamma, load, mu):
    """A mixture between walls of hemispheres of the number-mean diameter σ̄ = 1.25: radii by
    species and σ̄/2 for the hemispheres, inverse mass 0 for them, no sphere closer than
    a_i + a_j to another sphere or a hemisphere (all pairs, minimum image in x and y), every
    centre a radius inside the plates, the linear profile between the wall velocities, and
    an engine that runs under gravity (and the load)."""
    c = walled(N=N, gamma=gamma, load=load, mu=mu, law="velocity-dependent", e0=0.9, tc=1e-4)
    assert c.mixture and c.walled and c.sigma == pytest.approx(1.25)
    st = initial_state(c, np.random.default_rng(5))
    d = c.diameters()
    n_w = sum(st.info["wall_hemispheres"])
    assert n_w == 50 and len(st.r) == N + n_w
    assert np.array_equal(st.radius, np.r_[d / 2, np.full(n_w, 0.625)])
    assert np.allclose(st.inv_mass[:N], 1 / c.masses()) and not st.inv_mass[N:].any()
    Lx, _, H = c.L
    dr = st.r[:N, None, :] - st.r[None, :, :]
    dr[..., :2] -= Lx * np.round(dr[..., :2] / Lx)
    dist = np.sqrt((dr ** 2).sum(-1))
    dist[np.arange(N), np.arange(N)] = np.inf
    assert np.all(dist >= (st.radius[:N, None] + st.radius[None, :]) * (1 - 1e-9))
    z = st.r[:N, 2]
    assert np.all(z >= d / 2 * (1 - 1e-9)) and np.all(z <= H - d / 2 * (1 - 1e-9))
    ub, ut = c.wall_velocities
    m = c.masses()[:, None]
    v = st.v[:N].copy()
    v[:, 0] -= ub + (ut - ub) * z / H
    assert np.allclose(np.sum(m * v, 0), 0, atol=1e-9)
    assert np.all(st.omega[:N] == 0) == (mu == 0)
    eng = make_engine(c, st)
    assert eng.mixed and eng.box.gravity == -1.0 and (eng.box.load[0] > 0) == bool(load)
    eng.advance(np.inf, max_collisions=3000)
    assert eng.collisions == 3000 and eng.counters()["wall_collisions"] > 0


@pytest.mark.slow  # a whole run under gravity
def test_elastic_mixture_at_rest_under_gravity_weighs_on_the_floor(tmp_path):
    """A whole run of an elastic mixture between walls at rest under gravity (g = 1, N = 200,
    1.5 : 1, equal density): kinetic + potential energy of the samples conserved to 1e-9
    (relative), and the mean normal force of the walls balances the weight Σ m_i g
    (bottom − top, to 2 %; measured 1.0016, the top wall carrying a quarter of the weight of
    this hot gas); run files carry the species, diameters and masses, and the run folder's
    profiles come per species."""
    import h5py

    from granflow.io.run_folder import RunFolder
    from granflow.simulation import Simulation

    c = walled(run="equilibrate_time = 5.0\ntime = 60.0")
    out = Simulation(c, tmp_path / "run").run()
    area = c.L[0] * c.L[1]
    weight = float(c.masses().sum()) * 1.0
    floor = -out["wall_stress_bottom"][2] * area
    ceiling = out["wall_stress_top"][2] * area
    assert floor - ceiling == pytest.approx(weight, rel=0.02)
    with RunFolder(tmp_path / "run") as run:
        _, K = run.observable("kinetic_energy")
        _, U = run.observable("potential_energy")
        E = K + U
        assert np.max(np.abs(E - E[0])) / E[0] < 1e-9
        assert np.array_equal(run.species, c.species_of_particles())
        fr = next(run.frames("all"))
        assert np.array_equal(fr.species, c.species_of_particles())
        # the profiles of the run folder come per species, and add up
        from granflow.analysis import SliceProfiles

        prof = SliceProfiles.from_run(run, n_slices=12, check=False)
        assert prof.species_phi.shape == (2, 12)
        assert np.allclose(prof.species_phi.sum(0), prof.phi, rtol=1e-12)
    with h5py.File(tmp_path / "run" / "run.h5") as f:
        assert np.allclose(f["particles/all/diameter"][:], c.diameters())
        assert np.allclose(f["particles/all/mass"][:], c.masses())


@pytest.mark.slow  # a resting bed: many collisions per unit time
def test_inelastic_mixture_bed_at_rest_weighs_on_the_floor(tmp_path):
    """An inelastic mixture (e(V_n), e0 = 0.8, TC model) settled into a bed at rest on the
    floor: the bottom wall's mean normal force is the weight Σ m_i g to 2 % and the top wall
    is never hit (measured 1.0006 after 20 s + 20 s)."""
    from granflow.simulation import Simulation

    c = walled(law="velocity-dependent", e0=0.8, tc=1e-3,
               run="equilibrate_time = 20.0\ntime = 4.0")
    out = Simulation(c, tmp_path / "run").run()
    weight = float(c.masses().sum()) * 1.0
    assert -out["wall_stress_bottom"][2] * c.L[0] * c.L[1] == pytest.approx(weight, rel=0.02)
    assert out["wall_collisions_top"] == 0
