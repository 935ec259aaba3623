"""Reports and figures.

* :mod:`.figures`     :func:`figure` and :func:`save`, the two helpers every granflow figure is
  made and written with (Agg backend, PNG), and the figures of a run and of its analyses
* :mod:`.run_report`  ``granflow analyse DIR``: ``figures/*.png``, ``analysis.json`` and the
  page ``report.html``
* :mod:`.quantities`  what the page says about each number: the summary keys' definitions,
  the case's parameters, the kinetic-theory comparison and the steady-state rule
* :mod:`.diffusion`   ``granflow analyse DIR --diffusion``: MSD, Green–Kubo and labelling

The names below are loaded on first use, so drawing a figure (``granflow.report.figures``)
does not import the analyses.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

#: public name → the module of this package that defines it
_EXPORTS = {
    "figure": "figures", "save": "figures", "run_figures": "figures",
    "temperature_history": "figures", "profiles_figure": "figures", "rdf_figure": "figures",
    "order_series_figure": "figures", "snapshot_yz": "figures", "velocity_field": "figures",
    "view3d": "figures", "wall_stress_figure": "figures", "stress_pdf_figure": "figures",
    "scalogram_figure": "figures",
    "analyse": "run_report", "write_report": "run_report", "CAPTIONS": "run_report",
    "analyse_diffusion": "diffusion", "msd_figure": "diffusion", "vacf_figure": "diffusion",
}

__all__ = list(_EXPORTS)

if TYPE_CHECKING:
    # ``X as X``: an explicit re-export, the names of ``__all__`` for type checkers.
    from .diffusion import analyse_diffusion as analyse_diffusion
    from .diffusion import msd_figure as msd_figure
    from .diffusion import vacf_figure as vacf_figure
    from .figures import figure as figure
    from .figures import order_series_figure as order_series_figure
    from .figures import profiles_figure as profiles_figure
    from .figures import rdf_figure as rdf_figure
    from .figures import run_figures as run_figures
    from .figures import save as save
    from .figures import scalogram_figure as scalogram_figure
    from .figures import snapshot_yz as snapshot_yz
    from .figures import stress_pdf_figure as stress_pdf_figure
    from .figures import temperature_history as temperature_history
    from .figures import velocity_field as velocity_field
    from .figures import view3d as view3d
    from .figures import wall_stress_figure as wall_stress_figure
    from .run_report import CAPTIONS as CAPTIONS
    from .run_report import analyse as analyse
    from .run_report import write_report as write_report


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
