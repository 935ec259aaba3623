"""Quasi-steady conversion of a porous char particle versus time.

Solid-conversion law (random-pore model, Bhatia & Perlmutter, "A random pore model for
fluid-solid reactions: I. Isothermal, kinetic control", AIChE J. 26 (1980) 379–386): the local
reactive surface evolves as S(X)/S_0 = (1 - X) sqrt(1 - psi ln(1 - X)), psi the pore-structure
parameter (psi = 0 is the volume-reaction / uniform-conversion model).  Locally

    rho_C0 dX/dt = M_C k_0 S(X)/S_0 C^m,       D_e lap C = k_0 S(X)/S_0 C^m  (pseudo-steady gas),

with the particle size, D_e and the boundary layer held fixed (no shrinkage, no ash layer).  In the
dimensionless time
tau = t M_C k_0 C_b^m / rho_C0 and with w = -ln(1 - X),

    dw/dtau = (C/C_b)^m sqrt(1 + psi w),

which for frozen C over a step integrates exactly:  sqrt(1 + psi w_new) = sqrt(1 + psi w) +
psi c^m dtau / 2 (w_new = w + c^m dtau for psi = 0).  With C = C_b everywhere (kinetic control)
this gives the Bhatia–Perlmutter result X = 1 - exp(-tau (1 + psi tau / 4)).  The march is a
Heun predictor–corrector on c^m (two quasi-steady solves per step) with the BEM matrices of
:class:`~.particle.ParticleSolver` assembled once.  Burn-out time: mean conversion 0.99.

Ash-layer and elutriation variants (docs/physics.md §11.4; Levenspiel, *Chemical Reaction
Engineering*, 3rd ed. 1999, ch. 25, the shrinking-core and shrinking-particle models; Szekely, Evans
& Sohn, *Gas-Solid Reactions*, 1976, ch. 3): the carbon burns out of a core of radius r_c that keeps
its initial density, so X = 1 - xi^3 with xi = r_c/R.  :class:`AshLayer` keeps the burnt-out shell
R - r_c on the particle (O2 crosses it by pseudo-steady diffusion with D_ash, in series with the film
and the core); :class:`Elutriation` removes the ash as it forms, so the particle is the core and its
film shrinks with it (Sh constant, the Stokes regime).  For a first-order core the quasi-steady rate
is a closed form in xi, and the time is the quadrature

    tau(X) = int_xi^1 (3/s) / eta_o(Phi s, Bi_eff(s)) ds,
    eta_o = eta_c / (1 + (Phi s)^2 eta_c / (3 Bi_eff)),

with 1/Bi_eff = s/Bi + (D_e/D_ash)(1 - s) (ash layer) or 1/Bi_eff = 1/Bi (elutriation), and eta_c
the core's effectiveness: eq. (11.1.11) for a porous core, 3/(Phi s) for a sharp reaction front.
Pass either law to :func:`march_conversion` in place of :class:`RandomPoreLaw`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import quad

from .particle import ParticleProblem, ParticleSolver

__all__ = ["RandomPoreLaw", "AshLayer", "Elutriation", "ConversionHistory", "march_conversion",
           "kinetic_conversion", "shrinking_core_times", "core_effectiveness", "film_biot",
           "march_shrinking_core"]


@dataclass(frozen=True)
class RandomPoreLaw:
    """Random-pore solid-conversion law S(X)/S_0 = (1 - X) sqrt(1 - psi ln(1 - X)) (Bhatia & Perlmutter 1980).

    Attributes
    ----------
    psi : float
        Pore-structure parameter (0: volume-reaction model, uniform surface loss with X).
    """

    psi: float = 0.0

    def surface_factor(self, X):
        """Reactive-surface ratio S(X)/S_0 at conversion ``X`` (clipped to [0, 1))."""
        X = np.clip(np.asarray(X, float), 0.0, 1.0 - 1e-15)
        return (1.0 - X) * np.sqrt(1.0 - self.psi * np.log1p(-X))

    def factor_w(self, w):
        """S/S_0 = exp(-w) sqrt(1 + psi w) written in w = -ln(1 - X)."""
        return np.exp(-w) * np.sqrt(1.0 + self.psi * w)

    def advance(self, w, cm, dtau):
        """w after a step ``dtau`` of dimensionless time with frozen (C/C_b)^m = ``cm``, exactly:
        sqrt(1 + psi w_new) = sqrt(1 + psi w) + psi cm dtau / 2 (w + cm dtau for psi = 0).
        """
        if self.psi == 0.0:
            return w + cm * dtau
        root = np.sqrt(1.0 + self.psi * w) + 0.5 * self.psi * cm * dtau
        return (root * root - 1.0) / self.psi


def kinetic_conversion(tau, psi: float = 0.0):
    """Uniform (kinetic-regime) conversion X(tau) = 1 - exp(-tau (1 + psi tau / 4))."""
    tau = np.asarray(tau, float)
    return 1.0 - np.exp(-tau * (1.0 + psi * tau / 4.0))


_CORES = ("porous", "front")


@dataclass(frozen=True)
class AshLayer:
    """Shrinking core with an ash shell (Levenspiel 1999, ch. 25; Szekely, Evans & Sohn 1976, ch. 3).

    The carbon burns out of a core of radius r_c = xi R that keeps its initial density, so the
    conversion is X = 1 - xi^3.  The ash left behind stays on the particle as a shell r_c < r < R of
    effective diffusivity D_ash; O2 crosses it by pseudo-steady diffusion (the shell profile
    C = A + B/r, which is the thesis's linear gradient when the shell is thin), in series with the
    external film (k_m = Bi D_e/R, fixed size R) and the reacting core.  The three resistances of
    the O2 flux Q = (C_b - C_s)/R_ext to the core surface are

        R_ext = 1/(4 pi R^2 k_m) + (1/r_c - 1/R)/(4 pi D_ash),   i.e.  1/Bi_eff = xi/Bi + (D_e/D_ash)(1 - xi)

    for the core's Biot number Bi_eff = k_eff r_c/D_e.  Closed forms for a sphere with a sharp front
    (``core="front"``, times in tau = t M_C k C_b/rho_C0):

        film control      tau/tau_f = X,                             tau_f = Phi^2/(3 Bi)
        ash diffusion     tau/tau_a = 1 - 3(1 - X)^(2/3) + 2(1 - X),  tau_a = Phi^2 (D_e/D_ash)/6
        reaction control  tau/tau_r = 1 - (1 - X)^(1/3),             tau_r = Phi

    and under mixed control the three times add exactly (first order).

    Attributes
    ----------
    ash_diffusivity : float
        D_ash/D_e, the ash shell's effective diffusivity relative to the char's (inf: no ash resistance).
    core : str
        ``"porous"``: the core reacts throughout its volume, effectiveness eq. (11.1.11) at the core's
        Thiele modulus Phi xi; ``"front"``: a sharp reaction front, surface rate constant
        k_s = sqrt(k D_e) (the Phi -> infinity limit of the porous core, effectiveness 3/(Phi xi)).
    """

    ash_diffusivity: float = 1.0
    core: str = "porous"

    def __post_init__(self):
        if not self.ash_diffusivity > 0:
            raise ValueError("the ash diffusivity ratio D_ash/D_e must be > 0")
        if self.core not in _CORES:
            raise ValueError(f"unknown core model {self.core!r} ({', '.join(_CORES)})")

    def inverse_biot(self, xi, bi: float):
        """1/Bi_eff = xi/Bi + (D_e/D_ash)(1 - xi): film plus ash shell seen from the core surface."""
        return xi / bi + (1.0 - xi) / self.ash_diffusivity

    def particle_radius(self, xi):
        """Outer radius / R: the ash shell keeps the particle at its initial size."""
        return np.ones_like(np.asarray(xi, float))


@dataclass(frozen=True)
class Elutriation:
    """Shrinking particle: the ash is removed as it forms (attrition), so the particle is its core.

    Levenspiel (1999, ch. 25), the shrinking-particle model; Szekely, Evans & Sohn (1976, ch. 3).
    The particle radius is r_c = xi R and X = 1 - xi^3.  The film shrinks with the particle at a
    constant Sherwood number (the Stokes regime, Sh -> 2 for a small particle; here the problem's Sh),
    so k_m = Sh D_b/(2 r_c) and the core's Biot number Bi_eff = k_m r_c/D_e = Bi stays constant.
    Closed forms for a sphere with a sharp front (``core="front"``):

        film control (Stokes)  tau/tau_f = 1 - (1 - X)^(2/3),  tau_f = Phi^2/(2 Bi)
        reaction control       tau/tau_r = 1 - (1 - X)^(1/3),  tau_r = Phi

    and the times add under mixed control (first order).

    Attributes
    ----------
    core : str
        ``"porous"`` or ``"front"``, as for :class:`AshLayer`.
    """

    core: str = "porous"

    def __post_init__(self):
        if self.core not in _CORES:
            raise ValueError(f"unknown core model {self.core!r} ({', '.join(_CORES)})")

    def inverse_biot(self, xi, bi: float):
        """1/Bi_eff = 1/Bi: the film scales with the shrinking particle."""
        return np.full_like(np.asarray(xi, float), 1.0 / bi)

    def particle_radius(self, xi):
        """Outer radius / R: the particle is the core."""
        return np.asarray(xi, float)


def core_effectiveness(phi, core: str = "porous"):
    """Effectiveness of a first-order spherical core of Thiele modulus Phi = r_c sqrt(k/D_e) at its
    surface concentration: eq. (11.1.11) eta = (3/Phi^2)(Phi coth Phi - 1) for ``"porous"``
    (series 1 - Phi^2/15 below Phi = 1e-3), 3/Phi for a sharp front (``"front"``).
    """
    phi = np.asarray(phi, float)
    if core == "front":
        return 3.0 / phi
    small = phi < 1e-3
    safe = np.where(small, 1.0, phi)
    eta = 3.0 / safe**2 * (safe / np.tanh(safe) - 1.0)
    return np.where(small, 1.0 - phi**2 / 15.0, eta)


def film_biot(problem: ParticleProblem) -> float:
    """Film Biot number Bi = k_m R/D_e of a sphere from the problem's stagnant shell, eq. (11.1.10):
    k_m = D_b/(R (1 - R/R_inf)), so Bi = (Sh/2)(D_b/D_e); inf without external resistance.
    """
    if not problem.external:
        return float("inf")
    R = problem.body.equivalent_radius
    shell = 1.0 if problem.outer_radius is None else 1.0 - R / problem.outer_radius
    return float(problem.Db / (problem.De * shell))


def shrinking_core_times(X, phi: float, bi: float = float("inf"), ash_diffusivity: float = float("inf"),
                         elutriation: bool = False):
    """Closed-form times of the sharp-front sphere (Levenspiel 1999, ch. 25), additive under mixed
    control, in tau = t M_C k C_b/rho_C0 with Phi = R sqrt(k/D_e), Bi = k_m R/D_e:

    * reaction:   Phi (1 - (1 - X)^(1/3));
    * film:       Phi^2/(3 Bi) X (constant size), Phi^2/(2 Bi) (1 - (1 - X)^(2/3)) (shrinking, Stokes);
    * ash layer:  Phi^2 (D_e/D_ash)/6 (1 - 3(1 - X)^(2/3) + 2(1 - X)) (constant size only).

    Returns ``(reaction, film, ash)`` arrays.
    """
    X = np.asarray(X, float)
    y = 1.0 - X
    reaction = phi * (1.0 - np.cbrt(y))
    if elutriation:
        film = phi**2 / (2.0 * bi) * (1.0 - np.cbrt(y) ** 2)
        ash = np.zeros_like(X)
    else:
        film = phi**2 / (3.0 * bi) * X
        ash = phi**2 / (6.0 * ash_diffusivity) * (1.0 - 3.0 * np.cbrt(y) ** 2 + 2.0 * y)
    return reaction, film, ash


@dataclass
class ConversionHistory:
    """Result of :func:`march_conversion`.

    Attributes
    ----------
    tau : (S,) ndarray
        Dimensionless times tau = t M_C k_0 C_b^m / rho_C0 of the steps, from 0.
    X_mean : (S,) ndarray
        Volume-mean conversion at each step.
    eta : (S,) ndarray
        Effectiveness factor (particle rate / rate at C_b everywhere) at each step.
    burnout_tau : float
        tau at which the mean conversion reaches ``x_end`` (nan if not reached).
    snapshots : list of (tau, X_domain, X_surface)
        Conversion at the volume and surface nodes: at the start, at about evenly spaced mean
        conversions, and at the end (empty for the shrinking-core laws).
    solver : ParticleSolver
        The solver whose grid the snapshots live on (None for the shrinking-core laws).
    core_radius : (S,) ndarray or None
        Shrinking-core laws: core radius r_c/R at each step.
    particle_radius : (S,) ndarray or None
        Shrinking-core laws: outer radius / R at each step (1 with an ash layer, r_c/R with elutriation).
    """

    tau: np.ndarray
    X_mean: np.ndarray
    eta: np.ndarray
    burnout_tau: float
    snapshots: list = field(default_factory=list)  # (tau, X_domain, X_surface)
    solver: ParticleSolver | None = field(default=None, repr=False)
    core_radius: np.ndarray | None = None
    particle_radius: np.ndarray | None = None

    def local_conversion(self, snapshot: int, r, z):
        """Local conversion X at (r, z) inside the particle for a stored snapshot."""
        _, Xd, _ = self.snapshots[snapshot]
        if self.solver is None:
            raise ValueError("this history carries no ParticleSolver: no grid to interpolate on")
        return self.solver.domain.interpolator(Xd)(np.asarray(r, float), np.asarray(z, float))


def march_conversion(problem: ParticleProblem, law: RandomPoreLaw | AshLayer | Elutriation = RandomPoreLaw(),
                     x_end: float = 0.99, dx_step: float = 0.02, dw_step: float = 0.15, max_steps: int = 400,
                     n_snapshots: int = 6, solver: ParticleSolver | None = None) -> ConversionHistory:
    """Quasi-steady march of X(x, tau) until the mean conversion reaches ``x_end``.

    ``law``: :class:`RandomPoreLaw` (BEM march of the local conversion in the fixed particle) or one
    of the shrinking-core laws :class:`AshLayer`, :class:`Elutriation` (sphere, first order; the
    history at mean-conversion steps ``dx_step``, see :func:`march_shrinking_core`).
    """
    if isinstance(law, (AshLayer, Elutriation)):
        return march_shrinking_core(problem, law, x_end=x_end, dx_step=dx_step)
    S = solver or ParticleSolver(problem, use_domain=True)
    p = problem
    wv = S.domain.volume_weights
    V = wv.sum()
    wb = np.zeros(S.N)
    wd = np.zeros(S.domain.n)

    def solve(wb_, wd_, x0=None):
        sol = S.solve(k_surface=p.k * law.factor_w(wb_), k_domain=p.k * law.factor_w(wd_), x0=x0)
        cmb = (np.maximum(sol.u, 0.0) / p.Cb) ** p.order
        assert sol.u_domain is not None  # a non-uniform k is always solved on the volume grid
        cmd = (np.maximum(sol.u_domain, 0.0) / p.Cb) ** p.order
        return sol, cmb, cmd

    def xmean(wd_):
        return float(wv @ (-np.expm1(-wd_)) / V)

    taus, xs, etas = [0.0], [0.0], []
    snaps = [(0.0, np.zeros(S.domain.n), np.zeros(S.N))]
    targets = list(np.linspace(0.0, x_end, n_snapshots + 1)[1:-1])
    tau = 0.0
    sol, cmb, cmd = solve(wb, wd)
    etas.append(sol.eta)
    for _ in range(max_steps):
        # dX/dtau per node = (1-X) sqrt(1+psi w) c^m ; the mean rate sets the step
        rate = float(wv @ (np.exp(-wd) * np.sqrt(1.0 + law.psi * wd) * cmd) / V)
        # step: mean conversion changes by <= dx_step and no node's w = -ln(1-X) by > dw_step
        dwdt = float(np.max(np.concatenate(
            (cmd * np.sqrt(1.0 + law.psi * wd), cmb * np.sqrt(1.0 + law.psi * wb)))))
        dtau = min(dx_step / max(rate, 1e-12), dw_step / max(dwdt, 1e-12))
        wb_p = law.advance(wb, cmb, dtau)
        wd_p = law.advance(wd, cmd, dtau)
        sol_p, cmb_p, cmd_p = solve(wb_p, wd_p, x0=None)
        wb = law.advance(wb, 0.5 * (cmb + cmb_p), dtau)
        wd = law.advance(wd, 0.5 * (cmd + cmd_p), dtau)
        tau += dtau
        sol, cmb, cmd = solve(wb, wd)
        xm = xmean(wd)
        taus.append(tau)
        xs.append(xm)
        etas.append(sol.eta)
        while targets and xm >= targets[0]:
            targets.pop(0)
            snaps.append((tau, -np.expm1(-wd), -np.expm1(-wb)))
        if xm >= x_end:
            break
    tau_a = np.asarray(taus)
    x_a = np.asarray(xs)
    snaps.append((tau, -np.expm1(-wd), -np.expm1(-wb)))
    if x_a[-1] >= x_end:  # interpolate in ln(1 - X), which is nearly linear in tau
        burn = float(np.interp(-np.log1p(-x_end), -np.log1p(-np.minimum(x_a, 1 - 1e-15)), tau_a))
    else:
        burn = float("nan")
    return ConversionHistory(tau_a, x_a, np.asarray(etas), burn, snaps, S)


def march_shrinking_core(problem: ParticleProblem, law: AshLayer | Elutriation, x_end: float = 0.99,
                         dx_step: float = 0.02) -> ConversionHistory:
    """Conversion history of a first-order sphere under a shrinking-core law (docs/physics.md §11.4).

    Pseudo-steady O2 balance at the core surface, Q = 4 pi r_c^2 (Bi_eff D_e/r_c)(C_b - C_s) =
    eta_c k C_s (4/3) pi r_c^3, gives the carbon burning rate dX/dtau = xi^3 eta_o with
    eta_o = eta_c/(1 + (Phi xi)^2 eta_c/(3 Bi_eff)) (eq. 11.1.12 at the core), and
    tau(X) = int_xi^1 3 s^2 ds / (s^3 eta_o(s)), integrated by adaptive quadrature between the
    output conversions 0, dx_step, ..., x_end (so ``burnout_tau`` is tau(x_end) itself).
    ``history.eta`` is eta_o; Phi is the radius-based Thiele modulus of ``problem``, Bi from
    :func:`film_biot`.
    """
    if problem.body.kind != "sphere":
        raise ValueError("the shrinking-core laws are implemented for a sphere")
    if problem.order != 1.0:
        raise ValueError("the shrinking-core laws are implemented for a first-order reaction")
    if not 0.0 < x_end < 1.0:
        raise ValueError("x_end must lie in (0, 1)")
    phi = problem.thiele("radius")
    bi = film_biot(problem)

    def eta_o(xi):
        eta_c = core_effectiveness(phi * xi, law.core)
        return eta_c / (1.0 + (phi * xi) ** 2 * eta_c * law.inverse_biot(xi, bi) / 3.0)

    def dtau_dxi(s):
        return float(3.0 / (s * eta_o(s)))

    n = max(2, int(np.ceil(x_end / dx_step)) + 1)
    X = np.linspace(0.0, x_end, n)
    xi = np.cbrt(1.0 - X)
    tau = np.zeros(n)
    for i in range(1, n):
        step, _ = quad(dtau_dxi, xi[i], xi[i - 1], epsabs=0.0, epsrel=1e-12, limit=200)
        tau[i] = tau[i - 1] + step
    return ConversionHistory(tau, X, np.asarray(eta_o(xi), float), float(tau[-1]), [], None,
                             core_radius=xi, particle_radius=law.particle_radius(xi))
