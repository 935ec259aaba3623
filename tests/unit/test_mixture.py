"""Mixtures of spheres of several diameters and masses: the engine against an all-pairs
brute-force reference, and two-body collisions against their closed forms."""
import math

import numpy as np
import pytest

from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine, check_no_overlap
from granflow.errors import OverlapError
from granflow.state import MixedParticles, Particles, new_particles
from tests.conftest import make_law
from tests.reference import ReferenceEDMD
from tests.unit.test_against_reference import assert_same_sequence

#: diameters 1.4 : 1 and masses 2 : 1 (not 1.4³ = 2.744: a mass ratio of its own)
SIZE_RATIO = 1.4
MASS_RATIO = 2.0

CASES = {
    "periodic-elastic": dict(phi=0.25, e0=1.0, velocity_dependent=False, mu=0.0, beta0=-1.0,
                             shear_rate=0.0),
    "periodic-rough": dict(phi=0.3, e0=0.8, velocity_dependent=False, mu=0.3, beta0=0.4,
                           shear_rate=0.0),
    "periodic-elastic-lists": dict(phi=0.3, e0=1.0, velocity_dependent=False, mu=0.0,
                                   beta0=-1.0, shear_rate=0.0, skin=0.3),
    "periodic-rough-lists": dict(phi=0.3, e0=0.7, velocity_dependent=True, mu=0.41, beta0=0.4,
                                 shear_rate=0.0, skin=0.15),
    "lees-edwards-e(vn)": dict(phi=0.25, e0=0.9, velocity_dependent=True, mu=0.0, beta0=-1.0,
                               shear_rate=0.8),
    "lees-edwards-rough": dict(phi=0.2, e0=0.93, velocity_dependent=True, mu=0.123, beta0=0.4,
                               shear_rate=1.5),
    "lees-edwards-rough-sliding": dict(phi=0.2, e0=0.93, velocity_dependent=True, mu=0.123,
                                       beta0=0.4, shear_rate=1.5, layers_per_slab=1,
                                       aspect=(1.6, 1.0, 1.6)),
}


def binary(N, rng):
    """50:50: even slots large (σ = 1.4, m = 2), odd slots small (σ = 1, m = 1)."""
    large = np.arange(N) % 2 == 0
    diam = np.where(large, SIZE_RATIO, 1.0)
    mass = np.where(large, MASS_RATIO, 1.0)
    return diam, mass


@pytest.mark.slow  # seven 400-collision sequences: minutes with numba off, seconds compiled
@pytest.mark.parametrize("name", list(CASES))
def test_mixture_same_collision_sequence_as_brute_force(name):
    """A 50:50 binary mixture (size ratio 1.4, mass ratio 2), N = 60: the first 400 collisions
    are the same pairs in the same order as all-pairs all-images brute force, times to 1e-9
    (relative), final velocities and spins to 1e-8."""
    c = CASES[name]
    rng = np.random.default_rng(2025)
    N = 60
    diam, mass = binary(N, rng)
    side = (np.sum(math.pi * diam ** 3 / 6) / c["phi"]) ** (1 / 3)
    L = side * np.array(c.get("aspect", (1.0, 1.1, 0.95)))
    L *= (side ** 3 / np.prod(L)) ** (1 / 3)
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    if c["shear_rate"]:
        v[:, 0] += c["shear_rate"] * (r[:, 2] - L[2] / 2)
    w = rng.normal(size=(N, 3)) if c["mu"] else np.zeros((N, 3))
    ref = ReferenceEDMD(r, v, w, L, 1.0, e0=c["e0"], V0=0.5, alpha=0.2,
                        velocity_dependent=c["velocity_dependent"], mu=c["mu"], beta0=c["beta0"],
                        shear_rate=c["shear_rate"], radius=diam / 2, mass=mass)
    law = make_law(sigma=1.0, e0=c["e0"], restitution=int(c["velocity_dependent"]), V0=0.5,
                   alpha=0.2, mu=c["mu"], beta0=c["beta0"])
    p = new_particles(r, v, w, 1.0 / mass, radius=diam / 2)
    assert isinstance(p, MixedParticles)
    eng = Engine(p, make_box(L, c["shear_rate"], c["shear_rate"] > 0), law, buffer_capacity=64,
                 skin=c.get("skin"), layers_per_slab=c.get("layers_per_slab", 0))
    # cells at least the largest contact distance wide
    assert np.all(eng.cells.width >= SIZE_RATIO + (c.get("skin") or 0.0))
    if c.get("layers_per_slab"):
        assert eng.cells.slabs > 1
    n = 400
    kinds = {int(diam[a[1]] > 1) + int(diam[a[2]] > 1) for a in assert_same_sequence(eng, ref, n)}
    assert kinds == {0, 1, 2}  # small-small, small-large and large-large contacts all occurred
    eng.stream_all(ref.t)
    order = np.argsort(eng.ids)
    assert np.allclose(eng.p.v[order], ref.v, atol=1e-8)
    assert np.allclose(eng.p.omega[order], ref.w, atol=1e-8)
    assert eng.kinetic_energy() == pytest.approx(
        0.5 * np.sum(mass * np.sum(ref.v ** 2, 1))
        + 0.5 * np.sum(0.4 * mass * (diam / 2) ** 2 * np.sum(ref.w ** 2, 1)), rel=1e-10)


