"""Self-diffusion from mean-square displacement (Einstein) and velocity autocorrelation
(Green–Kubo), docs/physics.md §7.1 (thesis eqs 3.19, 3.24–3.28).

    ⟨(z − z0)²⟩ = 2 D t   (t ≫ t_col)          D_zz = ∫0^∞ ⟨C_z(0) C_z(t)⟩ dt        D* = D/(σ²γ)

Directions are ordered (x, y, z); in a sheared (Lees–Edwards) box the x column is the *peculiar*
x displacement, x(t) − x(0) − γ∫0^t (z(s) − H/2) ds, and the peculiar velocity
C = v − γ(z − H/2) x̂ (docs/physics.md §3.5); the raw x-MSD would grow like t³ (Taylor dispersion).

Unwrapping (:func:`unwrap`). Frames hold wrapped positions. Between consecutive frames the
displacement is taken as the minimum image. Under Lees–Edwards each exit through z = H (a z jump
of −H between frames) raises the particle's layer count n by one (through z = 0 lowers it), and the
particle is followed in its image of layer n, x + n Δx(t), z + n H, with Δx(t) the frame box's
Lees–Edwards offset, (γ H t) mod Lx (docs/physics.md §3.5): that image is continuous (the layer
above is offset by Δx and moves at +γH, which undoes the re-insertion's x −= Δx, v_x −= γH). This
is exact as long as every true displacement between frames is below half an edge; a minimum-image
jump above ``max_jump`` × edge (default 0.4) is taken as a sign that the frames are too sparse and
raises :class:`UnwrapError`.

Averaging over time origins (:func:`msd_fft`, :func:`autocorrelation_fft`) uses the FFT algorithm
of Kneller et al. / Calandrini et al.: MSD(m) = S1(m) − 2 S2(m) with
S2(m) = (1/(F−m)) Σ_k x_k x_{k+m} from a zero-padded FFT and S1 from cumulative sums of x².

Uncertainties are from block averaging: the record is cut into ``n_blocks`` contiguous time
blocks, each analysed alone; err = std(blocks, ddof=1)/√n_blocks.

:class:`MSD` and :class:`VACF` are trajectory analyses (see :mod:`granflow.analysis.base`):
``compute(frames)`` takes a sequence of :class:`~granflow.frame.Frame` at a fixed interval (box,
Lees–Edwards offset and shear rate from each ``frame.box``) and replaces the result.
"""
from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..box import FrameBox
from ..errors import GranflowError
from .base import Analysis, result

if TYPE_CHECKING:
    from ..frame import Frame

__all__ = ["MSD", "VACF", "UnwrapError", "SamplingWarning", "unwrap", "msd_fft", "msd_direct",
           "autocorrelation_fft", "peculiar_velocity"]


class UnwrapError(GranflowError, ValueError):
    """Frames too far apart to unwrap: a displacement between frames may exceed half a box edge."""


class SamplingWarning(UserWarning):
    """Velocity frames too sparse for the VACF (interval not ≪ the decay time)."""


# --- helpers -------------------------------------------------------------------------------------
def _uniform_dt(times: ArrayLike, F: int) -> float:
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


def _trajectory(frames: Iterable[Frame],
                velocities: bool = False) -> tuple[list[Frame], FrameBox, np.ndarray]:
    """(frames as a list, box of the first frame, times (F,)) of a trajectory, checked."""
    frames = list(frames)
    if not frames:
        raise ValueError("a trajectory needs at least one frame")
    box = frames[0].box
    for f in frames[1:]:
        if not box.same_cell(f.box) or f.N != frames[0].N:
            raise ValueError("the frames of a trajectory need the same box (edges, periodic axes, "
                             "shear rate) and the same particles")
    if velocities and any(f.velocities is None for f in frames):
        raise ValueError("the frames need velocities")
    return frames, box, np.array([f.time for f in frames])


