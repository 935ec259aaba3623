"""`granflow reproduce unbounded --quick` runs U1–U10 as a sweep and writes its comparison."""
from __future__ import annotations

import csv

import pytest

from granflow.reproduction.unbounded import run

pytestmark = pytest.mark.slow


def test_quick_reproduction_writes_the_comparison(tmp_path):
    rows = run(tmp_path / "out", runs_dir=tmp_path / "runs", quick=True, n_workers=2,
               progress=False, log=lambda m: None)
    assert [r["case"] for r in rows] == [f"U{k}" for k in range(1, 11)]
    assert all(r["status"] == "finished" for r in rows)
    for name in ("comparison.md", "comparison.csv", "T_star.png", "mean_e.png", "D_star.png",
                 "U1_profiles.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    with open(tmp_path / "out" / "comparison.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 10
    # even a short run gets U1's mean e and the MSD D* near the thesis (0.942, 0.765)
    u1 = table[0]
    assert float(u1["mean_e"]) == pytest.approx(0.942, abs=0.003)
    assert float(u1["D_star_msd_z"]) == pytest.approx(0.765, rel=0.15)
