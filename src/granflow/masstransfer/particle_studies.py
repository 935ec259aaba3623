"""Parameter studies of the single char particle: Thiele modulus, order, the dead core of m < 1,
Sherwood number, eccentricity, conversion versus time, and the convergence study.  Each writes PNG
figures and a JSON table into an output folder (``docs/reproduction/masstransfer/`` by default from the CLI).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from . import plots
from .convergence import convergence_table
from .conversion import AshLayer, Elutriation, RandomPoreLaw, march_conversion, shrinking_core_times
from .particle import ParticleProblem, ParticleSolver, solve_particle
from .radial import dead_core_onset, sphere_order_m, zero_order_dead_core

__all__ = ["STUDIES", "run_study", "run_studies", "save_table", "conversion_variants_table",
           "write_conversion_variants", "VARIANT_CASE"]


def save_table(out: Path, name: str, data: dict):
    """Write a study's numbers ``data`` as ``out/NAME.json``."""
    (out / f"{name}.json").write_text(json.dumps(data, indent=2, default=float))


def study_thiele(out: Path, n_elements: int = 32):
    phis = np.geomspace(0.1, 50, 14)
    curves: dict[str, Any] = {}
    data: dict[str, Any] = {"thiele_volume_surface": phis.tolist()}
    for shape, e in (("sphere", 0.0), ("prolate", 0.8), ("oblate", 0.8), ("prolate", 0.95), ("oblate", 0.95)):
        eta = [solve_particle(ParticleProblem.from_groups(shape, e, f, 1, None,
                                                          thiele_length="volume_surface",
                                                          n_elements=n_elements)).eta for f in phis]
        curves[f"{shape} e={e}"] = eta
        data[f"{shape}_{e}"] = eta
    curves["1/Phi_L"] = 1.0 / phis
    plots.family_figure(phis, curves, "Thiele modulus Phi_L (L = V_p/S_p)", "effectiveness factor eta",
                        out / "eta_vs_thiele.png", logx=True, logy=True, title="first order, no film")
    save_table(out, "eta_vs_thiele", data)


def _bem_eta_order(phi_g: float, m: float, n_elements: int) -> float:
    """eta of the BEM domain-integral solver for the sphere at generalised modulus ``phi_g``
    (L = V/S), or NaN where its answer is not usable: a computed C below zero anywhere (the
    solver clips C^m but does not follow a dead-core boundary) or Newton not converged.
    """
    prob = ParticleProblem.from_groups("sphere", 0.0, phi_g, m, None, generalised=True,
                                       thiele_length="volume_surface", n_elements=n_elements)
    maxit = 50
    sol = ParticleSolver(prob).solve(maxit=maxit)
    if sol.u_domain is not None and (np.min(sol.u_domain) < 0 or sol.newton_iterations >= maxit):
        return float("nan")
    return sol.eta


def _radius_thiele(phi_g, m):
    """Radius-based Phi_R = R sqrt(k C_s^(m-1)/D_e) of a sphere at the generalised modulus
    Phi_g = (R/3) sqrt((m+1) k C_s^(m-1)/(2 D_e)): Phi_R = 3 Phi_g sqrt(2/(m+1)).
    """
    return 3.0 * np.asarray(phi_g, float) * np.sqrt(2.0 / (m + 1.0))


def study_order(out: Path, n_elements: int = 20):
    """eta of the sphere (no film) against the generalised modulus for m = 0, 0.5, 1, 2.

    The curves are the radial solution with its dead core (:mod:`.radial`, exact for a sphere);
    the markers are the BEM domain-integral solver, shown where its C stays >= 0 (it has no
    dead core). The JSON holds both, and the dead-core radius.
    """
    phis = np.array([0.3, 1.0, 2.0, 3.0, 5.0])
    dense = np.linspace(0.05, 5.0, 100)
    data: dict[str, Any] = {"thiele_generalised": phis.tolist(),
                            "note": "m_*: radial solution (dead core resolved); m_*_bem: BEM, NaN where "
                                    "its C < 0 or Newton did not converge"}
    curves = {}
    for m in (0.0, 0.5, 1.0, 2.0):
        radial = [sphere_order_m(f, m) for f in _radius_thiele(phis, m)]
        data[f"m_{m}"] = [r.eta for r in radial]
        data[f"m_{m}_dead_core_radius"] = [r.x_c for r in radial]
        data[f"m_{m}_bem"] = [_bem_eta_order(f, m, n_elements) for f in phis]
        onset = dead_core_onset(m)
        curves[m] = {"radial": [sphere_order_m(f, m).eta for f in _radius_thiele(dense, m)],
                     "bem": data[f"m_{m}_bem"],
                     "onset": None if not np.isfinite(onset) else
                     (onset / 3.0 * np.sqrt((m + 1.0) / 2.0), sphere_order_m(onset, m).eta)}
    plots.order_figure(dense, phis, curves, out / "eta_vs_order.png")
    save_table(out, "eta_vs_order", data)


