"""Jamming of a Lubachevsky–Stillinger compression: one diameter and a 50:50 binary mixture of
diameter ratio 1.4 (docs/physics.md §3.8)."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.builders.packing import jam
from granflow.engine import check_no_overlap

pytestmark = pytest.mark.slow


def _jam(ratio: float, rate: float, seed: int = 1, N: int = 1000):
    d = np.r_[np.full(N // 2, ratio), np.full(N - N // 2, 1.0)]
    L = np.full(3, (np.sum(np.pi * d ** 3 / 6) / 0.3) ** (1 / 3))
    res = jam(d, L, np.random.default_rng(seed), growth_rate=rate)
    check_no_overlap(res.positions, L, res.diameters * (1 - 1e-9))
    return res


def test_binary_mixture_jams_denser_than_one_diameter():
    """At s = 0.01 √T (N = 1000) the binary jams at φ_J = 0.652 (measured), inside
    0.640–0.660 around the random close packing of this mixture (≈ 0.648, O'Hern et al. 2003);
    one diameter at the same rate jams at 0.642 (random close packing ≈ 0.64), at least 0.004
    below the binary (seed-to-seed spread of φ_J here ≈ 0.001)."""
    binary = _jam(1.4, 0.01)
    mono = _jam(1.0, 0.01)
    assert binary.Z > 1e3 and mono.Z > 1e3
    assert 0.640 < binary.phi_J < 0.660
    assert 0.630 < mono.phi_J < 0.650
    assert binary.phi_J > mono.phi_J + 0.004
    # the pressure grows as the free-volume form 3/(1 - φ/φ_J) in the last stretch: at the
    # point where Z first exceeds 100, the estimate agrees with the final one within 0.005
    phi, Z = binary.history.T
    k = int(np.argmax(Z > 100))
    assert phi[k] / (1 - 3 / Z[k]) == pytest.approx(binary.phi_J, abs=0.005)


def test_fast_growth_jams_lower():
    """s = 0.1 √T jams the binary at φ_J = 0.628–0.632 (three seeds measured), at least 0.01
    below s = 0.01 √T (0.652): a faster compression freezes a looser packing."""
    fast = _jam(1.4, 0.1)
    assert 0.620 < fast.phi_J < 0.640
    assert fast.collisions_per_particle < 500