def _two(r, v, radius, inv_mass, omega=None, L=50.0, law=None):
    p = new_particles(np.asarray(r, float), np.asarray(v, float),
                      np.zeros((2, 3)) if omega is None else np.asarray(omega, float),
                      np.asarray(inv_mass, float), radius=radius)
    eng = Engine(p, make_box(np.full(3, L)), law or make_law(e0=0.8), buffer_capacity=8)
    rec = {}

    def grab(buf, k):
        rec.update(t=float(buf.time[0]), J=buf.impulse[0].copy(), pos=buf.position[0].copy(),
                   i=int(buf.i[0]))

    eng.advance(np.inf, max_collisions=1, on_events=grab)
    return eng, rec


def test_head_on_unequal_masses_and_contact_time():
    """Head-on along x: radii 0.7 and 0.5, masses 3 and 1, e = 0.8. Contact when the centres
    are 1.2 apart: t = (gap - 1.2)/closing speed exactly; after it v1' = (m1 v1 + m2 v2 -
    m2 e (v1 - v2))/(m1 + m2), v2' = (m1 v1 + m2 v2 + m1 e (v1 - v2))/(m1 + m2), so momentum
    is conserved and the relative velocity is reversed times e (to 1e-12)."""
    m1, m2, e = 3.0, 1.0, 0.8
    v1, v2 = 1.5, -0.5
    x1, x2 = 10.0, 15.0
    eng, rec = _two([[x1, 20, 20], [x2, 20, 20]], [[v1, 0, 0], [v2, 0, 0]], [0.7, 0.5],
                    [1 / m1, 1 / m2], law=make_law(e0=e))
    t_c = (x2 - x1 - 1.2) / (v1 - v2)
    assert rec["t"] == pytest.approx(t_c, rel=1e-13)
    # the contact point is the large sphere's centre plus its radius along the normal
    assert rec["pos"][0] == pytest.approx(x1 + v1 * t_c + 0.7, rel=1e-13)
    eng.stream_all()
    u1, u2 = eng.p.v[0, 0], eng.p.v[1, 0]
    P = m1 * v1 + m2 * v2
    assert u1 == pytest.approx((P - m2 * e * (v1 - v2)) / (m1 + m2), rel=1e-12)
    assert u2 == pytest.approx((P + m1 * e * (v1 - v2)) / (m1 + m2), rel=1e-12)
    assert m1 * u1 + m2 * u2 == pytest.approx(P, rel=1e-12)
    assert (u2 - u1) == pytest.approx(e * (v1 - v2), rel=1e-12)


def test_oblique_contact_time_of_unequal_spheres():
    """Spheres of radii 0.9 and 0.35 on skew lines: the contact time is the smaller root of
    |Δr + Δv t| = 1.25, and at it the centres are 1.25 apart (to 1e-12)."""
    r = np.array([[10.0, 10.0, 10.0], [13.0, 10.8, 9.5]])
    v = np.array([[0.4, 0.1, -0.05], [-0.9, -0.2, 0.15]])
    dr, dv = r[1] - r[0], v[1] - v[0]
    a, b, c = dv @ dv, dr @ dv, dr @ dr - 1.25 ** 2
    t_c = (-b - math.sqrt(b * b - a * c)) / a
    eng, rec = _two(r, v, [0.9, 0.35], [1.0, 0.25])
    assert rec["t"] == pytest.approx(t_c, rel=1e-12)
    d = (r[1] + v[1] * t_c) - (r[0] + v[0] * t_c)
    assert np.linalg.norm(d) == pytest.approx(1.25, rel=1e-12)