def unwrap(frames: Iterable[Frame], max_jump: float = 0.4) -> np.ndarray:
    """Continuous (image) trajectories from wrapped frames.

    Parameters
    ----------
    frames : sequence of Frame, length F
        Wrapped positions (N, 3) in time order; box, Lees–Edwards offset Δx(t) and shear rate
        from each ``frame.box``, absolute times from ``frame.time``.
    max_jump : float
        Largest minimum-image step between frames, as a fraction of the edge, that is accepted.

    Returns
    -------
    ndarray, (F, N, 3) [m]
        Positions of the followed images; frame 0 as given.

    Raises
    ------
    UnwrapError
        When a step exceeds ``max_jump`` × edge: frames too sparse.
    """
    frames, box, times = _trajectory(frames)
    r = np.stack([f.positions for f in frames])
    off = np.array([f.box.le_offset for f in frames])
    return _unwrap(r, box, times, off, max_jump)


def _unwrap(r: np.ndarray, box: FrameBox, times: ArrayLike, off: np.ndarray,
            max_jump: float) -> np.ndarray:
    L = box.L
    #: the minimum image between frames, without the Lees–Edwards shift: under Lees–Edwards the
    #: z jumps are taken out first (layer counting), plain boxes have none
    still = FrameBox(L, box.periodic)
    if box.shear_rate and box.periodic_z:
        # layer index of the image the particle is followed in: +1 per exit through z = H
        jumps = np.round(np.diff(r[..., 2], axis=0) / L[2])
        layer = np.concatenate([np.zeros((1, r.shape[1])), -np.cumsum(jumps, axis=0)])
        img = r.copy()
        img[..., 2] += layer * L[2]
        img[..., 0] += layer * off[:, None]
        d = np.diff(img, axis=0)
        # the streaming displacement γ (z - H/2) Δt of the followed image grows with its layer:
        # take it out before choosing the nearest x image, so only the peculiar part is judged
        dt = np.diff(np.asarray(times, dtype=float))[:, None]
        zbar = 0.5 * (img[1:, :, 2] + img[:-1, :, 2])
        flow = box.shear_rate * (zbar - 0.5 * L[2]) * dt
        d[..., 0] -= flow
    else:
        d = np.diff(r, axis=0)
        flow = None
    d = still.minimum_image(d)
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


def autocorrelation_fft(x: ArrayLike) -> np.ndarray:
    """⟨x_k x_{k+m}⟩ over origins k, per column: x (F, ...) → (F, ...) with lag m on axis 0."""
    x = np.asarray(x, dtype=float)
    F = x.shape[0]
    n = 1 << int(np.ceil(np.log2(2 * F)))
    fx = np.fft.rfft(x, n=n, axis=0)
    acf = np.fft.irfft(fx * np.conj(fx), n=n, axis=0)[:F]
    counts = (F - np.arange(F)).reshape((F,) + (1,) * (x.ndim - 1))
    return acf / counts


def msd_fft(x: ArrayLike) -> np.ndarray:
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


def msd_direct(x: ArrayLike) -> np.ndarray:
    """O(F²) reference of :func:`msd_fft`."""
    x = np.asarray(x, dtype=float)
    F = x.shape[0]
    out = np.zeros_like(x)
    for m in range(1, F):
        out[m] = np.mean((x[m:] - x[:-m]) ** 2, axis=0)
    return out


def peculiar_velocity(velocities: ArrayLike, positions: ArrayLike, shear_rate: float,
                      H: float) -> np.ndarray:
    """C = v − γ(z − H/2) x̂ (docs/physics.md §3.5).

    Parameters
    ----------
    velocities, positions : array_like, (..., 3)
        [m/s], [m].
    shear_rate : float
        γ [1/s].
    H : float
        Box height [m].

    Returns
    -------
    ndarray, (..., 3) [m/s]
    """
    C = np.array(velocities, dtype=float, copy=True)
    if shear_rate:
        C[..., 0] -= shear_rate * (np.asarray(positions, dtype=float)[..., 2] - 0.5 * H)
    return C


def _per_particle_mean(fn: Callable[[np.ndarray], np.ndarray], x: np.ndarray,
                       chunk: int = 256) -> np.ndarray:
    """fn over (F, N, 3) in particle chunks, averaged over particles → (F, 3)."""
    F, N = x.shape[:2]
    acc = np.zeros((F, 3))
    for s in range(0, N, chunk):
        acc += fn(x[:, s:s + chunk]).sum(axis=1)
    return acc / N


