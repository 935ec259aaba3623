"""`granflow reproduce phase-diagram --quick`: the γ × e0 × μ sweep runs and classifies.

Even two strain units tell the two ends apart: the smooth e0 = 0.9 run keeps its crystal
(DB7-like), the frictional μ = 0.41 one melts it (DB10-like), as thesis §4.2 reports.
"""
from __future__ import annotations

import csv

import pytest

from granflow.reproduction.phase_diagram import run

pytestmark = pytest.mark.slow


def test_quick_phase_diagram(tmp_path):
    rows = run(tmp_path / "out", runs_dir=tmp_path / "runs", quick=True, n_workers=2,
               progress=False, log=lambda m: None)
    assert len(rows) == 4 and all(r["status"] == "finished" for r in rows)
    for name in ("phase_diagram.png", "phase_diagram.csv", "phase_diagram.md"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    with open(tmp_path / "out" / "phase_diagram.csv") as f:
        table = {(float(r["gamma"]), float(r["mu"])): r for r in csv.DictReader(f)}
    assert float(table[(1.0, 0.0)]["q6_end"]) > 0.3
    assert table[(1.0, 0.0)]["phase"] == "coexisting"
    assert float(table[(4.0, 0.41)]["q6_end"]) < float(table[(4.0, 0.0)]["q6_end"]) - 0.2
