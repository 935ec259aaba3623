"""Slice profiles along z with exact spherical-cap volume fractions (docs/physics.md §4.1–4.3),
and the granular temperature about the local flow between walls.

Sphere i (radius R, centre z_c) has the fraction a_i = F(h(z+Δz/2)) - F(h(z-Δz/2)) of its volume
in the slab [z - Δz/2, z + Δz/2], with h(ζ) = clip(ζ - (z_c - R), 0, 2R) and F(h) = h²(3R - h)/(4R³).
Per slice:

    ū_j = Σ a_i v_ij / Σ a_i                       (3.1)
    T_j = Σ a_i (ū_j - v_ij)² / Σ a_i               (3.3),   T = (T_x + T_y + T_z)/3   (3.4)
    φ   = V_p Σ a_i / (A_xy Δz),  V_p = πσ³/6        (3.5)
    ṁ_j = ρ_s φ ū_j  (mass flux per unit area)       (3.6)

Bin width (Loose & Ciccotti 1992, docs/physics.md §4.3): a slice must be thin, γΔz/√T ≪ 1, and
well filled, Σ_i a_i ≫ 1. :meth:`SliceProfiles.loose_ciccotti` returns both numbers per slice and
:meth:`SliceProfiles.check_loose_ciccotti` warns (:class:`LooseCiccottiWarning`) when either
fails. :func:`slice_count` is the one place the number of slices of a run is chosen.

:class:`SliceProfiles` and :class:`LocalTemperature` are frame analyses that accumulate (see
:mod:`granflow.analysis.base`).
"""
from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import NotComputedError
from ..frame import Frame
from .base import Analysis, feed, result

if TYPE_CHECKING:
    from ..box import FrameBox
    from ..config import Case
    from ..io.run_folder import RunFolder


class LooseCiccottiWarning(UserWarning):
    """Slices too wide for the velocity gradient, or too sparsely filled (Loose & Ciccotti
    1992; docs/physics.md §4.3).
    """


def cap_fraction(z_centre: ArrayLike, edges: ArrayLike, sigma: float) -> np.ndarray:
    """Fraction of each sphere's volume between consecutive ``edges`` (docs/physics.md §4.1).

    Parameters
    ----------
    z_centre : array_like, (N,)
        Centre heights [m].
    edges : array_like, (K + 1,)
        Increasing slice edges [m].
    sigma : float
        Diameter [m].

    Returns
    -------
    ndarray, (N, K)
    """
    R = 0.5 * sigma
    h = np.clip(np.asarray(edges)[None, :] - (np.asarray(z_centre)[:, None] - R), 0.0, 2 * R)
    F = h * h * (3 * R - h) / (4 * R ** 3)
    return np.diff(F, axis=1)