def _linear_fit(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A = np.vstack([t, np.ones_like(t)]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return coef[0], coef[1]


def _reduced(D: ArrayLike, sigma: float, shear_rate: float) -> np.ndarray:
    if shear_rate > 0:
        return np.asarray(D) / (sigma ** 2 * shear_rate)
    return np.full(np.shape(D), np.nan)


def _check_block_by(block_by: str) -> str:
    if block_by not in ("auto", "time", "particles"):
        raise ValueError("block_by must be 'auto', 'time' or 'particles'")
    return block_by


# --- MSD -----------------------------------------------------------------------------------------
class MSD(Analysis):
    """Mean-square displacement per direction and the Einstein D (docs/physics.md §7.1, thesis
    eqs. 3.24–3.26).

    A trajectory analysis: ``compute(frames)`` takes a whole sequence of frames and replaces
    the result. The box, Lees–Edwards offsets and shear rate γ come from the frames' boxes
    (under Lees–Edwards the x column is the peculiar displacement).

    Parameters
    ----------
    sigma : float
        Diameter [m] (for D* = D/(σ²γ)).
    t_collision : float, optional
        Mean free time t_col [s]; the fit window is [10 t_col, half the record] (t ≫ t_col).
        Required unless ``fit_window`` is given.
    fit_window : (t0, t1), optional
        Overrides the rule above [s].
    n_blocks : int
        Blocks for the uncertainty.
    max_jump : float
        See :func:`unwrap`.
    block_by : "auto" | "time" | "particles"
        "time" (contiguous time blocks, each fitted on [t0, min(t1, block/2)]), "particles"
        (particle groups over the whole record; ignores correlations between particles), or
        "auto": time blocks when half a block ≥ 2 t0, else particles (``block_kind``).
    species : bool or array_like (N,) int, optional
        Also the MSD and D of each species s = 0 … S−1 alone (a mixture's tracer
        self-diffusion D_s, each averaged over its own N_s particles, with the same fit window
        and blocks): True takes the first frame's ``species``, an array gives them.

    Notes
    -----
    Results: ``lag_times`` (M,) [s] with M = F//2 + 1 (lags up to half the record); ``msd``
    (M, 3) [m²] (peculiar x, y, z); ``fit_window`` (2,) [s] actually used; ``slope``,
    ``intercept``, ``D`` = slope/2, ``D_err``, ``D_star`` = D/(σ²γ) (NaN if γ = 0),
    ``D_star_err``: each (3,); ``D_blocks`` (n_blocks, 3); ``block_kind``. With ``species``:
    ``msd_species`` (S, M, 3) [m²], ``D_species``, ``D_species_err`` (S, 3) [m²/s] and
    ``species_counts`` (S,); a species with no particle has NaN rows.
    """

    def __init__(self, sigma: float = 1.0, t_collision: float | None = None,
                 fit_window: Sequence[float] | None = None, n_blocks: int = 5,
                 max_jump: float = 0.4, block_by: str = "auto",
                 species: bool | ArrayLike | None = None):
        self.species = species
        self.block_by = _check_block_by(block_by)
        self.sigma = float(sigma)
        self.t_collision = None if t_collision is None else float(t_collision)
        self.n_blocks = int(n_blocks)
        if t_collision is None and fit_window is None:
            raise ValueError("give t_collision (fit over t ≥ 10 t_col) or fit_window")
        self._fit_window = None if fit_window is None else tuple(map(float, fit_window))
        self.max_jump = float(max_jump)

    def displacements(self, frames: Iterable[Frame]) -> np.ndarray:
        """Unwrapped positions (F, N, 3) [m] with the peculiar x column under Lees–Edwards.

        Parameters
        ----------
        frames : sequence of Frame
            As for :meth:`compute`.
        """
        frames, box, t = _trajectory(frames)
        return self._displacements(frames, box, t)

    def _displacements(self, frames: Sequence[Frame], box: FrameBox,
                       t: np.ndarray) -> np.ndarray:
        r = np.stack([f.positions for f in frames])
        off = np.array([f.box.le_offset for f in frames])
        u = _unwrap(r, box, t, off, self.max_jump)
        if box.shear_rate and box.periodic_z:
            zc = u[..., 2] - 0.5 * box.L[2]
            dt = np.diff(t)[:, None]
            drift = np.concatenate([np.zeros((1, u.shape[1])),
                                    np.cumsum(0.5 * (zc[1:] + zc[:-1]) * dt, axis=0)])
            u[..., 0] -= box.shear_rate * drift
        return u

    def _window(self, T_rec: float) -> tuple[float, ...]:
        if self._fit_window is not None:
            return self._fit_window
        assert self.t_collision is not None  # __init__ asks for t_collision or fit_window
        return (10.0 * self.t_collision, 0.5 * T_rec)

    @staticmethod
    def _fit(lags: np.ndarray, msd: np.ndarray,
             w: Sequence[float]) -> tuple[np.ndarray, np.ndarray] | None:
        sel = (lags >= w[0]) & (lags <= w[1] + 1e-12 * max(1.0, w[1]))
        if sel.sum() < 3:
            return None
        slopes, icpt = _linear_fit(lags[sel], msd[sel])
        return slopes, icpt

    def _blocks(self, u: np.ndarray, dt: float,
                w: Sequence[float]) -> tuple[list[np.ndarray], str]:
        """Per-block D: time blocks if each can hold the window [w0, ≥ 2 w0], else particle
        groups over the whole record (documented in ``block_kind``).
        """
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
            fit = self._fit(lags, mb, w)
            assert fit is not None  # the whole record holds the window: compute() checked it
            out.append(fit[0] / 2.0)
        return out, "particles"

    def compute(self, frames: Iterable[Frame]) -> MSD:
        """MSD and D of a trajectory (replacing the previous result); returns self.

        Parameters
        ----------
        frames : sequence of Frame, length F
            Wrapped positions (N, 3) [m] at absolute times at a fixed interval, in order.
        """
        frames, box, times = _trajectory(frames)
        F = len(frames)
        dt = _uniform_dt(times, F)
        u = self._displacements(frames, box, times)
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
        blocks, D_err, kind = self._errors(u, dt, w)
        gamma = box.shear_rate
        self._res = dict(lag_times=lags, msd=msd, fit_window=np.array(w), slope=slope,
                         intercept=icpt, D=D, D_err=D_err, D_blocks=blocks, block_kind=kind,
                         D_star=_reduced(D, self.sigma, gamma),
                         D_star_err=_reduced(D_err, self.sigma, gamma))
        if self.species is not None and self.species is not False:
            self._res.update(self._per_species(frames, u, lags, dt, w))
        return self

    def _errors(self, u: np.ndarray, dt: float,
                w: Sequence[float]) -> tuple[np.ndarray, np.ndarray, str]:
        """(per-block D (n_blocks, 3), block standard error (3,), block kind)."""
        block_list, kind = self._blocks(u, dt, w)
        if len(block_list) >= 2:
            blocks = np.array(block_list)
            return blocks, blocks.std(axis=0, ddof=1) / np.sqrt(len(blocks)), kind
        warnings.warn("MSD: fewer than 2 blocks; no block uncertainty", RuntimeWarning,
                      stacklevel=3)
        return np.full((0, 3), np.nan), np.full(3, np.nan), kind

    def _per_species(self, frames: Sequence[Frame], u: np.ndarray, lags: np.ndarray, dt: float,
                     w: Sequence[float]) -> dict:
        """MSD (S, M, 3) and D, D_err (S, 3) of each species' particles alone."""
        N = u.shape[1]
        given = frames[0].species if self.species is True else self.species
        if given is None:
            raise ValueError("MSD(species=True): the frames carry no species; pass the "
                             "(N,) species indices instead")
        sp = np.asarray(given)
        if sp.shape != (N,) or not np.issubdtype(sp.dtype, np.integer) or np.any(sp < 0):
            raise ValueError(f"MSD species: expected ({N},) integer indices ≥ 0, got shape "
                             f"{sp.shape} of {sp.dtype}")
        S = int(sp.max()) + 1
        M = len(lags)
        msd_s = np.full((S, M, 3), np.nan)
        D_s = np.full((S, 3), np.nan)
        err_s = np.full((S, 3), np.nan)
        counts = np.bincount(sp, minlength=S)
        for k in range(S):
            sel = sp == k
            if not sel.any():
                continue
            us = u[:, sel]
            msd_s[k] = _per_particle_mean(msd_fft, us)[:M]
            fit = self._fit(lags, msd_s[k], w)
            assert fit is not None  # the same lags hold the window for all particles
            D_s[k] = fit[0] / 2.0
            if sel.sum() >= self.n_blocks or self.block_by != "particles":
                err_s[k] = self._errors(us, dt, w)[1]
        return dict(msd_species=msd_s, D_species=D_s, D_species_err=err_s,
                    species_counts=counts)

    lag_times = result(doc="(M,) lag times [s]")
    msd = result(doc="(M, 3) MSD [m²], columns peculiar x, y, z")
    fit_window = result(doc="(2,) fitted lag range [s]")
    slope = result(doc="(3,) fitted d⟨Δr_j²⟩/dt [m²/s]")
    intercept = result(doc="(3,) fit intercept [m²]")
    D = result(doc="(3,) D_jj = slope/2 [m²/s]")
    D_err = result(doc="(3,) block-averaged standard error [m²/s]")
    D_blocks = result(doc="(n_blocks, 3) per-block D [m²/s]")
    D_star = result(doc="(3,) D/(σ²γ); NaN if γ = 0")
    D_star_err = result(doc="(3,) error of D_star")
    block_kind = result(doc='"time", "particles" or "none": how the blocks were made')
    msd_species = result(doc="(S, M, 3) MSD of each species' particles [m²] (with species)")
    D_species = result(doc="(S, 3) D_jj of each species [m²/s] (with species)")
    D_species_err = result(doc="(S, 3) block standard error of D_species [m²/s]")
    species_counts = result(doc="(S,) particles of each species")


# --- VACF and Green–Kubo ------------------------------------------------------------------------
def _exp(t: np.ndarray, a: float, b: float) -> np.ndarray:
    return a * np.exp(-b * t)


class VACF(Analysis):
    """Velocity autocorrelation of peculiar velocities and Green–Kubo D (docs/physics.md §7.1,
    thesis eq 3.28).

    A trajectory analysis: ``compute(frames)`` takes a whole sequence of frames and replaces
    the result. With a shear rate γ in the frames' boxes (Lees–Edwards) the x velocity is the
    peculiar C_x = v_x − γ(z − H/2), from the frames' positions.

    Parameters
    ----------
    sigma : float
        Diameter [m] (for D*).
    t_collision : float, optional
        Mean free time [s]; the sampling criterion is dt ≤ t_col/5 (and, after the fit,
        dt ≤ 0.2/b, i.e. five samples per decay time); a :class:`SamplingWarning` otherwise.
    max_lag : float, optional
        Longest lag kept [s] (default: a quarter of the record).
    fit_until : float
        The exponential a·exp(−bt) is fitted on lags where C(t) ≥ fit_until·C(0) (default
        0.05), per direction.
    plateau : (t0, t1), optional
        Lag window [s] over which the running integral D(t) is averaged; default [10/b, 20/b]
        from the fit (the exponential part has decayed to e⁻¹⁰; later than the exponential
        alone needs, because a dense fluid's VACF has a slow positive tail, which adds ~5 % to D
        at φ = 0.2 between 5/b and 20/b), clipped to max_lag.
    n_blocks, block_by : int, str
        Blocks for the uncertainties, as in :class:`MSD` ("auto": time blocks when half a block
        covers the plateau window, else particle groups); ``block_kind``.

    Notes
    -----
    Results: ``lag_times`` (M,), ``vacf`` (M, 3) [m²/s²], ``running_integral`` (M, 3) [m²/s];
    ``a``, ``b``, ``D_exp`` = a/b, ``D_gk`` (plateau of the running integral), their ``*_err``,
    ``D_star_gk``, ``D_star_exp``, ``D_star_gk_err``, ``D_star_exp_err``: each (3,);
    ``plateau_window`` (3, 2) [s]; ``sampling_ratio`` = dt·b (3,); ``block_kind``.
    """

    def __init__(self, sigma: float = 1.0, t_collision: float | None = None,
                 max_lag: float | None = None, fit_until: float = 0.05,
                 plateau: Sequence[float] | None = None, n_blocks: int = 5,
                 block_by: str = "auto"):
        self.block_by = _check_block_by(block_by)
        self.sigma = float(sigma)
        self.t_collision = None if t_collision is None else float(t_collision)
        self.n_blocks = int(n_blocks)
        self.max_lag = None if max_lag is None else float(max_lag)
        self.fit_until = float(fit_until)
        self.plateau = None if plateau is None else tuple(map(float, plateau))

    def _analyse(self, C: np.ndarray, dt: float, M: int,
                 fixed: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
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

    def compute(self, frames: Iterable[Frame]) -> VACF:
        """VACF and Green–Kubo D of a trajectory (replacing the previous result); returns self.

        Parameters
        ----------
        frames : sequence of Frame, length F
            Velocities (N, 3) [m/s] (and positions, for the peculiar x velocity when the box
            has a shear rate) at absolute times at a fixed interval, in order.
        """
        frames, box, times = _trajectory(frames, velocities=True)
        # every frame has velocities (_trajectory checked): the filter only narrows the type
        v = np.stack([f.velocities for f in frames if f.velocities is not None])
        F = v.shape[0]
        dt = _uniform_dt(times, F)
        gamma = box.shear_rate
        if gamma:
            C = peculiar_velocity(v, np.stack([f.positions for f in frames]), gamma, box.L[2])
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
        block_kind = "none"
        if nb >= 2:
            Fb = F // nb
            need = int(np.ceil(windows[:, 1].max() / dt)) + 1
            Mb = min(M, Fb // 2)
            if self.block_by == "time" or (self.block_by == "auto" and Mb >= need):
                block_kind = "time"
                parts = [C[k * Fb:(k + 1) * Fb] for k in range(nb)]
            else:
                block_kind, Mb = "particles", M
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
        red = lambda x: _reduced(x, self.sigma, gamma)  # noqa: E731
        self._res = dict(lag_times=lags, vacf=vacf, running_integral=run, a=a, b=b,
                         D_exp=D_exp, D_gk=Dgk, a_err=err[0], b_err=err[1], D_exp_err=err[2],
                         D_gk_err=err[3], plateau_window=windows, sampling_ratio=ratio,
                         block_kind=block_kind,
                         D_star_gk=red(Dgk), D_star_exp=red(D_exp), D_star_gk_err=red(err[3]),
                         D_star_exp_err=red(err[2]))
        return self

    lag_times = result(doc="(M,) lag times [s]")
    vacf = result(doc="(M, 3) ⟨C_j(0) C_j(t)⟩ [m²/s²]")
    running_integral = result(doc="(M, 3) D_j(t) = ∫0^t ⟨C_j(0)C_j(s)⟩ ds [m²/s]")
    a = result(doc="(3,) fit amplitude a [m²/s²]")
    b = result(doc="(3,) fit decay rate b [1/s]")
    D_exp = result(doc="(3,) a/b [m²/s]")
    D_gk = result(doc="(3,) plateau of the running integral [m²/s]")
    a_err = result(doc="(3,) block error of a [m²/s²]")
    b_err = result(doc="(3,) block error of b [1/s]")
    D_exp_err = result(doc="(3,) block error of a/b [m²/s]")
    D_gk_err = result(doc="(3,) block error of D_gk [m²/s]")
    plateau_window = result(doc="(3, 2) plateau lags [s]")
    sampling_ratio = result(doc="(3,) dt·b")
    D_star_gk = result(doc="(3,) D_gk/(σ²γ); NaN if γ = 0")
    D_star_exp = result(doc="(3,) (a/b)/(σ²γ); NaN if γ = 0")
    D_star_gk_err = result(doc="(3,) error of D_star_gk")
    D_star_exp_err = result(doc="(3,) error of D_star_exp")
    block_kind = result(doc='"time", "particles" or "none": how the blocks were made')