def study_dead_core(out: Path):
    """Dead core of a sphere for m < 1 (docs/physics.md §11.1, eqs. 11.1.13–11.1.16): eta and the
    core radius x_c against the radius-based Phi_R for m = 0, 0.25, 0.5, 0.75 (and m = 1, no core),
    with the zero-order closed form as a check. Writes ``dead_core.png`` and ``dead_core.json``.
    """
    phis = np.geomspace(0.5, 100.0, 121)
    data: dict[str, Any] = {"thiele_radius": phis.tolist()}
    for m in (0.0, 0.25, 0.5, 0.75, 1.0):
        sols = [sphere_order_m(f, m) for f in phis]
        data[f"m_{m}"] = {"eta": [s.eta for s in sols], "x_c": [s.x_c for s in sols],
                          "onset": dead_core_onset(m)}
    check = phis[::6]
    closed = [zero_order_dead_core(f) for f in check]
    data["zero_order_closed_form"] = {"thiele_radius": check.tolist(), "x_c": [c[0] for c in closed],
                                      "eta": [c[1] for c in closed]}
    plots.dead_core_figure(data, out / "dead_core.png")
    save_table(out, "dead_core", data)


def _eta_or_nan(prob_kw):
    try:
        return solve_particle(ParticleProblem.from_groups(**prob_kw)).eta
    except ValueError:  # e.g. the nominal shell would cut through an elongated particle
        return float("nan")


def study_sherwood(out: Path, n_elements: int = 32):
    shs = np.array([2.0, 2.5, 3.0, 4.0, 6.0, 10.0, 20.0])
    curves: dict[str, Any] = {}
    data: dict[str, Any] = {"sherwood_nominal": shs.tolist()}
    for shape, e in (("sphere", 0.0), ("prolate", 0.9), ("oblate", 0.9)):
        for phi in (1.0, 5.0):
            eta = [_eta_or_nan(dict(shape=shape, eccentricity=e, thiele=phi, order=1, sherwood=s,
                                    diffusivity_ratio=1.0, n_elements=n_elements)) for s in shs]
            curves[f"{shape} e={e} Phi={phi}"] = eta
            data[f"{shape}_{e}_phi{phi}"] = eta
    plots.family_figure(shs, curves, "nominal Sherwood number (shell) Sh", "overall eta",
                        out / "eta_vs_sherwood.png", logx=True, title="first order, D_e/D_b = 1")
    save_table(out, "eta_vs_sherwood", data)


def study_eccentricity(out: Path, n_elements: int = 40):
    es = np.array([0.0, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99])
    curves: dict[str, Any] = {}
    data: dict[str, Any] = {"eccentricity": es.tolist()}
    for shape in ("prolate", "oblate"):
        for phi in (1.0, 5.0):
            eta = [solve_particle(ParticleProblem.from_groups(shape, e, phi, 1, 2.0, 1.0,
                                                              n_elements=n_elements)).eta
                   for e in es]
            curves[f"{shape} Phi_R={phi}"] = eta
            data[f"{shape}_phi{phi}"] = eta
    plots.family_figure(es, curves, "eccentricity e", "overall eta (Sh = 2, D_e/D_b = 1)",
                        out / "eta_vs_eccentricity.png")
    save_table(out, "eta_vs_eccentricity", data)
    # concentration maps of two representative cases
    for shape in ("prolate", "oblate"):
        sol = solve_particle(ParticleProblem.from_groups(shape, 0.9, 3.0, 1, 4.0, 1.0, n_elements=n_elements))
        plots.concentration_map(sol, out / f"map_{shape}_e0.9_phi3_sh4.png")
        plots.profiles_figure(sol, out / f"profiles_{shape}_e0.9_phi3_sh4.png")


