"""Reproduction studies: the thesis's studies, and the studies beyond it, one command each
(``granflow reproduce NAME``).

Every study has the same shape. It is a module of this package with

    run(out_dir, quick=False, scheduler=None, n_workers=None, progress=True, log=print, ...)

that runs what the study needs (simulation studies: a sweep on Dask; ``scheduler`` and
``n_workers`` choose the cluster), writes its figures (PNG) and its comparison with the thesis
and with theory (``comparison.md``, or the study's own Markdown table) into ``out_dir``, and
returns one result per run or step, each a dict with a ``status`` ("finished" or "skipped"
when all went well): a list of rows, or a dict keyed by the run's name. ``quick`` is a short
smoke-test version. :data:`STUDIES` names the studies; the command line dispatches through it.
"""
from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Study:
    """One entry of :data:`STUDIES`: ``granflow reproduce NAME`` runs ``MODULE.run``."""

    name: str  #: the command-line name (``granflow reproduce NAME``)
    module: str  #: the module of :mod:`granflow.reproduction` with its ``run``
    description: str  #: one line for ``granflow reproduce --help``
    title: str  #: what it writes, for the closing message
    out_dir: str  #: the default output folder
    #: how an unfinished run is named in the closing message, from its key and its row
    run_label: Callable[[object, dict], str] = lambda key, row: str(key)

    def load(self):
        """The study's module."""
        return importlib.import_module(f"{__name__}.{self.module}")

    def run(self, out_dir=None, **kwargs):
        """Run the study into ``out_dir`` (default :attr:`out_dir`); ``kwargs`` go to its
        ``run`` (``quick``, ``scheduler``, ``n_workers``, ``progress``, ``log``, ...).
        """
        return self.load().run(Path(out_dir or self.out_dir), **kwargs)

    def unfinished(self, results) -> list[str]:
        """The labels of the runs in ``results`` (as ``run`` returns them) that neither
        finished nor were skipped.
        """
        items = results.items() if isinstance(results, dict) else ((None, r) for r in results)
        return [self.run_label(key, row) for key, row in items
                if row.get("status") not in ("finished", "skipped")]


#: every reproduction study, by its command-line name
STUDIES = {s.name: s for s in (
    Study("masstransfer", "masstransfer",
          "thesis ch. 5: Fig. 5.3/5.5 equivalents, two-body and single-particle studies",
          "mass-transfer reproduction", "docs/reproduction/masstransfer"),
    Study("unbounded", "unbounded", "thesis §4.1: U1–U10 against kinetic theory and the thesis",
          "unbounded reproduction", "docs/reproduction/unbounded",
          lambda key, row: row["case"]),
    Study("diffusion-figures", "diffusion_figures",
          "thesis §4.1 Figs. 4.4–4.8, 4.10, 4.11: MSD, VACF, labelling of U1, U10 and BL1",
          "diffusion figures", "docs/reproduction/diffusion-figures",
          lambda key, row: str(key)),
    Study("dense", "dense", "thesis §4.2: DB1–DB14, DG1–DG2 stress PDFs, scalograms, Q6",
          "dense reproduction", "docs/reproduction/dense"),
    Study("contact-times", "contact_times",
          "thesis §2.3, Table 2.1: contact times under gravity, engine roots against closed forms",
          "contact-time table", "docs/reproduction/contact-times", lambda key, row: row["case"]),
    Study("restitution", "restitution",
          "thesis eq. 2.7, Fig. 2.4: the velocity-dependent restitution e(V_n) of the engine",
          "restitution figure", "docs/reproduction/restitution",
          lambda key, row: f"e0={row['e0']:g} V0={row['V0']:g}"),
    Study("wavelets", "wavelets",
          "thesis Figs. 3.6–3.9: the Morlet wavelet, a test signal, scales, white noise",
          "wavelet method figures", "docs/reproduction/wavelets",
          lambda key, row: f"Fig. {row['figure']}"),
    Study("phi-grid", "phi_grid", "beyond the thesis: T*, D* over φ 0.05–0.5 and four e",
          "phi-grid study", "docs/reproduction/phi-grid",
          lambda key, row: f"phi={row['phi']:g} e={row['e']:g}"),
    Study("phase-diagram", "phase_diagram",
          "beyond the thesis: where sheared crystal and fluid coexist (γ × e0 × μ)",
          "phase diagram", "docs/reproduction/phase-diagram",
          lambda key, row: f"gamma={row['gamma']:g} e0={row['e0']:g} mu={row['mu']:g}"),
    Study("segregation", "segregation",
          "beyond the thesis: mixtures sheared under gravity (size × mass ratio), Jenkins–Yoon",
          "segregation study", "docs/reproduction/segregation"),
)}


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


def read_measured(csv_path, columns, text=("case", "run_dir", "status")) -> list[dict]:
    """The measured ``columns`` of each row of a stored comparison.csv: the ``text`` columns as
    strings (empty → None), ``N`` as an int, the rest as floats (empty → None).
    """
    import csv

    with open(csv_path, newline="") as f:
        stored = list(csv.DictReader(f))
    rows = []
    for rec in stored:
        r: dict = {}
        for key in columns:
            v = rec.get(key)
            if key in text:
                r[key] = v or None
            elif v in (None, ""):
                r[key] = None
            else:
                r[key] = int(float(v)) if key == "N" else float(v)
        rows.append(r)
    return rows


def finish(fig, ax, path, xlabel, ylabel, title, legend_size=8):
    """Label, legend and save one study figure (PNG, :func:`granflow.report.figures.save`)."""
    from ..report.figures import save

    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=legend_size)
    ax.set_title(title)
    return save(fig, path)


def sweep_case_files(cases, runs_dir, source: str, scheduler=None, n_workers=None,
                     progress=True, log=print):
    """Write each ``(name, case)`` (a dict in the case-file layout, or TOML text) to
    ``runs_dir/cases/NAME.toml`` and run them all as one sweep (:func:`granflow.sweep.run_sweep`,
    finished runs skipped). Returns the sweep's table, one row per case in the given order.
    """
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
