"""Shared fixtures: small states built directly on the engine's arrays."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.box import make_box
from granflow.state import Law, new_particles


def make_law(sigma=1.0, e0=1.0, restitution=0, V0=0.5, alpha=0.2, mu=0.0, beta0=-1.0, K=0.4,
             tc=0.0, collapse_time=1e-9):
    return Law(sigma=sigma, K=K, restitution=restitution, e0=e0, V0=V0, alpha=alpha, mu=mu,
               beta0=beta0 if mu > 0 else -1.0, tc=tc, overlap_tol=1e-9,
               collapse_time=collapse_time)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def law_factory():
    return make_law


@pytest.fixture
def two_particle_state():
    """Factory: two particles with given positions, velocities, spins and inverse masses."""

    def build(r, v, omega=None, inv_mass=(1.0, 1.0)):
        r = np.asarray(r, float)
        omega = np.zeros((2, 3)) if omega is None else np.asarray(omega, float)
        return new_particles(r, np.asarray(v, float), omega, np.asarray(inv_mass, float))

    return build


@pytest.fixture
def periodic_box():
    def build(L, shear_rate=0.0, lees_edwards=False):
        return make_box(np.broadcast_to(np.asarray(L, float), (3,)), shear_rate, lees_edwards)

    return build
