"""Ring kernels against direct azimuthal quadrature (scipy.integrate.quad)."""
import numpy as np
import pytest
from scipy.integrate import quad

from granflow.masstransfer.kernels import helmholtz_ring, laplace_ring


def brute(kappa, xr, xz, yr, yz, nr, nz):
    def R(p):
        return np.sqrt(xr**2 + yr**2 - 2 * xr * yr * np.cos(p) + (xz - yz) ** 2)

    def g(p):
        r = R(p)
        return np.exp(-kappa * r) / (4 * np.pi * r) * yr

    def h(p):
        r = R(p)
        ydn = nr * (yr - xr * np.cos(p)) + nz * (yz - xz)
        return -ydn * (1 + kappa * r) * np.exp(-kappa * r) / (4 * np.pi * r**3) * yr

    kw = dict(limit=400, epsabs=0, epsrel=1e-12, points=[1e-6, 1e-4, 1e-3, 1e-2, 0.1])
    return 2 * quad(g, 0, np.pi, **kw)[0], 2 * quad(h, 0, np.pi, **kw)[0]


CASES = [  # (xr, xz, yr, yz, normal angle): far, near (d ~ 1e-3), on the axis, close to the axis
    (1.0, 0.0, 0.7, 0.4, 0.3),
    (0.8, 0.2, 0.8005, 0.2008, 1.1),
    (0.0, 0.5, 0.6, -0.3, 2.0),
    (0.05, 0.1, 0.07, 0.11, -0.7),
    (1.5, -0.3, 1.47, -0.25, 0.9),
]


@pytest.mark.parametrize("kappa", [0.0, 0.7, 6.0, 40.0])
@pytest.mark.parametrize("case", CASES)
def test_ring_kernels_match_direct_quadrature(kappa, case):
    xr, xz, yr, yz, th = case
    nr, nz = np.cos(th), np.sin(th)
    a = lambda v: np.array([v])  # noqa: E731
    G, H = helmholtz_ring(kappa, a(xr), a(xz), a(yr), a(yz), a(nr), a(nz))
    GL, HL = laplace_ring(a(xr), a(xz), a(yr), a(yz), a(nr), a(nz))
    Gb, Hb = brute(kappa, xr, xz, yr, yz, nr, nz)
    # errors measured against the Laplace scale of the pair (the Helmholtz kernel may be tiny)
    scale = abs(GL[0]) + abs(HL[0])
    assert abs(G[0] - Gb) < 1e-8 * scale
    assert abs(H[0] - Hb) < 1e-8 * scale


def test_helmholtz_tends_to_laplace():
    xr, xz, yr, yz = 0.9, 0.1, 0.5, -0.2
    GL, HL = laplace_ring(xr, xz, yr, yz, 0.6, 0.8)
    G, H = helmholtz_ring(1e-7, np.array([xr]), np.array([xz]), np.array([yr]), np.array([yz]),
                          np.array([0.6]), np.array([0.8]))
    assert G[0] == pytest.approx(float(GL), rel=1e-6)
    assert H[0] == pytest.approx(float(HL), rel=1e-6)