class SliceProfiles(Analysis):
    """Profiles of φ, ū, T_j and mass flux over ``n_slices`` equal slabs in z
    (docs/physics.md §4.1–4.3).

    A frame analysis that accumulates: each ``compute(frame)`` adds one frame to the time
    average until :meth:`reset`. The box comes from the frames (all with the same edges,
    periodic axes and shear rate): with periodic z (periodic and Lees–Edwards boxes) spheres cut
    by z = 0 or z = Lz contribute to the other end, and under Lees–Edwards the part of a sphere
    seen through the top (bottom) face moves γLz slower (faster) along x, as its image does
    (docs/physics.md §3.5). Without periodic z (walls) there are no images and the velocity
    reference is the measured profile itself.

    Parameters
    ----------
    n_slices : int
        Number of slices (:func:`slice_count` chooses it for a run).
    sigma : float
        Diameter [m].
    density : float
        ρ_s [kg/m³] for the mass flux.
    z_range : (z0, z1), optional
        The slabs tile [z0, z1] [m] (default [0, Lz] of the frames' box; with periodic z it must
        be the whole box); for a wall-bounded run, the gap between walls.
    species : sequence of mappings, optional
        The species of a mixture, each with ``diameter`` [m] and ``density`` [kg/m³] (the
        case's ``[particles] species``; ``name`` is used for labels when given). Frames must
        then carry ``species`` (index into this sequence per particle), each sphere gets its own
        radius σ_s/2 and mass m_s = ρ_s π σ_s³/6, and the profiles come per species too
        (:attr:`species_phi`, :attr:`species_velocity`, :attr:`species_temperature`; see
        Notes). Without it every sphere has diameter ``sigma``.
    reference : "auto" | "profile" | "linear"
        What the temperature is measured about. "profile": the bin-mean velocity ū_j (eq 3.3);
        this adds the shear artefact (γΔz)²/12 to T_x. "linear": the peculiar velocity
        C = v - γ(z_i - H/2) x̂ of each sphere (centre z_i; image-invariant under Lees–Edwards),
        then its bin mean, which removes the artefact (docs/physics.md §4.3, the better variant).
        "auto" means "linear" under Lees–Edwards shear (periodic z and γ ≠ 0), else "profile";
        :attr:`reference` is the resolved choice once a frame is in.

    Notes
    -----
    Mixtures (docs/physics.md §4.1 with per-sphere radii; the partial temperatures of
    Garzó & Dufty, Phys. Rev. E 59, 5895 (1999), about the mixture's flow velocity): with
    n_s = Σ_{i∈s} a_i spheres of species s in a slice and μ_i = m_i/m̄ (m̄ the frame's
    number-mean mass),

        φ_s = V_s n_s/(A Δz),        φ = Σ_s φ_s
        ū_s = Σ_{i∈s} a_i v_i / n_s                       (species velocity)
        ū = Σ_i a_i μ_i v_i / Σ_i a_i μ_i                   (mass-averaged mixture velocity)
        T_s = Σ_{i∈s} a_i μ_i (C_i - C̄)²/(3 n_s)           (about the mixture's C̄)
        T = Σ_i a_i μ_i (C_i - C̄)²/(3 Σ_i a_i) = Σ_s n_s T_s / Σ_s n_s

    with C_i and its mass-weighted slice mean C̄ as chosen by ``reference``; T and T_s are
    temperatures per unit mass of the mean mass, k T_s/m̄ (as the run's summary ``T``), so
    that a mixture in equipartition has T_s = T in every species. With one species μ_i = 1 and
    these are eqs. (3.1)–(3.5).

    Results are means over frames; ``*_std`` are the standard deviations of the per-frame
    profiles (the fluctuation bars) and ``*_sem`` the standard errors of the means, std/√F
    (frames taken as independent: frames ≥ ~10 mean free times apart).
    """

    accumulates = True

    def __init__(self, n_slices: int, sigma: float, density: float = 1.0,
                 z_range: Sequence[float] | None = None,
                 reference: str = "auto", species: Sequence[Any] | None = None):
        self.n_slices = int(n_slices)
        if self.n_slices < 1:
            raise ValueError("n_slices must be ≥ 1")
        self.sigma = float(sigma)
        self.density = float(density)
        self.z_range = None if z_range is None else tuple(map(float, z_range))
        if reference not in ("auto", "profile", "linear"):
            raise ValueError(f"reference must be 'auto', 'profile' or 'linear', not {reference!r}")
        self._reference = reference
        self.species = None if species is None else tuple(dict(sp) for sp in species)
        if self.species is not None:
            for k, sp in enumerate(self.species):
                for key in ("diameter", "density"):
                    v = sp.get(key)
                    if not isinstance(v, (int, float)) or not v > 0:
                        raise ValueError(f"species[{k}] {key} = {v!r}: expected a number > 0")
        self._reset_species_arrays()
        self.reset()

    def _reset_species_arrays(self) -> None:
        # diameters σ_s [m] and masses m_s = ρ_s π σ_s³/6 [kg] of the species, (n_species,)
        sp = self.species or ()
        self._d_s = np.array([float(x["diameter"]) for x in sp])
        self._m_s = np.array([float(x["density"]) for x in sp]) * np.pi * self._d_s ** 3 / 6

    @property
    def n_species(self) -> int:
        """Number of species (1 without ``species``)."""
        return 1 if self.species is None else len(self.species)

    @property
    def species_names(self) -> list[str]:
        """Names of the species (``species[k]["name"]``, else "0", "1", …)."""
        if self.species is None:
            return ["0"]
        return [str(sp.get("name", k)) for k, sp in enumerate(self.species)]

    def reset(self) -> SliceProfiles:
        """Forget every frame (and the box they set); returns self."""
        self._frames: list[tuple] = []
        self._species_frames: list[tuple] = []
        self._times: list[float] = []
        self._box: FrameBox | None = None
        self._edges: np.ndarray | None = (
            None if self.z_range is None
            else np.linspace(self.z_range[0], self.z_range[1], self.n_slices + 1))
        return self

    def _has_result(self) -> bool:
        return bool(self._frames)

    # --- geometry ----------------------------------------------------------------------------------
    @property
    def box(self) -> FrameBox | None:
        """The :class:`~granflow.box.FrameBox` of the first frame (None before compute)."""
        return self._box

    @property
    def edges(self) -> np.ndarray:
        """Slice edges, (n_slices + 1,) [m] (known once ``z_range`` or a frame's box is)."""
        if self._edges is None:
            raise NotComputedError("SliceProfiles.edges: call compute() first (without z_range "
                                   "the box height sets the slices)")
        return self._edges

    @property
    def z(self) -> np.ndarray:
        """Slice centres, (n_slices,) [m]."""
        e = self.edges
        return 0.5 * (e[1:] + e[:-1])

    @property
    def dz(self) -> float:
        """Slice width Δz [m]."""
        e = self.edges
        return float(e[1] - e[0])

    @result
    def periodic_z(self) -> bool:
        """True if the frames' box is periodic in z."""
        assert self._box is not None  # a frame is in (the result guard)
        return self._box.periodic_z

    @result
    def shear_rate(self) -> float:
        """Lees–Edwards shear rate γ of the frames' box [1/s] (0 for other boxes)."""
        assert self._box is not None  # a frame is in (the result guard)
        return self._box.shear_rate

    @property
    def reference(self) -> str:
        """"profile" or "linear" once a frame is in; before, the requested value."""
        if self._box is None or self._reference != "auto":
            return self._reference
        return "linear" if (self._box.shear_rate and self._box.periodic_z) else "profile"

    def _set_box(self, box: FrameBox) -> None:
        L = box.L
        if self.z_range is None:
            edges: np.ndarray | None = np.linspace(0.0, float(L[2]), self.n_slices + 1)
        else:
            if box.periodic_z and self.z_range != (0.0, float(L[2])):
                raise ValueError("z_range must be the whole box when z is periodic")
            edges = self._edges
        self._box, self._edges = box, edges

    # --- construction from a run folder -----------------------------------------------------------
    @classmethod
    def from_run(cls, run_dir: str | os.PathLike[str] | RunFolder, n_slices: int | None = None,
                 frames: str | Sequence[int] = "production", check: bool = True,
                 **kwargs: Any) -> SliceProfiles:
        """Profiles of a run folder, computed over its frames.

        Parameters
        ----------
        run_dir : path or RunFolder
            A run folder (``case.toml`` + ``run.h5``).
        n_slices : int, optional
            Default: :func:`slice_count` (with the run's temperature; between walls refined
            from the measured gradient).
        frames : "production" | "all" | sequence of int
            "production": frames at or after the start of production (from ``summary.json`` or
            the case's ``run.equilibrate_time``).
        check : bool
            Check the Loose–Ciccotti criterion (a :class:`LooseCiccottiWarning` when violated).
        **kwargs
            Further :class:`SliceProfiles` parameters (``density`` defaults to the case's).
        """
        from ..io.run_folder import RunFolder

        with RunFolder.open(run_dir) as run:
            case = run.case
            kw: dict[str, Any] = dict(density=case.particles.density)
            if case.mixture:
                kw["species"] = case.particles.species
            kw.update(kwargs)
            data = list(run.frames(frames, ("position", "velocity")))
            T = run.summary.get("T")
            periodic_z = run.periodic_z

        def build(n: int) -> SliceProfiles:
            return feed(data, cls(n, case.sigma, **kw))

        prof = build(n_slices or slice_count(case, T))
        if not n_slices and not periodic_z:
            for _ in range(3):  # finer slices can resolve a steeper shear band: refine again
                n = slice_count(case, T, profile=prof)
                if n <= prof.n_slices:
                    break
                prof = build(n)
        if check and data:
            prof.check_loose_ciccotti()
        return prof

    # --- computing -------------------------------------------------------------------------------
    def compute(self, frame: Frame) -> SliceProfiles:
        """Add one frame to the average; returns self.

        Parameters
        ----------
        frame : Frame
            Positions and velocities (N, 3) [m], [m/s]; its box must match the first frame's
            (edges, periodic axes, shear rate).
        """
        box = frame.box
        if frame.velocities is None:
            raise ValueError("SliceProfiles needs the frame's velocities")
        if self._box is None:
            self._set_box(box)
        elif not self._box.same_cell(box):
            raise ValueError("all frames of a SliceProfiles average need the same box (edges, "
                             "periodic axes, shear rate); reset() first for another box")
        rf, vf = frame.positions, frame.velocities
        periodic_z = box.periodic_z
        shear_rate = box.shear_rate
        edges = self.edges
        dz = (edges[-1] - edges[0]) / self.n_slices
        L = box.L
        area = L[0] * L[1]
        H = L[2]
        n = self.n_slices
        z0 = edges[0]
        sp = None
        R: Any
        Vp: Any
        if self.species is not None:
            if frame.species is None:
                raise ValueError("SliceProfiles with species needs frames that carry species "
                                 "(Frame.species)")
            sp = np.asarray(frame.species, dtype=np.int64)
            if sp.shape != (frame.N,) or sp.min() < 0 or sp.max() >= self.n_species:
                raise ValueError(f"Frame.species must be (N,) = ({frame.N},) indices in "
                                 f"[0, {self.n_species}), got shape {sp.shape}")
            d_s, m_s = self._d_s, self._m_s
            diameter = d_s[sp]
            mu = (m_s[sp] / np.mean(m_s[sp]))[:, None]  # μ_i = m_i/m̄, (N, 1)
            R = 0.5 * diameter[:, None]
            Vp = np.pi * diameter[:, None] ** 3 / 6
            biggest = float(d_s.max())
        else:
            R = 0.5 * self.sigma
            Vp = np.pi * self.sigma ** 3 / 6
            biggest = self.sigma
        m = int(np.ceil(biggest / dz)) + 1  # slices a sphere can touch
        offs = np.arange(m)
        jump = np.array([shear_rate * H, 0.0, 0.0])
        z = np.mod(rf[:, 2], H) if periodic_z else rf[:, 2]
        # sparse cap fractions: sphere i touches slices k0_i .. k0_i + m - 1 (index may run
        # past either end: there its image is cut, docs/physics.md §4.1 with edges z0 + kΔz)
        k0 = np.floor((z - np.ravel(R) - z0) / dz).astype(np.int64)
        ks = k0[:, None] + offs[None, :]
        lo = z0 + ks * dz
        h0 = np.clip(lo - (z[:, None] - R), 0.0, 2 * R)
        h1 = np.clip(lo + dz - (z[:, None] - R), 0.0, 2 * R)
        a = (h1 * h1 * (3 * R - h1) - h0 * h0 * (3 * R - h0)) / (4 * R ** 3)
        if periodic_z:
            wrap = np.floor_divide(ks, n)  # -1 below z0, +1 above z1
            kk = ks - wrap * n
            vel = vf[:, None, :] - wrap[:, :, None] * jump  # image velocities
        else:
            a = np.where((ks >= 0) & (ks < n), a, 0.0)
            kk = np.clip(ks, 0, n - 1)
            vel = np.broadcast_to(vf[:, None, :], ks.shape + (3,))
        if sp is not None:
            self._frames.append(self._mixture(a, kk, vel, vf, z, shear_rate, H, sp, mu, Vp,
                                              area * dz))
            self._times.append(frame.time)
            return self
        kf, af = kk.ravel(), a.ravel()
        w = np.bincount(kf, af, n)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.stack([np.bincount(kf, af * vel[:, :, c].ravel(), n) for c in range(3)],
                         axis=1) / w[:, None]
            if self.reference == "linear":
                # peculiar velocity about γ(z_c - H/2): the same for a sphere and its images
                C = vf.copy()
                C[:, 0] -= shear_rate * (z - 0.5 * H)
                Cb = np.broadcast_to(C[:, None, :], ks.shape + (3,))
            else:
                Cb = vel
            cbar = np.stack([np.bincount(kf, af * Cb[:, :, c].ravel(), n) for c in range(3)],
                            axis=1) / w[:, None]
            dev = Cb - cbar[kk]
            Tj = np.stack([np.bincount(kf, af * (dev[:, :, c] ** 2).ravel(), n)
                           for c in range(3)], axis=1) / w[:, None]
        phi = Vp * w / (area * dz)
        self._frames.append((phi, u, Tj, w, self.density * phi))
        self._times.append(frame.time)
        return self

    def _mixture(self, a: np.ndarray, kk: np.ndarray, vel: np.ndarray, vf: np.ndarray,
                 z: np.ndarray, shear_rate: float, H: float, sp: np.ndarray, mu: np.ndarray,
                 Vp: np.ndarray, slab_volume: float) -> tuple:
        """One frame of a mixture (see the class Notes): the totals (φ, ū, T_j, Σa_i, mass
        density) and, in ``_species_frames``, (φ_s, ū_s, T_s,j, n_s) per species.
        """
        n, S = self.n_slices, self.n_species
        kf = kk.ravel()

        def sums(weight: np.ndarray, values: np.ndarray | None = None) -> np.ndarray:
            # Σ weight (· values) per slice: (n,) or (n, 3)
            if values is None:
                return np.bincount(kf, weight.ravel(), n)
            return np.stack([np.bincount(kf, (weight * values[..., c]).ravel(), n)
                             for c in range(3)], axis=1)

        am = a * mu  # mass weights a_i μ_i
        w = sums(a)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = sums(am, vel) / sums(am)[:, None]
            if self.reference == "linear":
                C = vf.copy()
                C[:, 0] -= shear_rate * (z - 0.5 * H)
                Cb = np.broadcast_to(C[:, None, :], kk.shape + (3,))
            else:
                Cb = vel
            cbar = sums(am, Cb) / sums(am)[:, None]
            dev2 = (Cb - cbar[kk]) ** 2
            Tj = sums(am, dev2) / w[:, None]
            phi = sums(a * Vp) / slab_volume
            rho_m = sums(am) / slab_volume  # Σ a_i m_i/(A Δz) in units of m̄
            out = []
            for s in range(S):
                rows = sp == s
                a_s, kf_s = a[rows], kk[rows].ravel()

                def ssum(weight: np.ndarray, values: np.ndarray | None = None,
                         kf_s: np.ndarray = kf_s) -> np.ndarray:
                    if values is None:
                        return np.bincount(kf_s, weight.ravel(), n)
                    return np.stack([np.bincount(kf_s, (weight * values[..., c]).ravel(), n)
                                     for c in range(3)], axis=1)

                n_s = ssum(a_s)
                u_s = ssum(a_s, vel[rows]) / n_s[:, None]
                T_s = ssum(a_s * mu[rows], dev2[rows]) / n_s[:, None]
                out.append((ssum(a_s * Vp[rows]) / slab_volume, u_s, T_s, n_s))
        self._species_frames.append(tuple(np.stack([o[k] for o in out]) for k in range(4)))
        mbar = float(np.mean(self._m_s[sp]))
        return phi, u, Tj, w, rho_m * mbar

    # --- results ---------------------------------------------------------------------------------
    def _stack(self, k: int) -> np.ndarray:
        return np.stack([f[k] for f in self._frames])

    def _sem(self, std: np.ndarray) -> np.ndarray:
        return std / np.sqrt(max(self.n_frames, 1))

    @property
    def n_frames(self) -> int:
        """Frames in the average (0 before compute)."""
        return len(self._frames)

    @result
    def times(self) -> np.ndarray:
        """Times of the frames, (n_frames,) [s]."""
        return np.asarray(self._times)

    @result
    def phi(self) -> np.ndarray:
        """Solid fraction, (n_slices,)."""
        return self._stack(0).mean(axis=0)

    @result
    def phi_std(self) -> np.ndarray:
        """Standard deviation of the per-frame φ, (n_slices,)."""
        return self._stack(0).std(axis=0)

    @result
    def phi_sem(self) -> np.ndarray:
        """Standard error of the mean φ, (n_slices,)."""
        return self._sem(self.phi_std)

    @result
    def phi_frames(self) -> np.ndarray:
        """Per-frame φ, (F, n_slices)."""
        return self._stack(0)

    @result
    def velocity(self) -> np.ndarray:
        """Mass-averaged velocity ū, (n_slices, 3) [m/s]."""
        return np.nanmean(self._stack(1), axis=0)

    @result
    def velocity_std(self) -> np.ndarray:
        """Standard deviation of the per-frame ū, (n_slices, 3) [m/s]."""
        return np.nanstd(self._stack(1), axis=0)

    @result
    def velocity_sem(self) -> np.ndarray:
        """Standard error of the mean ū, (n_slices, 3) [m/s]."""
        return self._sem(self.velocity_std)

    @result
    def temperature_components(self) -> np.ndarray:
        """T_x, T_y, T_z per slice, (n_slices, 3) [m²/s²]."""
        return np.nanmean(self._stack(2), axis=0)

    @result
    def temperature_components_std(self) -> np.ndarray:
        """Standard deviation of the per-frame T_j, (n_slices, 3) [m²/s²]."""
        return np.nanstd(self._stack(2), axis=0)

    @result
    def temperature(self) -> np.ndarray:
        """T = (T_x + T_y + T_z)/3, (n_slices,) [m²/s²]."""
        return self.temperature_components.mean(axis=1)

    @result
    def temperature_std(self) -> np.ndarray:
        """Standard deviation of the per-frame T, (n_slices,) [m²/s²]."""
        return np.nanstd(self._stack(2).mean(axis=2), axis=0)

    @result
    def temperature_sem(self) -> np.ndarray:
        """Standard error of the mean T, (n_slices,) [m²/s²]."""
        return self._sem(self.temperature_std)

    @result
    def mass_flux(self) -> np.ndarray:
        """ṁ_j = ρ_s φ ū_j per unit area, (n_slices, 3) [kg/(m² s)] (a mixture:
        Σ_i a_i m_i ū_j/(A Δz) = Σ_s ρ_s φ_s ū_s,j).
        """
        if self.species is None:
            return self.density * self.phi[:, None] * self.velocity
        return self._stack(4).mean(axis=0)[:, None] * self.velocity

    @result
    def mass_flux_std(self) -> np.ndarray:
        """Standard deviation of the per-frame ṁ_j, (n_slices, 3) [kg/(m² s)]."""
        m = self._stack(4)[:, :, None] * self._stack(1)
        return np.nanstd(m, axis=0)

    # --- per species (mixtures) ------------------------------------------------------------------
    def _species_stack(self, k: int) -> np.ndarray:
        if self.species is None:
            raise NotComputedError("SliceProfiles: species profiles need species= (a mixture)")
        return np.stack([f[k] for f in self._species_frames])

    @result
    def species_phi(self) -> np.ndarray:
        """Solid fraction φ_s of each species, (n_species, n_slices); Σ_s φ_s = :attr:`phi`."""
        return self._species_stack(0).mean(axis=0)

    @result
    def species_phi_std(self) -> np.ndarray:
        """Standard deviation of the per-frame φ_s, (n_species, n_slices)."""
        return self._species_stack(0).std(axis=0)

    @result
    def species_velocity(self) -> np.ndarray:
        """Mean velocity ū_s of each species, (n_species, n_slices, 3) [m/s] (NaN where a
        species never was in a slice).
        """
        return _nanmean0(self._species_stack(1))

    @result
    def species_temperature_components(self) -> np.ndarray:
        """T_s,j about the mixture's velocity, (n_species, n_slices, 3) [m²/s²]."""
        return _nanmean0(self._species_stack(2))

    @result
    def species_temperature(self) -> np.ndarray:
        """T_s = (T_s,x + T_s,y + T_s,z)/3, (n_species, n_slices) [m²/s²]; in each frame
        Σ_s n_s T_s/Σ_s n_s is the mixture's T.
        """
        return self.species_temperature_components.mean(axis=2)

    @result
    def species_particles_per_slice(self) -> np.ndarray:
        """n_s = Σ_{i∈s} a_i per slice, (n_species, n_slices)."""
        return self._species_stack(3).mean(axis=0)

    @result
    def particles_per_slice(self) -> np.ndarray:
        """Σ a_i per slice, (n_slices,): the Loose–Ciccotti criterion wants ≫ 1
        (docs/physics.md §4.3).
        """
        return self._stack(3).mean(axis=0)

    # --- Loose–Ciccotti ----------------------------------------------------------------------------
    def velocity_gradient(self) -> np.ndarray:
        """du_x/dz per slice, (n_slices,) [1/s]: γ under Lees–Edwards, else from the profile."""
        self._require("velocity_gradient")
        if self.shear_rate and self.periodic_z:
            return np.full(self.n_slices, self.shear_rate)
        ux = self.velocity[:, 0]
        if self.n_slices < 2:
            return np.zeros(1)
        return np.gradient(ux, self.z)

    def flow_slices(self) -> np.ndarray:
        """Mask of the slices the Loose–Ciccotti check applies to, (n_slices,): all of a periodic
        box; between walls those whose centre is at least σ from either end of the slices
        (closer to a plate, centres are kept out by the plate and its hemispheres, so a slice
        there is sparse however thick the slices are). A mixture uses its largest σ_s: the
        largest spheres are kept out the farthest.
        """
        if self.periodic_z:
            return np.ones(self.n_slices, bool)
        z0, z1 = self.edges[0], self.edges[-1]
        reach = float(self._d_s.max()) if self.species is not None else self.sigma
        inner = (self.z - z0 >= reach) & (z1 - self.z >= reach)
        return inner if inner.any() else np.ones(self.n_slices, bool)

    def loose_ciccotti(self) -> dict:
        """The two numbers of the Loose–Ciccotti criterion per slice (docs/physics.md §4.3).

        Returns
        -------
        dict
            ``gradient_ratio`` = |du_x/dz| Δz/√T and ``count`` = Σ a_i, each (n_slices,).
        """
        T = self.temperature
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.abs(self.velocity_gradient()) * self.dz / np.sqrt(T)
        return {"gradient_ratio": ratio, "count": self.particles_per_slice}

    def check_loose_ciccotti(self, max_ratio: float = 0.2, min_count: float = 10.0) -> bool:
        """Check the Loose–Ciccotti criterion on the slices of :meth:`flow_slices`.

        Parameters
        ----------
        max_ratio : float
            Largest allowed γΔz/√T (standing for ≪ 1; thesis U1 has 0.11).
        min_count : float
            Smallest allowed Σa_i (standing for ≫ 1; U1 has 97).

        Returns
        -------
        bool
            False, with a :class:`LooseCiccottiWarning` per failed condition, when a slice
            fails.
        """
        lc = self.loose_ciccotti()
        flow = self.flow_slices()
        gradient_ratio = lc["gradient_ratio"][flow]
        ratio = np.nanmax(gradient_ratio) if np.any(np.isfinite(gradient_ratio)) else 0.0
        count = float(np.min(lc["count"][flow]))
        ok = True
        if ratio > max_ratio:
            warnings.warn(f"slices too wide for the shear: max γΔz/√T = {ratio:.3g} > "
                          f"{max_ratio:g} (Δz = {self.dz:.4g} m); use more slices",
                          LooseCiccottiWarning, stacklevel=2)
            ok = False
        if count < min_count:
            warnings.warn(f"slices too sparsely filled: min Σa_i = {count:.3g} < {min_count:g}; "
                          "use fewer slices or more frames", LooseCiccottiWarning, stacklevel=2)
            ok = False
        return ok

    def as_dict(self) -> dict:
        """Results as plain lists, for JSON: ``z``, ``phi``, ``phi_std``, ``velocity``,
        ``velocity_std``, ``temperature_components``, ``temperature``, ``temperature_std``,
        ``mass_flux``, ``particles_per_slice``, ``n_frames``, ``reference``.
        """
        out = {"z": self.z.tolist(), "phi": self.phi.tolist(), "phi_std": self.phi_std.tolist(),
               "velocity": self.velocity.tolist(), "velocity_std": self.velocity_std.tolist(),
               "temperature_components": self.temperature_components.tolist(),
               "temperature": self.temperature.tolist(),
               "temperature_std": self.temperature_std.tolist(),
               "mass_flux": self.mass_flux.tolist(),
               "particles_per_slice": self.particles_per_slice.tolist(),
               "n_frames": self.n_frames, "reference": self.reference}
        if self.species is not None:
            out.update(species=self.species_names, species_phi=self.species_phi.tolist(),
                       species_velocity=self.species_velocity.tolist(),
                       species_temperature=self.species_temperature.tolist())
        return out


