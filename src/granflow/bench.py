"""Speed benchmarks: collisions per second, memory per particle, scaling with N.

Elastic smooth spheres start from an fcc lattice with Maxwellian velocities (T = 1, σ = 1, m = 1),
run ``warmup`` collisions per particle, then are timed over ``measure`` collisions per particle
inside the kernel (no sampling, no output). The mixture entry is a 50:50 binary mixture of
diameter ratio 0.8 (the mixture kernels) against one-diameter spheres at the same N and φ. The
Lees–Edwards entry is the thesis case U1 (``le-demo``) against elastic spheres at the same N
and φ; the walled entries are the built-in
cases DB7 (dense, walls of hemispheres) and DG1 (walls and gravity) from their own starts, with
their share of wall events and their time per event relative to the Lees–Edwards case. Memory is
the exact size of the engine's per-particle arrays (state, calendar, cell links) divided by N, and
the process's peak RSS. Single-threaded by construction (the event loop is sequential).
"""
from __future__ import annotations

import json
import math
import platform
import resource
import time
from pathlib import Path

import numpy as np

from .assembly import collision_law, initial_state, simulation_box
from .box import make_box
from .builders.initial import fcc_positions
from .builders.velocities import maxwellian_velocities
from .config import LISTS_PHI_MIN, SCHEMA
from .engine import Engine
from .simulation import compile_kernels
from .state import Law, elastic_law, new_particles

DEFAULT_SKIN = SCHEMA["engine"]["skin"].default
FULL = [(10976, 0.20), (10976, 0.35), (10976, 0.50), (32000, 0.45), (97556, 0.20),
        (97556, 0.35), (97556, 0.50), (1000188, 0.45)]
QUICK = [(4000, 0.20), (4000, 0.45), (32000, 0.45)]


def _elastic_law() -> Law:
    return elastic_law(1.0)


def state_bytes(engine: Engine) -> int:
    """Bytes held in the engine's per-particle and per-cell arrays and neighbour lists (the
    fixed-size event buffer excluded).
    """
    buffers = {}
    for tup in (engine.p, engine.cal, engine.cells, engine.nb):
        for val in tup:
            if isinstance(val, np.ndarray):
                while val.base is not None:  # views of `hot` (and hot of its buffer) count once
                    val = val.base
                buffers[id(val)] = val.nbytes
    return sum(buffers.values())


def _time_engine(eng: Engine, warmup: float, measure: float) -> dict:
    N = eng.N
    eng.advance(np.inf, max_collisions=int(warmup * N / 2))
    eng.reorder()  # as the engine does every `reorder_every` collisions per particle
    c0 = eng.counters()
    t0 = time.perf_counter()
    eng.advance(np.inf, max_collisions=int(measure * N / 2))
    dt = time.perf_counter() - t0
    c1 = eng.counters()
    d = {k: c1[k] - c0[k] for k in c1}
    return {"collisions_per_second": d["collisions"] / dt, "events_per_second": d["events"] / dt,
            "seconds": dt, "collisions": d["collisions"],
            "wall_event_share": d["wall_collisions"] / d["events"],
            "cell_crossings_per_collision": d["cell_crossings"] / d["collisions"],
            "stale_per_collision": d["stale"] / d["collisions"],
            "bytes_per_particle": state_bytes(eng) / N,
            "list_capacity": int(eng.nb.list.shape[1]) if eng.nb.enabled else 0}


