"""Time to solution of granflow's U1 case beside soft-sphere DEM of the same flow in LAMMPS.

    python benchmarks/lammps_u1/time_to_solution.py [--lammps-time 0.1] [--skip-granflow]

(a) ``granflow run U1`` end to end (start, 20 s of equilibration, 20 s of production, summary,
run.h5, figures and report), single thread (NUMBA_NUM_THREADS=1), wall and CPU time; the numba
cache is the user's (a second run loads the kernels; the compile time is read from summary.json).

(b) LAMMPS, if an ``lmp`` executable is found (``--lmp``, then PATH, then beside this Python)
or the ``lammps`` Python module is importable: in.u1_hertz (steel), in.u1_hertz_soft (E / 1000)
and in.u1_hooke (t_c = 1 ms), each for ``--lammps-time`` seconds of the 40 s (at least
``--min-steps`` steps), single MPI rank and one OpenMP thread. The full 40 s is extrapolated
linearly from the measured time per step: steps(40 s) × time / steps measured, for the wall time
(LAMMPS's "Loop time") and for the CPU time (the process's, less that of the same input run for 0
steps, the random insertion). Otherwise it reports that LAMMPS is not installed.

Writes results.json and results.md beside this file and the table of benchmarks/README.md
between its ``lammps_u1`` markers. LAMMPS is not part of granflow: install it yourself (for
example ``pip install lammps mpich`` in a scratch virtual environment).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
README = HERE.parent / "README.md"
BEGIN, END = "<!-- lammps_u1:begin -->", "<!-- lammps_u1:end -->"
#: input, label, the switches that give in.restitution the same contact model
VARIANTS = [
    ("in.u1_hertz", "Hertz, steel (E = 200 GPa, ν = 0.3), e = 0.93", []),
    ("in.u1_hertz_soft", "Hertz, E softened 1000× (200 MPa), e = 0.93", ["-var", "Esoft", "1000"]),
    ("in.u1_hooke", "Hooke spring-dashpot, t_c = 1 ms, e = 0.93", ["-var", "model", "hooke"]),
]
SINGLE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                 "MKL_NUM_THREADS": "1"}


def _timed(cmd: list[str], cwd: Path, env: dict[str, str], log: Path) -> tuple[float, float, int]:
    """Run ``cmd``; its wall seconds, CPU seconds (user + system of it and its children) and exit code."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(log, "w") as out:
        rc = subprocess.run(cmd, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT).returncode
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, rc


def run_granflow(work: Path, sim_time: float) -> dict:
    """``granflow run U1`` end to end for ``sim_time`` seconds of equilibration plus production."""
    from granflow.config import load_case

    case = load_case("U1")
    eq = float(case.run.equilibrate_time)
    cmd = [sys.executable, "-m", "granflow", "-q", "run", "U1", "--out", str(work / "u1"), "--force"]
    if abs(eq + float(case.run.time) - sim_time) > 1e-12:
        cmd += ["--set", f"run.time={sim_time - eq!r}"]
    env = dict(os.environ, **SINGLE_THREAD)
    wall, cpu, rc = _timed(cmd, work, env, work / "granflow.log")
    if rc != 0:
        raise SystemExit(f"granflow failed ({rc}): {(work / 'granflow.log').read_text()[-3000:]}")
    summary = json.loads((work / "u1" / "summary.json").read_text())
    keep = ("collisions", "kernel_seconds", "compile_seconds", "wall_seconds", "T", "T_star")
    return {"command": " ".join(["granflow", *cmd[3:]]).replace(str(work) + "/", ""),
            "simulated_seconds": sim_time, "wall_seconds": wall, "cpu_seconds": cpu,
            "summary": {k: summary[k] for k in keep if k in summary}}


