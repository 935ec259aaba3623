"""``granflow masstransfer`` command line (argparse).

Wire into the main CLI with::

    from granflow.masstransfer import cli as mt_cli
    mt_cli.add_parser(subparsers)        # subparsers = parser.add_subparsers(...)
    ...
    args = parser.parse_args(); return args.func(args)

or run standalone: ``python -m granflow.masstransfer.cli particle --shape prolate ...``.

Sub-commands
------------
particle      one char particle: summary.json + figures (concentration map, profiles,
              optionally X(t) with --conversion)
capacitance   Laplace capacitance / Sh_eq of an absorbing spheroid in an unbounded medium
study         parameter studies (thiele, order, sherwood, eccentricity, conversion, convergence, all)
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

__all__ = ["add_parser", "handle", "main"]


def _particle_args(p):
    p.add_argument("--shape", choices=["sphere", "prolate", "oblate"], default="sphere")
    p.add_argument("--eccentricity", type=float, default=0.0, help="0 <= e <= 0.99")
    p.add_argument("--thiele", type=float, default=1.0, help="Thiele modulus Phi = L sqrt(k C_b^(m-1)/D_e)")
    p.add_argument("--thiele-length", choices=["radius", "volume_surface"], default="radius",
                   help="L = volume-equivalent radius (default) or V_p/S_p")
    p.add_argument("--generalised", action="store_true", help="use the Aris-Bischoff modulus sqrt((m+1)/2) Phi")
    p.add_argument("--order", type=float, default=1.0, help="reaction order m >= 0")
    p.add_argument("--sherwood", type=float, default=2.0,
                   help="nominal shell Sherwood number (2 = unbounded medium, 0 = no external resistance)")
    p.add_argument("--diffusivity-ratio", type=float, default=1.0, help="D_e / D_b")
    p.add_argument("--elements", type=int, default=40, help="quadratic elements on the particle")
    p.add_argument("--outer-elements", type=int, default=16)


def add_parser(subparsers):
    """Add the ``masstransfer`` sub-command (with its own sub-commands) to an argparse subparsers."""
    mt = subparsers.add_parser("masstransfer", help="axisymmetric BEM: porous char particle (issue 8)",
                               description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = mt.add_subparsers(dest="mt_command", required=True)

    p = sub.add_parser("particle", help="solve one char particle and write summary + figures")
    _particle_args(p)
    p.add_argument("--out", default="runs/masstransfer/particle", help="output folder")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--conversion", action="store_true", help="also march the conversion X(t)")
    p.add_argument("--psi", type=float, default=4.0, help="random-pore structural parameter")
    p.add_argument("--x-end", type=float, default=0.99, help="mean conversion that ends the march (burn-out)")

    c = sub.add_parser("capacitance", help="capacitance / Sh_eq of an absorbing spheroid (SPEC 11.2)")
    c.add_argument("--shape", choices=["sphere", "prolate", "oblate"], default="prolate")
    c.add_argument("--eccentricity", type=float, default=0.8)
    c.add_argument("--elements", type=int, default=40)

    s = sub.add_parser("study", help="parameter studies -> PNG + JSON")
    s.add_argument("name", choices=["thiele", "order", "sherwood", "eccentricity", "conversion", "convergence", "all"])
    s.add_argument("--out", default="docs/reproduction/masstransfer")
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
        from .conversion import RandomPoreLaw, march_conversion

        h = march_conversion(prob, RandomPoreLaw(args.psi), x_end=args.x_end)
        summary["conversion"] = {"law": "random pore (Bhatia & Perlmutter 1980)", "psi": args.psi,
                                 "burnout_tau": h.burnout_tau, "x_end": args.x_end,
                                 "tau": h.tau.tolist(), "X_mean": h.X_mean.tolist()}
        if not args.no_figures:
            files.append(plots.conversion_figure([h], [f"{prob.body.kind} e={prob.body.eccentricity:.2f}"],
                                                 out / "conversion.png"))
            files.append(plots.conversion_profiles_figure(h, out / "conversion_profiles.png"))
    summary["figures"] = [str(f) for f in files]
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    sh = "n/a" if sol.sherwood is None else f"{sol.sherwood:.6f}"
    print(f"{prob.body.kind} e={prob.body.eccentricity:.3f} Phi_R={prob.thiele('radius'):.4g} m={prob.order:g}: "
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
    from .studies import run_study

    done = run_study(args.name, args.out)
    print(f"wrote studies {', '.join(done)} to {args.out}")
    return 0


def handle(args) -> int:
    """Dispatch a parsed ``masstransfer`` namespace."""
    return {"particle": _cmd_particle, "capacitance": _cmd_capacitance, "study": _cmd_study}[args.mt_command](args)


def main(argv=None) -> int:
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