def test_rough_unequal_spheres_conserve_angular_momentum():
    """A grazing rough collision of a heavy large and a light small sphere (Walton friction,
    I_a = K m_a σ_a²/4): linear momentum and the angular momentum about the contact point,
    Σ m_a r_a × v_a + I_a ω_a, are conserved (to 1e-12), and the energy lost matches the
    law's dE."""
    law = make_law(e0=0.85, mu=0.3, beta0=0.35)
    r = np.array([[10.0, 10.0, 10.0], [11.2, 10.5, 10.2]])
    v = np.array([[0.5, -0.2, 0.1], [-0.6, 0.3, 0.0]])
    om = np.array([[0.0, 1.0, -2.0], [3.0, 0.0, 1.0]])
    rad = np.array([0.75, 0.4])
    m = np.array([2.5, 0.6])
    I = 0.4 * m * (2 * rad) ** 2 / 4
    eng, rec = _two(r, v, rad, 1 / m, omega=om, law=law)
    t = rec["t"]
    rc = r + v * t

    def moments(vel, spin):
        P = (m[:, None] * vel).sum(0)
        Lang = sum(m[a] * np.cross(rc[a], vel[a]) + I[a] * spin[a] for a in range(2))
        E = 0.5 * np.sum(m * np.sum(vel ** 2, 1)) + 0.5 * np.sum(I * np.sum(spin ** 2, 1))
        return P, Lang, E

    P0, L0, E0 = moments(v, om)
    eng.stream_all()
    P1, L1, E1 = moments(eng.p.v, eng.p.omega)
    assert np.allclose(P1, P0, rtol=0, atol=1e-12)
    assert np.allclose(L1, L0, rtol=0, atol=1e-11)
    assert E1 < E0
    assert np.linalg.norm(rc[1] - rc[0]) == pytest.approx(1.15, rel=1e-12)


def test_one_diameter_particles_are_not_a_mixture():
    """No radius gives the one-diameter tuple (kernels compiled apart), radii the mixture's."""
    r = np.zeros((2, 3))
    assert type(new_particles(r, r, r, np.ones(2))) is Particles
    assert type(new_particles(r, r, r, np.ones(2), radius=[0.5, 0.7])) is MixedParticles
    with pytest.raises(ValueError):
        new_particles(r, r, r, np.ones(2), radius=[0.5])
    with pytest.raises(ValueError):
        new_particles(r, r, r, np.ones(2), radius=[0.5, -1.0])


def test_overlap_check_uses_pair_contact_distances():
    """Centres 1.1 apart: fine for diameters 1 and 1, an overlap for 1.4 and 1 (contact 1.2)."""
    r = np.array([[1.0, 1.0, 1.0], [2.1, 1.0, 1.0], [3.5, 3.5, 3.5]])
    L = np.full(3, 5.0)
    check_no_overlap(r, L, np.array([1.0, 1.0, 1.4]))
    with pytest.raises(OverlapError, match="contact distance"):
        check_no_overlap(r, L, np.array([1.4, 1.0, 1.0]))


def test_mixed_insertion_respects_pair_distances():
    """Random insertion of 300 spheres, half σ = 1.4, half σ = 1, at φ = 0.3: no pair closer
    than (σ_i + σ_j)/2, checked by all pairs (minimum image)."""
    rng = np.random.default_rng(5)
    N = 300
    diam = np.where(np.arange(N) < N // 2, 1.4, 1.0)
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / 0.3) ** (1 / 3))
    r = random_positions(N, L, diam, rng)
    d = r[:, None, :] - r[None, :, :]
    d -= L * np.round(d / L)
    dist = np.sqrt((d ** 2).sum(-1)) + np.eye(N) * 1e9
    assert np.all(dist >= (diam[:, None] + diam[None, :]) / 2)