def find_lammps(explicit: str | None) -> list[str] | None:
    """The command that runs LAMMPS: ``lmp`` (given, on PATH, or beside this Python), else the
    ``lammps`` Python module, else None.
    """
    for cand in (explicit, shutil.which("lmp"), str(Path(sys.executable).with_name("lmp"))):
        if cand and Path(cand).exists() and os.access(cand, os.X_OK):
            return [cand]
    try:
        import lammps  # noqa: F401
    except Exception:
        return None
    script = ("import sys, lammps; l = lammps.lammps(cmdargs=sys.argv[1:]); "
              "l.file(sys.argv[sys.argv.index('-in') + 1]); l.close()")
    return [sys.executable, "-c", script]


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_CPU = re.compile(r"([0-9.]+)% CPU use with")
_E = re.compile(r"restitution: model \S+ Esoft \S+ t_c \S+ e (\S+)")
_U1 = re.compile(r"u1: model (\S+) sigma (\S+) m (\S+) t_c (\S+) dt (\S+) steps (\d+)")


def run_lammps(lmp: list[str], work: Path, sim_time: float, full_time: float,
               min_steps: int) -> list[dict]:
    """Each LAMMPS variant for ``sim_time`` simulated seconds (at least ``min_steps`` steps),
    extrapolated to ``full_time``.
    """
    env = dict(os.environ, **SINGLE_THREAD)
    rows = []
    for name, label, switches in VARIANTS:
        log = work / f"{name}.log"
        _, _, rc_e = _timed([*lmp, "-in", str(HERE / "in.restitution"), *switches, "-log", "none"],
                            HERE, env, log)
        e = _E.search(log.read_text())
        if rc_e != 0 or e is None:
            raise SystemExit(f"LAMMPS failed on in.restitution {switches}: {log.read_text()[-3000:]}")
        # the same input for 0 steps first: its CPU time is the start (insertion) alone
        cmd0 = [*lmp, "-in", str(HERE / name), "-var", "tsim", "0", "-log", "none"]
        _, cpu0, rc0 = _timed(cmd0, HERE, env, log)
        if rc0 != 0:
            raise SystemExit(f"LAMMPS failed on {name} ({rc0}): {log.read_text()[-3000:]}")
        first = _U1.search(log.read_text())
        stretch = sim_time if first is None else max(sim_time, min_steps * float(first.group(5)))
        cmd = [*lmp, "-in", str(HERE / name), "-var", "tsim", repr(stretch), "-log", "none"]
        wall, cpu, rc = _timed(cmd, HERE, env, log)
        text = log.read_text()
        loop, u1 = _LOOP.search(text), _U1.search(text)
        if rc != 0 or loop is None or u1 is None:
            raise SystemExit(f"LAMMPS failed on {name} ({rc}): {text[-3000:]}")
        loop_s, steps = float(loop.group(1)), int(loop.group(3))
        share = _CPU.search(text)
        loop_cpu = cpu - cpu0  # the steps alone
        dt = float(u1.group(5))
        full_steps = round(full_time / dt)
        rows.append({"input": name, "model": label, "t_c": float(u1.group(4)), "dt": dt,
                     "restitution_head_on": float(e.group(1)),
                     "simulated_seconds": steps * dt, "steps": steps, "loop_seconds": loop_s,
                     "process_wall_seconds": wall, "process_cpu_seconds": cpu,
                     "start_cpu_seconds": cpu0,
                     "loop_cpu_share_reported": float(share.group(1)) / 100 if share else None,
                     "loop_cpu_seconds": loop_cpu, "seconds_per_step": loop_s / steps,
                     "cpu_seconds_per_step": loop_cpu / steps, "full_steps": full_steps,
                     "full_seconds_extrapolated": loop_s / steps * full_steps,
                     "full_cpu_seconds_extrapolated": loop_cpu / steps * full_steps})
    return rows


def lammps_version(lmp: list[str]) -> str:
    """The first line LAMMPS prints of itself."""
    try:
        out = subprocess.run([*lmp, "-h"], capture_output=True, text=True, timeout=120).stdout
    except Exception:
        return "unknown"
    for line in out.splitlines():
        if "Large-scale Atomic/Molecular" in line:
            return line.strip()
    return "unknown"


