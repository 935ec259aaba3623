"""Wall stress on a tiling of small sensors (docs/physics.md §9).

Synthetic records are Poisson impacts, uniform over the wall, with exponentially distributed
normal impulses; the sensor signal is then a compound Poisson sum, whose mean, variance and
PDF shape are known. A short walled shear cell checks the same statistics on real impulses.
"""
import math

import numpy as np
import pytest

from granflow.analysis import (
    SensorStress,
    StressPDF,
    WallStress,
    compound_poisson_moments,
    expected_impacts,
    sensor_area_for,
)

RATE = 5e4        # impacts per m² per s: 50 per window on a 1 m² wall at 1 kHz
J0 = 1e-3         # mean normal impulse [kg m/s]
F_S = 1000.0      # sample rate [Hz]
T = 2.0           # record length [s]: 2000 windows


def poisson_record(seed, L=(1.0, 1.0), rate=RATE, T=T, walls=1):
    """A Poisson process of impacts on ``walls`` walls of L_x × L_y, times uniform in [0, T):
    J_z ~ Exp(J0), J_x = 0.3 J_z ξ (ξ standard normal), J_y = 0."""
    rng = np.random.default_rng(seed)
    n = rng.poisson(rate * L[0] * L[1] * T * walls)
    J = np.zeros((n, 3))
    J[:, 2] = rng.exponential(J0, n)
    J[:, 0] = 0.3 * J[:, 2] * rng.normal(size=n)
    return dict(time=rng.uniform(0, T, n), wall=rng.integers(0, walls, n), impulse=J,
                x=rng.uniform(0, L[0], n), y=rng.uniform(0, L[1], n))


def test_pooled_sensor_mean_is_the_wall_mean():
    """Sensors of side 0.095 m leave a strip of 0.05 m of the 1 m wall untiled, so their pooled
    mean is an independent-ish estimate of the wall's: the difference D of the two means of
    S_z and of S_x lies within 4 standard deviations of D for compound Poisson impacts,
    Var D = ν⟨J²⟩/T [(1 − f)²/A_t + (1 − f)/A_w] with f = A_t/A_w (tiled over whole area)."""
    rec = poisson_record(1)
    ss = SensorStress(F_S, 0.095, (1.0, 1.0)).compute(**rec, t_start=0.0, t_end=T)
    ws = WallStress(F_S, area=1.0).compute(**rec, t_start=0.0, t_end=T)
    assert (ss.n_x, ss.n_y, ss.n_sensors) == (10, 10, 100)
    A_t, A_w = ss.tiled_area, 1.0
    f = A_t / A_w
    for j, J2 in ((2, 2 * J0 ** 2), (0, 0.09 * 2 * J0 ** 2)):  # ⟨J_x²⟩ = 0.09 ⟨J_z²⟩
        sd = math.sqrt(RATE * J2 / T * ((1 - f) ** 2 / A_t + (1 - f) / A_w))
        d = ss.stress_mean[0, j] - ws.stress_mean[0, j]
        assert abs(d) < 4 * sd, (j, d, sd)
    # and both are ν⟨J_z⟩ = 50 Pa within 4 standard errors of the wall mean
    assert ws.stress_mean[0, 2] == pytest.approx(RATE * J0, abs=4 * math.sqrt(RATE * 2 * J0 ** 2 / T))


def test_pdf_shape_is_set_by_impacts_per_window():
    """λ decides the PDF: sensors chosen by sensor_area_for(ν, f_s, 0.5) see λ = 0.5 (within 4
    Poisson standard errors) and their pooled PDF is exponential, as a whole and in its tail
    above the mean; the whole wall (λ = 50) is Gaussian in both."""
    rec = poisson_record(2)
    side = math.sqrt(sensor_area_for(RATE, F_S, 0.5))
    assert side == pytest.approx(0.1, rel=1e-12)
    ss = SensorStress(F_S, side, (1.0, 1.0)).compute(**rec, t_start=0.0, t_end=T)
    lam = expected_impacts(RATE, F_S, ss.sensor_area)
    n_samples = ss.n_sensors * len(ss.times)
    assert ss.impacts_per_window[0] == pytest.approx(lam, abs=4 * math.sqrt(lam / n_samples))
    small = StressPDF().compute(ss.stress_pooled[0, :, 2])
    wall = StressPDF().compute(WallStress(F_S, area=1.0).compute(**rec, t_start=0.0, t_end=T)
                               .stress[0, :, 2])
    assert (small.best_fit, small.tail_best_fit) == ("exponential", "exponential")
    assert (wall.best_fit, wall.tail_best_fit) == ("gaussian", "gaussian")


def _variance_se(lam, moments, scale, n):
    """Standard error of a sample variance of n compound Poisson samples: √((μ4 − σ⁴)/n) with
    μ4 = κ4 + 3κ2², κ_k = λ⟨J^k⟩/scale^k (scale = A_s Δt)."""
    k2 = lam * moments[2] / scale ** 2
    k4 = lam * moments[4] / scale ** 4
    return math.sqrt((k4 + 2 * k2 ** 2) / n)


