"""``[initial] kind = "file"`` with per-particle diameters and masses: the file's sizes define
the spheres (or must match the case's species)."""
import math

import numpy as np
import pytest

from granflow.assembly import initial_state
from granflow.config import Case
from granflow.errors import ConfigError, OverlapError

POLY = """name = "poly"
[particles]
N = 300
phi = 0.3
density = 2.0
size_distribution = {kind = "uniform", mean = 1.0, polydispersity = 0.25, seed = 2}
[box]
shape = "cube"
[boundary]
kind = "periodic"
[collision]
restitution = "constant"
e0 = 1.0
[initial]
kind = "random"
temperature = 1.0
[run]
time = 1.0
"""

FROM_FILE = """name = "restart"
[particles]
N = {N}
phi = 0.3
{species}
[box]
shape = "cube"
[boundary]
kind = "periodic"
[collision]
restitution = "constant"
e0 = 1.0
[initial]
kind = "file"
file = "{file}"
temperature = 1.0
[run]
time = 1.0
"""


def _saved_poly(tmp_path, **change):
    c = Case.from_toml(POLY)
    st = initial_state(c, np.random.default_rng(1))
    arrays = dict(position=st.r, velocity=st.v, diameter=c.diameters(), mass=c.masses())
    arrays.update(change)
    path = tmp_path / "state.npz"
    np.savez(path, **arrays)
    return c, st, path


def test_npz_with_diameters_and_masses_defines_the_spheres(tmp_path):
    """An .npz of a polydisperse start read by a case without sizes: the same diameters,
    masses, mean diameter, box (φ = Σ π σ_i³/(6V) = 0.3 gives the same cube side, 1e-12), and a
    start with the file's positions, velocities, radii σ_i/2 and inverse masses."""
    c, st, path = _saved_poly(tmp_path)
    r = Case.from_toml(FROM_FILE.format(N=300, species="", file=path))
    assert r.sized and not r.mixture
    assert np.array_equal(r.diameters(), c.diameters())
    assert np.array_equal(r.masses(), c.masses())
    assert r.sigma == pytest.approx(c.sigma, rel=1e-12)
    assert r.L == pytest.approx(c.L, rel=1e-12)
    assert r.mass == pytest.approx(c.mass, rel=1e-12)
    st2 = initial_state(r, np.random.default_rng(9))
    assert np.allclose(st2.r, np.mod(st.r, c.L), rtol=0, atol=1e-12)
    assert np.array_equal(st2.v, st.v)
    assert np.array_equal(st2.radius, c.diameters() / 2)
    assert np.allclose(st2.inv_mass, 1 / c.masses(), rtol=1e-12)


def test_npz_without_masses_takes_the_density(tmp_path):
    """Without ``mass`` every sphere weighs ρ_s π σ_i³/6 with the case's density (1 here)."""
    c, _, path = _saved_poly(tmp_path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data if k != "mass"}
    np.savez(path, **arrays)
    r = Case.from_toml(FROM_FILE.format(N=300, species="", file=path))
    assert np.allclose(r.masses(), math.pi * c.diameters() ** 3 / 6, rtol=1e-12)


def test_file_sizes_are_checked(tmp_path):
    """N must match; every diameter > 0; the file's spheres may not overlap."""
    c, st, path = _saved_poly(tmp_path)
    with pytest.raises(ConfigError, match="holds 300 diameters; the case has"):
        Case.from_toml(FROM_FILE.format(N=299, species="", file=path))
    d = c.diameters().copy()
    d[7] = 0.0
    _, _, bad = _saved_poly(tmp_path, diameter=d)
    with pytest.raises(ConfigError, match="particle 7 has 0.0"):
        Case.from_toml(FROM_FILE.format(N=300, species="", file=bad))
    r = st.r.copy()
    r[1] = r[0] + [0.5 * (d[0] + d[1]) * 0.9, 0, 0]
    _, _, overlap = _saved_poly(tmp_path, position=r)
    case = Case.from_toml(FROM_FILE.format(N=300, species="", file=overlap))
    with pytest.raises(OverlapError):
        initial_state(case, np.random.default_rng(0))


SPECIES = ('species = [{name = "large", diameter = 1.4, fraction = 0.5},\n'
           '           {name = "small", diameter = 1.0, fraction = 0.5}]')


@pytest.mark.slow  # a whole (short) run
def test_restart_from_a_mixture_run_h5(tmp_path):
    """A mixture run's run.h5 (``particles/all/diameter``, ``mass``) starts a new run: with the
    same species its diameters must match (they do); without species the file's diameters
    define the spheres: the same σ_i, masses and box, and a species list that disagrees with
    the file is refused."""
    from granflow.simulation import Simulation

    first = Case.from_toml(FROM_FILE.format(N=200, species=SPECIES, file="x").replace(
        'kind = "file"\nfile = "x"', 'kind = "random"').replace(
        "time = 1.0", "collisions_per_particle = 5"))
    Simulation(first, tmp_path / "run").run()
    h5 = tmp_path / "run" / "run.h5"
    same = Case.from_toml(FROM_FILE.format(N=200, species=SPECIES, file=h5))
    st = initial_state(same, np.random.default_rng(0))
    assert np.array_equal(st.radius, first.diameters() / 2)
    bare = Case.from_toml(FROM_FILE.format(N=200, species="", file=h5))
    assert np.allclose(bare.diameters(), first.diameters(), rtol=1e-12)
    assert np.allclose(bare.masses(), first.masses(), rtol=1e-12)
    assert bare.L == pytest.approx(first.L, rel=1e-12)
    st2 = initial_state(bare, np.random.default_rng(0))
    assert np.allclose(st2.radius, st.radius, rtol=1e-12)
    other = Case.from_toml(FROM_FILE.format(N=200, species=SPECIES.replace("1.4", "1.3"),
                                            file=h5))
    with pytest.raises(ConfigError, match="its diameters differ from the case's"):
        initial_state(other, np.random.default_rng(0))