def elastic(N: int, phi: float, warmup: float = 5.0, measure: float = 20.0, seed: int = 1,
            shuffle: bool = False) -> dict:
    """Elastic spheres from an fcc lattice; neighbour search as a case's "auto" would choose.

    ``shuffle`` numbers the particles at random, as a long run would leave them without the
    engine's renumbering in cell order (which then restores locality after ``reorder_every``).
    """
    side = (N * math.pi / (6 * phi)) ** (1 / 3)
    L = np.array([side] * 3)
    rng = np.random.default_rng(seed)
    r = fcc_positions(N, L, 1.0, rng)
    if shuffle:
        r = r[rng.permutation(N)]
    p = new_particles(r, maxwellian_velocities(N, 1.0, rng), np.zeros((N, 3)), np.ones(N))
    skin = DEFAULT_SKIN if phi >= LISTS_PHI_MIN else None
    eng = Engine(p, make_box(L), _elastic_law(), skin=skin)
    out = _time_engine(eng, warmup, measure)
    out.update({"name": f"elastic N={N} phi={phi}" + (" shuffled" if shuffle else ""), "N": N,
                "phi": phi, "neighbour_search": "lists" if skin else "cells"})
    return out


def binary_mixture(N: int, phi: float, ratio: float = 0.8, warmup: float = 5.0,
                   measure: float = 20.0, seed: int = 1) -> list[dict]:
    """A 50:50 binary mixture of elastic spheres (diameters 1 and ``ratio``, m = 1 for both, as
    Smallenburg's EDMD ``Multi`` has them) at packing fraction ``phi`` = Σ π σ_i³ / (6 V), and
    one-diameter elastic spheres at the same N and φ timed right after it.

    The mixture starts on the fcc lattice of the one-diameter benchmark in the box of the
    mixture's volume, V = N π (1 + ratio³) / (12 φ): its neighbour distance is above 1 whenever
    φ (2 / (1 + ratio³)) < 0.74, so no pair overlaps; diameters are dealt at random (``seed``).
    It runs the mixture kernels (:class:`granflow.state.MixedParticles`, per-pair contact
    distances); the row's ``ratio_to_elastic`` is its rate over the one-diameter row's.
    """
    mean_volume = math.pi / 12 * (1.0 + ratio ** 3)
    side = (N * mean_volume / phi) ** (1 / 3)
    L = np.array([side] * 3)
    rng = np.random.default_rng(seed)
    r = fcc_positions(N, L, 1.0, rng)
    diam = np.where(rng.permutation(N) < N // 2, 1.0, ratio)
    p = new_particles(r, maxwellian_velocities(N, 1.0, rng), np.zeros((N, 3)), np.ones(N),
                      radius=diam / 2)
    skin = DEFAULT_SKIN if phi >= LISTS_PHI_MIN else None
    eng = Engine(p, make_box(L), _elastic_law(), skin=skin)
    mix = _time_engine(eng, warmup, measure)
    mix.update({"name": f"mixture 50:50 ratio {ratio} N={N} phi={phi}", "N": N, "phi": phi,
                "size_ratio": ratio, "neighbour_search": "lists" if skin else "cells"})
    el = elastic(N, phi, warmup=warmup, measure=measure, seed=seed)
    el["name"] = f"elastic N={N} phi={phi} (same as mixture)"
    mix["ratio_to_elastic"] = mix["collisions_per_second"] / el["collisions_per_second"]
    return [mix, el]


def lees_edwards_u1(warmup: float = 10.0, measure: float = 20.0) -> list[dict]:
    """The thesis case U1 (le-demo) and elastic spheres at the same N and φ."""
    from .config import load_case

    case = load_case("le-demo")
    start = initial_state(case)
    p = new_particles(start.r, start.v, start.omega, start.inv_mass)
    eng = Engine(p, start.box, collision_law(case))
    le = _time_engine(eng, warmup, measure)
    phi = case.particles.phi
    le.update({"name": "lees-edwards le-demo (U1)", "N": case.N, "phi": phi,
               "cell_slabs": int(eng.cells.slabs)})
    el = elastic(case.N, phi, warmup=warmup, measure=measure)
    el["name"] = f"elastic N={case.N} phi={phi} (same as U1)"
    le["ratio_to_elastic"] = le["collisions_per_second"] / el["collisions_per_second"]
    return [le, el]


#: the periodic box timed beside a walled case: the fcc lattice nearest DB7's N (4 · 14³)
PERIODIC_N_BESIDE_WALLS = 10976


def walled(name: str, warmup_time: float = 0.5, measure: float = 200.0) -> list[dict]:
    """A built-in walled case (DB7: dense, walls; DG1: walls and gravity) from its own start,
    after ``warmup_time`` simulated seconds, timed over ``measure`` collisions per particle, with
    the neighbour search the case chooses; then elastic spheres in a periodic box at the same φ
    (N = :data:`PERIODIC_N_BESIDE_WALLS`, fcc start) timed right after it. The walled row's
    ``ratio_to_periodic`` is its collision rate over the box's.
    """
    from .config import load_case

    case = load_case(name)
    start = initial_state(case)
    eng = Engine(new_particles(start.r, start.v, start.omega, start.inv_mass), start.box,
                 collision_law(case), skin=case.skin)
    eng.advance(warmup_time)
    out = _time_engine(eng, 0.0, measure)
    out.update({"name": f"walls {name}" + (" (gravity)" if case.gravity_z else ""), "N": case.N,
                "phi": case.particles.phi, "neighbour_search": case.neighbour_search})
    box = elastic(PERIODIC_N_BESIDE_WALLS, case.particles.phi)
    box["name"] = f"elastic N={PERIODIC_N_BESIDE_WALLS} phi={case.particles.phi} (same as {name})"
    out["ratio_to_periodic"] = out["collisions_per_second"] / box["collisions_per_second"]
    return [out, box]


def lees_edwards_like(name: str, warmup_time: float = 0.5, measure: float = 200.0) -> dict:
    """Lees–Edwards shear of the same particles as walled case ``name`` (N, φ, σ, collision
    law, γ) without walls or gravity, from a random packing: the reference for the walls'
    per-event cost at equal density.
    """
    from .config import load_case

    ref = load_case(name)
    c = ref.collision
    case = load_case("le-demo").with_overrides([
        f"particles.N={ref.N}", f"particles.phi={ref.particles.phi}",
        f"box.H={ref.L[2]}", f"boundary.shear_rate={ref.apparent_shear_rate}",
        f"collision.e0={c.e0}", f"collision.mu={c.mu}", f"collision.beta0={c.beta0}",
        "initial.kind='packing'"])
    start = initial_state(case, np.random.default_rng(1))
    eng = Engine(new_particles(start.r, start.v, start.omega, start.inv_mass),
                 simulation_box(case), collision_law(case))
    eng.advance(warmup_time)
    out = _time_engine(eng, 0.0, measure)
    out.update({"name": f"lees-edwards like {name}", "N": case.N, "phi": case.particles.phi})
    return out


def run(quick: bool = False, include_large: bool = True, progress: bool = False,
        echo: bool = True) -> dict:
    """Run the benchmark set and return the results as a JSON-ready dict.

    ``quick`` runs only the small elastic systems; otherwise the elastic N-scaling series (without
    N ≥ 500 000 unless ``include_large``), a 50:50 binary mixture (diameter ratio 0.8,
    N = 32 000, φ = 0.45) against one-diameter spheres, U1 against elastic spheres, a
    Lees–Edwards run at DB7's density and the walled cases DB7 and DG1. The dict holds
    ``results`` (one row per system: collisions/s, events/s, bytes per particle, ...),
    ``scaling`` (rate ratio largest/smallest N at each φ), ``compile_seconds``,
    ``peak_rss_bytes`` and the machine description.
    ``progress``: report the systems done (:class:`granflow.progress.Progress`); ``echo``:
    print each row as it is measured.
    """
    from .progress import Progress

    t_compile = compile_kernels()
    systems = QUICK if quick else [s for s in FULL if include_large or s[0] < 500_000]
    n_total = len(systems) + (0 if quick else 8)
    bar = Progress("bench", enabled=progress)
    results = []

    def done(row: dict) -> None:
        results.append(row)
        if echo:
            _print_row(row)
        bar.update(len(results) / n_total, f"{len(results)}/{n_total} systems, last {row['name']}")

    for N, phi in systems:
        done(elastic(N, phi, measure=10.0 if N > 500_000 else 20.0))
    if not quick:
        for row in binary_mixture(32000, 0.45):
            done(row)
        le_rows = lees_edwards_u1()
        for row in le_rows:
            done(row)
        dense_le = lees_edwards_like("DB7")
        done(dense_le)
        for name in ("DB7", "DG1"):
            row, box = walled(name)
            # per-event cost relative to the Lees–Edwards cases (the target: at most 1.5): U1 is
            # dilute (most events cheap cell crossings), the second has DB7's density
            row["event_time_ratio_to_lees_edwards"] = (le_rows[0]["events_per_second"]
                                                       / row["events_per_second"])
            row["event_time_ratio_to_dense_lees_edwards"] = (dense_le["events_per_second"]
                                                             / row["events_per_second"])
            done(row)
            done(box)
    bar.close()
    scaling = {}
    by_phi: dict[float, list] = {}
    for row in results:
        # the one-diameter references timed beside U1 and the mixture are not part of the series
        if row["name"].startswith("elastic N=") and "(same as" not in row["name"]:
            by_phi.setdefault(row["phi"], []).append(row)
    for phi, rows in by_phi.items():
        rows = sorted(rows, key=lambda r: r["N"])
        if len(rows) > 1:
            scaling[str(phi)] = {f"{rows[-1]['N']}/{rows[0]['N']}":
                                 rows[-1]["collisions_per_second"] / rows[0]["collisions_per_second"]}
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"results": results, "scaling": scaling, "compile_seconds": t_compile,
            "peak_rss_bytes": peak_rss, "machine": platform.platform(),
            "processor": platform.processor(), "python": platform.python_version()}


