"""Initial states of a case: positions, velocities, angular velocities.

* ``random``: random sequential insertion where it is quick (φ ≤ 0.25), above that an fcc
  lattice melted by an elastic event-driven run (φ ≤ 0.45; the fluid is stable there).
* ``fcc``: a face-centred cubic lattice with ≥ N sites fitted to the box, surplus sites removed
  at random.
* ``packing``: Lubachevsky–Stillinger compression up to φ = 0.63 (:mod:`.packing`).
* ``file``: positions (and optionally velocities) from an ``.npz`` or ``.h5`` file, checked for
  overlaps.

Velocities are Maxwellian at the given granular temperature T (per unit mass, T = ⟨C²⟩/3),
shifted to zero total momentum and scaled to exactly T; under Lees–Edwards the shear profile
γ(z - H/2) is added to v_x. Angular velocities follow equipartition, ⟨ω²⟩ = 3T/(K σ²/4), for
rough particles (μ > 0), and are zero for smooth ones. Everything is drawn from one seeded
``numpy.random.Generator``, so a seed fixes the state.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .._core.insertion import insert_candidates
from ..errors import ConfigError, OverlapError

#: random insertion is used up to this solid fraction, a melted lattice above
INSERTION_PHI_MAX = 0.25


def random_positions(N: int, L, sigma: float, rng: np.random.Generator,
                     max_candidates_per_particle: int = 2000) -> np.ndarray:
    """N non-overlapping centres uniformly at random in the periodic box L (random insertion)."""
    L = np.asarray(L, dtype=np.float64)
    ncell = np.maximum(1, np.floor(L / sigma)).astype(np.int64)
    head = np.full(int(np.prod(ncell)), -1, np.int64)
    nxt = np.full(N, -1, np.int64)
    pos = np.empty((N, 3))
    have = 0
    drawn = 0
    batch = max(1024, N)
    while have < N:
        if drawn > max_candidates_per_particle * N:
            raise ConfigError(f"random insertion placed only {have} of {N} spheres after "
                              f"{drawn} candidates; the solid fraction is too high for insertion")
        cand = rng.random((batch, 3)) * L
        drawn += batch
        have = insert_candidates(cand, L, sigma, N, pos, have, head, nxt, ncell)
    return pos


def fcc_positions(N: int, L, sigma: float, rng: np.random.Generator | None = None) -> np.ndarray:
    """Sites of an fcc lattice fitted to the box (n_x × n_y × n_z unit cells, 4 sites each).

    The cell counts are chosen so that 4 n_x n_y n_z ≥ N with the cells as close to cubic as
    possible; surplus sites are removed at random (``rng``) or from the end. Raises
    :class:`ConfigError` if the nearest-neighbour distance would be below σ.
    """
    L = np.asarray(L, dtype=np.float64)
    a0 = (4 * np.prod(L) / N) ** (1 / 3)
    n = np.maximum(1, np.round(L / a0)).astype(int)
    while 4 * np.prod(n) < N:
        # grow the axis with the widest cells
        n[np.argmax(L / n)] += 1
    a = L / n
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    nn = min(math.hypot(a[0], a[1]), math.hypot(a[0], a[2]), math.hypot(a[1], a[2])) / 2
    nn = min(nn, a.min())
    if nn < sigma * (1 + 1e-9):
        raise ConfigError(f"an fcc lattice of {N} sites in box {L.tolist()} has neighbour distance "
                          f"{nn:.4g} < diameter {sigma:.4g}: too dense")
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), -1).reshape(-1, 3)
    sites = ((grid[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * a
    if len(sites) > N:
        keep = (rng.choice(len(sites), N, replace=False) if rng is not None else np.arange(N))
        sites = sites[np.sort(keep)]
    return np.ascontiguousarray(sites)


def maxwellian_velocities(N: int, T: float, rng: np.random.Generator) -> np.ndarray:
    """Velocities with zero total momentum and exactly ⟨v²⟩/3 = T (equal masses)."""
    v = rng.normal(0.0, math.sqrt(T), (N, 3))
    v -= v.mean(axis=0)
    v *= math.sqrt(3 * T / np.mean(np.sum(v ** 2, axis=1)))
    return v


def _shear_profile(v, r, case):
    if case.lees_edwards:
        H = case.L[2]
        v[:, 0] += case.shear_rate * (r[:, 2] - H / 2)
    return v


def _angular(N, T, case, rng):
    if case["collision"]["mu"] == 0.0:
        return np.zeros((N, 3))
    K = case["collision"]["K"]
    # equipartition: (1/2) I ⟨ω_a²⟩ = (1/2) m T per axis, I = K m σ²/4
    return rng.normal(0.0, math.sqrt(4 * T / (K * case.sigma ** 2)), (N, 3))


def _melt(r, case, rng):
    """Melt a lattice by an elastic smooth run of a few collisions per particle."""
    from ..box import make_box
    from ..engine import Engine
    from ..state import Law, new_particles

    N = len(r)
    per_particle = case["initial"]["melt_collisions_per_particle"]
    if per_particle <= 0:
        return r
    v = maxwellian_velocities(N, 1.0, rng)
    p = new_particles(r, v, np.zeros((N, 3)), np.ones(N))
    law = Law(sigma=case.sigma, K=0.4, restitution=0, e0=1.0, V0=1.0, alpha=1.0, mu=0.0,
              beta0=-1.0, tc=0.0, overlap_tol=1e-9, collapse_time=0.0)
    eng = Engine(p, make_box(case.L), law, buffer_capacity=1 << 14)
    eng.advance(np.inf, max_collisions=int(per_particle * N / 2))
    return eng.positions()


def _from_file(path: Path, case, wrap_z: bool = True):
    if not path.exists():
        raise ConfigError(f"[initial] file = {str(path)!r}: no such file")
    if path.suffix == ".npz":
        data = np.load(path)
        r = data["position"]
        v = data["velocity"] if "velocity" in data else None
    elif path.suffix in (".h5", ".hdf5"):
        import h5py

        with h5py.File(path, "r") as f:
            g = f["particles/all"]
            r = g["position/value"][-1]
            v = g["velocity/value"][-1] if "velocity" in g else None
    else:
        raise ConfigError(f"[initial] file = {str(path)!r}: expected an .npz or .h5 file")
    if r.shape != (case.N, 3):
        raise ConfigError(f"[initial] file = {str(path)!r}: position has shape {r.shape}, the case "
                          f"needs ({case.N}, 3)")
    r = np.asarray(r, dtype=np.float64)
    if wrap_z:
        return np.mod(r, case.L), v
    r[:, :2] = np.mod(r[:, :2], case.L[:2])
    return r, v


def build_initial(case, rng: np.random.Generator | None = None):
    """Positions, velocities and angular velocities, (N, 3) each, for a validated case."""
    from ..engine import check_no_overlap

    ini = case["initial"]
    rng = rng if rng is not None else np.random.default_rng(ini["seed"])
    N, L, sigma, phi = case.N, case.L, case.sigma, case["particles"]["phi"]
    T = ini["temperature"]
    v = None
    if ini["kind"] == "packing":
        from .packing import packing

        r = packing(N, L, sigma, rng)
    elif ini["kind"] == "random":
        if phi <= INSERTION_PHI_MAX:
            r = random_positions(N, L, sigma, rng)
        else:
            r = _melt(fcc_positions(N, L, sigma, rng), case, rng)
    elif ini["kind"] == "fcc":
        r = fcc_positions(N, L, sigma, rng)
    else:
        r, v = _from_file(Path(ini["file"]), case)
    try:
        check_no_overlap(r, L, sigma)
    except OverlapError as exc:
        raise OverlapError(f"initial state of case {case.name!r}: {exc}") from None
    if v is None:
        v = _shear_profile(maxwellian_velocities(N, T, rng), r, case)
    omega = _angular(N, T, case, rng)
    return r, v, omega