@pytest.mark.parametrize("side", [0.1, 0.25])
def test_sensor_variance_is_compound_poisson(side):
    """Var S_z of the pooled sensor samples = λ⟨J²⟩/(A_s Δt)² (compound_poisson_moments), within
    4 standard errors of a sample variance (from the cumulants of Exp(J0): ⟨J^k⟩ = k! J0^k),
    for λ = 0.5 and λ = 3.1."""
    rec = poisson_record(3)
    ss = SensorStress(F_S, side, (1.0, 1.0)).compute(**rec, t_start=0.0, t_end=T)
    mean, var = compound_poisson_moments(RATE, F_S, ss.sensor_area, J0, 2 * J0 ** 2)
    lam = expected_impacts(RATE, F_S, ss.sensor_area)
    n = ss.n_sensors * len(ss.times)
    se = _variance_se(lam, {2: 2 * J0 ** 2, 4: 24 * J0 ** 4}, ss.sensor_area / F_S, n)
    assert ss.stress_var[0, 2] == pytest.approx(var, abs=4 * se)
    assert mean == pytest.approx(RATE * J0, rel=1e-12)   # ⟨S⟩ does not depend on A_s


def test_tiles_partition_the_tiled_region():
    """Two walls of 0.7 × 0.5 m, side 0.15 m (4 × 3 tiles, strips of 0.1 and 0.05 m dropped):
    per window, Σ_s S_s A_s Δt equals the impulse of the contacts inside [0, 0.6) × [0, 0.45)
    summed by hand (1e-12), and the counts add up exactly; every sensor equals WallStress with
    that sensor's rectangle."""
    L = (0.7, 0.5)
    rec = poisson_record(4, L=L, rate=2e4, T=0.05, walls=2)
    ss = SensorStress(500.0, 0.15, L).compute(**rec, t_start=0.0, t_end=0.05)
    assert (ss.n_x, ss.n_y) == (4, 3)
    dt = 1 / 500.0
    t, w, J, x, y = (rec[k] for k in ("time", "wall", "impulse", "x", "y"))
    inside = (x < 0.6) & (y < 0.45)
    assert 0 < inside.mean() < 0.9
    total = ss.stress.sum(axis=1) * ss.sensor_area * dt          # (W, K, 3)
    for a in (0, 1):
        for k in range(len(ss.times)):
            m = inside & (w == a) & (t >= k * dt) & (t < (k + 1) * dt)
            np.testing.assert_allclose(total[a, k], J[m].sum(axis=0), rtol=1e-12, atol=1e-18)
            assert ss.counts[a, :, k].sum() == m.sum()
    for s in (0, 5, 11):
        one = WallStress(500.0, sensor=ss.sensor_bounds[s]).compute(**rec, t_start=0.0, t_end=0.05)
        np.testing.assert_allclose(ss.stress[:, s], one.stress, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ss.tiled_stress * ss.tiled_area, total / dt, rtol=1e-12)


def test_sensors_can_move_with_their_wall():
    """Impacts at one point of a wall moving at u = 0.37 m/s (x = (0.05 + u t) mod 1) all land on
    sensor 0 of that wall when the sensors move with it, and on every column of sensors when
    they are fixed in the box."""
    t = np.linspace(0, 3.0, 3001)[:-1]
    x = np.mod(0.05 + 0.37 * t, 1.0)
    rec = dict(time=t, wall=np.ones_like(t, int), impulse=np.tile([0, 0, 1e-3], (len(t), 1)),
               x=x, y=np.full_like(t, 0.05))
    moving = SensorStress(10.0, 0.1, (1.0, 1.0), wall_velocity=(0.0, 0.37)).compute(**rec, t_start=0.0,
                                                                                t_end=3.0)
    fixed = SensorStress(10.0, 0.1, (1.0, 1.0)).compute(**rec, t_start=0.0, t_end=3.0)
    assert moving.counts[0, 0].sum() == moving.counts.sum() == len(t)
    hit = fixed.counts[0].sum(axis=1).reshape(10, 10)[:, 0]
    assert np.all(hit > 0)


