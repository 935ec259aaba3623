"""The DG1 settling row of the dense study's table: the bottom region's first Q6 above 0.3, in
the 100 Hz early window if it orders there, else in the whole run (later, so disagreeing)."""
from __future__ import annotations

import numpy as np

from granflow.reproduction.dense_report import thesis_rows

GAMMA = 13.0


def _run(t_end, t_order, dt):
    t = np.arange(0.0, t_end + 1e-12, dt)
    q = np.where(t >= t_order, 0.45, 0.05)
    return {"q6_bottom": q.tolist(), "q6_times": t.tolist(), "gamma": GAMMA}


def _row(now):
    return next(r for r in thesis_rows(now, {}) if r["quantity"].startswith("DG1: the crystal"))


def test_a_bed_that_orders_early_agrees():
    row = _row({"DG1-early": _run(0.5, 0.2, 0.01), "DG1": _run(1.5, 0.2, 0.1)})
    assert row["now"] == "t* = 2.6" and row["verdict"] == "agrees"


def test_a_bed_that_orders_after_the_window_is_reported_with_its_time():
    row = _row({"DG1-early": _run(0.5, 9.0, 0.01), "DG1": _run(1.5, 1.2, 0.1)})
    assert row["now"].startswith("t* = 15.6 (not in the first 6.5") and row["verdict"] == "disagrees"


def test_a_bed_that_never_orders_says_so():
    row = _row({"DG1-early": _run(0.5, 9.0, 0.01), "DG1": _run(1.5, 9.0, 0.1)})
    assert row["now"].startswith("never") and row["verdict"] == "disagrees"
