"""Per-species slice profiles of a mixture and the segregation index, on constructed frames
with known answers."""
import math

import numpy as np
import pytest

from granflow.analysis import SegregationIndex, SliceProfiles, series
from granflow.frame import Frame, FrameBox

SPECIES = ({"name": "large", "diameter": 1.5, "density": 1.0},
           {"name": "small", "diameter": 1.0, "density": 2.0})


def walled_frame(rng, n_large=300, n_small=500, L=(10.0, 10.0, 12.0), drift=(0.5, 0.0, 0.0),
                 time=0.0):
    """Spheres anywhere in the gap (centres at least a radius from the plates), species 0
    large, 1 small, each species with its own mean velocity and temperature."""
    sp = np.r_[np.zeros(n_large, int), np.ones(n_small, int)]
    d = np.array([s["diameter"] for s in SPECIES])[sp]
    r = rng.random((len(sp), 3)) * L
    r[:, 2] = d / 2 + rng.random(len(sp)) * (L[2] - d)
    v = rng.normal(size=(len(sp), 3)) * np.where(sp == 0, 1.0, 0.6)[:, None]
    v[sp == 0] += drift
    v[:, 0] += 0.3 * r[:, 2]  # a shear profile
    return Frame(FrameBox(L, (True, True, False), walls=(0.0, L[2])), r, v, time, species=sp)


@pytest.mark.parametrize("reference", ["profile", "linear"])
def test_species_profiles_sum_to_the_total_and_weight_to_its_temperature(rng, reference):
    """Σ_s φ_s(z) = φ(z) (to 1e-12), Σ_s n_s T_s/Σ_s n_s = T in every slice where any sphere
    is, and Σ_s ρ_s φ_s ū_s = the mass flux; the shapes are (n_species, n_slices[, 3])."""
    prof = SliceProfiles(12, 1.25, z_range=(0.0, 12.0), reference=reference, species=SPECIES)
    prof.compute(walled_frame(rng))
    assert prof.species_phi.shape == (2, 12) and prof.species_velocity.shape == (2, 12, 3)
    assert prof.species_temperature.shape == (2, 12)
    assert np.allclose(prof.species_phi.sum(0), prof.phi, rtol=1e-12, atol=0)
    n_s = prof.species_particles_per_slice
    assert np.allclose(n_s.sum(0), prof.particles_per_slice, rtol=1e-12)
    weighted = np.nansum(n_s * prof.species_temperature, 0) / n_s.sum(0)
    assert np.allclose(weighted, prof.temperature, rtol=1e-12)
    rho = np.array([s["density"] for s in SPECIES])
    flux = np.nansum(rho[:, None, None] * prof.species_phi[:, :, None] * prof.species_velocity,
                     0)
    assert np.allclose(flux, prof.mass_flux, rtol=1e-10, atol=1e-12)
    # the large spheres drift 0.5 m/s faster along x: their mean velocity shows it
    dux = prof.species_velocity[0, 2:-2, 0] - prof.species_velocity[1, 2:-2, 0]
    assert np.mean(dux) == pytest.approx(0.5, abs=0.15)


def test_one_slice_gives_the_species_means(rng):
    """One slice over the whole gap holds every sphere whole: φ_s = N_s π σ_s³/(6 A H),
    ū_s = the species' mean velocity, ū = the mass-weighted mean, and T_s = μ_s⟨(v − ū)²⟩/3
    with μ_s = m_s/m̄ (to 1e-12)."""
    fr = walled_frame(rng)
    prof = SliceProfiles(1, 1.25, z_range=(0.0, 12.0), species=SPECIES).compute(fr)
    sp, v = fr.species, fr.velocities
    d = np.array([s["diameter"] for s in SPECIES])
    m = np.array([s["density"] for s in SPECIES]) * math.pi * d ** 3 / 6
    mi = m[sp]
    u = (mi[:, None] * v).sum(0) / mi.sum()
    for s in range(2):
        sel = sp == s
        assert prof.species_phi[s, 0] == pytest.approx(
            sel.sum() * math.pi * d[s] ** 3 / 6 / (10 * 10 * 12), rel=1e-12)
        assert np.allclose(prof.species_velocity[s, 0], v[sel].mean(0), rtol=1e-12)
        T_s = m[s] / mi.mean() * np.mean(np.sum((v[sel] - u) ** 2, 1)) / 3
        assert prof.species_temperature[s, 0] == pytest.approx(T_s, rel=1e-12)
    assert np.allclose(prof.velocity[0], u, rtol=1e-12)


def test_identical_species_give_the_one_species_profiles(rng):
    """Two species of the same diameter and density: the totals are the one-species profiles
    (periodic box, to 1e-12)."""
    L = (6.0, 6.0, 8.0)
    r = rng.random((400, 3)) * L
    v = rng.normal(size=(400, 3))
    sp = rng.integers(0, 2, 400)
    same = ({"diameter": 0.8, "density": 3.0}, {"diameter": 0.8, "density": 3.0})
    one = SliceProfiles(10, 0.8, density=3.0).compute(Frame(FrameBox(L), r, v))
    two = SliceProfiles(10, 0.8, density=3.0, species=same).compute(
        Frame(FrameBox(L), r, v, species=sp))
    for name in ("phi", "velocity", "temperature_components", "mass_flux",
                 "particles_per_slice"):
        assert np.allclose(getattr(two, name), getattr(one, name), rtol=1e-12, atol=1e-14), name
    assert np.allclose(two.species_phi.sum(0), one.phi, rtol=1e-12)


