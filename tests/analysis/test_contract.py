"""The analysis contract (granflow.analysis.base): one base class, frames as input, the one
minimum image of FrameBox, run folders read as frames."""
import numpy as np
import pytest

import granflow.analysis as ga
from granflow.analysis import (
    MSD,
    RDF,
    VACF,
    Analysis,
    CollisionProfiles,
    ContactScaledRDF,
    Labelling,
    LocalTemperature,
    PairCollisionRates,
    PartialRDF,
    Periodicity,
    Scalogram,
    SegregationIndex,
    SliceProfiles,
    Steinhardt,
    StressPDF,
    WallStress,
    feed,
    local_temperature,
    series,
    slice_count,
)
from granflow.errors import NotComputedError
from granflow.frame import Frame, FrameBox, frames_from_arrays
from granflow.io.run_folder import RunFolder

ANALYSES = [SliceProfiles(4, 0.1), LocalTemperature(0.1), RDF(1.0), Steinhardt(),
            MSD(t_collision=0.1), VACF(), CollisionProfiles(4, (1, 1, 1), 0.1),
            WallStress(100.0, area=1.0), StressPDF(), Scalogram(), Periodicity(),
            Labelling(0.4, 0.2, 1.0, 1.0, 10), PairCollisionRates(2, 1.0), PartialRDF([1.4, 1.0]),
            SegregationIndex(), ContactScaledRDF([1.0, 1.2])]
RESULT = {"SliceProfiles": "phi", "LocalTemperature": "temperature", "RDF": "rdf",
          "Steinhardt": "Q", "MSD": "D", "VACF": "D_gk", "CollisionProfiles": "gamma_star",
          "WallStress": "stress", "StressPDF": "mean", "Scalogram": "modulus",
          "Periodicity": "is_periodic", "Labelling": "D", "PairCollisionRates": "rates",
          "PartialRDF": "rdf", "SegregationIndex": "index", "ContactScaledRDF": "rdf"}


@pytest.mark.parametrize("a", ANALYSES, ids=lambda a: type(a).__name__)
def test_one_base_guard_names_class_and_property(a):
    """Every analysis derives from Analysis; a result read before compute raises
    NotComputedError naming the class and the property; repr shows the class."""
    name = type(a).__name__
    assert isinstance(a, Analysis) and not a.computed
    with pytest.raises(NotComputedError, match=rf"{name}\.{RESULT[name]}"):
        getattr(a, RESULT[name])
    assert repr(a).startswith(name + "(")


def test_reader_is_not_in_analysis():
    assert not hasattr(ga, "RunData") and not hasattr(ga, "RunFolder")


def test_accumulate_until_reset_and_replace(rng):
    """SliceProfiles and RDF add frames until reset(); Steinhardt replaces its result."""
    L = np.array([6.0, 6.0, 6.0])
    frames = [Frame(FrameBox(L), rng.random((200, 3)) * L, rng.normal(size=(200, 3)), time=k)
              for k in range(3)]
    prof, rdf = feed(frames, SliceProfiles(6, 0.5), RDF(0.5, r_max=2.0))
    assert prof.accumulates and rdf.accumulates and not Steinhardt.accumulates
    assert prof.n_frames == rdf.n_frames == 3
    np.testing.assert_array_equal(prof.times, [0.0, 1.0, 2.0])
    assert prof.reset() is prof and prof.n_frames == 0 and not prof.computed
    with pytest.raises(NotComputedError):
        _ = prof.phi
    assert prof.compute(frames[0]).n_frames == 1
    st = Steinhardt(0.5, r_max=0.9)
    q = series(frames, st, Q6=lambda s: s.Q[1])
    assert q["Q6"].shape == (3,) and q["Q6"][-1] == st.Q[1]
    with pytest.raises(ValueError, match="accumulates"):
        series(frames, RDF(0.5, r_max=2.0), g=lambda a: a.rdf)


def test_frames_of_another_box_are_refused(rng):
    prof = SliceProfiles(4, 0.5).compute(Frame(FrameBox([4, 4, 4]), rng.random((50, 3)),
                                               rng.normal(size=(50, 3))))
    with pytest.raises(ValueError, match="same box"):
        prof.compute(Frame(FrameBox([4, 4, 5]), rng.random((50, 3)), rng.normal(size=(50, 3))))


