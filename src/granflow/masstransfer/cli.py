"""granflow masstransfer: steady diffusion and reaction around axisymmetric particles, solved
with boundary elements.

Commands
--------
particle      one porous char particle (sphere or spheroid) with a reaction of order m inside
              and an external film: effectiveness factor, Sherwood number, summary.json and
              figures (concentration map, surface profiles; the conversion X(t) with --conversion)
capacitance   capacitance and Sherwood number of an absorbing spheroid in an unbounded medium
study         parameter studies of the single particle (thiele, order, dead_core, sherwood,
              eccentricity, conversion, conversion_variants, convergence, or all): PNG figures
              and JSON tables
twobody       two coaxial spheroids, each active (absorbing, C = 0) or inert (no flux): local
              and average Sherwood number of the active body
dispersivity  fluid dispersivity D/D_m of a sheared suspension (our reconstruction of the model
              of docs/physics.md §11.3), optionally as contour maps over phi and Re Sc

The whole mass-transfer reproduction (thesis Fig. 5.3 and 5.5 equivalents, the studies and
comparison.md) is `granflow reproduce masstransfer`.

Also runs standalone: python -m granflow.masstransfer.cli particle --shape prolate ...
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

__all__ = ["add_parser", "handle", "main"]


def _particle_args(p):
    p.add_argument("--shape", choices=["sphere", "prolate", "oblate"], default="sphere",
                   help="particle shape (spheroids of equal volume; default sphere)")
    p.add_argument("--eccentricity", type=float, default=0.0, help="0 <= e <= 0.99")
    p.add_argument("--thiele", type=float, default=1.0, help="Thiele modulus Phi = L sqrt(k C_b^(m-1)/D_e)")
    p.add_argument("--thiele-length", choices=["radius", "volume_surface"], default="radius",
                   help="L = volume-equivalent radius (default) or V_p/S_p")
    p.add_argument("--generalised", action="store_true",
                   help="use the Aris-Bischoff modulus sqrt((m+1)/2) Phi")
    p.add_argument("--order", type=float, default=1.0, help="reaction order m >= 0")
    p.add_argument("--sherwood", type=float, default=2.0,
                   help="nominal shell Sherwood number (2 = unbounded medium, 0 = no external resistance)")
    p.add_argument("--diffusivity-ratio", type=float, default=1.0, help="D_e / D_b")
    p.add_argument("--elements", type=int, default=40, help="quadratic elements on the particle")
    p.add_argument("--outer-elements", type=int, default=16,
                   help="quadratic elements on the outer sphere of the boundary layer")


def add_parser(subparsers):
    """Add the ``masstransfer`` sub-command (with its own sub-commands) to an argparse subparsers."""
    mt = subparsers.add_parser("masstransfer",
                               help="boundary elements: char particles, two coaxial bodies, dispersivity",
                               description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = mt.add_subparsers(dest="mt_command", required=True)

    p = sub.add_parser("particle", help="solve one char particle and write summary + figures")
    _particle_args(p)
    p.add_argument("--out", default="runs/masstransfer/particle", help="output folder")
    p.add_argument("--no-figures", action="store_true", help="write summary.json only")
    p.add_argument("--conversion", action="store_true", help="also march the conversion X(t)")
    p.add_argument("--psi", type=float, default=4.0, help="random-pore structural parameter")
    p.add_argument("--law", choices=["random-pore", "ash-layer", "elutriation"], default="random-pore",
                   help="conversion law: random pore in the fixed particle (BEM march), or a shrinking "
                        "core that keeps its ash as a shell or sheds it (sphere, first order; "
                        "docs/physics.md §11.4)")
    p.add_argument("--ash-diffusivity", type=float, default=1.0,
                   help="ash-layer law: the ash shell's D_ash/D_e")
    p.add_argument("--x-end", type=float, default=0.99, help="mean conversion that ends the march (burn-out)")

    c = sub.add_parser("capacitance",
                       help="capacitance / Sh_eq of an absorbing spheroid in an unbounded medium")
    c.add_argument("--shape", choices=["sphere", "prolate", "oblate"], default="prolate",
                   help="body shape (default prolate)")
    c.add_argument("--eccentricity", type=float, default=0.8, help="0 <= e <= 0.99")
    c.add_argument("--elements", type=int, default=40, help="quadratic elements on the body")

    s = sub.add_parser("study", help="parameter studies -> PNG + JSON")
    s.add_argument("name", choices=["thiele", "order", "dead_core", "sherwood", "eccentricity",
                                   "conversion", "conversion_variants", "convergence", "all"],
                   help="which study: effectiveness against the Thiele modulus, the reaction "
                        "order, the Sherwood number or the eccentricity; the dead core of orders "
                        "m < 1 in a sphere; conversion histories; random pore against the ash-layer "
                        "and elutriation laws (reads conversion.json); element convergence; or all")
    s.add_argument("--out", default="docs/reproduction/masstransfer",
                   help="folder for the PNG figures and JSON tables")
    tb = sub.add_parser("twobody", help="two coaxial spheroids, active/inert: local and average Sh")
    tb.add_argument("--distance", type=float, default=4.0, help="centre distance / R_eq")
    tb.add_argument("--shape1", choices=["sphere", "prolate", "oblate"], default="sphere", help="active body")
    tb.add_argument("--e1", type=float, default=0.0, help="eccentricity of the active body")
    tb.add_argument("--shape2", choices=["sphere", "prolate", "oblate"], default="sphere", help="neighbour")
    tb.add_argument("--e2", type=float, default=0.0, help="eccentricity of the neighbour")
    tb.add_argument("--neighbour", choices=["active", "inert"], default="active",
                    help="the neighbour absorbs too (C = 0) or is inert (zero flux)")
    tb.add_argument("--method", choices=["elements", "wavelets"], default="elements",
                    help="quadratic-element collocation or multiwavelet Galerkin")
    tb.add_argument("--elements", type=int, default=32, help="quadratic elements per body (elements)")
    tb.add_argument("--order", type=int, default=4, help="multiwavelet order k (wavelets)")
    tb.add_argument("--levels", type=int, default=3, help="multiwavelet levels J (wavelets)")
    tb.add_argument("--out", default=None, help="folder for summary.json and figures")
    tb.add_argument("--no-figures", action="store_true", help="write summary.json only")

    d = sub.add_parser("dispersivity",
                       help="fluid dispersivity D/D_m (our reconstruction, docs/physics.md §11.3)")
    d.add_argument("--phi", type=float, nargs="+", default=[0.3],
                   help="solid fractions of the suspension")
    d.add_argument("--re-sc", type=float, nargs="+", default=[100.0], help="Re Sc = sigma^2 gamma / D_m")
    d.add_argument("--B", type=float, default=0.02, help="B = 2 sigma^2 gamma/(18 nu_f)")
    d.add_argument("--rho-f", type=float, default=1.2, help="fluid density [kg/m³]")
    d.add_argument("--rho-p", type=float, default=2450.0, help="particle density [kg/m³]")
    d.add_argument("--e", type=float, default=0.8, help="coefficient of restitution")
    d.add_argument("--g0", default="cs", help="radial distribution model (cs, goldshtein, ...)")
    d.add_argument("--tortuosity", choices=["maxwell", "weissberg", "none"], default="maxwell",
                   help="bulk-diffusion factor 1/τ_f of the fluid phase (docs/physics.md §11.3)")
    d.add_argument("--map", default=None, help="also write the Fig. 5.5 contour maps into this folder")

    mt.set_defaults(func=handle)
    return mt


def _problem(args):
    from .particle import ParticleProblem

    sh = None if args.sherwood in (None, 0.0) else args.sherwood
    return ParticleProblem.from_groups(args.shape, args.eccentricity, args.thiele, args.order, sh,
                                       args.diffusivity_ratio, thiele_length=args.thiele_length,
                                       generalised=args.generalised, n_elements=args.elements,
                                       n_outer=args.outer_elements)


def _cmd_particle(args) -> int:
    from . import plots
    from .particle import ParticleSolver

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    prob = _problem(args)
    t0 = time.perf_counter()
    solver = ParticleSolver(prob)
    sol = solver.solve()
    elapsed = time.perf_counter() - t0
    summary = sol.summary()
    summary["solve_seconds"] = elapsed
    files = []
    if not args.no_figures:
        files.append(plots.concentration_map(sol, out / "concentration_map.png"))
        files.append(plots.profiles_figure(sol, out / "profiles.png"))
    if args.conversion:
        from .conversion import AshLayer, Elutriation, RandomPoreLaw, march_conversion

        law: RandomPoreLaw | AshLayer | Elutriation
        if args.law == "ash-layer":
            law, desc = AshLayer(args.ash_diffusivity), {"law": "ash layer (shrinking core)",
                                                         "ash_diffusivity": args.ash_diffusivity}
        elif args.law == "elutriation":
            law, desc = Elutriation(), {"law": "elutriation (shrinking particle)"}
        else:
            law = RandomPoreLaw(args.psi)
            desc = {"law": "random pore (Bhatia & Perlmutter 1980)", "psi": args.psi}
        h = march_conversion(prob, law, x_end=args.x_end)
        summary["conversion"] = {**desc, "burnout_tau": h.burnout_tau, "x_end": args.x_end,
                                 "tau": h.tau.tolist(), "X_mean": h.X_mean.tolist()}
        if not args.no_figures:
            files.append(plots.conversion_figure([h], [f"{prob.body.kind} e={prob.body.eccentricity:.2f}"],
                                                 out / "conversion.png"))
            if h.solver is not None:
                files.append(plots.conversion_profiles_figure(h, out / "conversion_profiles.png"))
    summary["figures"] = [str(f) for f in files]
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    sh = "n/a" if sol.sherwood is None else f"{sol.sherwood:.6f}"
    print(f"{prob.body.kind} e={prob.body.eccentricity:.3f} Phi_R={prob.thiele('radius'):.4g} "
          f"m={prob.order:g}: "
          f"eta={sol.eta:.6f} eta_internal={sol.eta_internal:.6f} Sh={sh} ({elapsed:.2f} s) -> {out}")
    return 0


def _cmd_capacitance(args) -> int:
    from .exterior import sherwood_active
    from .geometry import make_particle

    body = make_particle(args.shape, args.eccentricity)
    cap, sh = sherwood_active(body, args.elements)
    print(json.dumps({"shape": body.kind, "eccentricity": body.eccentricity, "capacitance": cap,
                      "capacitance_exact": body.capacitance, "sherwood_eq": sh}, indent=2))
    return 0


def _cmd_study(args) -> int:
    from .particle_studies import run_study

    done = run_study(args.name, args.out)
    print(f"wrote studies {', '.join(done)} to {args.out}")
    return 0


def _cmd_twobody(args) -> int:
    import numpy as np

    from .twobody import coaxial_pair, solve_coaxial

    prob = coaxial_pair(args.distance, args.shape1, args.e1, args.shape2, args.e2, args.neighbour == "active")
    sol = solve_coaxial(prob, args.method, n_elements=args.elements, order=args.order, levels=args.levels)
    summary = sol.summary()
    summary.pop("wavelet_coefficients", None)
    theta = np.linspace(0.0, np.pi, 91)
    summary["theta"] = theta.tolist()
    summary["sherwood_local"] = {str(i): sol.sherwood_local(i, theta).tolist()
                                 for i, b in enumerate(prob.bodies) if b.active}
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        if not args.no_figures:
            from .plots import twobody_figures

            summary["figures"] = [str(f) for f in twobody_figures(sol, out)]
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    b0 = summary["bodies"][0]
    print(f"{args.shape1} e={args.e1:g} (active) + {args.shape2} e={args.e2:g} ({args.neighbour}) "
          f"at l={args.distance:g}: "
          f"Sh_avg={b0['sherwood_average']:.6f} Sh(0)={b0['sherwood_theta_0']:.5f} "
          f"Sh(pi/2)={b0['sherwood_theta_half_pi']:.5f} Sh(pi)={b0['sherwood_theta_pi']:.5f} "
          f"Q={b0['total_flux']:.6f} [{sol.method}, {sol.n_unknowns} unknowns, {sol.seconds:.2f} s]"
          + (f" -> {args.out}" if args.out else ""))
    return 0


def _cmd_dispersivity(args) -> int:
    import numpy as np

    from .dispersivity import DispersivityModel, energy_balance_residual

    m = DispersivityModel(args.B, args.rho_f, args.rho_p, args.e, args.g0, args.tortuosity)
    rows = []
    for phi in args.phi:
        T = float(m.temperature(phi))
        for pe in args.re_sc:
            rows.append({"phi": phi, "re_sc": pe, "D_over_Dm": float(m(phi, pe)), "T_star": T,
                         "bulk_term": float(m.bulk_term(phi)), "slope": float(m.particle_coefficient(phi)),
                         "energy_residual": float(energy_balance_residual(T, phi, m.e, m.beta))})
    out = {"model": "our reconstruction of docs/physics.md §11.3 (not the thesis formula)", "B": args.B,
           "stokes_gamma_tau_v": m.stokes, "viscous_damping_beta": m.beta, "rho_f": args.rho_f,
           "rho_p": args.rho_p, "e": args.e, "g0": args.g0, "tortuosity": args.tortuosity, "values": rows}
    if args.map:
        from .twobody_studies import study_dispersivity

        Path(args.map).mkdir(parents=True, exist_ok=True)
        study_dispersivity(Path(args.map))
        out["map"] = str(Path(args.map) / "fig5_5_dispersivity.png")
    print(json.dumps(out, indent=2, default=float))
    return 0 if np.all(np.isfinite([r["D_over_Dm"] for r in rows])) else 1


def handle(args) -> int:
    """Dispatch a parsed ``masstransfer`` namespace."""
    return {"particle": _cmd_particle, "capacitance": _cmd_capacitance, "study": _cmd_study,
            "twobody": _cmd_twobody, "dispersivity": _cmd_dispersivity}[args.mt_command](args)


def main(argv=None) -> int:
    """Run ``python -m granflow.masstransfer.cli ARGS`` (``masstransfer`` may be omitted in
    ``argv``; default ``sys.argv[1:]``); returns the exit status.
    """
    parser = argparse.ArgumentParser(prog="python -m granflow.masstransfer.cli")
    sub = parser.add_subparsers(dest="command", required=True)
    add_parser(sub)
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "masstransfer":
        argv = ["masstransfer"] + argv
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
