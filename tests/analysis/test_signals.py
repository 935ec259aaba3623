"""Wall-stress signal analyses (granflow.analysis.signals): PDF fits, Morlet scalogram on the
thesis test signal (docs/physics.md §10), periodicity of stick-slip versus noise, figures."""
import math

import numpy as np
import pytest

pytest.importorskip("pywt")

from granflow.analysis import THESIS_WAVELET, Periodicity, Scalogram, StressPDF, ridge_frequency  # noqa: E402
from granflow.errors import NotComputedError  # noqa: E402

DT = 1e-3


def thesis_signal(dt=DT):
    """Sine at 8 Hz for t < 2π, then 16 Hz up to 4π (docs/physics.md §10, thesis Fig 3.7)."""
    t = np.arange(0.0, 4 * np.pi, dt)
    return t, np.where(t < 2 * np.pi, np.sin(2 * np.pi * 8 * t), np.sin(2 * np.pi * 16 * t))


def sawtooth(n, dt, period, rng, jitter=0.15, noise=0.5):
    """Stick-slip-like signal: linear build-up from 0 to 1 then a sudden drop, each cycle's
    period drawn uniformly in period·(1 ± jitter), plus Gaussian noise of std ``noise``."""
    t = np.arange(n) * dt
    starts = [0.0]
    while starts[-1] <= t[-1] + period:
        starts.append(starts[-1] + period * (1 + jitter * rng.uniform(-1, 1)))
    starts = np.array(starts)
    k = np.searchsorted(starts, t, side="right") - 1
    return (t - starts[k]) / (starts[k + 1] - starts[k]) + noise * rng.normal(size=n)


def ou_noise(n, dt, tau, rng):
    """Ornstein–Uhlenbeck (red) noise of unit variance and correlation time tau."""
    a = math.exp(-dt / tau)
    z = rng.normal(size=n) * math.sqrt(1 - a * a)
    x = np.empty(n)
    x[0] = rng.normal()
    for i in range(1, n):
        x[i] = a * x[i - 1] + z[i]
    return x


@pytest.fixture(scope="module")
def thesis_scalogram():
    t, s = thesis_signal()
    return t, s, Scalogram().compute(s, DT)


def _segments(t, margin=1.0):
    """Times at least ``margin`` s from both ends and from the jump at 2π."""
    return ((t > margin) & (t < 2 * np.pi - margin),
            (t > 2 * np.pi + margin) & (t < 4 * np.pi - margin))


# --- Scalogram ---------------------------------------------------------------------------------

def test_thesis_test_signal_dominant_scales(thesis_scalogram):
    """cmor2.0-0.75 with 1/a normalisation: the ridge is at 0.094 s and 0.047 s within 5 % (in
    fact within 1 %; the 1/a ridge a = C/f gives 0.09375 and 0.046875), and the ridge frequency
    is 8 and 16 Hz within 1 %."""
    t, s, sc = thesis_scalogram
    assert sc.wavelet == THESIS_WAVELET == "cmor2.0-0.75"
    assert sc.normalisation == "L1"
    assert sc.coefficients.shape == (len(sc.scales), len(t))
    assert np.iscomplexobj(sc.coefficients)
    i8, i16 = _segments(t)
    d = sc.dominant_scale
    for sel, ref, f in ((i8, 0.094, 8.0), (i16, 0.047, 16.0)):
        assert np.all(np.abs(d[sel] / ref - 1) < 0.05)
        assert abs(np.median(d[sel]) / ref - 1) < 0.01
        assert abs(np.median(d[sel]) / (0.75 / f) - 1) < 0.005
        np.testing.assert_allclose(sc.dominant_frequency[sel], f, rtol=0.01)
    # a tone A sin(ωt) has |C| = A/2 on its ridge with 1/a normalisation and cmor2.0-C
    ridge_mod = sc.modulus[sc.ridge_index, np.arange(len(t))]
    np.testing.assert_allclose(ridge_mod[i8 | i16], 0.5, rtol=0.01)