def test_species_profiles_need_frames_with_species(rng):
    prof = SliceProfiles(4, 1.0, species=SPECIES)
    with pytest.raises(ValueError, match="carry species"):
        prof.compute(Frame(FrameBox([5, 5, 5]), rng.random((10, 3)) * 5, rng.random((10, 3))))
    with pytest.raises(ValueError, match=r"species\[1\] diameter = -1"):
        SliceProfiles(4, 1.0, species=({"diameter": 1, "density": 1},
                                       {"diameter": -1, "density": 1}))


def layers(rng, n, H, large_on_top=True, L=20.0):
    """n large and n small centres, each species filling one half of the layer [0, H]."""
    lo = rng.random(n) * H / 2
    hi = H / 2 + rng.random(n) * H / 2
    z = np.r_[hi, lo] if large_on_top else np.r_[lo, hi]
    r = np.c_[rng.random((2 * n, 2)) * L, z]
    return r, np.r_[np.zeros(n, int), np.ones(n, int)]


def test_segregation_index_of_constructed_layers(rng):
    """Large spheres filling the upper half: I = 1 (z̄_L = 3H/4, z̄_S = H/4) and R = 3; the
    small ones on top: I = −1, R = 1/3; a random mixture: I = 0 within 4 standard deviations
    (2/√12)√(2/n); a bed filling the lower half of the gap reads 1 with height='bed' and 1/2
    with the gap."""
    n, H = 4000, 10.0
    box = FrameBox([20.0, 20.0, H], (True, True, False), walls=(0.0, H))
    r, sp = layers(rng, n, H)
    seg = SegregationIndex(0, 1).compute(Frame(box, r, species=sp))
    assert seg.index == pytest.approx(1.0, abs=0.02) and seg.height_ratio == pytest.approx(3, rel=0.03)
    assert np.allclose(seg.mean_heights, [0.75 * H, 0.25 * H], rtol=0.02)
    r, sp = layers(rng, n, H, large_on_top=False)
    seg.compute(Frame(box, r, species=sp))
    assert seg.index == pytest.approx(-1.0, abs=0.02)
    assert seg.height_ratio == pytest.approx(1 / 3, rel=0.03)
    mixed = np.c_[rng.random((2 * n, 2)) * 20.0, rng.random(2 * n) * H]
    seg.compute(Frame(box, mixed, species=sp))
    assert abs(seg.index) < 4 * (2 / math.sqrt(12)) * math.sqrt(2 / n)
    assert seg.height_ratio == pytest.approx(1.0, abs=0.05)
    # a bed in the lower half of a gap twice as high
    tall = FrameBox([20.0, 20.0, 2 * H], (True, True, False), walls=(0.0, 2 * H))
    r, sp = layers(rng, n, H)
    assert SegregationIndex(height="bed").compute(
        Frame(tall, r, species=sp)).index == pytest.approx(1.0, abs=0.03)
    assert SegregationIndex().compute(Frame(tall, r, species=sp)).index == pytest.approx(
        0.5, abs=0.02)
    # heights above a raised floor (a plate that moved up by 3)
    up = FrameBox([20.0, 20.0, H + 3], (True, True, False), walls=(3.0, H + 3))
    r[:, 2] += 3.0
    assert SegregationIndex().compute(Frame(up, r, species=sp)).layer_height == H
    assert SegregationIndex().compute(Frame(up, r, species=sp)).index == pytest.approx(
        1.0, abs=0.02)


def test_segregation_series_follows_the_frames(rng):
    """series() over frames of layers sliding apart: I grows linearly with the separation."""
    n, H = 2000, 10.0
    box = FrameBox([20.0, 20.0, H], (True, True, False), walls=(0.0, H))
    frames = []
    for k, shift in enumerate((0.0, 1.0, 2.0)):
        z = rng.random(2 * n) * (H - 2.0) + 1.0
        z[:n] += shift / 2
        z[n:] -= shift / 2
        r = np.c_[rng.random((2 * n, 2)) * 20.0, z]
        frames.append(Frame(box, r, species=np.r_[np.zeros(n, int), np.ones(n, int)],
                            time=float(k)))
    s = series(frames, SegregationIndex(), index=lambda a: a.index)
    assert np.allclose(s["time"], [0, 1, 2])
    assert np.allclose(s["index"], [0.0, 0.2, 0.4], atol=0.03)


def test_segregation_index_errors(rng):
    box = FrameBox([5, 5, 5], (True, True, False), walls=(0.0, 5.0))
    with pytest.raises(ValueError, match="carry species"):
        SegregationIndex().compute(Frame(box, rng.random((4, 3))))
    with pytest.raises(ValueError, match="must both be in the frame"):
        SegregationIndex().compute(Frame(box, rng.random((4, 3)), species=np.zeros(4, int)))
    with pytest.raises(ValueError, match="height = 'top'"):
        SegregationIndex(height="top")
