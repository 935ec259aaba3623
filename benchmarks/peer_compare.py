"""Side-by-side speed of granflow and a peer EDMD code on the same initial configuration.

    python benchmarks/peer_compare.py CONFIG.sph [MORE.sph ...] [--peer-cmd "PATH/md CONFIG.sph 5 80"
        ...] [--warmup 5] [--measure 80] [--pairs 3]

CONFIG.sph is the plain-text format of Smallenburg's EDMD (arXiv 2201.01100): N, then the three
box edges, then one line "a x y z r" per sphere. Lengths are taken in units of the largest
diameter σ. If every radius is the same, granflow runs one-diameter spheres (σ = 1, its
monodisperse kernels); otherwise a mixture with each sphere's own diameter (σ_i / σ ≤ 1, its
mixture kernels, :class:`granflow.state.MixedParticles`). Either way the spheres are elastic,
m = 1 for all (as EDMD's ``Multi`` sets it), T = 1, neighbour search as "auto" chooses, for a
warm-up and a measured stretch; the peer command, if given, is run after each granflow run and
the last "coll_per_s=" figure it prints is read. The two alternate (granflow, peer, granflow,
peer, ...) ``--pairs`` times, so that a drift of the machine's speed falls on both; the ratio is
taken pair by pair and the median is reported.

Several configurations (one ``--peer-cmd`` for each, in the same order, or none) are run in turn
within each round: granflow on the first, its peer, granflow on the second, its peer, ...; the
granflow rate on each later configuration is also given relative to the first, round by round
(a mixture against one-diameter spheres at the same N and φ, timed interleaved).

The defaults time 80 collisions per particle (40 N collisions) after 5 of warm-up: shorter runs
are dominated by the start-up transient of the queue and of the peer's event lists. No peer code
is part of granflow: build the peer yourself (benchmarks/README.md, benchmarks/edmd_patch.sh).
The load average of the machine is printed with every measurement (``os.getloadavg``), and each
rate is given per second of wall clock and per second of the process's own CPU time (the peer's
``cpu_coll_per_s=``): on a machine shared with other work the CPU-time ratio is the steadier one.
"""
import argparse
import os
import re
import statistics
import subprocess
import time

import numpy as np

from granflow.bench import DEFAULT_SKIN, _elastic_law, state_bytes
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities
from granflow.config import LISTS_PHI_MIN
from granflow.engine import Engine
from granflow.simulation import compile_kernels
from granflow.state import new_particles


def read_sph(path):
    """Read a CONFIG.sph file: (N, box edges as written, positions / σ (N, 3), box edges / σ,
    diameters / σ (N,)).

    σ is the largest diameter (twice the largest radius column), so every diameter / σ is ≤ 1,
    as EDMD's ``Multi`` cell grid (cells 1.5 wide, shell 1.5 × the pair's contact distance)
    assumes. With all radii equal σ is the diameter of every sphere and the diameters are ones.
    """
    with open(path) as f:
        N = int(f.readline())
        L = np.array([float(x) for x in f.readline().split()])
        rows = [line.split() for line in f if line.strip()]
    if len(rows) < N:
        raise ValueError(f"{path}: {len(rows)} sphere lines for N = {N}")
    r = np.array([[float(a) for a in row[1:4]] for row in rows[:N]])
    diam = 2 * np.array([float(row[4]) for row in rows[:N]])
    if not np.all(diam > 0):
        raise ValueError(f"{path}: radius column must be > 0, got min {diam.min() / 2}")
    sigma = float(diam.max())
    return N, L, r / sigma, L / sigma, diam / sigma


def make_engine(path, seed=1):
    """A granflow engine on the configuration in ``path`` (:func:`read_sph`): elastic spheres,
    m = 1, Maxwellian velocities (T = 1, seed ``seed``); one-diameter spheres if all radii are
    equal, else a mixture (``radius`` given to :func:`granflow.state.new_particles`). Neighbour
    lists (skin 0.4 σ of the largest diameter) at φ ≥ LISTS_PHI_MIN, cell search below.
    Returns the engine and φ.
    """
    N, _, r, L, diam = read_sph(path)
    phi = float(np.sum(np.pi / 6 * diam ** 3) / np.prod(L))
    rng = np.random.default_rng(seed)
    skin = DEFAULT_SKIN if phi >= LISTS_PHI_MIN else None
    mixed = bool(np.any(diam != diam[0]))
    p = new_particles(np.mod(r, L), maxwellian_velocities(N, 1.0, rng), np.zeros((N, 3)),
                      np.ones(N), radius=diam / 2 if mixed else None)
    return Engine(p, make_box(L), _elastic_law(), skin=skin), phi


