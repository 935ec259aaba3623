"""Command line: ``granflow run | resume | analyse | cases | bench | reproduce | theory | sweep |
masstransfer``.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import os
import signal
import sys
from pathlib import Path

from .errors import ConfigError, GranflowError

_log = logging.getLogger("granflow.cli")


def _run_folder(case) -> Path:
    """The default run folder runs/NAME; a case name must be a plain folder name."""
    name = case.name
    if not name or Path(name).name != name or name in (".", "..") or "\\" in name:
        raise ConfigError(f"name = {name!r}: a case name names its run folder runs/NAME and must "
                          "be a plain name (no '/', '..' or absolute path); give --out instead")
    return Path("runs") / name


class _EarlyStop:
    """Keeps a stop signal (SIGINT, SIGTERM, SIGHUP) that arrives while a run is set up (kernels
    loaded, initial state built) and hands it to the run, which then writes its first
    checkpoint and stops: the folder is resumable. Before, SIGTERM took its default action
    there, leaving a claimed folder with no checkpoint (not resumable, refused without
    --force). A second signal stops at once.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.sim = None
        self._old: dict = {}

    def __enter__(self) -> _EarlyStop:
        from .simulation import STOP_SIGNALS

        for sig in STOP_SIGNALS:
            try:
                self._old[sig] = signal.signal(sig, self._record)
            except ValueError:  # not the main thread (main() called from a worker)
                break
        return self

    def _record(self, signum, frame) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum
        if self.sim is not None:
            self.sim.request_stop(signum)

    def hand_over(self, sim) -> None:
        """From now on a signal goes to ``sim`` (``sim.run()`` then installs its own handlers)."""
        self.sim = sim
        if self.signum is not None:
            sim.request_stop(self.signum)

    def close(self) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)
        self._old = {}

    def __exit__(self, *exc) -> None:
        self.close()


def _cmd_run(args) -> int:
    from .config import load_case
    from .simulation import Simulation

    with _EarlyStop() as early:
        case = load_case(args.case)
        if args.set:
            case = case.with_overrides(args.set)
        out = Path(args.out) if args.out else _run_folder(case)
        sim = Simulation(case, out, progress=not args.quiet, force=args.force)
        early.hand_over(sim)
        if sim.moved_aside is not None:
            print(f"granflow: --force: the previous run's files are now in {sim.moved_aside}")
        return _finish(sim, out, args, early)


def _cmd_resume(args) -> int:
    from .simulation import Simulation

    with _EarlyStop() as early:
        sim = Simulation.resume(args.dir, progress=not args.quiet)
        early.hand_over(sim)
        return _finish(sim, Path(args.dir), args, early)


def _analyse_locked(out: Path, **kw) -> dict:
    """The run report of ``out``, written while holding the folder's lock."""
    from .io.run_lock import RunFolderLock
    from .report import analyse

    with RunFolderLock(out, "analyse"):
        return analyse(out, **kw)


