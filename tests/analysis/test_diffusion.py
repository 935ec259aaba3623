"""Self-diffusion by MSD and Green–Kubo (granflow.analysis.diffusion, docs/physics.md §7.1)."""
from __future__ import annotations

import dataclasses
import json

import h5py
import numpy as np
import pytest

from granflow.analysis.diffusion import MSD, VACF, SamplingWarning, UnwrapError, msd_direct, msd_fft, unwrap
from granflow.errors import NotComputedError
from granflow.frame import FrameBox, frames_from_arrays


def wrap(r, L):
    return np.mod(r, L)


# --- (a) Brownian walkers -------------------------------------------------------------------------
def test_fft_msd_equals_direct_average():
    """Tolerance 1e-10 (absolute, on O(1) values): the FFT/cumsum algorithm is exact."""
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(size=(300, 7, 3)), axis=0)
    assert np.max(np.abs(msd_fft(x) - msd_direct(x))) < 1e-10 * np.max(msd_direct(x))


def test_brownian_walkers_recover_D():
    """Random walks with D = 0.05 (per direction), wrapped into a periodic box: D within 3 %."""
    rng = np.random.default_rng(2)
    D, dt, F, N = 0.05, 0.01, 400, 5000
    L = np.array([1.0, 1.0, 1.0])
    steps = rng.normal(scale=np.sqrt(2 * D * dt), size=(F, N, 3))
    steps[0] = rng.uniform(0, 1.0, size=(N, 3))
    r = wrap(np.cumsum(steps, axis=0), L)
    t = 5.0 + dt * np.arange(F)          # absolute times need not start at 0
    m = MSD(sigma=1.0, t_collision=dt).compute(frames_from_arrays(FrameBox(L), r, t))
    assert m.fit_window[0] == pytest.approx(10 * dt)
    assert m.fit_window[1] == pytest.approx(0.5 * dt * (F - 1))
    np.testing.assert_allclose(m.D, D, rtol=0.03)
    assert np.all(np.isfinite(m.D_err)) and np.all(m.D_err < 0.03 * D)
    assert np.all(np.isnan(m.D_star))    # no shear rate: D* undefined
    # the same walkers analysed without unwrapping are far off (the box is only 1.5 rms wide)
    raw = msd_fft(r[:, :500])[: F // 2].mean(axis=(1, 2))
    lag = t[: F // 2] - t[0]
    sel = lag >= 10 * dt
    D_raw = np.polyfit(lag[sel], raw[sel], 1)[0] / 2
    assert abs(D_raw / D - 1) > 0.3


def test_not_computed_and_sparse_frames():
    m = MSD(t_collision=0.1)
    with pytest.raises(NotComputedError):
        _ = m.D
    with pytest.raises(NotComputedError):
        _ = VACF().D_gk
    r = np.zeros((3, 1, 3))
    r[1, 0, 0] = 0.45                    # a 0.45 L hop between frames: ambiguous
    with pytest.raises(UnwrapError, match="frames too sparse"):
        unwrap(frames_from_arrays(FrameBox([1.0, 1.0, 1.0]), r))


# --- (b) Ornstein–Uhlenbeck velocities ------------------------------------------------------------
def test_ou_vacf_exponential_fit_and_green_kubo():
    """OU velocities with the thesis U1 values a = 0.0149 m²/s², b = 9.0 1/s (docs/physics.md §7.1):
    fitted a, b and D = a/b, and the Green–Kubo plateau, within 5 % (D = 1.656e-3 m²/s)."""
    a, b, dt, F, N = 0.0149, 9.0, 0.01, 20000, 100
    rng = np.random.default_rng(3)
    f = np.exp(-b * dt)
    v = np.empty((F, N, 3))
    v[0] = rng.normal(scale=np.sqrt(a), size=(N, 3))
    kicks = rng.normal(scale=np.sqrt(a * (1 - f * f)), size=(F, N, 3))
    for k in range(1, F):
        v[k] = f * v[k - 1] + kicks[k]
    t = dt * np.arange(F)
    sigma, gamma = 0.03317, 2.0
    box = FrameBox([1.0, 1.0, 1.0])
    z_half = np.full((F, N, 3), 0.5)   # z = H/2: C = v
    vc = VACF(sigma=sigma, t_collision=0.1, max_lag=3.0).compute(
        frames_from_arrays(box, z_half, t, v))
    np.testing.assert_allclose(vc.a, a, rtol=0.05)
    np.testing.assert_allclose(vc.b, b, rtol=0.05)
    np.testing.assert_allclose(vc.D_exp, a / b, rtol=0.05)
    np.testing.assert_allclose(vc.D_gk, a / b, rtol=0.05)
    assert np.all(vc.D_gk_err < 0.05 * a / b)
    # D* = D/(σ²γ): the same run read as U1 (γ = 2 1/s) gives the thesis 0.751 within 5 %
    vs = VACF(sigma=sigma, t_collision=0.1, max_lag=3.0)
    vs.compute(frames_from_arrays(FrameBox([1.0, 1.0, 1.0], shear_rate=gamma), z_half, t, v))
    np.testing.assert_allclose(vs.D_star_gk, 0.751, rtol=0.05)
    np.testing.assert_allclose(vs.D_star_exp, 0.751, rtol=0.05)


def test_vacf_sampling_warning():
    rng = np.random.default_rng(4)
    v = rng.normal(size=(400, 10, 3))
    with pytest.warns(SamplingWarning):
        VACF(t_collision=0.1).compute(frames_from_arrays(FrameBox([1, 1, 1]), np.zeros_like(v),
                                                         0.1 * np.arange(400), v))


# --- (c) Lees–Edwards unwrapping ------------------------------------------------------------------
def test_lees_edwards_unwrap_is_exact():
    """A path crossing z = H and z = 0 several times, wrapped with the x jump −nΔx(t) of docs/physics.md
    §3.5, is unwrapped to the continuous path (to 1e-9); ignoring the jump would not be."""
    L = np.array([4.0, 5.0, 3.0])
    gamma = 0.7
    t = 1.3 + 0.01 * np.arange(2000)
    true = np.stack([0.5 + 0.9 * t, 2.0 - 0.3 * t, 1.5 + 2.9 * np.sin(0.8 * (t - t[0]))], axis=-1)[:, None]
    n = np.floor(true[..., 2] / L[2])
    dx = np.mod(gamma * L[2] * t, L[0])
    wrapped = true.copy()
    wrapped[..., 2] -= n * L[2]
    wrapped[..., 0] -= n * dx[:, None]
    wrapped = np.mod(wrapped, L)
    assert np.ptp(n) >= 2                # crosses both faces
    sheared = FrameBox(L, shear_rate=gamma)   # Δx(t) = (γ H t) mod Lx
    u = unwrap(frames_from_arrays(sheared, wrapped, t))
    np.testing.assert_allclose(u - u[0], true - true[0], atol=1e-9)
    plain = unwrap(frames_from_arrays(FrameBox(L), wrapped, t), max_jump=0.51)
    assert np.max(np.abs(plain[..., 0] - u[..., 0])) > 0.1
    # a particle carried by the mean flow, v_x = γ(z − H/2), has no peculiar x displacement
    zs = true[..., 2]
    xs = 0.5 + gamma * np.concatenate([[0.0], np.cumsum(0.5 * (zs[1:, 0] + zs[:-1, 0] - L[2])
                                                        * np.diff(t))])[:, None]
    flow = np.stack([xs, np.full_like(xs, 1.0), zs], axis=-1)
    w2 = flow.copy()
    w2[..., 2] -= n * L[2]
    w2[..., 0] -= n * dx[:, None]
    w2 = np.mod(w2, L)
    disp = MSD(t_collision=0.01).displacements(frames_from_arrays(sheared, w2, t))
    assert np.max(np.abs(disp[..., 0] - disp[0, :, 0])) < 1e-9


# --- (d) elastic hard spheres ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def hs02_run(tmp_path_factory):
    from granflow.config import load_case
    from granflow.simulation import Simulation

    out = tmp_path_factory.mktemp("hs02")
    case = load_case("elastic-demo").with_overrides([
        "particles.N=1000", "particles.phi=0.2", "run.equilibrate_collisions_per_particle=10",
        "run.collisions_per_particle=250", "run.frame_interval=0.02",
        "run.sample_interval=0.02"])
    Simulation(case, out, progress=False).run()
    return out


def test_elastic_hard_spheres_msd_gk_enskog(hs02_run):
    """φ = 0.2, N = 1000, σ = T = 1. MSD and Green–Kubo D agree within 10 %, and both lie within
    15 % of Enskog × 1.2 (Enskog, CS g0, underestimates D here because of correlated
    collisions: Alder, Gass & Wainwright, J. Chem. Phys. 53, 3813 (1970) find D/D_E ≈ 1.2 at
    V/V0 ≈ 3–4), and above the bare Enskog value."""
    from granflow.config import Case
    from granflow.theory.shear import collision_frequency, self_diffusion

    case = Case.from_file(hs02_run / "case.toml")
    s = json.loads((hs02_run / "summary.json").read_text())
    with h5py.File(hs02_run / "run.h5") as f:
        t = f["particles/all/position/time"][:]
        keep = t >= s["sim_time"] - s["production_time"] - 1e-9
        r = f["particles/all/position/value"][keep]
        v = f["particles/all/velocity/value"][keep]
        t = t[keep]
    T = s["T"]
    t_col = 1.0 / collision_frequency(0.2, case.sigma, T)
    frames = frames_from_arrays(FrameBox(case.L), r, t, v)
    m = MSD(case.sigma, t_collision=t_col).compute(frames)
    vc = VACF(case.sigma, t_collision=t_col).compute(frames)
    D_msd, D_gk = m.D.mean(), vc.D_gk.mean()
    D_E = self_diffusion(0.2, 1.0, case.sigma, T, g0="cs")
    print(f"D_msd={D_msd:.4f}±{np.linalg.norm(m.D_err) / 3:.4f} D_gk={D_gk:.4f} "
          f"D_exp={vc.D_exp.mean():.4f} D_E={D_E:.4f} b={vc.b.mean():.3f} "
          f"window={m.fit_window} blocks={m.block_kind}/{vc.block_kind}")
    assert abs(D_msd / D_gk - 1) < 0.10
    for D in (D_msd, D_gk):
        assert abs(D / (1.2 * D_E) - 1) < 0.15
        assert D > D_E


def test_msd_per_species_recovers_two_known_D():
    """Random walks of two species, D = 0.05 (2000 walkers) and 0.01 (3000), interleaved, in a
    periodic box: each species' D within 4 of its block standard errors and 6 % (measured:
    at most 3.5 % and 3 errors off; errors ≈ 1 %), shapes (S, 3) and (S, M, 3); the
    all-particle D is the number-weighted mean (0.4·0.05 + 0.6·0.01 = 0.026) within 3 %;
    species from the frames give the same."""
    rng = np.random.default_rng(3)
    dt, F = 0.01, 400
    sp = rng.permutation(np.r_[np.zeros(2000, int), np.ones(3000, int)])
    D_true = np.where(sp == 0, 0.05, 0.01)
    L = np.ones(3)
    steps = rng.normal(size=(F, len(sp), 3)) * np.sqrt(2 * D_true * dt)[None, :, None]
    steps[0] = rng.uniform(0, 1.0, size=(len(sp), 3))
    r = wrap(np.cumsum(steps, axis=0), L)
    t = dt * np.arange(F)
    m = MSD(sigma=1.0, t_collision=dt, species=sp).compute(frames_from_arrays(FrameBox(L), r, t))
    assert m.D_species.shape == (2, 3) and m.msd_species.shape == (2, F // 2 + 1, 3)
    for k, D in enumerate((0.05, 0.01)):
        assert np.all(np.abs(m.D_species[k] - D) < 4 * m.D_species_err[k])
        np.testing.assert_allclose(m.D_species[k], D, rtol=0.06)
    assert np.all(m.D_species_err < 0.03 * m.D_species)
    assert list(m.species_counts) == [2000, 3000]
    np.testing.assert_allclose(m.D, 0.026, rtol=0.03)
    frames = [dataclasses.replace(f, species=sp) for f in frames_from_arrays(FrameBox(L), r, t)]
    m2 = MSD(sigma=1.0, t_collision=dt, species=True).compute(frames)
    np.testing.assert_allclose(m2.D_species, m.D_species, rtol=1e-12)
    with pytest.raises(ValueError, match="integer indices"):
        MSD(sigma=1.0, t_collision=dt, species=sp[:10]).compute(
            frames_from_arrays(FrameBox(L), r, t))