def _print_row(row):
    extra = f"  ×{row['ratio_to_elastic']:.2f} of elastic" if "ratio_to_elastic" in row else ""
    if "event_time_ratio_to_lees_edwards" in row:
        extra = (f"  wall events {100 * row['wall_event_share']:.1f} %, time per event "
                 f"×{row['event_time_ratio_to_lees_edwards']:.2f} of U1, "
                 f"×{row['event_time_ratio_to_dense_lees_edwards']:.2f} of dense Lees–Edwards, "
                 f"×{row['ratio_to_periodic']:.2f} of a periodic box ({row['neighbour_search']})")
    print(f"{row['name']:46s} {row['collisions_per_second'] / 1e3:8.1f} k coll/s "
          f"{row['events_per_second'] / 1e3:8.1f} k events/s {row['bytes_per_particle']:6.0f} B/particle"
          f"{extra}", flush=True)


def main(quick: bool = False, out=None, include_large: bool = True, progress: bool = False,
         as_json: bool = False) -> int:
    """Print the benchmark table (and write it as JSON to ``out`` if given); returns the exit status 0.

    ``progress``: report the systems done on stderr; ``as_json``: print the results as one JSON
    document instead of the table.
    """
    if not as_json:
        print(f"{'system':46s} {'collisions':>15s} {'events':>17s} {'memory':>12s}")
    res = run(quick=quick, include_large=include_large, progress=progress, echo=not as_json)
    if out:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(json.dumps(res, indent=2) + "\n")
    if as_json:
        print(json.dumps(res, indent=2))
        return 0
    for phi, s in res["scaling"].items():
        for k, val in s.items():
            big, small = k.split("/")
            print(f"N-scaling at phi={phi}: rate(N={big}) / rate(N={small}) = {val:.2f}")
    print(f"peak RSS {res['peak_rss_bytes'] / 2**20:.0f} MiB; compile/cache {res['compile_seconds']:.1f} s")
    if out:
        print(f"wrote {out}")
    return 0