def _finish(sim, out: Path, args, early: _EarlyStop | None = None) -> int:
    print(f"granflow: {sim.case.name}: N = {sim.case.N}, sigma = {sim.case.sigma:.6g} m, "
          f"kernels ready in {sim.compile_seconds:.2f} s (compile or cache load)")
    summary = sim.run()
    if early is not None:
        early.close()  # the analysis below is stopped by a signal as usual
    if summary["status"] == "interrupted":
        print(f"granflow: interrupted at t = {summary['sim_time']:.6g} s after "
              f"{summary['collisions']} collisions; checkpoint written. Continue with "
              f"`granflow resume {out}`")
        sig = summary.get("stop_signal", "SIGINT")
        return 128 + int(getattr(signal, sig, signal.SIGINT))
    steady = summary.get("steady_state") or {}
    if steady.get("steady") is False:
        drifts = ", ".join(f"{k} drifts {100 * v['relative_drift']:+.1f} % (p = {v['p_value']:.2g})"
                           for k, v in steady.items()
                           if isinstance(v, dict) and v.get("steady") is False)
        print(f"granflow: warning: the production phase is not steady: {drifts}; its averages "
              "depend on when the run stopped (equilibrate longer)", file=sys.stderr)
    if not getattr(args, "no_figures", False) and not getattr(args, "no_report", False):
        res = _analyse_locked(out, progress=not args.quiet)
        print(f"granflow: report: {out / 'report.html'} ({len(res['figures'])} figures, "
              f"analysis {res['seconds']:.1f} s)")
    elif not getattr(args, "no_figures", False):
        from .report.figures import run_figures

        figs = run_figures(out)
        print(f"granflow: figures: {', '.join(str(f) for f in figs)}")
    keys = ("sim_time", "collisions", "collisions_per_second", "T", "T_star", "Z",
            "collision_rate", "mean_e", "pxz_star", "energy_drift")
    print(f"granflow: finished {sim.case.name} in {summary['wall_seconds']:.1f} s -> {out}")
    for k in keys:
        if summary.get(k) is not None:
            val = summary[k]
            print(f"  {k:24s} {val:.6g}" if isinstance(val, float) else f"  {k:24s} {val}")
    return 0


def _cmd_analyse(args) -> int:
    out = Path(args.dir)
    if not (out / "run.h5").exists() or not (out / "case.toml").exists():
        print(f"granflow: {out} is not a run folder (it needs case.toml and run.h5)",
              file=sys.stderr)
        return 2
    res = _analyse_locked(out, n_slices=args.slices, rdf_frames=args.rdf_frames,
                          q6_region=tuple(args.q6_region) if args.q6_region else None,
                          progress=not args.quiet)
    print(f"granflow: analysed {out} in {res['seconds']:.1f} s -> {out / 'report.html'}")
    if args.diffusion:
        from .report import analyse_diffusion

        d = analyse_diffusion(out)
        for k in ("D_star_msd_z", "D_star_gk_z", "D_star_labelling"):
            if d.get(k) is not None:
                err = d.get(k + "_error")
                print(f"  {k:24s} {d[k]:.4g}" + (f" ± {err:.2g}" if err else ""))
        for k in ("msd_skipped", "gk_skipped"):
            if k in d:
                print(f"  {k}: {d[k]}")
        for name, D, err in zip(d.get("species", ()), d.get("D_species_msd", ()),
                                d.get("D_species_msd_error", ()), strict=False):
            print(f"  {'D_z ' + name:24s} {D[2]:.4g} ± {err[2]:.2g} m²/s (MSD, this species)")
    for w in res.get("loose_ciccotti_warnings", []):
        print(f"  warning: {w}")
    p = res.get("profiles", {})
    for k in ("phi_mean", "Tx_over_Tz", "ux_slope_over_gamma"):
        if p.get(k) is not None:
            print(f"  {k:24s} {p[k]:.6g}")
    c = (res.get("rdf") or {}).get("contact")
    if c:
        print(f"  {'g(sigma+)':24s} {c['measured']:.4g} (CS {c['carnahan-starling']:.4g})")
    pr = res.get("partial_rdf")
    if pr and pr.get("contact"):
        names = pr["names"]
        for a in range(len(names)):
            for b in range(a, len(names)):
                print(f"  {'g_st(sigma_st+) ' + names[a] + '-' + names[b]:24s} "
                      f"{pr['contact'][a][b]:.4g} (BMCSL {pr['bmcsl'][a][b]:.4g})")
    if res.get("collisions", {}).get("gamma_over_pxz_star") is not None:
        print(f"  {'Gamma*/S*_xz':24s} {res['collisions']['gamma_over_pxz_star']:.4g}")
    return 0


