"""Self-diffusion from mean-square displacement (Einstein) and velocity autocorrelation
(Green–Kubo), SPEC §7.1 (thesis eqs 3.19, 3.24–3.28).

    ⟨(z − z0)²⟩ = 2 D t   (t ≫ t_col)          D_zz = ∫0^∞ ⟨C_z(0) C_z(t)⟩ dt        D* = D/(σ²γ)

Directions are ordered (x, y, z); in a sheared (Lees–Edwards) box the x column is the *peculiar*
x displacement, x(t) − x(0) − γ∫0^t (z(s) − H/2) ds, and the peculiar velocity
C = v − γ(z − H/2) x̂ (SPEC §3.5); the raw x-MSD would grow like t³ (Taylor dispersion).

Unwrapping (:func:`unwrap`). Frames hold wrapped positions. Between consecutive frames the
displacement is taken as the minimum image. Under Lees–Edwards each exit through z = H (a z jump
of −H between frames) raises the particle's layer count n by one (through z = 0 lowers it), and the
particle is followed in its image of layer n, x + n Δx(t), z + n H, with Δx(t) = (γ H t) mod Lx
(SPEC §3.5): that image is continuous (the layer above is offset by Δx and moves at +γH, which
undoes the re-insertion's x −= Δx, v_x −= γH). This is exact as long as every true displacement
between frames is below half an edge; a minimum-image jump above ``max_jump`` × edge (default 0.4) is taken
as a sign that the frames are too sparse and raises :class:`UnwrapError`.

Averaging over time origins (:func:`msd_fft`, :func:`autocorrelation_fft`) uses the FFT algorithm
of Kneller et al. / Calandrini et al.: MSD(m) = S1(m) − 2 S2(m) with
S2(m) = (1/(F−m)) Σ_k x_k x_{k+m} from a zero-padded FFT and S1 from cumulative sums of x².

Uncertainties are from block averaging: the record is cut into ``n_blocks`` contiguous time
blocks, each analysed alone; err = std(blocks, ddof=1)/√n_blocks.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..errors import GranflowError, NotComputedError

__all__ = ["MSD", "VACF", "UnwrapError", "SamplingWarning", "unwrap", "msd_fft", "msd_direct",
           "autocorrelation_fft", "peculiar_velocity"]


class UnwrapError(GranflowError, ValueError):
    """Frames too far apart to unwrap: a displacement between frames may exceed half a box edge."""


class SamplingWarning(UserWarning):
    """Velocity frames too sparse for the VACF (interval not ≪ the decay time)."""


# --- helpers -------------------------------------------------------------------------------------
def _uniform_dt(times, F):
    t = np.asarray(times, dtype=float)
    if t.shape != (F,):
        raise ValueError(f"times must have shape ({F},), got {t.shape}")
    if F < 2:
        raise ValueError("need at least 2 frames")
    d = np.diff(t)
    dt = float(np.mean(d))
    if dt <= 0 or np.max(np.abs(d - dt)) > 1e-6 * dt:
        raise ValueError("frames must be at a fixed, increasing time interval")
    return dt


def unwrap(positions, L, times=None, shear_rate=0.0, lees_edwards=None, le_offset=None,
           max_jump=0.4):
    """Continuous (image) trajectories from wrapped frames.

    positions : (F, N, 3) wrapped positions; L : (Lx, Ly, H).
    Under Lees–Edwards (default: ``shear_rate`` > 0) ``le_offset`` (F,) gives Δx at each frame,
    by default (γ H t) mod Lx from ``times`` (absolute simulation times). Returns (F, N, 3).
    """
    r = np.asarray(positions, dtype=float)
    if r.ndim != 3 or r.shape[2] != 3:
        raise ValueError(f"positions must be (F, N, 3), got {r.shape}")
    L = np.asarray(L, dtype=float)
    F = r.shape[0]
    if lees_edwards is None:
        lees_edwards = shear_rate > 0
    if lees_edwards:
        if le_offset is None:
            if times is None:
                raise ValueError("Lees–Edwards unwrapping needs times or le_offset")
            le_offset = np.mod(shear_rate * L[2] * np.asarray(times, dtype=float), L[0])
        off = np.asarray(le_offset, dtype=float)
        if off.shape != (F,):
            raise ValueError(f"le_offset must have shape ({F},)")
        # layer index of the image the particle is followed in: +1 per exit through z = H
        jumps = np.round(np.diff(r[..., 2], axis=0) / L[2])
        layer = np.concatenate([np.zeros((1, r.shape[1])), -np.cumsum(jumps, axis=0)])
        img = r.copy()
        img[..., 2] += layer * L[2]
        img[..., 0] += layer * off[:, None]
        d = np.diff(img, axis=0)
        # the streaming displacement γ (z - H/2) Δt of the followed image grows with its layer:
        # take it out before choosing the nearest x image, so only the peculiar part is judged
        flow = np.zeros_like(d[..., 0])
        if times is not None and shear_rate:
            dt = np.diff(np.asarray(times, dtype=float))[:, None]
            zbar = 0.5 * (img[1:, :, 2] + img[:-1, :, 2])
            flow = shear_rate * (zbar - 0.5 * L[2]) * dt
        d[..., 0] -= flow
    else:
        d = np.diff(r, axis=0)
        flow = None
    d -= L * np.round(d / L)
    frac = np.max(np.abs(d) / L) if d.size else 0.0
    if frac > max_jump:
        k, i, j = np.unravel_index(np.argmax(np.abs(d) / L), d.shape)
        raise UnwrapError(
            f"displacement {d[k, i, j]:.4g} of particle {i} along axis {'xyz'[j]} between frames "
            f"{k} and {k + 1} is {frac:.2f} of the box edge (> max_jump = {max_jump}): frames too "
            "sparse to unwrap unambiguously (true displacements must stay below L/2); write "
            "frames more often")
    if flow is not None:
        d[..., 0] += flow
    out = np.empty_like(r)
    out[0] = r[0]
    np.cumsum(d, axis=0, out=out[1:])
    out[1:] += r[0]
    return out


def autocorrelation_fft(x):
    """⟨x_k x_{k+m}⟩ over origins k, per column: x (F, ...) → (F, ...) with lag m on axis 0."""
    x = np.asarray(x, dtype=float)
    F = x.shape[0]
    n = 1 << int(np.ceil(np.log2(2 * F)))
    fx = np.fft.rfft(x, n=n, axis=0)
    acf = np.fft.irfft(fx * np.conj(fx), n=n, axis=0)[:F]
    counts = (F - np.arange(F)).reshape((F,) + (1,) * (x.ndim - 1))
    return acf / counts


def msd_fft(x):
    """MSD(m) = ⟨(x_{k+m} − x_k)²⟩ over origins, per column: x (F, ...) → (F, ...)."""
    x = np.asarray(x, dtype=float)
    F = x.shape[0]
    sq = x * x
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(sq, axis=0)], axis=0)
    m = np.arange(F)
    # Σ_{k=0}^{F-m-1} x_k² + Σ_{k=m}^{F-1} x_k²
    s1 = c[F - m] + (c[F] - c[m])
    counts = (F - m).reshape((F,) + (1,) * (x.ndim - 1))
    return s1 / counts - 2.0 * autocorrelation_fft(x)


def msd_direct(x):
    """O(F²) reference of :func:`msd_fft`."""
    x = np.asarray(x, dtype=float)
    F = x.shape[0]
    out = np.zeros_like(x)
    for m in range(1, F):
        out[m] = np.mean((x[m:] - x[:-m]) ** 2, axis=0)
    return out


def peculiar_velocity(velocities, positions, shear_rate, H):
    """C = v − γ(z − H/2) x̂ (SPEC §3.5), for any leading shape (..., 3)."""
    C = np.array(velocities, dtype=float, copy=True)
    if shear_rate:
        C[..., 0] -= shear_rate * (np.asarray(positions, dtype=float)[..., 2] - 0.5 * H)
    return C


def _per_particle_mean(fn, x, chunk=256):
    """fn over (F, N, 3) in particle chunks, averaged over particles → (F, 3)."""
    F, N = x.shape[:2]
    acc = np.zeros((F, 3))
    for s in range(0, N, chunk):
        acc += fn(x[:, s:s + chunk]).sum(axis=1)
    return acc / N


def _linear_fit(t, y):
    A = np.vstack([t, np.ones_like(t)]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return coef[0], coef[1]


def _reduced(D, sigma, shear_rate):
    if shear_rate > 0:
        return np.asarray(D) / (sigma ** 2 * shear_rate)
    return np.full(np.shape(D), np.nan)


class _Result:
    """Shared parameters of the diffusion analyses and the freud-style result access."""

    def _init_common(self, L, sigma, shear_rate, t_collision, n_blocks, block_by):
        if block_by not in ("auto", "time", "particles"):
            raise ValueError("block_by must be 'auto', 'time' or 'particles'")
        self.block_by = block_by
        self.L = np.asarray(L, dtype=float)
        self.sigma = float(sigma)
        self.shear_rate = float(shear_rate)
        self.t_collision = None if t_collision is None else float(t_collision)
        self.n_blocks = int(n_blocks)

    def _get(self, name):
        if not hasattr(self, "_res"):
            raise NotComputedError(f"{type(self).__name__}.{name}: call compute() first")
        return self._res[name]


# --- MSD -----------------------------------------------------------------------------------------
class MSD(_Result):
    """Mean-square displacement per direction and the Einstein D (SPEC eqs 3.24–3.26).

    Parameters
    ----------
    L : (3,) box edges (Lx, Ly, H).
    sigma : diameter [m] (for D*).
    shear_rate : γ [1/s]; > 0 means a Lees–Edwards box (unless ``lees_edwards=False``).
    t_collision : mean free time t_col [s]; the fit window is
        [10 t_col, half the record] (t ≫ t_col). Required unless ``fit_window`` is given.
    fit_window : (t0, t1), optional, overrides the rule above.
    n_blocks : blocks for the uncertainty.
    block_by : "time" (contiguous time blocks, each fitted on [t0, min(t1, block/2)]),
        "particles" (particle groups over the whole record; ignores correlations between
        particles), or "auto": time blocks when half a block ≥ 2 t0, else particles. The choice
        made is ``block_kind`` after compute.
    max_jump : see :func:`unwrap`.

    ``compute(positions, times, le_offset=None)``: positions (F, N, 3) wrapped, times (F,)
    absolute simulation times at a fixed interval. Returns self.

    Results: ``lag_times`` (M,) [s] with M = F//2 + 1 (lags up to half the record);
    ``msd`` (M, 3) [m²] (peculiar x, y, z); ``fit_window`` (2,) [s] actually used;
    ``slope``, ``intercept``, ``D`` = slope/2, ``D_err``, ``D_star`` = D/(σ²γ) (NaN if γ = 0),
    ``D_star_err``: each (3,); ``D_blocks`` (n_blocks, 3).
    """

    def __init__(self, L, sigma=1.0, shear_rate=0.0, t_collision=None, fit_window=None,
                 n_blocks=5, lees_edwards=None, max_jump=0.4, block_by="auto"):
        self._init_common(L, sigma, shear_rate, t_collision, n_blocks, block_by)
        self.lees_edwards = (self.shear_rate > 0) if lees_edwards is None else bool(lees_edwards)
        if t_collision is None and fit_window is None:
            raise ValueError("give t_collision (fit over t ≥ 10 t_col) or fit_window")
        self.user_window = None if fit_window is None else tuple(map(float, fit_window))
        self.max_jump = float(max_jump)

    def displacements(self, positions, times, le_offset=None):
        """Unwrapped displacement series (F, N, 3) with the peculiar x column."""
        t = np.asarray(times, dtype=float)
        u = unwrap(positions, self.L, t, self.shear_rate, self.lees_edwards, le_offset,
                   self.max_jump)
        if self.lees_edwards and self.shear_rate:
            zc = u[..., 2] - 0.5 * self.L[2]
            dt = np.diff(t)[:, None]
            drift = np.concatenate([np.zeros((1, u.shape[1])),
                                    np.cumsum(0.5 * (zc[1:] + zc[:-1]) * dt, axis=0)])
            u[..., 0] -= self.shear_rate * drift
        return u

    def _window(self, T_rec):
        if self.user_window is not None:
            return self.user_window
        return (10.0 * self.t_collision, 0.5 * T_rec)

    @staticmethod
    def _fit(lags, msd, w):
        sel = (lags >= w[0]) & (lags <= w[1] + 1e-12 * max(1.0, w[1]))
        if sel.sum() < 3:
            return None
        slopes, icpt = _linear_fit(lags[sel], msd[sel])
        return slopes, icpt

    def _blocks(self, u, dt, w):
        """Per-block D: time blocks if each can hold the window [w0, ≥ 2 w0], else particle
        groups over the whole record (documented in ``block_kind``)."""
        nb = self.n_blocks
        if nb < 2:
            return [], "none"
        F, N = u.shape[:2]
        Fb = F // nb
        Tb_half = 0.5 * dt * (Fb - 1)
        if self.block_by == "time" or (self.block_by == "auto" and Tb_half >= 2 * w[0]):
            out = []
            for b in range(nb):
                mb = _per_particle_mean(msd_fft, u[b * Fb:(b + 1) * Fb])[:Fb // 2 + 1]
                fb = self._fit(dt * np.arange(mb.shape[0]), mb, (w[0], min(w[1], Tb_half)))
                if fb is None:
                    return [], "time"
                out.append(fb[0] / 2.0)
            return out, "time"
        M = F // 2 + 1
        lags = dt * np.arange(M)
        out = []
        for g in np.array_split(np.arange(N), nb):
            mb = _per_particle_mean(msd_fft, u[:, g])[:M]
            out.append(self._fit(lags, mb, w)[0] / 2.0)
        return out, "particles"

    def compute(self, positions, times, le_offset=None) -> "MSD":
        r = np.asarray(positions, dtype=float)
        F = r.shape[0]
        dt = _uniform_dt(times, F)
        u = self.displacements(r, times, le_offset)
        M = F // 2 + 1
        msd = _per_particle_mean(msd_fft, u)[:M]
        lags = dt * np.arange(M)
        T_rec = dt * (F - 1)
        w = self._window(T_rec)
        fit = self._fit(lags, msd, w)
        if fit is None:
            raise ValueError(f"fit window {w} holds fewer than 3 lags of the record "
                             f"(lags up to {lags[-1]:.4g} s): record too short for t ≥ 10 t_col")
        slope, icpt = fit
        D = slope / 2.0
        blocks, kind = self._blocks(u, dt, w)
        if len(blocks) >= 2:
            blocks = np.array(blocks)
            D_err = blocks.std(axis=0, ddof=1) / np.sqrt(len(blocks))
        else:
            warnings.warn("MSD: fewer than 2 blocks; no block uncertainty", RuntimeWarning,
                          stacklevel=2)
            blocks = np.full((0, 3), np.nan)
            D_err = np.full(3, np.nan)
        self.block_kind = kind
        self._res = dict(lag_times=lags, msd=msd, fit_window=np.array(w), slope=slope,
                         intercept=icpt, D=D, D_err=D_err, D_blocks=blocks,
                         D_star=_reduced(D, self.sigma, self.shear_rate),
                         D_star_err=_reduced(D_err, self.sigma, self.shear_rate))
        return self

    lag_times = property(lambda s: s._get("lag_times"), doc="(M,) lag times [s]")
    msd = property(lambda s: s._get("msd"), doc="(M, 3) MSD [m²], columns peculiar x, y, z")
    fit_window = property(lambda s: s._get("fit_window"), doc="(2,) fitted lag range [s]")
    slope = property(lambda s: s._get("slope"), doc="(3,) fitted d⟨Δr_j²⟩/dt [m²/s]")
    intercept = property(lambda s: s._get("intercept"), doc="(3,) fit intercept [m²]")
    D = property(lambda s: s._get("D"), doc="(3,) D_jj = slope/2 [m²/s]")
    D_err = property(lambda s: s._get("D_err"), doc="(3,) block-averaged standard error [m²/s]")
    D_blocks = property(lambda s: s._get("D_blocks"), doc="(n_blocks, 3) per-block D [m²/s]")
    D_star = property(lambda s: s._get("D_star"), doc="(3,) D/(σ²γ); NaN if γ = 0")
    D_star_err = property(lambda s: s._get("D_star_err"), doc="(3,) error of D_star")


# --- VACF and Green–Kubo ------------------------------------------------------------------------
def _exp(t, a, b):
    return a * np.exp(-b * t)


class VACF(_Result):
    """Velocity autocorrelation of peculiar velocities and Green–Kubo D (SPEC eq 3.28).

    Parameters
    ----------
    L : (3,) box edges; sigma : diameter; shear_rate : γ (peculiar x velocity under Lees–Edwards).
    t_collision : mean free time [s]; the sampling criterion is dt ≤ t_col/5 (and, after the
        fit, dt ≤ 0.2/b, i.e. five samples per decay time); a :class:`SamplingWarning` otherwise.
    max_lag : longest lag kept [s] (default: a quarter of the record).
    fit_until : the exponential a·exp(−bt) is fitted on lags where C(t) ≥ fit_until·C(0)
        (default 0.05), per direction.
    plateau : (t0, t1) lag window over which the running integral D(t) is averaged; default
        [10/b, 20/b] from the fit (the exponential part has decayed to e⁻¹⁰; later than the
        exponential alone needs, because a dense fluid's VACF has a slow positive tail, which
        adds ~5 % to D at φ = 0.2 between 5/b and 20/b), clipped to max_lag.
    n_blocks, block_by : blocks for the uncertainties, as in :class:`MSD` ("auto": time blocks
        when half a block covers the plateau window, else particle groups); ``block_kind``.

    ``compute(velocities, times, positions=None)``: velocities (F, N, 3), times (F,) at a fixed
    interval; positions (F, N, 3) (wrapped z) are needed for the peculiar x velocity when γ > 0.

    Results: ``lag_times`` (M,), ``vacf`` (M, 3) [m²/s²], ``running_integral`` (M, 3) [m²/s];
    ``a``, ``b``, ``D_exp`` = a/b, ``D_gk`` (plateau of the running integral), their ``*_err``,
    ``D_star_gk``, ``D_star_exp``, ``D_star_gk_err``, ``D_star_exp_err``: each (3,);
    ``plateau_window`` (3, 2) [s]; ``sampling_ratio`` = dt·b (3,).
    """

    def __init__(self, L, sigma=1.0, shear_rate=0.0, t_collision=None, max_lag=None,
                 fit_until=0.05, plateau=None, n_blocks=5, block_by="auto"):
        self._init_common(L, sigma, shear_rate, t_collision, n_blocks, block_by)
        self.max_lag = None if max_lag is None else float(max_lag)
        self.fit_until = float(fit_until)
        self.plateau = None if plateau is None else tuple(map(float, plateau))

    def _analyse(self, C, dt, M, fixed=None):
        vacf = _per_particle_mean(autocorrelation_fft, C)[:M]
        lags = dt * np.arange(M)
        from scipy.integrate import cumulative_trapezoid
        from scipy.optimize import curve_fit

        run = cumulative_trapezoid(vacf, lags, axis=0, initial=0.0)
        a = np.empty(3)
        b = np.empty(3)
        Dgk = np.empty(3)
        windows = np.empty((3, 2))
        for j in range(3):
            c = vacf[:, j]
            below = np.nonzero(c < self.fit_until * c[0])[0]
            n = int(below[0]) if below.size else M
            n = max(n, 3)
            try:
                p, _ = curve_fit(_exp, lags[:n], c[:n], p0=(c[0], 1.0 / max(lags[n - 1], dt)))
            except RuntimeError:
                p = (np.nan, np.nan)
            a[j], b[j] = p
            if fixed is not None:
                w = fixed[j]
            elif self.plateau is not None:
                w = self.plateau
            else:
                w = (10.0 / b[j], 20.0 / b[j])
            w = (min(w[0], lags[-1]), min(w[1], lags[-1]))
            windows[j] = w
            sel = (lags >= w[0]) & (lags <= w[1])
            Dgk[j] = run[sel, j].mean() if sel.any() else run[-1, j]
        return lags, vacf, run, a, b, Dgk, windows

    def compute(self, velocities, times, positions=None) -> "VACF":
        v = np.asarray(velocities, dtype=float)
        F = v.shape[0]
        dt = _uniform_dt(times, F)
        if self.shear_rate:
            if positions is None:
                raise ValueError("positions are needed for the peculiar velocity when γ > 0")
            C = peculiar_velocity(v, positions, self.shear_rate, self.L[2])
        else:
            C = v
        if self.t_collision is not None and dt > self.t_collision / 5:
            warnings.warn(f"VACF: sampling interval {dt:.3g} s > t_col/5 = "
                          f"{self.t_collision / 5:.3g} s; the VACF decay is under-resolved",
                          SamplingWarning, stacklevel=2)
        maxlag = self.max_lag if self.max_lag is not None else 0.25 * dt * (F - 1)
        M = min(F, int(round(maxlag / dt)) + 1)
        lags, vacf, run, a, b, Dgk, windows = self._analyse(C, dt, M)
        ratio = dt * b
        if np.any(ratio > 0.2):
            warnings.warn(f"VACF: sampling interval × decay rate = {ratio.max():.2f} > 0.2 "
                          "(fewer than 5 samples per decay time)", SamplingWarning, stacklevel=2)
        nb = self.n_blocks
        blk = []
        self.block_kind = "none"
        if nb >= 2:
            Fb = F // nb
            need = int(np.ceil(windows[:, 1].max() / dt)) + 1
            Mb = min(M, Fb // 2)
            if self.block_by == "time" or (self.block_by == "auto" and Mb >= need):
                self.block_kind = "time"
                parts = [C[k * Fb:(k + 1) * Fb] for k in range(nb)]
            else:
                self.block_kind, Mb = "particles", M
                parts = [C[:, g] for g in np.array_split(np.arange(C.shape[1]), nb)]
            for Ck in parts:
                _, _, _, ak, bk, Dk, _ = self._analyse(Ck, dt, Mb, windows)
                blk.append((ak, bk, ak / bk, Dk))
        if len(blk) >= 2:
            arr = np.array(blk)  # (nb, 4, 3)
            err = arr.std(axis=0, ddof=1) / np.sqrt(len(blk))
        else:
            err = np.full((4, 3), np.nan)
        D_exp = a / b
        red = lambda x: _reduced(x, self.sigma, self.shear_rate)  # noqa: E731
        self._res = dict(lag_times=lags, vacf=vacf, running_integral=run, a=a, b=b,
                         D_exp=D_exp, D_gk=Dgk, a_err=err[0], b_err=err[1], D_exp_err=err[2],
                         D_gk_err=err[3], plateau_window=windows, sampling_ratio=ratio,
                         D_star_gk=red(Dgk), D_star_exp=red(D_exp), D_star_gk_err=red(err[3]),
                         D_star_exp_err=red(err[2]))
        return self

    lag_times = property(lambda s: s._get("lag_times"), doc="(M,) lag times [s]")
    vacf = property(lambda s: s._get("vacf"), doc="(M, 3) ⟨C_j(0) C_j(t)⟩ [m²/s²]")
    running_integral = property(lambda s: s._get("running_integral"),
                                doc="(M, 3) D_j(t) = ∫0^t ⟨C_j(0)C_j(s)⟩ ds [m²/s]")
    a = property(lambda s: s._get("a"), doc="(3,) fit amplitude a [m²/s²]")
    b = property(lambda s: s._get("b"), doc="(3,) fit decay rate b [1/s]")
    D_exp = property(lambda s: s._get("D_exp"), doc="(3,) a/b [m²/s]")
    D_gk = property(lambda s: s._get("D_gk"), doc="(3,) plateau of the running integral [m²/s]")
    a_err = property(lambda s: s._get("a_err"), doc="(3,) block error of a")
    b_err = property(lambda s: s._get("b_err"), doc="(3,) block error of b")
    D_exp_err = property(lambda s: s._get("D_exp_err"), doc="(3,) block error of a/b")
    D_gk_err = property(lambda s: s._get("D_gk_err"), doc="(3,) block error of D_gk")
    plateau_window = property(lambda s: s._get("plateau_window"), doc="(3, 2) plateau lags [s]")
    sampling_ratio = property(lambda s: s._get("sampling_ratio"), doc="(3,) dt·b")
    D_star_gk = property(lambda s: s._get("D_star_gk"), doc="(3,) D_gk/(σ²γ); NaN if γ = 0")
    D_star_exp = property(lambda s: s._get("D_star_exp"), doc="(3,) (a/b)/(σ²γ); NaN if γ = 0")
    D_star_gk_err = property(lambda s: s._get("D_star_gk_err"), doc="(3,)")
    D_star_exp_err = property(lambda s: s._get("D_star_exp_err"), doc="(3,)")