@pytest.mark.slow
def test_mixture_checkpoint_resumes_bit_for_bit(tmp_path):
    """A Lees–Edwards rough mixture run 600 collisions straight, and 300 + checkpoint (written,
    read back, a new engine) + 300: the same particles, radii and calendar, bit for bit."""
    from granflow.io import checkpoint as ckpt

    rng = np.random.default_rng(7)
    N = 80
    diam, mass = binary(N, rng)
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / 0.25) ** (1 / 3))
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    w = rng.normal(size=(N, 3))
    law = make_law(e0=0.9, mu=0.2, beta0=0.3)

    def fresh():
        return Engine(new_particles(r, v, w, 1.0 / mass, radius=diam / 2),
                      make_box(L, 1.0, True), law, buffer_capacity=64)

    a = fresh()
    a.advance(np.inf, max_collisions=600)
    b = fresh()
    b.advance(np.inf, max_collisions=300)
    ckpt.save(tmp_path / "c.h5", b, {})
    t, _ = ckpt.load(tmp_path / "c.h5")
    assert isinstance(t["particles"], MixedParticles)
    c = Engine(t["particles"], t["box"], law, buffer_capacity=64, cells=t["cells"],
               calendar=t["calendar"], control=t["control"], neighbours=t["neighbours"],
               ids=t["ids"])
    c.advance(np.inf, max_collisions=300)
    for name in ("r", "v", "omega", "t_last", "counter", "radius"):
        assert np.array_equal(getattr(a.p, name), getattr(c.p, name)), name
    assert np.array_equal(a.cal.time, c.cal.time)


@pytest.mark.parametrize("skin", [None, 0.3])
def test_mixture_renumbering_slots_leaves_the_dynamics_unchanged(skin):
    """Slots renumbered in cell order every half collision per particle carry their radii
    along: the same trajectory, particle by particle, as without renumbering (to 1e-12)."""
    rng = np.random.default_rng(8)
    N = 400
    diam, mass = binary(N, rng)
    L = np.full(3, (np.sum(math.pi * diam ** 3 / 6) / 0.3) ** (1 / 3))
    r = random_positions(N, L, diam, rng)
    v = maxwellian_velocities(N, 1.0, rng)
    runs = []
    for every in (0.0, 0.5):
        eng = Engine(new_particles(r, v, np.zeros((N, 3)), 1.0 / mass, radius=diam / 2),
                     make_box(L), make_law(e0=0.95), skin=skin)
        eng.reorder_every = every
        for _ in range(40):
            eng.advance(eng.time + 0.05)
        eng.stream_all()
        runs.append((eng.in_id_order(eng.p.r), eng.in_id_order(eng.p.v), eng.collisions,
                     eng.in_id_order(eng.p.radius), not np.array_equal(eng.ids, np.arange(N))))
    (ra, va, ca, rad_a, moved_a), (rb, vb, cb, rad_b, moved_b) = runs
    assert not moved_a and moved_b  # the second run really renumbered
    assert np.array_equal(rad_a, diam / 2) and np.array_equal(rad_b, diam / 2)
    assert ca == cb
    assert np.allclose(ra, rb, rtol=0, atol=1e-12) and np.allclose(va, vb, rtol=0, atol=1e-12)


def test_mixture_sphere_meets_a_hemisphere_and_a_plate_at_its_own_radius():
    """Between walls: a sphere of radius 0.7 falling (no gravity) onto a bottom hemisphere of
    radius 0.3 touches it when the centres are 1.0 apart, and bounces (e = 1, infinite mass)
    with v_z reversed; a sphere of radius 0.45 rising to the top plate (no hemisphere under it)
    touches it when its centre is 0.45 below the plate. Times exact to 1e-12."""
    Lx = Ly = 8.0
    H = 6.0
    r = np.array([[2.0, 2.0, 2.5], [6.0, 6.0, 3.0], [2.0, 2.0, 0.0], [0.5, 0.5, H]])
    v = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 0.8], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    radius = np.array([0.7, 0.45, 0.3, 0.25])
    p = new_particles(r, v, np.zeros((4, 3)), np.array([1.0, 0.5, 0.0, 0.0]), radius=radius)
    box = make_box((Lx, Ly, H), walls={"first": (2, 3, 4), "z": (0.0, H), "ux": (0.0, 0.0)})
    eng = Engine(p, box, make_law(e0=1.0), buffer_capacity=8)
    got = []

    def grab(buf, k):
        got.extend((float(buf.time[a]), int(buf.i[a]), int(buf.j[a]), int(buf.kind[a]))
                   for a in range(k))

    eng.advance(np.inf, max_collisions=2, on_events=grab)
    t_hemi = (2.5 - 1.0) / 1.0
    t_plate = (H - 0.45 - 3.0) / 0.8
    assert got[0][:3] == (pytest.approx(t_hemi, rel=1e-12), 0, 2)
    assert got[1][0] == pytest.approx(t_plate, rel=1e-12) and got[1][1] == 1
    eng.stream_all()
    assert eng.p.v[0, 2] == pytest.approx(1.0, rel=1e-12)
    assert eng.p.v[1, 2] == pytest.approx(-0.8, rel=1e-12)