def _cmd_export(args) -> int:
    from .io.export import export
    from .io.run_lock import RunFolderLock

    out = Path(args.dir)
    if not (out / "run.h5").exists() or not (out / "case.toml").exists():
        raise ConfigError(f"{out} is not a run folder (it needs case.toml and run.h5)")
    if args.stride < 1:
        raise ConfigError(f"--stride {args.stride}: expected an integer ≥ 1")
    with RunFolderLock(out, "export"):
        try:
            path = export(out, args.format, args.out, frames=args.frames, stride=args.stride)
        except ConfigError as exc:  # name the options as the user typed them
            msg = str(exc)
            for field, option in (("frames = ", "--frames "), ("format = ", "--format ")):
                if msg.startswith(field):
                    msg = option + msg[len(field):]
            raise ConfigError(msg) from None
    print(f"granflow: wrote {path} ({args.format}; OVITO reads every format, ASE extended XYZ "
          "and the LAMMPS dump, HOOMD and freud the GSD)")
    return 0


def _cmd_cases(args) -> int:
    from .config import Case, builtin_cases

    rows = []
    for name, path in builtin_cases().items():
        case = Case.from_file(path)
        rows.append({"name": name, "N": case.N, "phi": case.particles.phi,
                     "boundary": case.boundary.kind, "shear_rate": case.apparent_shear_rate,
                     "description": case.description, "path": str(path)})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max(16, *(len(str(row["name"])) + 1 for row in rows))
    for row in rows:
        print(f"{row['name']:{width}s} N={row['N']:<7d} phi={row['phi']:<6g} "
              f"{row['boundary']:13s} {row['description']}")
    return 0


def _cmd_bench(args) -> int:
    from .bench import main as bench_main

    return bench_main(quick=args.quick, out=args.out, include_large=not args.no_large,
                      progress=not args.quiet, as_json=args.json)


def _cmd_theory(args) -> int:
    from .theory import format_theory_table, theory_table

    if not (math.isfinite(args.phi) and 0 < args.phi < 0.74):
        raise ConfigError(f"--phi {args.phi!r}: expected a solid fraction in (0, 0.74)")
    if not (math.isfinite(args.e) and 0 <= args.e <= 1):
        raise ConfigError(f"--e {args.e!r}: expected a restitution coefficient in [0, 1]")
    try:
        table = theory_table(args.phi, args.e, g0=args.g0)
    except ValueError as exc:  # an unknown g0 model, or phi beyond the model's packing limit
        raise ConfigError(f"theory --phi {args.phi} --e {args.e} --g0 {args.g0}: {exc}") from None
    print(json.dumps(table, indent=2) if args.json else format_theory_table(table))
    return 0