def _conversion_runs(cases, law, n_elements, data):
    """March the conversion of each ``(shape, e, phi, label, key)`` case (Sh=2, first order);
    record each history in ``data[key]`` and return the histories and their labels.
    """
    hs, labels = [], []
    for shape, e, phi, label, key in cases:
        h = march_conversion(ParticleProblem.from_groups(shape, e, phi, 1, 2.0, 1.0, n_elements=n_elements,
                                                         domain_nt=20), law, dx_step=0.04)
        hs.append(h)
        labels.append(label)
        data[key] = {"tau": h.tau.tolist(), "X": h.X_mean.tolist(), "burnout": h.burnout_tau}
    return hs, labels


def study_conversion(out: Path, n_elements: int = 12):
    law = RandomPoreLaw(4.0)
    data: dict[str, Any] = {}
    hs, labels = _conversion_runs([("sphere", 0.0, phi, f"sphere Phi={phi}", f"sphere_phi{phi}")
                                   for phi in (0.1, 1.0, 3.0, 6.0)], law, n_elements, data)
    plots.conversion_figure(hs, labels, out / "conversion_vs_thiele.png", "random pore psi=4, Sh=2")
    plots.conversion_profiles_figure(hs[2], out / "conversion_profiles_sphere_phi3.png")
    hs, labels = _conversion_runs([(shape, e, 3.0, f"{shape} e={e}", f"{shape}_{e}_phi3")
                                   for shape, e in (("sphere", 0.0), ("prolate", 0.8), ("prolate", 0.95),
                                                    ("oblate", 0.8), ("oblate", 0.95))],
                                   law, n_elements, data)
    plots.conversion_figure(hs, labels, out / "conversion_vs_eccentricity.png", "Phi_R=3, psi=4, Sh=2")
    plots.conversion_profiles_figure(hs[2], out / "conversion_profiles_prolate_e0.95_phi3.png")
    save_table(out, "conversion", data)


#: The conversion-law comparison: the conversion study's sphere at Phi_R = 3 (first order, Sh = 2,
#: D_e/D_b = 1), its random-pore history (psi = 4) beside the two shrinking-core laws with a porous
#: core; the ash shell's diffusivity D_ash/D_e.  (With D_ash = D_b and Sh = 2 the ash shell and the
#: film add up to the film of the bare core, so the two laws would coincide: docs/physics.md §11.4.)
VARIANT_CASE: dict[str, Any] = {"thiele": 3.0, "sherwood": 2.0, "diffusivity_ratio": 1.0, "psi": 4.0,
                                "ash_diffusivity": 0.25, "random_pore_key": "sphere_phi3.0"}
#: relative tolerance of the shrinking-core march against the closed forms
VARIANT_TOL = 1e-3


def _limit_cases():
    """(label, problem groups, law, closed-form function of X -> (tau, tau_limit)) of each limit."""
    inf = float("inf")

    def closed(phi, bi=inf, dash=inf, elu=False, part=None):
        def f(X):
            names = ("reaction", "film", "ash")
            parts = dict(zip(names, shrinking_core_times(X, phi, bi, dash, elu), strict=True))
            tot = parts[part] if part else sum(parts.values())
            full = dict(zip(names, shrinking_core_times(1.0, phi, bi, dash, elu), strict=True))
            return tot, float(full[part] if part else sum(full.values()))
        return f

    bi_small = 1e-6  # Sh = 2, D_e/D_b = 1e6
    return [
        ("ash-layer diffusion: 1 - 3(1-X)^(2/3) + 2(1-X)", (1.0, None, 1.0), AshLayer(1e-7, "front"),
         closed(1.0, dash=1e-7, part="ash")),
        ("reaction, shrinking core: 1 - (1-X)^(1/3)", (2.0, None, 1.0), AshLayer(inf, "front"),
         closed(2.0, part="reaction")),
        ("reaction, shrinking particle: 1 - (1-X)^(1/3)", (2.0, None, 1.0), Elutriation("front"),
         closed(2.0, elu=True, part="reaction")),
        ("film, constant size: X", (1.0, 2.0, 1.0 / bi_small), AshLayer(inf, "front"),
         closed(1.0, bi=bi_small, part="film")),
        ("film, shrinking particle (Stokes): 1 - (1-X)^(2/3)", (1.0, 2.0, 1.0 / bi_small),
         Elutriation("front"),
         closed(1.0, bi=bi_small, elu=True, part="film")),
        ("mixed, ash layer: sum of the three times", (3.0, 4.0, 2.0), AshLayer(0.3, "front"),
         closed(3.0, bi=1.0, dash=0.3)),
        ("mixed, shrinking particle: sum of the two times", (3.0, 4.0, 2.0), Elutriation("front"),
         closed(3.0, bi=1.0, elu=True)),
        ("porous core at Phi = 1e4: 1 - (1-X)^(1/3)", (1e4, None, 1.0), AshLayer(inf, "porous"),
         closed(1e4, part="reaction")),
    ]