def test_minimum_image_periodic_lees_edwards_and_walls():
    """Against an explicit search over the images r + n1 a1 + n2 a2 + n3 a3, a3 = (Δx, 0, H):
    the nearest image whenever it is closer than half the smallest edge (every pair within
    r_max of g(r) and Steinhardt); always an image of the separation given."""
    rng = np.random.default_rng(7)
    L = np.array([4.0, 5.0, 3.0])
    dr = rng.uniform(-1.5, 1.5, (500, 3)) * L
    for box in (FrameBox(L), FrameBox(L, le_offset=1.7, shear_rate=0.3),
                FrameBox(L, (True, True, False))):
        got = box.minimum_image(dr)
        n3s = (-2, -1, 0, 1, 2) if box.periodic_z else (0,)
        best = np.full(len(dr), np.inf)
        for n1 in range(-3, 4):
            for n2 in range(-3, 4):
                for n3 in n3s:
                    shift = np.array([n1 * L[0] + n3 * box.le_offset, n2 * L[1], n3 * L[2]])
                    best = np.minimum(best, np.linalg.norm(dr + shift, axis=1))
        d = np.linalg.norm(got, axis=1)
        near = best < 0.5 * L.min()
        assert near.sum() > 20
        np.testing.assert_allclose(d[near], best[near], atol=1e-12)
        shift = got - dr
        n3 = shift[:, 2] / L[2]
        n1 = (shift[:, 0] - np.round(n3) * box.le_offset) / L[0]
        for n in (n1, shift[:, 1] / L[1], n3):
            np.testing.assert_allclose(n, np.round(n), atol=1e-12)
        if not box.periodic_z:
            np.testing.assert_array_equal(got[:, 2], dr[:, 2])


def test_frame_box_at_time_and_reduced_offset():
    box = FrameBox([4.0, 4.0, 2.0], shear_rate=0.5)
    assert box.at(3.0).le_offset == pytest.approx(3.0)        # γ H t = 3 < Lx
    assert box.at(5.0).le_offset == pytest.approx(1.0)        # 5 mod 4
    assert box.at(3.0).reduced_offset == pytest.approx(-1.0)  # [-Lx/2, Lx/2)
    assert FrameBox([4.0, 4.0, 2.0]).at(5.0).le_offset == 0.0
    fr = frames_from_arrays(box, np.zeros((3, 2, 3)), [0.0, 1.0, 2.0])
    assert [f.box.le_offset for f in fr] == pytest.approx([0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        Frame(FrameBox([1, 1, 1]), np.zeros((4, 2)))


def test_local_temperature_frame_analysis_equals_the_kernel(rng):
    z = rng.uniform(0.0, 8.0, 3000)
    v = rng.normal(size=(3000, 3))
    r = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    box = FrameBox([1.0, 1.0, 9.0], (True, True, False), walls=(0.0, 8.0))
    lt = LocalTemperature(1.0).compute(Frame(box, r, v)).compute(Frame(box, r, v))
    np.testing.assert_array_equal(lt.temperature_components,
                                  local_temperature(z, v, 0.0, 8.0, 1.0))
    assert lt.n_frames == 2


def test_slice_count_is_one_decision(le_run):
    """The observer's collision profiles and the run's slice profiles ask slice_count; with the
    run's temperature the Lees–Edwards count meets the Loose–Ciccotti bound."""
    case = le_run["case"]
    T = le_run["summary"]["T"]
    n = slice_count(case, T)
    assert n >= slice_count(case) >= 8
    gamma_dz_sqrtT = case.shear_rate * case.L[2] / n / np.sqrt(T)
    assert gamma_dz_sqrtT <= 0.2 or n == case.N // 20
    assert SliceProfiles.from_run(le_run["dir"], check=False).n_slices == n


def test_run_folder_frames_carry_box_time_and_step(le_run):
    with RunFolder(le_run["dir"]) as run:
        frames = list(run.frames("all", ("position",), stride=7))
        idx = np.arange(run.n_frames)[::7]
        times, steps = run.frame_times, run.frame_steps
        for f, k in zip(frames, idx, strict=True):
            assert f.time == times[k] and f.step == steps[k] and f.velocities is None
            assert f.box.shear_rate == le_run["case"].shear_rate and f.box.periodic_z
            np.testing.assert_array_equal(f.positions, run.arrays(k, ("position",)))
        # the offset of each frame is the engine's recorded lees_edwards_offset, ≈ (γHt) mod Lx
        k = idx[-1]
        assert frames[-1].box.le_offset == pytest.approx(run.box(k).at(times[k]).le_offset,
                                                         abs=1e-9)