# --- real impulses --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    """A 0.3 × 0.3 × 0.25 m shear cell of 1200 spheres (σ = 0.025 m) at φ = 0.45 between walls
    of 64 hemispheres, 1 s of production (about 5000 impacts per wall; a few seconds)."""
    from granflow.config import load_case
    from granflow.io.run_folder import RunFolder
    from granflow.simulation import Simulation

    out = tmp_path_factory.mktemp("sensor_cell")
    case = load_case("DB7").with_overrides([
        "particles.N=1200", "particles.phi=0.45", "box.Lx=0.3", "box.Ly=0.3", "box.H=0.25",
        "walls.count=64", "initial.kind='packing'", "initial.temperature=0.05",
        "run.equilibrate_time=0.3", "run.time=1.0"])
    Simulation(case, out, progress=False).run()
    with RunFolder(out) as run:
        g = run.h5["wall_impulses"]
        rec = {k: g[k][:] for k in ("time", "wall", "impulse", "x", "y")}
        t0 = run.production_start
    t1 = float(rec["time"].max())
    return {"rec": rec, "t0": t0, "t1": t1, "L": (0.3, 0.3), "sigma": case.sigma}


def test_real_impulses_are_compound_poisson_on_small_sensors(cell):
    """Real wall impacts at 250 Hz on 0.04 m sensors (7 × 7, A_s ≈ 2.5 σ², λ ≈ 0.35): the tiles
    partition the tiled region (1e-12 against WallStress on it), the variance of the pooled
    compressive S_z is the compound Poisson one from the measured ν, ⟨J⟩, ⟨J²⟩ (independent
    impacts) within 4 standard errors from the measured ⟨J⁴⟩, and the pooled PDF is best fitted
    by an exponential while the whole wall at 125 Hz (λ ≈ 40) is Gaussian."""
    rec, t0, t1, L = cell["rec"], cell["t0"], cell["t1"], cell["L"]
    ss = SensorStress(250.0, 0.04, L, sigma=cell["sigma"]).compute(**rec, t_start=t0, t_end=t1)
    assert ss.n_sensors == 49 and 2 < ss.sensor_area_star < 3
    a = 0.04 * 7
    region = WallStress(250.0, sensor=(0, a, 0, a)).compute(**rec, t_start=t0, t_end=t1)
    np.testing.assert_allclose(ss.tiled_stress, region.stress, rtol=1e-12, atol=1e-9)
    whole = WallStress(125.0, area=L[0] * L[1]).compute(**rec, t_start=t0, t_end=t1)
    t, w, J, x, y = (rec[k] for k in ("time", "wall", "impulse", "x", "y"))
    for i, wall in enumerate(ss.walls):
        sign = 1.0 if wall == 0 else -1.0      # compressive: the bottom wall pushes up
        on = (t >= t0) & (t < ss.window_edges[-1]) & (w == wall) & (x < a) & (y < a)
        Jz = sign * J[on, 2]
        nu = ss.impact_rate[i]
        assert nu == pytest.approx(on.sum() / (a * a * (ss.window_edges[-1] - t0)), rel=1e-9)
        lam = expected_impacts(nu, 250.0, ss.sensor_area)
        assert 0.2 < lam < 0.6
        _, var = compound_poisson_moments(nu, 250.0, ss.sensor_area, Jz.mean(), np.mean(Jz ** 2))
        n = ss.n_sensors * len(ss.times)
        se = _variance_se(lam, {2: np.mean(Jz ** 2), 4: np.mean(Jz ** 4)}, ss.sensor_area / 250.0, n)
        assert ss.stress_var[i, 2] == pytest.approx(var, abs=4 * se)
        assert StressPDF().compute(sign * ss.stress_pooled[i, :, 2]).best_fit == "exponential"
        assert whole.counts[i].mean() > 30
        assert StressPDF().compute(sign * whole.stress[i, :, 2]).best_fit == "gaussian"


def test_sensor_scan_keeps_the_single_impulse_shape():
    """The dense study's sensor scan on compound Poisson impacts on two walls (the top wall's
    impulses on the particles point down): skewness × √λ stays at the single impulse's
    ⟨J³⟩/⟨J²⟩^{3/2} = 6/2^{3/2} = 2.121 (exponential J) at every side, within 15 % (the largest
    sensor has 18 000 samples, a skewness standard error of about 6 %), while λ grows 64-fold
    and the family goes from exponential (λ ≈ 0.8) to Gaussian (λ ≈ 51)."""
    from granflow.reproduction.dense_analysis import sensor_scan
    from granflow.reproduction.dense_report import scan_invariant

    rec = poisson_record(5, rate=5e5, walls=2)
    rec["impulse"][rec["wall"] == 1] *= -1.0
    sigma = 0.02  # sides 2σ … 16σ = 0.04 … 0.32 m: λ = 5e5 a² / 1 kHz = 0.8 … 51
    scan = sensor_scan(rec, 0.0, sigma, (1.0, 1.0, 0.5), (0.0, 0.0),
                       dict(sigma=sigma, density=1.0, shear_rate=1.0))
    assert [row["side_sigma"] for row in scan] == [2.0, 4.0, 8.0, 16.0]
    for wall in ("top", "bottom"):
        lam = [row[wall]["impacts_per_window"] for row in scan]
        assert lam == pytest.approx([0.8, 3.2, 12.8, 51.2], rel=0.05)
        assert scan_invariant(scan, wall) == pytest.approx([6 / 2 ** 1.5] * 4, rel=0.15)
        assert scan[0][wall]["best_fit"] == "exponential"
        assert (scan[-1][wall]["best_fit"], scan[-1][wall]["tail_best_fit"]) == ("gaussian",
                                                                                  "gaussian")