def conversion_variants_table(random_pore: dict) -> dict:
    """The numbers of the conversion-law comparison: the random-pore history ``random_pore``
    (``tau``, ``X``, ``burnout`` of the conversion study's :data:`VARIANT_CASE` run), the ash-layer and
    elutriation histories of the same sphere, and the shrinking-core march in each controlling limit
    against the closed forms of Levenspiel (1999, ch. 25); docs/physics.md §11.4.
    """
    c = VARIANT_CASE
    prob = ParticleProblem.from_groups("sphere", 0.0, c["thiele"], 1, c["sherwood"], c["diffusivity_ratio"])
    curves = {f"random pore psi={c['psi']:g} (BEM)": {k: random_pore[k] for k in ("tau", "X", "burnout")}}
    for label, law in ((f"ash layer D_ash/D_e={c['ash_diffusivity']:g}", AshLayer(c["ash_diffusivity"])),
                       ("elutriation", Elutriation())):
        h = march_conversion(prob, law, dx_step=0.01)
        curves[label] = {"tau": h.tau.tolist(), "X": h.X_mean.tolist(), "burnout": h.burnout_tau}
    limits = {}
    for label, (phi, sh, ratio), law, fn in _limit_cases():
        h = march_conversion(ParticleProblem.from_groups("sphere", 0.0, phi, 1, sh, ratio), law, dx_step=0.02)
        tau_cf, tau_lim = fn(h.X_mean)
        err = float(np.max(np.abs(h.tau[1:] / tau_cf[1:] - 1.0)))
        limits[label] = {"X": h.X_mean.tolist(), "tau_ratio": (h.tau / tau_lim).tolist(),
                         "closed_form": (tau_cf / tau_lim).tolist(), "tau_limit": tau_lim,
                         "max_rel_error": err}
    # identity: an ash shell of D_ash = D_b inside an Sh = 2 film is the bare core's Sh = 2 film
    same = ParticleProblem.from_groups("sphere", 0.0, c["thiele"], 1, 2.0, 1.0)
    ha = march_conversion(same, AshLayer(1.0), dx_step=0.05)
    he = march_conversion(same, Elutriation(), dx_step=0.05)
    identity = float(np.max(np.abs(ha.tau[1:] / he.tau[1:] - 1.0)))
    return {"case": dict(c), "x_end": 0.99, "tolerance": VARIANT_TOL, "curves": curves, "limits": limits,
            "identity_ash_Db_vs_elutriation_Sh2": identity}