def _cmd_sweep(args) -> int:
    from .sweep import run_sweep

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers {args.workers}: expected at least 1 worker")
    table = run_sweep(args.grid, out=args.out, scheduler=args.scheduler, n_workers=args.workers,
                      progress=not args.quiet, retries=args.retries,
                      log=lambda msg: _log.info("sweep: %s", msg))
    failed = table[table["status"] == "failed"]
    counts = table["status"].value_counts().to_dict()
    print("granflow: sweep: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    for _, row in failed.iterrows():
        params = "".join(f", {k}={row[k]}" for k in table.attrs.get("grid_keys", []))
        how = (f"after {row['attempts']} attempt(s)" if row["attempts"]
               else "invalid case, not run")
        print(f"  failed: run {row['run']} ({row['base']}{params}), {how}: {row['error']}",
              file=sys.stderr)
    return 1 if len(failed) else 0


def _cmd_reproduce(args) -> int:
    from .reproduction import STUDIES

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers {args.workers}: expected at least 1 worker")
    study = STUDIES[args.study]
    out = Path(args.out) if args.out else Path(study.out_dir)
    extra = {}
    if args.from_csv is not None:
        if args.study not in ("unbounded", "phi-grid", "phase-diagram", "diffusion-figures",
                              "segregation"):
            raise ConfigError(f"--from-csv: the {args.study} study has no stored-csv rebuild; "
                              "it is one of unbounded, phi-grid, phase-diagram, "
                              "diffusion-figures, segregation")
        extra["from_csv"] = args.from_csv
    results = study.run(out, quick=args.quick, scheduler=args.scheduler, n_workers=args.workers,
                        **extra,
                        progress=not args.quiet,
                        log=lambda msg: _log.info("reproduce: %s", msg))
    bad = study.unfinished(results)
    print(f"granflow: {study.title} written to {out}"
          + (f"; not finished: {', '.join(bad)}" if bad else ""))
    return 1 if bad else 0


VERBOSE_HELP = "more messages: debug details of the start, the kernels and the run"
QUIET_HELP = "warnings and errors only: no progress bar or progress lines"
JSON_HELP = "print the results as JSON on stdout (for scripts) instead of a table"


def build_parser() -> argparse.ArgumentParser:
    """The ``granflow`` argument parser, every sub-command and option with its help."""
    from ._version import __version__

    ap = argparse.ArgumentParser(prog="granflow", description=__doc__)
    ap.add_argument("--version", action="version", version=f"granflow {__version__}")
    ap.add_argument("-v", "--verbose", action="count", default=0, help=VERBOSE_HELP)
    ap.add_argument("-q", "--quiet", action="store_true", default=False, help=QUIET_HELP)
    # the same two options after the sub-command (`granflow run CASE -q`); SUPPRESS keeps a
    # sub-command that was not given them from resetting what was given before it
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS,
                        help=VERBOSE_HELP)
    common.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                        help=QUIET_HELP)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", parents=[common], help="run a built-in case or a case file")
    r.add_argument("case", help="built-in case name (see `granflow cases`) or path to a .toml")
    r.add_argument("--out", help="run folder (default runs/NAME)")
    r.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override a case field (TOML value syntax); repeatable")
    r.add_argument("--force", action="store_true", help="overwrite an existing run folder")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    r.add_argument("--no-report", action="store_true",
                   help="skip `granflow analyse` at the end (report.html and its figures)")
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser("resume", parents=[common], help="continue an interrupted run from its checkpoint")
    s.add_argument("dir", help="the run folder (holds case.toml and checkpoint.h5)")
    s.add_argument("--no-figures", action="store_true",
                   help="skip the report and its PNG figures at the end")
    s.set_defaults(func=_cmd_resume)
    a = sub.add_parser("analyse", parents=[common],
                       help="analyse a run folder: figures/*.png and report.html")
    a.add_argument("dir", help="the run folder (holds case.toml and run.h5)")
    a.add_argument("--slices", type=int, default=None, help="number of z slices (default: auto)")
    a.add_argument("--rdf-frames", type=int, default=50, help="frames used for g(r)")
    a.add_argument("--q6-region", type=float, nargs=2, metavar=("Z0", "Z1"), default=None,
                   help="Q6 of the particles with Z0 <= z < Z1 [m] (default: whole box)")
    a.add_argument("--diffusion", action="store_true",
                   help="also self-diffusion: MSD, Green–Kubo and labelling (diffusion.json, "
                        "figures/msd.png, figures/vacf.png, figures/labelling.png; D keys in "
                        "summary.json)")
    a.set_defaults(func=_cmd_analyse)
    ex = sub.add_parser("export", parents=[common], help="write a run's frames for OVITO, ASE or HOOMD tools")
    ex.add_argument("dir", help="the run folder (holds case.toml and run.h5)")
    ex.add_argument("--format", choices=["xyz", "gsd", "lammps-dump"], default="xyz",
                    help="extended XYZ (OVITO, ASE; triclinic cell under Lees–Edwards), GSD "
                         "(HOOMD schema; OVITO, freud) or a LAMMPS text dump (OVITO, ASE, "
                         "LAMMPS tools; the sheared cell as an xz tilt); every format carries "
                         "per-particle radius and species")
    ex.add_argument("--out", default=None,
                    help="output file (default DIR/trajectory.xyz, .gsd or .dump)")
    ex.add_argument("--frames", default="all", metavar="WHICH",
                    help="'all' (default), 'last', a frame index (negative from the end) or a "
                         "slice START:STOP[:STEP]")
    ex.add_argument("--stride", type=int, default=1,
                    help="write every STRIDE-th of the chosen frames")
    ex.set_defaults(func=_cmd_export)
    c = sub.add_parser("cases", parents=[common], help="list the built-in cases")
    c.add_argument("--json", action="store_true", help=JSON_HELP)
    c.set_defaults(func=_cmd_cases)
    b = sub.add_parser("bench", parents=[common], help="measure collisions per second, memory and N-scaling")
    b.add_argument("--quick", action="store_true", help="small systems only (a smoke test)")
    b.add_argument("--no-large", action="store_true", help="skip the N = 10^6 system")
    b.add_argument("--out", default=None, help="write the results as JSON here")
    b.add_argument("--json", action="store_true", help=JSON_HELP)
    b.set_defaults(func=_cmd_bench)
    from .reproduction import STUDIES

    rp = sub.add_parser("reproduce", parents=[common],
                        help="reproduce a study of the thesis, or one beyond it",
                        epilog="studies:\n" + "\n".join(f"  {st.name:14s} {st.description}"
                                                         for st in STUDIES.values()),
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    rp.add_argument("study", choices=list(STUDIES), help="which study (listed below)")
    rp.add_argument("--out", default=None, help="folder for the comparison and figures "
                    "(default docs/reproduction/STUDY)")
    rp.add_argument("--quick", action="store_true", help="a short smoke-test version")
    rp.add_argument("--scheduler", default=None, help="a Dask scheduler tcp://HOST:PORT")
    rp.add_argument("--workers", type=int, default=None, help="local Dask workers")
    rp.add_argument("--from-csv", default=None, metavar="CSV",
                    help="rebuild the pages (and, where the table holds their data, the figures) from "
                         "the csv a study stored, without running anything: comparison.csv "
                         "(unbounded, phi-grid), phase_diagram.csv (phase-diagram), fits.csv "
                         "(diffusion-figures: the page only)")
    rp.set_defaults(func=_cmd_reproduce)
    t = sub.add_parser("theory", parents=[common], help="kinetic-theory predictions for steady simple shear")
    t.add_argument("--phi", type=float, required=True, help="solid fraction φ, in (0, 0.74)")
    t.add_argument("--e", type=float, required=True,
                   help="normal restitution coefficient e, in [0, 1]")
    t.add_argument("--g0", default="cs",
                   help="radial distribution at contact: cs (Carnahan–Starling, default), "
                        "goldshtein, lun-savage, ma-ahmadi, torquato (docs/physics.md §5)")
    t.add_argument("--json", action="store_true", help=JSON_HELP)
    t.set_defaults(func=_cmd_theory)
    sw = sub.add_parser("sweep", parents=[common], help="run a grid of cases on Dask (docs/sweep.md)")
    sw.add_argument("grid", help="a GRID.toml (base case, [set], [grid]; see docs/sweep.md)")
    sw.add_argument("--out", default=None,
                    help="sweep folder (default: the grid's `out`, else runs/GRID-STEM)")
    sw.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                    help="an existing Dask scheduler (default: a LocalCluster on this machine)")
    sw.add_argument("--workers", type=int, default=None,
                    help="LocalCluster worker processes (default: the usable cores)")
    sw.add_argument("--retries", type=int, default=1, help="retries of a failed run (default 1)")
    sw.set_defaults(func=_cmd_sweep)
    from .masstransfer.cli import add_parser as add_masstransfer

    add_masstransfer(sub)
    return ap


def main(argv=None) -> int:
    """Run the command line; returns the exit status (2 for a user's mistake, with one line
    naming it, never a traceback).
    """
    args = build_parser().parse_args(argv)
    from .progress import configure_logging

    configure_logging(-1 if args.quiet else args.verbose)
    try:
        return args.func(args) or 0
    except GranflowError as exc:
        print(f"granflow: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("granflow: stopped (a second interrupt); the last checkpoint is intact",
              file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `granflow cases | head`: the reader left; say nothing more
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (kept open until exit)
        except OSError:
            pass
        return 0
    except OSError as exc:
        # a full disk, a vanished folder, a permission change mid-run: name the file
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"granflow: error: {exc.strerror or exc}{where}; the last checkpoint, if any, is "
              "intact", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