def run_granflow(path, warmup=5.0, measure=80.0, seed=1):
    """Time granflow on the configuration in ``path`` (:func:`make_engine`): ``warmup`` then
    ``measure`` collisions per particle. Returns N, φ, collisions per second of wall clock and
    of the process's CPU time, bytes/particle, the search, whether it ran the mixture kernels.
    """
    eng, phi = make_engine(path, seed)
    N = eng.N
    eng.advance(np.inf, max_collisions=int(warmup * N / 2))
    eng.reorder()
    c0 = eng.collisions
    u0 = time.process_time()
    t0 = time.perf_counter()
    eng.advance(np.inf, max_collisions=int(measure * N / 2))
    dt = time.perf_counter() - t0
    du = time.process_time() - u0
    return {"N": N, "phi": phi, "collisions_per_second": (eng.collisions - c0) / dt,
            "collisions_per_cpu_second": (eng.collisions - c0) / du,
            "bytes_per_particle": state_bytes(eng) / N,
            "neighbour_search": "lists" if eng.nb.enabled else "cells", "mixture": eng.mixed}


def run_peer(cmd):
    """Run the peer command in a scratch folder (EDMD writes its ``press.*.sph`` files where it
    runs); its last printed "coll_per_s=" figure (wall clock) or None, and its last
    "cpu_coll_per_s=" figure (CPU time, benchmarks/edmd_patch.sh prints it) or None.
    """
    import tempfile

    with tempfile.TemporaryDirectory(prefix="peer-") as scratch:
        out = subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=scratch).stdout
    wall = [float(x) for x in re.findall(r"(?<![a-z_])coll_per_s=([0-9.eE+]+)", out)]
    cpu = [float(x) for x in re.findall(r"cpu_coll_per_s=([0-9.eE+]+)", out)]
    return (wall[-1] if wall else None), (cpu[-1] if cpu else None)


def _load():
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def _summary(label, values):
    each = ", ".join(f"{v:.2f}" for v in values)
    return f"{label}: median {statistics.median(values):.2f} over {len(values)} (each: {each})"


def main():
    """Command line: time granflow on each CONFIG.sph and its peer command, alternating, and
    print each pair, the median ratios (wall clock and CPU time) and, with several
    configurations, granflow's rate on each against the first.
    """
    ap = argparse.ArgumentParser()
    ap.add_argument("config", nargs="+", help="the starting states, EDMD .sph files")
    ap.add_argument("--peer-cmd", action="append", default=[],
                    help="the peer's command line, run in a scratch folder: give absolute paths; "
                         "once per config, in the same order (or not at all)")
    ap.add_argument("--warmup", type=float, default=5.0, help="collisions per particle")
    ap.add_argument("--measure", type=float, default=80.0, help="collisions per particle")
    ap.add_argument("--pairs", type=int, default=3, help="interleaved granflow/peer pairs")
    a = ap.parse_args()
    if a.peer_cmd and len(a.peer_cmd) != len(a.config):
        ap.error(f"--peer-cmd given {len(a.peer_cmd)} times for {len(a.config)} configs: "
                 "give one per config or none")
    compile_kernels()
    names = [os.path.basename(c) for c in a.config]
    # (wall, cpu) ratio lists: granflow / peer per config, granflow on config n / on config 0
    to_peer = {n: ([], []) for n in range(len(a.config))}
    to_first = {n: ([], []) for n in range(1, len(a.config))}
    for k in range(a.pairs):
        first = None
        for n, config in enumerate(a.config):
            load = _load()
            ours = run_granflow(config, a.warmup, a.measure, seed=1 + k)
            rate, cpu = ours["collisions_per_second"], ours["collisions_per_cpu_second"]
            kind = "mixture" if ours["mixture"] else "one diameter"
            print(f"granflow  {names[n]} N={ours['N']} phi={ours['phi']:.3f} {kind}, "
                  f"{ours['neighbour_search']}: {rate / 1e3:.1f} k coll/s ({cpu / 1e3:.1f} k per "
                  f"CPU s), {ours['bytes_per_particle']:.0f} B/particle ({load})", flush=True)
            if n == 0:
                first = (rate, cpu)
            else:
                to_first[n][0].append(rate / first[0])
                to_first[n][1].append(cpu / first[1])
            if not a.peer_cmd:
                continue
            load = _load()
            peer, peer_cpu = run_peer(a.peer_cmd[n])
            if peer is None:
                print("peer: no coll_per_s= in its output")
                return
            to_peer[n][0].append(rate / peer)
            line = f"peer      {peer / 1e3:.1f} k coll/s"
            if peer_cpu:
                to_peer[n][1].append(cpu / peer_cpu)
                line += f" ({peer_cpu / 1e3:.1f} k per CPU s)"
            line += f"; granflow / peer = {to_peer[n][0][-1]:.2f}"
            if peer_cpu:
                line += f" (CPU time: {to_peer[n][1][-1]:.2f})"
            print(f"{line} ({load})", flush=True)
    for n, (wall, cpu) in to_peer.items():
        if wall:
            print(_summary(f"{names[n]} granflow / peer, wall clock", wall))
        if cpu:
            print(_summary(f"{names[n]} granflow / peer, CPU time", cpu))
    for n, (wall, cpu) in to_first.items():
        print(_summary(f"granflow {names[n]} / {names[0]}, wall clock", wall))
        print(_summary(f"granflow {names[n]} / {names[0]}, CPU time", cpu))
    print(f"end: {_load()}")


if __name__ == "__main__":
    main()
