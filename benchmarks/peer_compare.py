"""Side-by-side speed of granflow and a peer EDMD code on the same initial configuration.

    python benchmarks/peer_compare.py CONFIG.sph [--peer-cmd "PATH/md CONFIG.sph 5 80"]
        [--warmup 5] [--measure 80] [--pairs 3]

CONFIG.sph is the plain-text format of Smallenburg's EDMD (arXiv 2201.01100): N, then the three
box edges, then one line "a x y z r" per sphere. granflow runs elastic spheres from it (σ = 1,
m = 1, T = 1, neighbour search as "auto" chooses) for a warm-up and a measured stretch; the peer
command, if given, is run after each granflow run and the last "coll_per_s=" figure it prints is
read. The two alternate (granflow, peer, granflow, peer, ...) ``--pairs`` times, so that a drift of
the machine's speed falls on both; the ratio is taken pair by pair and the median is reported.
The defaults time 80 collisions per particle (40 N collisions) after 5 of warm-up: shorter runs
are dominated by the start-up transient of the queue and of the peer's event lists. No peer code
is part of granflow: build the peer yourself (benchmarks/README.md).
"""
import argparse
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
    """Read a CONFIG.sph file: (N, box edges as written, positions / σ (N, 3), box edges / σ).

    σ is the diameter of the first sphere (twice its radius column); all spheres are taken equal.
    """
    with open(path) as f:
        N = int(f.readline())
        L = np.array([float(x) for x in f.readline().split()])
        rows = [line.split() for line in f if line.strip()]
    r = np.array([[float(a) for a in row[1:4]] for row in rows[:N]])
    sigma = 2 * float(rows[0][4])
    return N, L, r / sigma, L / sigma


def run_granflow(path, warmup=5.0, measure=80.0, seed=1):
    """Time granflow on the configuration in ``path``: elastic spheres, Maxwellian velocities (T = 1,
    seed ``seed``), ``warmup`` then ``measure`` collisions per particle; neighbour lists at
    φ ≥ LISTS_PHI_MIN, cell search below. Returns N, φ, collisions/s, bytes/particle, the search.
    """
    N, _, r, L = read_sph(path)
    phi = N * np.pi / 6 / np.prod(L)
    rng = np.random.default_rng(seed)
    skin = DEFAULT_SKIN if phi >= LISTS_PHI_MIN else None
    eng = Engine(new_particles(np.mod(r, L), maxwellian_velocities(N, 1.0, rng),
                               np.zeros((N, 3)), np.ones(N)), make_box(L), _elastic_law(),
                 skin=skin)
    eng.advance(np.inf, max_collisions=int(warmup * N / 2))
    eng.reorder()
    c0 = eng.collisions
    t0 = time.perf_counter()
    eng.advance(np.inf, max_collisions=int(measure * N / 2))
    dt = time.perf_counter() - t0
    return {"N": N, "phi": phi, "collisions_per_second": (eng.collisions - c0) / dt,
            "bytes_per_particle": state_bytes(eng) / N,
            "neighbour_search": "lists" if skin else "cells"}


def run_peer(cmd):
    """Run the peer command in a scratch folder (EDMD writes its ``press.*.sph`` files where it
    runs); its last printed "coll_per_s=" figure, or None.
    """
    import tempfile

    with tempfile.TemporaryDirectory(prefix="peer-") as scratch:
        out = subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=scratch).stdout
    rates = [float(x) for x in re.findall(r"coll_per_s=([0-9.eE+]+)", out)]
    return rates[-1] if rates else None


def main():
    """Command line: time granflow on CONFIG.sph and the peer command, alternating, and print
    each pair and the median ratio.
    """
    ap = argparse.ArgumentParser()
    ap.add_argument("config", help="the starting state, an EDMD .sph file")
    ap.add_argument("--peer-cmd", default=None,
                    help="the peer's command line, run in a scratch folder: give absolute paths")
    ap.add_argument("--warmup", type=float, default=5.0, help="collisions per particle")
    ap.add_argument("--measure", type=float, default=80.0, help="collisions per particle")
    ap.add_argument("--pairs", type=int, default=3, help="interleaved granflow/peer pairs")
    a = ap.parse_args()
    compile_kernels()
    ratios = []
    for k in range(a.pairs):
        ours = run_granflow(a.config, a.warmup, a.measure, seed=1 + k)
        print(f"granflow  N={ours['N']} phi={ours['phi']:.3f} {ours['neighbour_search']}: "
              f"{ours['collisions_per_second'] / 1e3:.1f} k coll/s, "
              f"{ours['bytes_per_particle']:.0f} B/particle", flush=True)
        if not a.peer_cmd:
            continue
        rate = run_peer(a.peer_cmd)
        if rate is None:
            print("peer: no coll_per_s= in its output")
            return
        ratios.append(ours["collisions_per_second"] / rate)
        print(f"peer     {rate / 1e3:.1f} k coll/s; granflow / peer = {ratios[-1]:.2f}", flush=True)
    if ratios:
        print(f"median granflow / peer over {len(ratios)} pairs = {statistics.median(ratios):.2f} "
              f"(each: {', '.join(f'{r:.2f}' for r in ratios)})")


if __name__ == "__main__":
    main()
