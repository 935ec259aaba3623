"""The thesis's studies, and the studies beyond it, as one command each (``granflow reproduce``)."""
from __future__ import annotations

import math
from pathlib import Path


def fmt(x, digits: int = 3) -> str:
    """A table cell: floats to ``digits`` significant figures, None and non-finite as "–"."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


def pct(a, b):
    """100 (a/b − 1), or None when either is missing or b is 0."""
    if a is None or b is None or not b:
        return None
    return 100.0 * (a / b - 1.0)


def finish(fig, ax, path, xlabel, ylabel, title, legend_size=8):
    """Label, legend and save one study figure (PNG) through :mod:`granflow.plots`."""
    from .. import plots

    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=legend_size)
    ax.set_title(title)
    return plots._save(fig, path, plots._plt())


def sweep_case_files(cases, runs_dir, source: str, scheduler=None, n_workers=None,
                     progress=True, log=print):
    """Write each ``(name, case)`` (a dict in the case-file layout, or TOML text) to
    ``runs_dir/cases/NAME.toml`` and run them all as one sweep (:func:`granflow.sweep.run_sweep`,
    finished runs skipped). Returns the sweep's table, one row per case in the given order."""
    import tomli_w

    from ..sweep import Grid, run_sweep

    runs_dir = Path(runs_dir)
    case_dir = runs_dir / "cases"
    case_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, case in cases:
        path = case_dir / f"{name}.toml"
        path.write_text(case if isinstance(case, str) else tomli_w.dumps(case))
        paths.append(str(path.resolve()))
    grid = Grid.from_dict({"cases": paths}, source=source)
    return run_sweep(grid, out=runs_dir, scheduler=scheduler, n_workers=n_workers,
                     progress=progress, log=log)
