"""Helpers shared by several test modules: a small case that starts from a saved state, and the
exact comparison of two runs' checkpoints."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from granflow.io import checkpoint as ckpt

#: the per-particle arrays two bit-identical runs must share
PARTICLE_FIELDS = ("r", "v", "omega", "t_last", "counter", "t_coll", "cell")


def write_file_case(folder: Path, state_name: str, extra: str = "") -> Path:
    """A 200-particle Lees–Edwards case (e = 0.9) starting from ``state_name`` (relative to the
    case file's folder), 0.5 s long, written to ``folder/from-file.toml``; ``extra`` is appended."""
    case = folder / "from-file.toml"
    case.write_text(f"""name = "from-file"
[particles]
N = 200
phi = 0.185
[box]
Lx = 1.0
Ly = 1.0
H = 1.0
[boundary]
kind = "lees-edwards"
shear_rate = 2.0
[collision]
restitution = "constant"
e0 = 0.9
[initial]
kind = "file"
file = "{state_name}"
temperature = 0.01
[run]
equilibrate_time = 0.0
time = 0.5
{extra}""")
    return case


def assert_same_state(dir_a: Path, dir_b: Path) -> None:
    """The checkpoints of two run folders hold the same particles, calendar times, counters and
    observable series, bit for bit."""
    (ta, ma), (tb, mb) = ckpt.load(dir_a / "checkpoint.h5"), ckpt.load(dir_b / "checkpoint.h5")
    for name in PARTICLE_FIELDS:
        a, b = getattr(ta["particles"], name), getattr(tb["particles"], name)
        assert np.array_equal(a, b), f"particles.{name} differs"
    assert np.array_equal(ta["calendar"].time, tb["calendar"].time)
    assert np.array_equal(ta["control"].ints, tb["control"].ints)
    assert ma["series"] == mb["series"]


def small_unbounded_case(name: str, N: int, equilibrate: float, production: float,
                         slab_cells: int = 0, extra: tuple[str, ...] = ()):
    """Thesis case ``name`` (U1–U10) with ``N`` particles of the same diameter, density, law and
    shear rate in a cube shrunk to keep φ, run ``equilibrate`` + ``production`` s with MSD and
    Green–Kubo on the fly sampled at t_col/5 (as the unbounded study does) and, if
    ``slab_cells`` > 0, a labelling slab of that many whole cells in the middle of the box."""
    import math

    from granflow.box import CELL_MARGIN
    from granflow.config import load_case
    from granflow.theory import T_star, collision_frequency

    base = load_case(name)
    L = (N / base.N) ** (1 / 3) * base.L[0]
    phi, sigma, gamma = base.particles.phi, base.sigma, base.shear_rate
    T = float(T_star(phi, base.collision.e0, g0="goldshtein")) * (sigma * gamma) ** 2
    dt = 1.0 / float(collision_frequency(phi, sigma, T, g0="cs")) / 5
    over = [f"particles.N={N}", f"box.Lx={L}", f"box.Ly={L}", f"box.H={L}",
            f"run.equilibrate_time={equilibrate}", f"run.time={production}",
            f"run.sample_interval={dt}", "run.frame_interval=1e9", "diffusion.enabled=true",
            f"diffusion.msd_every={max(1, round(0.1 / dt))}", "diffusion.vacf_particles=1000",
            "diffusion.vacf_samples=3000"]
    if slab_cells:
        nz = int(math.floor(L / (sigma * CELL_MARGIN)))
        width = L / nz
        over += [f"labelling.z0={((nz - slab_cells) // 2) * width}",
                 f"labelling.thickness={slab_cells * width}", "labelling.p=[1.0, 0.5]"]
    return base.with_overrides(over + list(extra))


#: a 50:50 binary mixture of diameter ratio 1.4 and equal masses (density of the large 1/1.4³)
BINARY_SPECIES = ('species = [{name = "large", diameter = 1.4, density = 0.7289, fraction = 0.5},\n'
                  '           {name = "small", diameter = 1.0, fraction = 0.5}]')


def sheared_cube_case(name: str, particles: str, temperature: float, run: str,
                      seed: int | None = None) -> str:
    """The TOML of a Lees–Edwards cube (shear rate 1, e = 0.9) from a random start:
    ``particles`` is the body of its [particles] table and ``run`` that of its [run] table."""
    seed_line = f"seed = {seed}\n" if seed is not None else ""
    return f"""name = "{name}"
[particles]
{particles}
[box]
shape = "cube"
[boundary]
kind = "lees-edwards"
shear_rate = 1.0
[collision]
restitution = "constant"
e0 = 0.9
[initial]
kind = "random"
temperature = {temperature}
{seed_line}[run]
{run}"""


def momentum_and_wall_impulse(eng, n: int, t_stop: float = np.inf,
                              max_collisions: int | None = None):
    """Advance a walled engine and return (ΔP of its n mobile particles, Σ impulse recorded on
    the walls, elapsed time); every recorded collision must have the mobile particle as i.
    """
    J = np.zeros(3)

    def grab(buf, k):
        wall = buf.j[:k] >= n
        assert np.all(buf.i[:k] < n)
        J[:] += buf.impulse[:k][wall].sum(axis=0)

    eng.stream_all()
    P0 = eng.p.v[:n].sum(axis=0).copy()
    t0 = eng.time
    eng.advance(t_stop, max_collisions, on_events=grab)
    eng.stream_all()
    return eng.p.v[:n].sum(axis=0) - P0, J, eng.time - t0

