"""Failures on an existing cluster (``scheduler=``, as ``--scheduler tcp://HOST:PORT``): invalid
cases, runs that raise on the worker, the CLI exit code, and extending a sweep."""
from __future__ import annotations

import pandas as pd

from granflow.cli import main
from granflow.sweep import run_sweep

from .conftest import TINY_SET, write_grid


def test_invalid_and_raising_runs_are_reported_and_the_others_finish(tmp_path, scheduler):
    """e0 = 1.5 is rejected at expansion: status 'failed', 0 attempts, the ConfigError message, no
    folder. A valid case whose initial file is missing raises on the worker: it is retried once
    (2 attempts), then reported 'failed' with its error, and error.txt holds the traceback. The
    other runs finish."""
    grid = write_grid(tmp_path, 'base = "elastic-demo"\n' + TINY_SET + """
        "initial.file" = "does-not-exist.h5"
        [grid]
        "initial.kind" = ["random", "file"]
        "collision.e0" = [1.0, 1.5]
        """)
    out = tmp_path / "sweep"
    t = run_sweep(grid, out=out, scheduler=scheduler, progress=False)
    t = t.set_index(["initial.kind", "collision.e0"])
    assert t.loc[("random", 1.0), "status"] == "finished"
    for kind in ("random", "file"):
        row = t.loc[(kind, 1.5)]
        assert row["status"] == "failed" and row["attempts"] == 0
        assert row["error"].startswith("ConfigError: [collision] e0 = 1.5: not allowed")
        assert pd.isna(row["run_id"])
    row = t.loc[("file", 1.0)]
    assert row["status"] == "failed" and row["attempts"] == 2
    assert "ConfigError: [initial] file = 'does-not-exist.h5': no such file" in row["error"]
    assert "no such file" in (out / row["run_id"] / "error.txt").read_text()
    assert len(pd.read_csv(out / "sweep.csv")) == 4
    assert len([p for p in out.iterdir() if p.is_dir()]) == 2  # invalid cases get no folder


def test_cli_sweep_extends_a_sweep_and_exits_nonzero_on_failure(tmp_path, scheduler, capsys):
    """`granflow sweep GRID --scheduler ADDR` runs a grid (exit 0); adding a value to the grid
    runs only the new case (the old one is 'skipped'); a grid with a failing case exits 1 and
    prints the failure with its error."""
    body = 'base = "elastic-demo"\n' + TINY_SET + '[grid]\n"particles.phi" = [{}]\n'
    grid = write_grid(tmp_path, body.format("0.1"))
    out = tmp_path / "sweep"
    assert main(["sweep", str(grid), "--out", str(out), "--scheduler", scheduler, "--quiet"]) == 0
    write_grid(tmp_path, body.format("0.1, 0.15"))
    assert main(["sweep", str(grid), "--out", str(out), "--scheduler", scheduler, "--quiet"]) == 0
    t = pd.read_csv(out / "sweep.csv")
    assert list(t["status"]) == ["skipped", "finished"]
    assert list(t["particles.phi"]) == [0.1, 0.15]
    write_grid(tmp_path, body.format("0.1, 0.9"))
    capsys.readouterr()
    assert main(["sweep", str(grid), "--out", str(out), "--scheduler", scheduler, "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "particles.phi=0.9" in err and "[particles] phi = 0.9" in err


def test_interrupted_run_is_resumed_from_its_checkpoint(tmp_path, scheduler):
    """A run folder left with a checkpoint but no summary (an interrupted sweep) is resumed, not
    restarted afresh (a fresh start clears the folder, so a marker file left in it survives only a
    resume), and the finished run includes the interrupted part's wall time."""
    from granflow.simulation import Simulation
    from granflow.sweep import Grid, expand

    grid = write_grid(tmp_path, 'base = "elastic-demo"\n' + TINY_SET.replace("20", "200"))
    (run,) = expand(Grid.load(grid))
    out = tmp_path / "sweep"
    part = Simulation(run.case, out / run.run_id, progress=False).run(max_samples=3)
    assert part["status"] == "interrupted" and not (out / run.run_id / "summary.json").exists()
    (out / run.run_id / "marker.txt").write_text("kept on resume")
    t = run_sweep(grid, out=out, scheduler=scheduler, progress=False)
    assert t.loc[0, "status"] == "finished" and t.loc[0, "attempts"] == 1
    assert t.loc[0, "wall_seconds"] >= part["wall_seconds"]
    assert t.loc[0, "events"] > part["events"]
    assert (out / run.run_id / "summary.json").exists()
    assert (out / run.run_id / "marker.txt").exists()
