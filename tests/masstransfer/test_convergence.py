"""Error versus number of elements: the observed order for each kernel."""
import numpy as np
import pytest

from granflow.masstransfer.convergence import capacitance_error, observed_order, sphere_dirichlet_error

NS = (8, 16, 32)


@pytest.mark.parametrize("kappa", [0.0, 5.0])
def test_quadratic_elements_nodal_flux_order(kappa):
    err = [sphere_dirichlet_error(n, kappa) for n in NS]
    assert np.all(np.diff(err) < 0)
    # quadratic elements: at least O(h^3); O(h^4) is observed (3.9)
    assert observed_order(NS, err) > 3.5
    assert err[-1] < 2e-5


def test_helmholtz_large_kappa_converges():
    err = [sphere_dirichlet_error(n, 50.0) for n in NS]
    assert observed_order(NS, err) > 3.0
    assert err[-1] < 1e-5


def test_capacitance_superconvergence():
    err = [capacitance_error(n, 0.9) for n in (4, 8, 16)]
    assert observed_order((4, 8, 16), err) > 4.5
