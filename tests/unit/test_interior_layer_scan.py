"""Lees–Edwards boxes: the in-place walk of the layers that border no sheared face against the
stencil-array search it replaces there."""
import math

import numpy as np
import pytest

from granflow._core import codes
from granflow._core.cells import STENCIL_FULL, stencil
from granflow._core.predict import _scan, _scan_any, interior_layer
from granflow.box import make_box
from granflow.builders.initial import maxwellian_velocities, random_positions
from granflow.engine import Engine
from granflow.state import new_particles
from tests.conftest import make_law


@pytest.mark.parametrize("layers_per_slab", [0, 3, 5])
def test_interior_layers_give_the_stencil_search_bit_for_bit(layers_per_slab):
    """N = 900 at φ = 0.2 under shear γ = 1.5 (grid at rest, and slabs of at least 3 and 5 layers that
    slide): every particle of an interior layer gets, from the fast walk, the contact time and
    partner of the general search over its stencil, exactly, at 5 times along a run; and both
    kinds of layer are present."""
    rng = np.random.default_rng(7)
    N, sigma, phi, gamma = 900, 1.0, 0.2, 1.5
    side = (N * math.pi / (6 * phi)) ** (1 / 3)
    L = np.array([side, side, side])
    r = random_positions(N, L, sigma, rng)
    v = maxwellian_velocities(N, 1.0, rng)
    v[:, 0] += gamma * (r[:, 2] - side / 2)
    eng = Engine(new_particles(r, v, np.zeros((N, 3)), np.ones(N)), make_box(L, gamma, True),
                 make_law(sigma=sigma, e0=0.9), layers_per_slab=layers_per_slab)
    p, cells, box, law, ctl = eng.p, eng.cells, eng.box, eng.law, eng.ctl
    st_cell, st_shift = ctl.stencil_cell, ctl.stencil_shift
    n_interior = 0
    for _ in range(5):
        eng.advance(np.inf, max_collisions=2 * N)
        t = eng.time
        for i in range(N):
            if not interior_layer(p, cells, box, law, i):
                continue
            n_interior += 1
            fast = _scan_any(p, cells, box, law, ctl, i, t, STENCIL_FULL, st_cell, st_shift)
            n_st = stencil(cells, box, p.cell[i], t, ctl.ints[codes.C_LE_K], STENCIL_FULL,
                           st_cell, st_shift)
            slow = _scan(p, cells, box, law, ctl, i, t, st_cell, st_shift, n_st)
            assert fast == slow, (i, fast, slow)
    assert ctl.ints[codes.C_ERROR] == 0
    assert 0.2 * 5 * N < n_interior < 0.9 * 5 * N
