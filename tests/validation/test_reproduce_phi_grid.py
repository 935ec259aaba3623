"""`granflow reproduce phi-grid --quick`: the φ × e study runs as a sweep and writes its
figures and comparison; even the short runs sit near kinetic theory."""
from __future__ import annotations

import csv

import pytest

from granflow.reproduction.phi_grid import run

pytestmark = pytest.mark.slow


def test_quick_phi_grid_writes_the_comparison(tmp_path):
    rows = run(tmp_path / "out", runs_dir=tmp_path / "runs", quick=True, n_workers=2,
               progress=False, log=lambda m: None)
    assert len(rows) == 4 and all(r["status"] == "finished" for r in rows)
    for name in ("comparison.md", "comparison.csv", "T_star.png", "D_star.png", "D_reduced.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    with open(tmp_path / "out" / "comparison.csv") as f:
        table = {(float(r["phi"]), float(r["e"])): r for r in csv.DictReader(f)}
    sheared = table[(0.3, 0.9)]
    # 1000 spheres, 40 collisions each: T* within 15 % of the CS theory (1.21)
    assert float(sheared["T_star"]) == pytest.approx(float(sheared["T_star_theory_cs"]), rel=0.15)
    elastic = table[(0.1, 1.0)]
    assert elastic["T_star"] == ""  # no shear, no T*
    assert float(elastic["Z"]) == pytest.approx(1.521, rel=0.02)  # Carnahan–Starling
    finite = float(elastic["D_reduced_speedy"]) - float(elastic["yeh_hummer_shift"])
    assert float(elastic["D_reduced_msd"]) == pytest.approx(finite, rel=0.08)
