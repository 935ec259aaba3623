"""Continuous size distributions in flows: between walls of hemispheres and under Lees–Edwards
shear (the sample, overlaps by brute force, energy, the imposed shear rate), and the collision
sequence of a polydisperse Lees–Edwards box against all-pairs brute force."""
import math

import numpy as np
import pytest

from granflow.assembly import initial_state, make_engine
from granflow.box import FrameBox, le_offset, make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.config import Case, sample_diameters
from granflow.engine import Engine
from granflow.state import new_particles
from tests.conftest import make_law
from tests.helpers import sheared_cube_case
from tests.reference import ReferenceEDMD
from tests.unit.test_against_reference import assert_same_sequence

#: excess kurtosis + 3 of the two distributions at δ = 0.2 (tests/unit/test_size_distribution.py)
KURTOSIS = {"uniform": 1.8, "lognormal": 3.67}

WALLED = """name = "poly-walls"
[particles]
N = {N}
phi = {phi}
density = 2.0
size_distribution = {{kind = "{kind}", mean = 1.0, polydispersity = 0.2, seed = 9}}
[box]
Lx = 7.0
Ly = 7.0
H = 10.0
[boundary]
kind = "walls"
shear_rate = {gamma}
[walls]
arrangement = "irregular"
count = 28
seed = 2
[collision]
restitution = "constant"
e0 = {e0}
[initial]
kind = "random"
temperature = 1.0
seed = 6
[run]
time = 1.0
"""

LE = sheared_cube_case(
    "poly-le", "N = {N}\nphi = 0.2\ndensity = 1.0\nsize_distribution = {{kind = \"{kind}\", mean = 1.0, "
    "polydispersity = 0.2, seed = 3}}", 1.5, "time = 1.0\n", seed=8)


def _sample_ok(d, mean, delta, kind):
    """The sample's mean and std/mean within 5 standard errors of the requested ones."""
    N = len(d)
    assert np.mean(d) == pytest.approx(mean, abs=5 * delta * mean / math.sqrt(N))
    assert np.std(d) / np.mean(d) == pytest.approx(
        delta, abs=5 * delta * math.sqrt((KURTOSIS[kind] - 1) / (4 * N)))


def _clearance_walled(r, radius, n_mobile, Lxy):
    """Smallest r_ij/(a_i + a_j) over every pair with a mobile sphere, hemispheres included
    (minimum image along x and y, none along z), by brute force."""
    d = r[:n_mobile, None, :] - r[None, :, :]
    d[..., :2] -= Lxy * np.round(d[..., :2] / Lxy)
    q = np.sqrt((d ** 2).sum(-1)) / (radius[:n_mobile, None] + radius[None, :])
    q[np.arange(n_mobile), np.arange(n_mobile)] = np.inf
    return float(q.min())


def _clearance_le(r, diam, box: FrameBox):
    """Smallest r_ij/σ_ij over all pairs, nearest Lees–Edwards image, by brute force."""
    N = len(r)
    d = box.minimum_image((r[:, None, :] - r[None, :, :]).reshape(-1, 3)).reshape(N, N, 3)
    q = np.sqrt((d ** 2).sum(-1)) / (0.5 * (diam[:, None] + diam[None, :]))
    q[np.arange(N), np.arange(N)] = np.inf
    return float(q.min())