def _hms(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def table(res: dict) -> str:
    """The markdown table and its notes, from the results."""
    g, lam = res.get("granflow"), res.get("lammps") or {}
    load = res.get("load_average")
    lines = [f"Measured {res['date']} on {res['machine']}, one thread each; {res['full_time']:g} s of "
             "simulated shear of U1 (N = 9679, φ = 0.185, γ̇ = 2 1/s, ρ = 7800 kg/m³, e = 0.93, "
             "smooth spheres).", "",
             "| code, contact model | time step | measured stretch | its wall / CPU time | "
             f"time to solution ({res['full_time']:g} s): CPU | wall | CPU × granflow's |",
             "|---|---|---|---|---|---|---|"]
    if g:
        lines.append(f"| granflow, event-driven hard spheres with e(V_n) (`{g['command']}`) | none "
                     f"(events) | all {g['simulated_seconds']:g} s, end to end | "
                     f"{g['wall_seconds']:.0f} s / {g['cpu_seconds']:.0f} s | **{_hms(g['cpu_seconds'])}** "
                     f"| {_hms(g['wall_seconds'])} | 1 |")
    for r in lam.get("runs", []):
        ratio = f"{r['full_cpu_seconds_extrapolated'] / g['cpu_seconds']:.0f}" if g else "–"
        e_meas = f" (head-on pair: e = {r['restitution_head_on']:.3f})" if "restitution_head_on" in r else ""
        lines.append(f"| LAMMPS `{r['input']}`: {r['model']}{e_meas} | {r['dt']:.3g} s (t_c/50, t_c = "
                     f"{r['t_c']:.3g} s) | {r['simulated_seconds']:.3g} s, {r['steps']} steps | "
                     f"{r['loop_seconds']:.1f} s / {r['loop_cpu_seconds']:.1f} s (steps only) | "
                     f"**{_hms(r['full_cpu_seconds_extrapolated'])}** (extrapolated) | "
                     f"{_hms(r['full_seconds_extrapolated'])} (extrapolated) | {ratio} |")
    lines.append("")
    if lam.get("runs"):
        lines.append(f"LAMMPS: {lam['version']}, one MPI rank, one OpenMP thread. Its time to solution "
                     "is extrapolated linearly from the measured stretch: (40 s / dt steps) × (time per "
                     "step measured); the CPU time of the steps is the process's CPU time less that of "
                     "the same input run for 0 steps (the random insertion). The Hertz t_c is taken at "
                     "a normal approach speed of 0.1 m/s (`vref`).")
    else:
        lines.append("LAMMPS is not installed here (no `lmp` and no `lammps` module): only granflow "
                     "was timed.")
    if g:
        s = g["summary"]
        extra = ", ".join(f"{k} {s[k]:.4g}" if isinstance(s[k], float) else f"{k} {s[k]}" for k in s)
        lines += ["", f"granflow's run (summary.json): {extra}. Its CPU time includes numba loading "
                  "or compiling the kernels (compile_seconds, wall) and the figures and report."]
    if load:
        lines += ["", "The machine was shared with other work (load average "
                  f"{load[0]:.1f} at the start and {load[1]:.1f} at the end of the last measurement, on "
                  f"{os.cpu_count()} cores), so the wall times are longer than on a free core. Each code "
                  "runs on one thread, so its CPU time is its time to solution on a free core: the "
                  "CPU times are the comparable figures."]
    return "\n".join(lines) + "\n"


TOP_README = HERE.parents[1] / "README.md"
SUMMARY_BEGIN, SUMMARY_END = "<!-- lammps_u1:summary:begin -->", "<!-- lammps_u1:summary:end -->"


def summary_sentence(res: dict) -> str:
    """One sentence for the project README: granflow's CPU time for U1's shear beside the
    LAMMPS variants', from ``res`` (results.json).
    """
    g = res.get("granflow") or {}
    runs = (res.get("lammps") or {}).get("runs") or []
    if not g.get("cpu_seconds") or not runs:
        return ""
    labels = {"in.u1_hertz": "with Hertz contacts of steel",
              "in.u1_hertz_soft": "with E softened 1000×",
              "in.u1_hooke": "with a Hooke spring of t_c = 1 ms"}
    parts = [f"{r['full_cpu_seconds_extrapolated'] / 60:.1f} min {labels.get(r['input'], r['model'])}"
             f" ({r['full_cpu_seconds_extrapolated'] / g['cpu_seconds']:.0f}×)" for r in runs]
    from granflow.config import load_case

    return (f"**Time to solution**: the thesis's U1 ({res.get('full_time', 40):g} s of Lees–Edwards "
            f"shear, {load_case('U1').N} spheres) takes granflow {g['cpu_seconds']:.0f} s of CPU "
            "end to end; LAMMPS granular DEM on one core needs " + "; ".join(parts)
            + " ([benchmarks/README.md](benchmarks/README.md#time-to-solution-beside-lammps), "
            "measured by `benchmarks/lammps_u1/time_to_solution.py`).")


def write_top_readme(res: dict) -> None:
    """Put :func:`summary_sentence` between the summary markers of the project README."""
    sentence = summary_sentence(res)
    text = TOP_README.read_text()
    if not sentence or SUMMARY_BEGIN not in text or SUMMARY_END not in text:
        return
    text = (text[:text.index(SUMMARY_BEGIN)] + f"{SUMMARY_BEGIN}\n{sentence}\n"
            + text[text.index(SUMMARY_END):])
    TOP_README.write_text(text)


def write_readme(md: str) -> None:
    """Put ``md`` between the markers of benchmarks/README.md (appended as a section if absent)."""
    text = README.read_text()
    block = f"{BEGIN}\n{md}{END}"
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n## Time to solution beside LAMMPS\n\n" + block + "\n"
    README.write_text(text)


def main(argv: list[str] | None = None) -> int:
    """Run the comparison and write results.json, results.md and the README table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time", type=float, default=40.0, help="simulated seconds to solution (40)")
    ap.add_argument("--lammps-time", type=float, default=0.1,
                    help="simulated seconds LAMMPS runs, extrapolated to --time (0.1)")
    ap.add_argument("--min-steps", type=int, default=20000,
                    help="LAMMPS runs at least this many steps (20000)")
    ap.add_argument("--lmp", help="the LAMMPS executable (default: lmp on PATH or beside Python)")
    ap.add_argument("--skip-granflow", action="store_true",
                    help="keep granflow's numbers from results.json")
    ap.add_argument("--skip-lammps", action="store_true", help="keep LAMMPS's numbers from results.json")
    ap.add_argument("--no-readme", action="store_true", help="do not rewrite benchmarks/README.md")
    args = ap.parse_args(argv)

    out = HERE / "results.json"
    old = json.loads(out.read_text()) if out.exists() else {}
    res = {"date": datetime.date.today().isoformat(),
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
           "full_time": args.time, "load_average": [os.getloadavg()[0]]}
    with tempfile.TemporaryDirectory(prefix="u1-tts-") as tmp:
        work = Path(tmp)
        if args.skip_granflow and "granflow" in old:
            res["granflow"] = old["granflow"]
        elif not args.skip_granflow:
            res["granflow"] = run_granflow(work, args.time)
            print(f"granflow: {res['granflow']['wall_seconds']:.1f} s wall", file=sys.stderr)
        if args.skip_lammps and "lammps" in old:
            res["lammps"] = old["lammps"]
        elif not args.skip_lammps:
            lmp = find_lammps(args.lmp)
            if lmp is None:
                print("LAMMPS is not installed (no lmp, no lammps module)", file=sys.stderr)
                res["lammps"] = {"installed": False}
            else:
                runs = run_lammps(lmp, work, args.lammps_time, args.time, args.min_steps)
                res["lammps"] = {"installed": True, "version": lammps_version(lmp), "runs": runs}
                for r in runs:
                    print(f"LAMMPS {r['input']}: {r['seconds_per_step'] * 1e3:.3f} ms/step, "
                          f"{r['full_seconds_extrapolated']:.0f} s for {args.time:g} s", file=sys.stderr)
    res["load_average"].append(os.getloadavg()[0])
    if args.skip_granflow and args.skip_lammps:  # only the table is rewritten, from results.json
        res = {**res, **{k: old[k] for k in ("date", "machine", "load_average") if k in old}}
    out.write_text(json.dumps(res, indent=2) + "\n")
    md = table(res)
    (HERE / "results.md").write_text(md)
    if not args.no_readme:
        write_readme(md)
        write_top_readme(res)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
