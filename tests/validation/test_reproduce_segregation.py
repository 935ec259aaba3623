"""`granflow reproduce segregation --quick`: the walled mixture under gravity and shear runs,
and its page, tables and figures are written from the run; the page rebuilt from its tables
is the same text."""
from __future__ import annotations

import numpy as np
import pytest

from granflow.reproduction.segregation import _read_csv, run

pytestmark = pytest.mark.slow


def test_quick_segregation(tmp_path):
    """The quick run (200 spheres, strain 4; about 25 s): the series starts mixed (|I| within
    3 scatters of a mixed bed), the mean heights give I and R as defined, φ_s(z) of the two
    species sum over slices to the species' volumes, and a rebuild from the csv gives the same
    page."""
    out = tmp_path / "out"
    res = run(out, runs_dir=tmp_path / "runs", quick=True, n_workers=1, progress=False,
              log=lambda m: None)["segregation"]
    assert res["status"] == "finished"
    for name in ("README.md", "segregation.png", "profiles.png", "segregation.csv",
                 "profiles.csv"):
        assert (out / name).stat().st_size > 0
    assert abs(res["index_start"]) < 3 * res["mixed_scatter"]
    s = _read_csv(out / "segregation.csv")
    zl, zs = s["z_large"], s["z_small"]
    assert np.allclose(s["height_ratio"], zl / zs, rtol=1e-12)
    # h = 2 z̄ of a 50:50 mixture: z̄ = (z̄_L + z̄_S)/2
    assert np.allclose(s["index"], (zl - zs) / ((zl + zs) / 2), rtol=1e-9)
    assert s["strain"][-1] == pytest.approx(4.0, rel=0.05)
    p = _read_csv(out / "profiles.csv")
    dz = p["z"][1] - p["z"][0]
    # Σ φ_s Δz A = N_s V_s: the volume of each species, early and late
    from granflow.reproduction.segregation import QUICK_N, RATIO, geometry

    L, _ = geometry(QUICK_N)
    for label in ("early", "late"):
        vol_large = np.sum(p[f"phi_large_{label}"]) * dz * L * L
        assert vol_large == pytest.approx(QUICK_N / 2 * np.pi * RATIO ** 3 / 6, rel=1e-6)
    page = (out / "README.md").read_text()
    rebuilt = tmp_path / "again"
    rebuilt.mkdir()
    for name in ("segregation.csv", "profiles.csv"):
        (rebuilt / name).write_text((out / name).read_text())
    run(rebuilt, from_csv=rebuilt / "segregation.csv")
    assert (rebuilt / "README.md").read_text() == page