def test_thesis_test_signal_l2_ridge_and_formula():
    """1/√a normalisation moves the ridge to a ω = (ω0 + √(ω0² + 2))/2 (docs/physics.md §10): 0.0958 s and
    0.0479 s for C = 0.75 (still within 5 % of the thesis values, 2 % above them)."""
    t, s = thesis_signal()
    sc = Scalogram(normalisation="L2", scales=np.geomspace(0.02, 0.3, 150)).compute(s, DT)
    w0 = 2 * np.pi * 0.75
    aw = 0.5 * (w0 + math.sqrt(w0 ** 2 + 2))
    i8, i16 = _segments(t)
    for sel, f in ((i8, 8.0), (i16, 16.0)):
        a = np.median(sc.dominant_scale[sel])
        assert a == pytest.approx(aw / (2 * np.pi * f), rel=0.005)
        assert float(ridge_frequency(a, THESIS_WAVELET, "L2")) == pytest.approx(f, rel=0.005)
    assert np.median(sc.dominant_scale[i8]) / 0.094 - 1 == pytest.approx(0.019, abs=0.005)


def test_frequencies_argument_and_metadata():
    t, s = thesis_signal()
    f = np.linspace(4.0, 32.0, 57)
    sc = Scalogram(frequencies=f).compute(s, DT, t0=2.0)
    np.testing.assert_allclose(sc.frequencies, f)
    np.testing.assert_allclose(sc.scales, 0.75 / f)
    np.testing.assert_allclose(sc.times[[0, 1]], [2.0, 2.0 + DT])
    i8, i16 = _segments(t)
    assert np.median(sc.dominant_scale[i8]) == pytest.approx(0.09375, rel=0.005)
    assert np.median(sc.dominant_scale[i16]) == pytest.approx(0.046875, rel=0.005)
    ph = sc.phase
    assert ph.shape == sc.modulus.shape and np.all(np.abs(ph) <= np.pi)
    np.testing.assert_allclose(sc.modulus * np.exp(1j * ph), sc.coefficients, atol=1e-12)
    assert sc.coi_mask.shape == sc.modulus.shape
    assert not sc.coi_mask[:, 0].any() and sc.coi_mask[:, len(t) // 2].all()
    with pytest.raises(ValueError):
        Scalogram(scales=[0.1], frequencies=[10.0])
    with pytest.raises(ValueError):
        Scalogram(wavelet="morl")


def test_transform_matches_direct_convolution():
    """Independent check: C(a, b) = (1/a) Σ_n s(t_n) ψ*((t_n − b)/a) Δt with
    ψ(x) = (πB)^{−1/2} e^{−x²/B} e^{i2πCx} by a plain numpy sum, on a noisy two-tone signal.
    pywt places coefficient k at t_k − δ, δ within about ±Δt/2, so the complex value may differ
    by up to πCΔt/a of the ridge modulus; the modulus agrees within 0.5 %."""
    t, s = thesis_signal()
    s = s + 0.3 * np.random.default_rng(1).normal(size=len(t))
    B, C = 2.0, 0.75

    def psi(x):
        return (np.pi * B) ** -0.5 * np.exp(-x ** 2 / B) * np.exp(2j * np.pi * C * x)

    scales = np.array([0.047, 0.094])
    sc = Scalogram(scales=scales).compute(s, DT)
    sc2 = Scalogram(scales=scales, normalisation="L2").compute(s, DT)
    for i, a in enumerate(scales):
        ks = np.arange(1500, len(t) - 1500, 997)
        direct = np.array([np.sum(s * np.conj(psi((t - t[k]) / a))) * DT / a for k in ks])
        ref = np.abs(direct).max()
        got = sc.coefficients[i, ks]
        assert np.max(np.abs(np.abs(got) - np.abs(direct))) < 0.005 * ref
        assert np.max(np.abs(got - direct)) < (np.pi * C * DT / a + 0.005) * ref
        # L2 = √a · L1 (eq 3.39's 1/√a)
        np.testing.assert_allclose(sc2.coefficients[i], math.sqrt(a) * sc.coefficients[i],
                                   rtol=1e-12)


# --- Periodicity -------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_white_noise_has_no_persistent_ridge(seed):
    rng = np.random.default_rng(seed)
    p = Periodicity().compute(rng.normal(size=8000), DT)
    assert p.ridge_persistence < 0.3
    assert p.peak_prominence < 4
    assert not p.is_periodic


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_periodicity_separates_stick_slip_from_noise(seed):
    """A noisy sawtooth (period 0.1 s ± 15 %, noise std half the drop) and a tone in noise are
    periodic; white, exponential and red (OU, τ = 0.01 s and 0.1 s) noise are not."""
    rng = np.random.default_rng(100 + seed)
    n = 8000
    saw = Periodicity().compute(sawtooth(n, DT, 0.1, rng), DT)
    assert saw.is_periodic
    assert saw.ridge_persistence > 0.9 and saw.peak_prominence > 20
    assert saw.peak_frequency == pytest.approx(10.0, rel=0.15)
    assert saw.ridge_frequency == pytest.approx(10.0, rel=0.15)
    tone = Periodicity().compute(np.sin(2 * np.pi * 12 * np.arange(n) * DT)
                                 + 0.5 * rng.normal(size=n), DT)
    assert tone.is_periodic and tone.peak_frequency == pytest.approx(12.0, abs=1.0)
    for noise in (rng.normal(size=n), rng.exponential(1.0, n)):
        p = Periodicity().compute(noise, DT)
        assert not p.is_periodic
        assert p.ridge_persistence < 0.3 and p.peak_prominence < 4
    for tau in (0.01, 0.1):   # red noise: large R at low f, but no drop below the peak
        p = Periodicity().compute(ou_noise(n, DT, tau, rng), DT)
        assert not p.is_periodic
        assert not (p.low_frequency_contrast >= 3)


# --- StressPDF ---------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pdf_recovers_gaussian_and_exponential(seed):
    """n = 20000: Gaussian (μ = 5, σ = 1) and exponential (scale 2) parameters within 3 %, whole
    and tail (half-normal σ_t = σ; exponential tail rate = 1/scale by memorylessness)."""
    rng = np.random.default_rng(seed)
    g = StressPDF().compute(rng.normal(5.0, 1.0, 20000))
    mu, sd = g.gaussian_params
    assert mu == pytest.approx(5.0, rel=0.03) and sd == pytest.approx(1.0, rel=0.03)
    assert g.tail_sigma == pytest.approx(1.0, rel=0.03)
    assert g.best_fit == "gaussian" and g.tail_best_fit == "gaussian"
    assert g.mean == mu and g.std == sd and g.n == 20000
    e = StressPDF().compute(rng.exponential(2.0, 20000))
    loc, scale = e.exponential_params
    assert abs(loc) < 0.01 and scale == pytest.approx(2.0, rel=0.03)
    assert e.exponential_rate == pytest.approx(0.5, rel=0.03)
    assert 1 / e.tail_rate == pytest.approx(2.0, rel=0.03)
    assert e.best_fit == "exponential" and e.tail_best_fit == "exponential"
    e0 = StressPDF(exp_loc=0.0).compute(rng.exponential(2.0, 20000))
    assert e0.exponential_params[0] == 0.0
    assert e0.exponential_params[1] == pytest.approx(2.0, rel=0.03)


@pytest.mark.parametrize("n", [2000, 5000])
def test_pdf_picks_the_right_family(n):
    for seed in range(10):
        rng = np.random.default_rng(1000 + seed)
        g = StressPDF().compute(rng.normal(5.0, 1.0, n))
        e = StressPDF().compute(0.3 + rng.exponential(2.0, n))
        assert (g.best_fit, g.tail_best_fit) == ("gaussian", "gaussian"), seed
        assert (e.best_fit, e.tail_best_fit) == ("exponential", "exponential"), seed


def test_pdf_against_scipy_and_closed_forms():
    """Log-likelihoods and AIC by hand; the half-normal tail equals scipy's halfnorm fit and
    the truncated-normal search at u = μ; histogram integrates to 1; the tail overlay carries
    the weight n_t/n."""
    from scipy import stats
    from scipy.integrate import trapezoid  # np.trapezoid is numpy >= 2 only

    rng = np.random.default_rng(7)
    s = rng.gamma(4.0, 1.5, 5000)
    p = StressPDF(bins=40).compute(s)
    assert len(p.bin_edges) == 41 and len(p.density) == 40
    assert np.sum(p.density * np.diff(p.bin_edges)) == pytest.approx(1.0)
    mu, sd = s.mean(), s.std()
    assert p.loglik["gaussian"] == pytest.approx(np.sum(stats.norm.logpdf(s, mu, sd)))
    lam = 1 / (mu - s.min())
    assert p.loglik["exponential"] == pytest.approx(np.sum(np.log(lam) - lam * (s - s.min())))
    assert p.aic["gaussian"] == pytest.approx(4 - 2 * p.loglik["gaussian"])
    assert p.peak_to_mean == pytest.approx(s.max() / mu)
    x = s[s > mu] - mu
    assert p.n_tail == len(x) and p.tail_threshold == mu
    assert p.tail_rate == pytest.approx(1 / x.mean())
    assert p.tail_sigma == pytest.approx(stats.halfnorm.fit(x, floc=0)[1], rel=1e-6)
    assert StressPDF._tail_sigma(x, mu + 1e-12, mu) == pytest.approx(p.tail_sigma, rel=1e-4)
    grid = np.linspace(mu, s.max() * 1.5, 20001)
    for fam in ("gaussian", "exponential"):
        assert trapezoid(p.tail_pdf(grid, fam), grid) == pytest.approx(len(x) / len(s),
                                                                         rel=1e-3)
    # a fixed location above some samples: exponential impossible
    q = StressPDF(exp_loc=0.0).compute(rng.normal(0.0, 1.0, 500))
    assert q.loglik["exponential"] == -np.inf and q.best_fit == "gaussian"
    # a numeric tail threshold: truncated normal about the mean
    g = StressPDF(tail=6.0).compute(rng.normal(5.0, 1.0, 20000))
    assert g.tail_threshold == 6.0 and g.tail_sigma == pytest.approx(1.0, rel=0.05)


# --- contract and figures ----------------------------------------------------------------------

@pytest.mark.parametrize("cls,attr", [(StressPDF, "density"), (StressPDF, "best_fit"),
                                      (Scalogram, "coefficients"), (Scalogram, "dominant_scale"),
                                      (Periodicity, "is_periodic"),
                                      (Periodicity, "ridge_persistence")])
def test_not_computed(cls, attr):
    with pytest.raises(NotComputedError):
        getattr(cls(), attr)


def test_compute_returns_self_and_validates():
    rng = np.random.default_rng(0)
    x = rng.normal(size=1000)
    p = StressPDF()
    assert p.compute(x) is p
    sc = Scalogram()
    assert sc.compute(x, DT) is sc
    q = Periodicity()
    assert q.compute(x, DT) is q
    with pytest.raises(ValueError):
        StressPDF().compute(np.ones((3, 3)))
    with pytest.raises(ValueError):
        Scalogram().compute(x, 0.0)


def test_figures_write_png(tmp_path, thesis_scalogram):
    from granflow.report.figures import scalogram_figure, stress_pdf_figure

    t, s, sc = thesis_scalogram
    rng = np.random.default_rng(0)
    pdf = StressPDF().compute(rng.exponential(2.0, 5000))
    out = [stress_pdf_figure(pdf, tmp_path / "pdf.png", title="exp"),
           scalogram_figure(sc, tmp_path / "sc.png", title="test", signal=s),
           scalogram_figure(sc, tmp_path / "sub" / "sc2.png")]
    for f in out:
        assert f.exists() and f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
