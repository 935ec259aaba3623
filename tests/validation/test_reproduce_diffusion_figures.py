"""The diffusion-figures study in quick mode (35–50 s of CPU measured): a short U1 already gives the
thesis's MSD D* and VACF decay rate, and labelled contents in the ratio of the labelling
probabilities; the page and the figures are written."""
from __future__ import annotations

import csv

import pytest

pytestmark = pytest.mark.slow


def test_quick_diffusion_figures(tmp_path):
    from granflow.reproduction import diffusion_figures

    out = tmp_path / "out"
    res = diffusion_figures.run(out, runs_dir=tmp_path / "runs", quick=True, n_workers=2,
                                progress=False)
    assert all(r["status"] == "finished" for r in res.values())
    u1 = res["U1"]
    # thesis 0.765 (MSD); 8 s of production: block error ≈ 2 %
    assert u1["D_star_msd_z"] == pytest.approx(0.765, rel=0.08)
    # thesis b = 9.0 1/s: the VACF decays at the collision-damping rate
    assert u1["vacf_b_z"] == pytest.approx(9.0, rel=0.15)
    # the labelled content rises towards p/2 of the slab's mean content (0.42 after 8 s at
    # p = 1), and is proportional to p at every time
    n1, n05, n02 = (u1[f"n_plateau_p{p:g}"] for p in (1.0, 0.5, 0.2))
    assert 0.35 < n1 < 0.52
    assert n05 / n1 == pytest.approx(0.5, rel=0.15)
    assert n02 / n1 == pytest.approx(0.2, rel=0.25)
    with open(out / "fits.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["case"] for r in rows} >= {"U1", "U10", "U1/U10", "BL1"}
    for name in ("fig4_4_msd", "fig4_5_vacf", "fig4_6_labelled_content",
                 "fig4_7_labelled_profiles", "fig4_8_labelled_flux", "fig4_10_snapshot",
                 "fig4_11_bounded_layer"):
        assert (out / f"{name}.png").stat().st_size > 10_000
    text = (out / "README.md").read_text()
    assert "quick mode" in text and "| 4.4 | U1 | D*_z by MSD |" in text
    # the page is generated from fits.csv alone: rebuilt from it, it is the same text
    assert {"msd_record", "steady_labelling_record", "wall_seconds"} <= {r["quantity"] for r in rows}
    again = tmp_path / "again"
    diffusion_figures.run(again, quick=True, from_csv=out / "fits.csv")
    assert (again / "README.md").read_text() == text