@pytest.mark.slow  # a few thousand collisions between walls: minutes with numba off
@pytest.mark.parametrize("kind, gamma, e0", [("lognormal", 0.0, 1.0), ("uniform", 1.0, 0.9)])
def test_polydisperse_spheres_between_walls(kind, gamma, e0):
    """N = 170 (200) spheres of a size distribution (δ = 0.2, φ ≈ 0.2 (0.24)) in a 7 × 7 × 10
    gap between two walls of 28 hemispheres of
    the mean diameter: the sample has the requested mean and δ (5 standard errors), every
    sphere has its own radius and mass ρ_s π σ_i³/6, and after 30 collisions per particle no
    pair, hemispheres included, is closer than a_i + a_j (1e-9) and every centre is its own
    radius inside the plates. Walls at rest and e = 1: the kinetic energy is conserved to
    1e-10 (relative). Walls moving ±γH/2 along x: the flow picks up the walls' shear, the mean
    u_x of the upper half of the spheres above that of the lower half."""
    N = 200 if gamma else 170
    # φ must be the sample's in the given box
    phi = np.sum(math.pi * sample_diameters(kind, 1.0, 0.2, N, seed=9) ** 3 / 6) / 490.0
    c = Case.from_toml(WALLED.format(N=N, phi=repr(float(phi)), kind=kind, gamma=gamma, e0=e0))
    d = c.diameters()
    _sample_ok(d, 1.0, 0.2, kind)
    assert c.sized and c.walled and c.sigma == pytest.approx(np.mean(d), rel=1e-12)
    st = initial_state(c, np.random.default_rng(1))
    n_w = len(st.r) - N
    assert n_w == 56
    assert np.array_equal(st.radius[:N], d / 2)
    assert np.allclose(st.inv_mass[:N], 6 / (2.0 * math.pi * d ** 3), rtol=1e-12)
    eng = make_engine(c, st)
    Lxy, H = c.L[0], c.L[2]
    e_start = eng.kinetic_energy()
    for _ in range(5):
        eng.advance(np.inf, max_collisions=6 * N // 2)
        eng.stream_all()
        r = eng.in_id_order(eng.positions())
        radius = eng.in_id_order(eng.p.radius)
        assert _clearance_walled(r, radius, N, Lxy) >= 1 - 1e-9
        z = r[:N, 2]
        assert np.all(z >= d / 2 * (1 - 1e-9)) and np.all(z <= H - d / 2 * (1 - 1e-9))
    assert eng.counters()["wall_collisions"] > 100
    if not gamma:
        assert eng.kinetic_energy() == pytest.approx(e_start, rel=1e-10)
    else:
        v = eng.in_id_order(eng.p.v)[:N]
        upper = z > H / 2
        assert v[upper, 0].mean() > v[~upper, 0].mean()


@pytest.mark.slow  # 100 collisions per particle under shear: minutes with numba off
@pytest.mark.parametrize("kind", ["lognormal", "uniform"])
def test_polydisperse_lees_edwards_shear_keeps_the_imposed_rate(kind):
    """N = 400 spheres of a size distribution (δ = 0.2) at φ = 0.2 under Lees–Edwards shear
    γ = 1, e = 0.9: the sample has the requested mean and δ (5 standard errors) and fills the
    box to φ = Σπσ_i³/(6V) (1e-12); over 20 frames after 40 collisions per particle the
    least-squares slope of v_x against z is γ within 5 % (measured 1.001 ± 0.005 lognormal,
    1.006 ± 0.007 uniform); no pair is closer than σ_ij through the sheared
    images (1e-9); and the total momentum, the peculiar one along y and z, stays 0 (1e-9
    relative to Σ m|v|): collisions conserve it and crossing the sheared faces only changes
    v_x."""
    N = 400
    c = Case.from_toml(LE.format(N=N, kind=kind))
    d = c.diameters()
    _sample_ok(d, 1.0, 0.2, kind)
    L = np.asarray(c.L)
    assert np.sum(math.pi * d ** 3 / 6) / np.prod(L) == pytest.approx(0.2, rel=1e-12)
    eng = make_engine(c, initial_state(c, np.random.default_rng(2)))
    m = 1 / eng.in_id_order(eng.p.inv_mass)
    eng.advance(np.inf, max_collisions=40 * N // 2)
    slopes = []
    for _ in range(20):
        eng.advance(np.inf, max_collisions=N)
        eng.stream_all()
        r = np.mod(eng.in_id_order(eng.positions()), L)
        v = eng.in_id_order(eng.p.v)
        slopes.append(np.polyfit(r[:, 2], v[:, 0], 1)[0])
        scale = np.sum(m * np.linalg.norm(v, axis=1))
        assert np.abs(np.sum(m[:, None] * v, 0)[1:]).max() < 1e-9 * scale
    assert np.mean(slopes) == pytest.approx(1.0, rel=0.05)
    box = FrameBox(L, le_offset=le_offset(eng.box, eng.time), shear_rate=1.0)
    assert _clearance_le(r, d, box) >= 1 - 1e-9


@pytest.mark.slow  # 400 brute-force steps per case: minutes with numba off
@pytest.mark.parametrize("mu", [0.0, 0.2])
def test_polydisperse_lees_edwards_same_collision_sequence_as_brute_force(mu):
    """N = 60 spheres with lognormal diameters (δ = 0.25) and masses ∝ σ_i³, under
    Lees–Edwards shear γ = 1.2 with e(V_n), smooth or rough: the first 400 collisions are the
    same pairs in the same order as all-pairs all-images brute force, times to 1e-9
    (relative), final velocities and spins to 1e-8."""
    rng = np.random.default_rng(77)
    N, phi, gamma = 60, 0.22, 1.2
    diam = sample_diameters("lognormal", 1.0, 0.25, N, seed=5)
    mass = diam ** 3
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / phi) ** (1 / 3)) * [1.0, 1.1, 0.95]
    L *= (np.sum(math.pi * diam ** 3 / 6) / phi / np.prod(L)) ** (1 / 3)
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    v[:, 0] += gamma * (r[:, 2] - L[2] / 2)
    w = rng.normal(size=(N, 3)) if mu else np.zeros((N, 3))
    beta0 = 0.4 if mu else -1.0
    ref = ReferenceEDMD(r, v, w, L, 1.0, e0=0.9, V0=0.5, alpha=0.2, velocity_dependent=True,
                        mu=mu, beta0=beta0, shear_rate=gamma, radius=diam / 2, mass=mass)
    law = make_law(sigma=1.0, e0=0.9, restitution=1, V0=0.5, alpha=0.2, mu=mu, beta0=beta0)
    eng = Engine(new_particles(r, v, w, 1.0 / mass, radius=diam / 2),
                 make_box(L, gamma, True), law, buffer_capacity=64)
    n = 400
    assert_same_sequence(eng, ref, n)
    eng.stream_all(ref.t)
    order = np.argsort(eng.ids)
    assert np.allclose(eng.p.v[order], ref.v, atol=1e-8)
    assert np.allclose(eng.p.omega[order], ref.w, atol=1e-8)