def _walled_mixture(N, gravity, law, seed, H=8.0, Lxy=6.0, ux=(0.0, 0.0)):
    """N spheres of a 50:50 binary (σ 1.4 : 1, mass 2 : 1) between two walls of 4 × 4
    hemispheres of diameter 1 at z = 0 and H, 1.5 apart (a small sphere reaches the plate
    between four of them), placed by the walled mixture builder."""
    from granflow.builders.packing import mixture_between_walls
    from granflow.builders.walls import regular_layout

    rng = np.random.default_rng(seed)
    diam, mass = binary(N, rng)
    xy = regular_layout(16, Lxy, Lxy)
    r_mob = mixture_between_walls(diam, (Lxy, Lxy, H), rng, xy, xy, 1.0)
    M = len(xy)
    r = np.concatenate([r_mob, np.c_[xy, np.zeros(M)], np.c_[xy, np.full(M, H)]])
    v = np.zeros_like(r)
    v[:N] = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    v[N:N + M, 0], v[N + M:, 0] = ux
    w = np.zeros_like(r)
    if law.mu > 0:
        w[:N] = rng.normal(size=(N, 3))
    radius = np.r_[diam, np.ones(2 * M)] / 2
    p = new_particles(r, v, w, np.r_[1.0 / mass, np.zeros(2 * M)], radius=radius)
    box = make_box((Lxy, Lxy, H), gravity=gravity,
                   walls={"first": (N, N + M, N + 2 * M), "z": (0.0, H), "ux": ux})
    return Engine(p, box, law, buffer_capacity=256), radius, mass


def _all_pairs_clear(eng, radius, Lxy, tol=1e-9):
    """Smallest r_ij/(a_i + a_j) over all pairs with a mobile sphere (minimum image in x and
    y, none in z: the walls bound it), by brute force."""
    r = eng.positions()
    mob = eng.p.inv_mass > 0
    d = r[mob][:, None, :] - r[None, :, :]
    d[..., :2] -= Lxy * np.round(d[..., :2] / Lxy)
    dist = np.sqrt((d ** 2).sum(-1))
    contact = radius[mob][:, None] + radius[None, :]
    q = dist / contact
    q[np.arange(mob.sum()), np.flatnonzero(mob)] = np.inf
    return q.min()


@pytest.mark.slow  # thousands of collisions: minutes with numba off
def test_walled_mixture_under_gravity_conserves_energy_and_never_overlaps():
    """An elastic 1.4 : 1 mixture (mass ratio 2) between hemisphere walls under gravity, placed
    by the walled mixture builder at φ = 0.3 (compressed from 0.25): after every 2000 of
    20000 collisions no pair (all pairs, brute force) is closer than a_i + a_j, every centre
    is at least its own radius from the plates, and kinetic + potential energy is conserved to
    1e-10 (relative)."""
    N, H, Lxy = 80, 8.0, 6.0
    eng, radius, mass = _walled_mixture(N, -2.0, make_law(e0=1.0), 11, H=H, Lxy=Lxy)
    phi = np.sum(math.pi * (2 * radius[:N]) ** 3 / 6) / (Lxy * Lxy * H)
    assert phi > 0.25  # the builder compressed the mixture
    assert _all_pairs_clear(eng, radius, Lxy) >= 1 - 1e-9

    def energy():
        eng.stream_all()
        return eng.kinetic_energy() + eng.potential_energy()

    E0 = energy()
    for _ in range(10):
        eng.advance(np.inf, max_collisions=2000)
        eng.stream_all()
        assert _all_pairs_clear(eng, radius, Lxy) >= 1 - 1e-9
        z = eng.positions()[:N, 2]
        assert np.all(z >= radius[:N] * (1 - 1e-9)) and np.all(z <= H - radius[:N] * (1 - 1e-9))
    assert abs(energy() - E0) / E0 < 1e-10
    c = eng.counters()
    assert c["wall_collisions"] > 500 and c["plate_collisions"] > 0


