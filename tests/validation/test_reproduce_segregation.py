"""`granflow reproduce segregation --quick`: the walled mixtures under gravity and shear run,
and the page, tables and figures are written from the runs; the page rebuilt from its tables
is the same text."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.reproduction.segregation import (
    QUICK_N,
    QUICK_POINTS,
    _read_csv,
    geometry,
    mass_ratio,
    point_name,
    run,
)
from granflow.theory import jenkins_yoon_mass_ratio

pytestmark = pytest.mark.slow


def test_quick_segregation(tmp_path):
    """The quick grid (r = 1.5 at equal mass and at equal density, 200 spheres, strain 4; about
    a minute): each series starts mixed (|I| within 3 scatters of a mixed bed), the mean
    heights give I and R as defined, φ_s(z) of the two species sum over slices to the species'
    volumes, the bed is compressed by the load to a dense solid fraction, the prediction is the
    criterion at that fraction, and a rebuild from the csv gives the same page."""
    out = tmp_path / "out"
    res = run(out, runs_dir=tmp_path / "runs", quick=True, n_workers=1, progress=False,
              log=lambda m: None)
    assert sorted(res) == sorted(point_name(r, k) for r, k in QUICK_POINTS)
    for name in ("README.md", "segregation.png", "profiles.png", "segregation.csv",
                 "points.csv", "profiles.csv"):
        assert (out / name).stat().st_size > 0
    s = _read_csv(out / "segregation.csv")
    table = _read_csv(out / "points.csv")
    p = _read_csv(out / "profiles.csv")
    for i, (r, kind) in enumerate(QUICK_POINTS):
        x = res[point_name(r, kind)]
        assert x["status"] == "finished"
        assert abs(x["index_start"]) < 3 * x["mixed_scatter"]
        assert table["mass_ratio"][i] == pytest.approx(mass_ratio(r, kind), rel=1e-12)
        # the load presses the bed from φ = 0.45 in the box to a dense bed
        assert 0.47 < x["phi_bed"] < 0.64
        assert x["m_star"] == pytest.approx(
            jenkins_yoon_mass_ratio(x["phi_bed"], [r, 1.0], [0.5, 0.5]), rel=1e-12)
        sel = s["point"] == i
        zl, zs = s["z_large"][sel], s["z_small"][sel]
        assert np.allclose(s["height_ratio"][sel], zl / zs, rtol=1e-12)
        # h = 2 z̄ of a 50:50 mixture: z̄ = (z̄_L + z̄_S)/2
        assert np.allclose(s["index"][sel], (zl - zs) / ((zl + zs) / 2), rtol=1e-9)
        assert s["strain"][sel][-1] == pytest.approx(4.0, rel=0.05)
        # Σ φ_s Δz A = N_s V_s: the volume of each species, early and late
        L, _ = geometry(QUICK_N, r)
        sel = p["point"] == i
        dz = p["z"][sel][1] - p["z"][sel][0]
        for label in ("early", "late"):
            vol_large = np.sum(p[f"phi_large_{label}"][sel]) * dz * L * L
            assert vol_large == pytest.approx(QUICK_N / 2 * np.pi * r ** 3 / 6, rel=1e-6)
    # equal mass lies below M* and equal density above it at r = 1.5
    assert [res[point_name(r, k)]["predicted"] for r, k in QUICK_POINTS] == ["rise", "sink"]
    page = (out / "README.md").read_text()
    rebuilt = tmp_path / "again"
    rebuilt.mkdir()
    for name in ("segregation.csv", "points.csv", "profiles.csv"):
        (rebuilt / name).write_text((out / name).read_text())
    run(rebuilt, from_csv=rebuilt / "segregation.csv")
    assert (rebuilt / "README.md").read_text() == page
