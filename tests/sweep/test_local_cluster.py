"""The default path: ``run_sweep`` starts its own 2-worker LocalCluster, runs a 2×2 grid of tiny
cases, writes the table, and a re-run skips everything."""
from __future__ import annotations

import json
import time

import pandas as pd

from granflow.sweep import run_sweep

from .conftest import TINY_SET, write_grid

GRID = 'base = "elastic-demo"\n' + TINY_SET + """
[grid]
"particles.phi" = [0.1, 0.2]
"collision.e0" = [1.0, 0.9]
"""


def test_sweep_on_local_cluster_then_rerun_skips(tmp_path):
    """4 run folders named by config_id, each with a summary.json of that config_id; sweep.csv and
    sweep.parquet hold 4 rows whose grid columns match the grid and whose collision rate Z rises
    with phi at each e0. A second sweep recomputes nothing: every row is 'skipped', no
    summary.json is rewritten, and it takes seconds (no cluster is started)."""
    grid = write_grid(tmp_path, GRID)
    out = tmp_path / "sweep"
    table = run_sweep(grid, out=out, n_workers=2, progress=False)

    assert list(table["status"]) == ["finished"] * 4
    dirs = sorted(p for p in out.iterdir() if p.is_dir())
    assert [d.name for d in dirs] == sorted(table["run_id"])
    for d in dirs:
        assert json.loads((d / "summary.json").read_text())["config_id"] == d.name
    for table_file in (pd.read_csv(out / "sweep.csv"), pd.read_parquet(out / "sweep.parquet")):
        assert len(table_file) == 4
        assert list(table_file["particles.phi"]) == [0.1, 0.1, 0.2, 0.2]
        assert list(table_file["collision.e0"]) == [1.0, 0.9, 1.0, 0.9]
        assert list(table_file["phi"]) == [0.1, 0.1, 0.2, 0.2]  # the summary agrees
        assert list(table_file["N"]) == [200] * 4
    for e0 in (1.0, 0.9):
        z = table[table["collision.e0"] == e0].sort_values("particles.phi")["Z"].to_numpy()
        assert z[1] > z[0], (e0, z)

    mtimes = {d.name: (d / "summary.json").stat().st_mtime_ns for d in dirs}
    t0 = time.perf_counter()
    again = run_sweep(grid, out=out, n_workers=2, progress=False)
    assert time.perf_counter() - t0 < 5.0
    assert list(again["status"]) == ["skipped"] * 4
    assert {d.name: (d / "summary.json").stat().st_mtime_ns for d in dirs} == mtimes
    pd.testing.assert_series_equal(again["Z"], table["Z"])