def _nanmean0(a: np.ndarray) -> np.ndarray:
    """Mean over axis 0 ignoring NaN, NaN (without a warning) where all are NaN."""
    ok = np.isfinite(a)
    count = ok.sum(axis=0)
    total = np.where(ok, a, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def slice_count(case: Case, T: float | None = None, profile: SliceProfiles | None = None) -> int:
    """The number of z slices for the profiles of a run of ``case``: the one place it is chosen
    (slice profiles of a run folder, the on-the-fly collision profiles, the run figures).

    Loose & Ciccotti (1992; docs/physics.md §4.3): a slice must be thin, γΔz/√T ≪ 1, and well
    filled, Σa_i ≫ 1.

    * Without ``profile``: about 100 particles per slice, between 8 and 100 slices; under
      Lees–Edwards with a known temperature T, at least γH/(0.18√T) slices (a margin below the
      check's 0.2) as long as each keeps ≥ 20 particles.
    * With ``profile``, a first :class:`SliceProfiles` of a wall-bounded run: the velocity
      gradient between walls is not γ everywhere (shear bands, slip), so it is read off the
      profile, over its :meth:`~SliceProfiles.flow_slices`: n = n_0 max(|du_x/dz| Δz/√T)/0.18
      slices make the steepest slice thin enough, as long as every slice keeps 10 particles
      (Σa_i falls as n_0/n), at most 200; never fewer than n_0.

    Parameters
    ----------
    case : granflow.config.Case
        Uses ``N``, ``L`` and ``shear_rate`` (the Lees–Edwards rate; 0 for other boxes).
    T : float, optional
        The run's granular temperature [m²/s²] (``summary.json``'s ``T``), once known.
    profile : SliceProfiles, optional
        A first profile to refine from (wall-bounded runs).

    Returns
    -------
    int
    """
    if profile is not None:
        return _refined_slices(profile)
    N = int(case.N)
    n = int(min(100, max(8, N // 100)))
    shear_rate, H = float(case.shear_rate), float(case.L[2])
    if shear_rate and T:
        need = int(np.ceil(abs(shear_rate) * H / (0.18 * np.sqrt(T))))  # margin below 0.2
        n = max(n, min(need, N // 20))
    return int(n)


def _refined_slices(prof: SliceProfiles, max_ratio: float = 0.18, min_count: float = 10.0,
                    max_slices: int = 200) -> int:
    """Slice count refined from a first profile (see :func:`slice_count`)."""
    lc = prof.loose_ciccotti()
    flow = prof.flow_slices()
    ratio = lc["gradient_ratio"][flow]
    if not np.any(np.isfinite(ratio)):
        return prof.n_slices
    n0 = prof.n_slices
    need = int(np.ceil(n0 * float(np.nanmax(ratio)) / max_ratio))
    room = int(np.floor(n0 * float(np.min(lc["count"][flow])) / min_count))
    return int(max(n0, min(need, room, max_slices)))


# --- temperature about the local flow between walls ----------------------------------------------
def local_temperature(z: ArrayLike, v: ArrayLike, z_bottom: float, z_top: float,
                      sigma: float) -> np.ndarray:
    """(T_x, T_y, T_z) about the local flow of one sample between walls [m²/s²].

    The gap is cut into slabs about one diameter thick; in each slab v_x is measured from its
    least-squares line in z and v_y, v_z from their slab means (so neither the flow profile nor
    its gradient across a slab, (γΔz)²/12, counts as temperature), and the squares are summed
    over the slabs with n - 2 and n - 1 degrees of freedom (slabs with fewer than 3 particles
    are skipped). Written here because it is a per-slab least-squares residual that no library
    computes in one call. :class:`LocalTemperature` is the frame analysis around it.

    Parameters
    ----------
    z : array_like, (N,)
        Centre heights [m].
    v : array_like, (N, 3)
        Velocities [m/s].
    z_bottom, z_top : float
        The plates [m].
    sigma : float
        Diameter [m] (the slab thickness).

    Returns
    -------
    ndarray, (3,) [m²/s²]
    """
    z = np.asarray(z, dtype=float)
    v = np.asarray(v, dtype=float)
    n_slabs = max(1, int((z_top - z_bottom) / sigma))
    k = np.clip(((z - z_bottom) / (z_top - z_bottom) * n_slabs).astype(np.int64), 0, n_slabs - 1)
    n = np.bincount(k, minlength=n_slabs).astype(float)
    ok = n >= 3
    sum_z = np.bincount(k, z, n_slabs)
    mean_z = np.divide(sum_z, n, out=np.zeros(n_slabs), where=n > 0)
    dz = z - mean_z[k]
    szz = np.bincount(k, dz * dz, n_slabs)
    out = np.zeros(3)
    for a in range(3):
        mean_v = np.divide(np.bincount(k, v[:, a], n_slabs), n, out=np.zeros(n_slabs), where=n > 0)
        dv = v[:, a] - mean_v[k]
        dof = n - 1
        if a == 0:
            slope = np.divide(np.bincount(k, dz * dv, n_slabs), szz, out=np.zeros(n_slabs),
                              where=szz > 0)
            dv = dv - slope[k] * dz
            dof = n - 2
        ss = np.bincount(k, dv * dv, n_slabs)
        out[a] = ss[ok].sum() / max(dof[ok].sum(), 1.0)
    return out


class LocalTemperature(Analysis):
    """Granular temperature about the local flow between walls, averaged over frames
    (:func:`local_temperature`).

    A frame analysis that accumulates: each ``compute(frame)`` adds one frame until
    :meth:`reset`. The gap is the frame box's plate heights (``frame.box.walls``), or
    [0, Lz] when the box has none.

    Parameters
    ----------
    sigma : float
        Diameter [m] (slabs about σ thick).
    """

    accumulates = True

    def __init__(self, sigma: float):
        self.sigma = float(sigma)
        self.reset()

    def reset(self) -> LocalTemperature:
        """Forget every frame; returns self."""
        self._T: list[np.ndarray] = []
        return self

    def _has_result(self) -> bool:
        return bool(self._T)

    def compute(self, frame: Frame) -> LocalTemperature:
        """Add one frame; returns self.

        Parameters
        ----------
        frame : Frame
            Positions and velocities (N, 3); the plates from ``frame.box.walls``.
        """
        if frame.velocities is None:
            raise ValueError("LocalTemperature needs the frame's velocities")
        box = frame.box
        zb, zt = box.walls if box.walls is not None else (0.0, float(box.L[2]))
        self._T.append(local_temperature(frame.positions[:, 2], frame.velocities, zb, zt,
                                         self.sigma))
        return self

    @property
    def n_frames(self) -> int:
        """Frames in the average (0 before compute)."""
        return len(self._T)

    @result
    def temperature_components(self) -> np.ndarray:
        """Mean (T_x, T_y, T_z) about the local flow, (3,) [m²/s²]."""
        return np.mean(self._T, axis=0)

    @result
    def temperature_components_std(self) -> np.ndarray:
        """Standard deviation of the per-frame components, (3,) [m²/s²]."""
        return np.std(self._T, axis=0)

    @result
    def temperature(self) -> float:
        """(T_x + T_y + T_z)/3 [m²/s²]."""
        return float(np.mean(self.temperature_components))