@pytest.mark.slow  # thousands of collisions: minutes with numba off
def test_walled_mixture_wall_impulses_balance_the_momentum():
    """A rough inelastic mixture (e(V_n) and the TC model, so that spheres resting on the
    floor do not collapse) sheared between moving walls under gravity: Σ m_i Δv_i =
    −(impulses the walls received) + Σ m_i g Δt, to round-off (every wall collision recorded
    once, with each sphere's own mass)."""
    N, g = 80, 2.0
    law = make_law(e0=0.85, restitution=1, mu=0.3, beta0=0.3, tc=1e-3)
    eng, radius, mass = _walled_mixture(N, -g, law, 12,
                                        ux=(-0.5, 0.5))
    J = np.zeros(3)

    def grab(buf, k):
        wall = buf.j[:k] >= N
        J[:] += buf.impulse[:k][wall].sum(axis=0)

    eng.stream_all()
    P0 = (mass[:, None] * eng.p.v[:N]).sum(0)
    t0 = eng.time
    eng.advance(t0 + 3.0, on_events=grab)
    eng.stream_all()
    dP = (mass[:, None] * eng.p.v[:N]).sum(0) - P0
    expected = -J + np.array([0.0, 0.0, -g * mass.sum() * (eng.time - t0)])
    assert dP == pytest.approx(expected, rel=1e-9, abs=1e-9 * np.abs(J).max())
    assert eng.counters()["wall_collisions"] > 200


@pytest.mark.slow  # 250 brute-force steps: minutes with numba off
@pytest.mark.parametrize("mu, ux", [(0.0, (0.0, 0.0)), (0.3, (-0.6, 0.6))])
def test_walled_mixture_same_collision_sequence_as_brute_force(mu, ux):
    """A 1.4 : 1 mixture (mass ratio 2) between walls of touching hemispheres of diameter 1
    (no sphere reaches a plate), at rest or moving ±0.6 along x, smooth or rough, no gravity:
    the first 250 collisions are the same pairs in the same order as all-pairs brute force
    (images along x and y), times to 1e-9 (relative), velocities and spins to 1e-8."""
    from granflow.builders.walls import regular_layout
    from tests.reference import ReferenceWalledEDMD

    rng = np.random.default_rng(31)
    N, Lxy, H = 40, 6.0, 7.0
    diam, mass = binary(N, rng)
    xy = regular_layout(36, Lxy, Lxy)  # spacing 1: the plate is out of reach
    from granflow.builders.packing import mixture_between_walls

    r_mob = mixture_between_walls(diam, (Lxy, Lxy, H), rng, xy, xy, 1.0)
    M = len(xy)
    r = np.concatenate([r_mob, np.c_[xy, np.zeros(M)], np.c_[xy, np.full(M, H)]])
    v = np.zeros_like(r)
    v[:N] = maxwellian_velocities(N, 1.0, rng) / np.sqrt(mass)[:, None]
    v[N:N + M, 0], v[N + M:, 0] = ux
    w = np.zeros_like(r)
    if mu:
        w[:N] = rng.normal(size=(N, 3))
    radius = np.r_[diam, np.ones(2 * M)] / 2
    masses = np.r_[mass, np.full(2 * M, np.inf)]
    ref = ReferenceWalledEDMD(r, v, w, (Lxy, Lxy, H), radius, masses, e0=0.9, mu=mu,
                              beta0=0.4 if mu else -1.0, velocity_dependent=True)
    law = make_law(e0=0.9, restitution=1, mu=mu, beta0=0.4)
    p = new_particles(r, v, w, np.r_[1.0 / mass, np.zeros(2 * M)], radius=radius)
    box = make_box((Lxy, Lxy, H), walls={"first": (N, N + M, N + 2 * M), "z": (0.0, H),
                                         "ux": ux})
    eng = Engine(p, box, law, buffer_capacity=64)
    # the rough sheared run agrees to 1e-9 in time for 299 collisions, then the chaos of the
    # dense packing amplifies round-off past it (one-off run); 250 leave a margin
    n = 250
    walls = sum(a[2] >= N for a in assert_same_sequence(eng, ref, n))
    assert walls > 20 and eng.counters()["plate_collisions"] == 0
    eng.stream_all(ref.t)
    assert np.allclose(eng.p.v[:N], ref.v[:N], atol=1e-8)
    assert np.allclose(eng.p.omega[:N], ref.w[:N], atol=1e-8)