def _variants_page(data: dict) -> str:
    c = data["case"]
    curves = data["curves"]
    L = ["# Conversion of a char sphere: random pore, ash layer, elutriation\n",
         "Generated by `granflow masstransfer study conversion_variants` from "
         "[conversion_variants.json](conversion_variants.json) (the random-pore history from the "
         "conversion study's [conversion.json](conversion.json)). Models: docs/physics.md §11.1 "
         "(random pore) and §11.4 (ash layer, elutriation). Figure: "
         "[conversion_variants.png](conversion_variants.png).\n",
         f"Sphere, first order, Phi_R = {c['thiele']:g}, Sh = {c['sherwood']:g}, "
         f"D_e/D_b = {c['diffusivity_ratio']:g}; random pore psi = {c['psi']:g}; ash shell "
         f"D_ash/D_e = {c['ash_diffusivity']:g}; the shrinking-core laws with a porous core. "
         "Times tau = t M_C k C_b/rho_C0; burn-out at mean conversion "
         f"{data['x_end']:g}.\n",
         "| law | burn-out tau_b | tau at X = 0.5 |", "|---|---|---|"]
    for lab, cv in curves.items():
        t50 = float(np.interp(0.5, cv["X"], cv["tau"]))
        L.append(f"| {lab} | {cv['burnout']:.4f} | {t50:.4f} |")
    L += ["", "## Shrinking-core march against the closed forms (Levenspiel 1999, ch. 25)\n",
          "Sharp reaction front unless stated; each row is the largest relative difference of tau(X) "
          f"over X = 0.02 ... 0.99 from the closed form. Tolerance {data['tolerance']:g}.\n",
          "| limit | tau_limit | max rel. error | within |", "|---|---|---|---|"]
    for lab, lim in data["limits"].items():
        ok = "yes" if lim["max_rel_error"] <= data["tolerance"] else "no"
        L.append(f"| {lab} | {lim['tau_limit']:.6g} | {lim['max_rel_error']:.1e} | {ok} |")
    L += ["", "An ash shell with D_ash = D_b inside an Sh = 2 film adds up to the Sh = 2 film of the bare "
          "core, so the ash-layer and elutriation laws coincide there: largest relative difference "
          f"{data['identity_ash_Db_vs_elutriation_Sh2']:.1e}.", ""]
    return "\n".join(L)


def write_conversion_variants(out: Path, data: dict) -> list:
    """Write ``conversion_variants.json``, ``conversion_variants.png`` and ``conversion_variants.md``
    into ``out`` from the table ``data`` of :func:`conversion_variants_table`; return the paths.
    """
    c = data["case"]
    save_table(out, "conversion_variants", data)
    limits = {k.split(":")[0]: v for k, v in data["limits"].items()}
    fig = plots.conversion_variants_figure(
        data["curves"], limits, out / "conversion_variants.png",
        f"sphere Phi_R={c['thiele']:g}, Sh={c['sherwood']:g}, first order")
    page = out / "conversion_variants.md"
    page.write_text(_variants_page(data))
    return [out / "conversion_variants.json", fig, page]


def study_conversion_variants(out: Path, from_json: bool = False):
    """The conversion-law comparison from the conversion study's ``conversion.json`` in ``out``;
    ``from_json`` rebuilds the figure and page from ``conversion_variants.json`` instead.
    """
    if from_json:
        data = json.loads((out / "conversion_variants.json").read_text())
    else:
        conv = json.loads((out / "conversion.json").read_text())
        data = conversion_variants_table(conv[VARIANT_CASE["random_pore_key"]])
    return write_conversion_variants(out, data)


def study_convergence(out: Path):
    table = convergence_table((4, 8, 16, 32, 64))
    plots.convergence_figure(table, out / "convergence.png")
    save_table(out, "convergence", table)


STUDIES = {
    "thiele": study_thiele,
    "order": study_order,
    "dead_core": study_dead_core,
    "sherwood": study_sherwood,
    "eccentricity": study_eccentricity,
    "conversion": study_conversion,
    "conversion_variants": study_conversion_variants,
    "convergence": study_convergence,
}


def run_studies(studies: dict, name: str, out) -> list:
    """Run the study ``name`` of ``studies`` (or every one for ``"all"``) into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from ..progress import Progress

    names = list(studies) if name == "all" else [name]
    bar = Progress(f"mass-transfer study {name}")
    for k, n in enumerate(names):
        bar.update(k / len(names), f"{n} ({k + 1} of {len(names)})")
        studies[n](out)
    bar.close(f"{len(names)} studies into {out}")
    return names


def run_study(name: str, out) -> list:
    """Run the single-particle study ``name`` of :data:`STUDIES` (or every one for ``"all"``)
    into ``out``; return the names run.
    """
    return run_studies(STUDIES, name, out)
