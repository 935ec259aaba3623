"""What the run report says about each number: the definitions of the ``summary.json`` keys,
the case's parameters in words, the kinetic-theory comparison and the steady-state verdict.

Everything here is plain data or pure functions of a summary dict, a :class:`~granflow.config.Case`
and the production series; :mod:`granflow.report.run_report` renders it as HTML.

Units (docs/physics.md, "Conventions and units"): SI; T is the granular temperature per unit mass
[m²/s²]; starred quantities are dimensionless, T* = T/(σγ)², S* = S/(ρ_s σ² γ²) (p* alike),
Γ* = Γ/(ρ_s σ² γ³), D* = D/(σ²γ).
"""
from __future__ import annotations

import json
import math
from typing import Any, NamedTuple

import numpy as np


class Quantity(NamedTuple):
    """How the report shows one summary key: ``label`` (words), ``symbol`` and ``unit``
    (trusted HTML), ``description`` (one sentence of meaning), ``group`` (the page table).
    """

    label: str
    symbol: str
    unit: str
    description: str
    group: str = "flow"


#: the tables of the page, in order, with their headings
GROUPS = {"flow": "Measured flow state (production averages)",
          "walls": "Walls",
          "diffusion": "Self-diffusion",
          "run": "Run statistics"}

# unit strings (HTML)
_T = "m²/s²"
_STAR_T = "dimensionless, T/(σγ)²"
_STAR_S = "dimensionless, ÷ ρ<sub>s</sub>σ²γ²"
_STAR_G = "dimensionless, ÷ ρ<sub>s</sub>σ²γ³"
_STAR_D = "dimensionless, D/(σ²γ)"
_ONE = "dimensionless"


def _sub(base: str, sub: str, star: bool = False) -> str:
    return f"{base}{'<sup>*</sup>' if star else ''}<sub>{sub}</sub>"


#: key of summary.json → how the report shows it (docs/output.md lists the same keys)
QUANTITIES: dict[str, Quantity] = {
    # the flow (granflow.observers.thermo, docs/physics.md §4.4–4.5)
    "T": Quantity("granular temperature", "T", _T,
                  "⟨C²⟩/3 per unit mass, C the peculiar velocity (v minus the mean flow "
                  "γ(z − H/2) x̂ under Lees–Edwards shear, minus the mean velocity otherwise, "
                  "so between walls T holds the flow profile: see the local T)."),
    "T_x": Quantity("temperature, streamwise", _sub("T", "x"), _T, "⟨C<sub>x</sub>²⟩."),
    "T_y": Quantity("temperature, lateral", _sub("T", "y"), _T, "⟨C<sub>y</sub>²⟩."),
    "T_z": Quantity("temperature, gradient direction", _sub("T", "z"), _T,
                    "⟨C<sub>z</sub>²⟩."),
    "temperature_ratio": Quantity("temperature ratio of the two species", "T<sub>0</sub>/T<sub>1</sub>",
                                  _ONE, "k T of the first species over k T of the second (mixtures "
                                  "of two species; 1 at equipartition, docs/physics.md §4.7)."),
    "T_star": Quantity("scaled granular temperature", "T<sup>*</sup>", _STAR_T,
                       "T/(σγ)²: the temperature in units of the shear speed across one "
                       "diameter."),
    "P": Quantity("pressure", "p", "Pa",
                  "One third of the trace of the pressure tensor, kinetic plus collisional "
                  "virial (docs/physics.md (4.4.4))."),
    "Z": Quantity("compressibility factor", "Z", _ONE,
                  "p/(n m T): 1 for an ideal gas, above 1 from collisions (docs/physics.md "
                  "(4.4.5))."),
    "p_star": Quantity("scaled pressure", "p<sup>*</sup>", _STAR_S, "p/(ρ<sub>s</sub>σ²γ²)."),
    "pxz_star": Quantity("scaled shear stress", _sub("S", "xz", True), _STAR_S,
                         "S<sub>xz</sub> = −P<sub>xz</sub> (kinetic plus collisional) over "
                         "ρ<sub>s</sub>σ²γ²; positive for γ &gt; 0."),
    "Gamma_star": Quantity("scaled dissipation rate", "Γ<sup>*</sup>", _STAR_G,
                           "Energy lost in collisions per unit volume and time over "
                           "ρ<sub>s</sub>σ²γ³; equals S*<sub>xz</sub> in steady homogeneous "
                           "shear (docs/physics.md (4.4.3))."),
    "dissipation_rate": Quantity("dissipation rate", "Γ", "W/m³",
                                 "Energy lost in collisions per unit volume and time."),
    "collision_rate": Quantity("collision rate per particle", "f<sub>c</sub>", "1/s",
                               "2N<sub>c</sub>/(N Δt): each collision counts for both "
                               "partners (docs/physics.md §4.5)."),
    "mean_e": Quantity("mean normal restitution", "⟨e⟩", _ONE,
                       "Normal restitution averaged over the production collisions."),
    "energy_drift": Quantity("energy drift", "|ΔE|/E", _ONE,
                             "Relative change of the kinetic energy over production; energy "
                             "is conserved in elastic smooth runs, so this measures the "
                             "integration error."),
    # walled cells (granflow.observers.walls, docs/physics.md §9)
    "wall_stress_top": Quantity("stress on the top wall", "S(top)", "Pa",
                                "Force per area (x, y, z) on the top wall: impulses received "
                                "/(A Δt); compressive normal stress is +z.", "walls"),
    "wall_stress_bottom": Quantity("stress on the bottom wall", "S(bottom)", "Pa",
                                   "Force per area (x, y, z) on the bottom wall; compressive "
                                   "normal stress is −z.", "walls"),
    "wall_stress_top_star": Quantity("scaled normal stress, top wall", _sub("S", "z", True)
                                     + "(top)", _STAR_S,
                                     "Compressive normal stress on the top wall over "
                                     "ρ<sub>s</sub>σ²γ² (γ the apparent rate).", "walls"),
    "wall_stress_bottom_star": Quantity("scaled normal stress, bottom wall",
                                        _sub("S", "z", True) + "(bottom)", _STAR_S,
                                        "Compressive normal stress on the bottom wall over "
                                        "ρ<sub>s</sub>σ²γ².", "walls"),
    "wall_shear_top_star": Quantity("scaled shear stress, top wall", _sub("S", "x", True)
                                    + "(top)", _STAR_S,
                                    "S<sub>x</sub> on the top wall; negative: it opposes the "
                                    "wall's motion.", "walls"),
    "wall_shear_bottom_star": Quantity("scaled shear stress, bottom wall",
                                       _sub("S", "x", True) + "(bottom)", _STAR_S,
                                       "S<sub>x</sub> on the bottom wall; equal and opposite "
                                       "to the top's at steady state.", "walls"),
    "slip_velocity_top": Quantity("slip velocity, top wall", _sub("u", "slip") + "(top)",
                                  "m/s", "Mean x velocity of the particles within σ of the "
                                  "top plate minus the wall's velocity.", "walls"),
    "slip_velocity_bottom": Quantity("slip velocity, bottom wall",
                                     _sub("u", "slip") + "(bottom)", "m/s",
                                     "Mean x velocity of the particles within σ of the bottom "
                                     "plate minus the wall's velocity.", "walls"),
    "mean_gap": Quantity("mean gap", "H̄", "m",
                         "Mean plate separation (H unless the top wall is loaded).", "walls"),
    "T_local": Quantity("local granular temperature", _sub("T", "loc"), _T,
                        "Temperature about the local flow: slabs ~σ thick, v<sub>x</sub> about "
                        "its fitted line in z in each slab (the plain T holds the flow "
                        "profile).", "walls"),
    "T_local_x": Quantity("local temperature, streamwise", _sub("T", "loc,x"), _T,
                          "x part of the local temperature.", "walls"),
    "T_local_y": Quantity("local temperature, lateral", _sub("T", "loc,y"), _T,
                          "y part of the local temperature.", "walls"),
    "T_local_z": Quantity("local temperature, gradient direction", _sub("T", "loc,z"), _T,
                          "z part of the local temperature.", "walls"),
    "T_local_star": Quantity("scaled local temperature", _sub("T", "loc", True), _STAR_T,
                             "T<sub>loc</sub>/(σγ)² with the apparent shear rate.", "walls"),
    "plane_stress_top": Quantity("normal stress 4σ below the top wall", _sub("P", "zz")
                                 + "(top plane)", "Pa",
                                 "Method of planes: collisional momentum flux across the plane "
                                 "plus the kinetic part next to it.", "walls"),
    "plane_stress_bottom": Quantity("normal stress 4σ above the bottom wall",
                                    _sub("P", "zz") + "(bottom plane)", "Pa",
                                    "As the top plane, near the bottom wall.", "walls"),
    "plane_stress_kinetic_share": Quantity("kinetic share of the plane stresses",
                                           "kinetic/total", _ONE,
                                           "(bottom, top): about 1/Z in a dense flow.", "walls"),
    "wall_collisions_top": Quantity("collisions with the top wall", "", "count",
                                    "Hemispheres and plate, production phase.", "walls"),
    "wall_collisions_bottom": Quantity("collisions with the bottom wall", "", "count",
                                       "Hemispheres and plate, production phase.", "walls"),
    "wall_event_share": Quantity("share of wall events", "", _ONE,
                                 "Wall collisions over all events, whole run.", "walls"),
    "plate_collisions": Quantity("collisions with the flat plates", "", "count",
                                 "The backstop between hemispheres, whole run.", "walls"),
    "load_updates": Quantity("load updates", "", "count",
                             "Updates of the loaded top wall's acceleration.", "walls"),
    # diffusion by labelling (granflow.observers.labelling, docs/physics.md §7.2)
    "D_star_labelling": Quantity("self-diffusion by labelling", _sub("D", "z", True)
                                 + " (labelling)", _STAR_D,
                                 "Nonequilibrium labelling through a slab: error-weighted mean "
                                 "over the labelling probabilities (docs/physics.md §7.2).",
                                 "diffusion"),
    # the run itself (granflow.simulation)
    "status": Quantity("status", "", "", "“finished”, or “interrupted” by a signal.", "run"),
    "stop_signal": Quantity("stop signal", "", "", "The signal that ended the run.", "run"),
    "sim_time": Quantity("simulated time", "t", "s", "Equilibration plus production.", "run"),
    "production_time": Quantity("production time", "Δt", "s",
                                "The averaged part of the run.", "run"),
    "production_collisions": Quantity("production collisions", "", "count",
                                      "Pair collisions in the averaged part.", "run"),
    "samples": Quantity("samples", "", "count",
                        "Velocity samples averaged over (about two mean free times apart).",
                        "run"),
    "events": Quantity("events", "", "count",
                       "Collisions, cell crossings and the other events, whole run.", "run"),
    "collisions": Quantity("collisions", "", "count", "All collisions, whole run.", "run"),
    "cell_crossings": Quantity("cell crossings", "", "count", "Neighbour-cell crossings.",
                               "run"),
    "stale_events": Quantity("stale events", "", "count",
                             "Predicted events invalidated before they happened.", "run"),
    "edge_wraps": Quantity("box-edge wraps", "", "count",
                           "Wraps across the Lees–Edwards edge inside sliding cells.", "run"),
    "cell_slabs": Quantity("sliding cell slabs", "K", "count",
                           "Slabs of the cell grid (1 = at rest).", "run"),
    "wall_seconds": Quantity("wall-clock time", "", "s",
                             "The timed loop, sampling and output included, compiling "
                             "excluded.", "run"),
    "kernel_seconds": Quantity("time in the compiled kernels", "", "s", "", "run"),
    "compile_seconds": Quantity("compile time", "", "s",
                                "Compiling or loading the kernels (numba cache).", "run"),
    "start_seconds": Quantity("start time", "", "s",
                              "Building the initial state and the engine.", "run"),
    "events_per_second": Quantity("events per second", "", "1/s", "Over the wall-clock time.",
                                  "run"),
    "collisions_per_second": Quantity("collisions per second", "", "1/s",
                                      "Over the wall-clock time.", "run"),
    "granflow_version": Quantity("granflow version", "", "", "", "run"),
}

_METHODS = {"msd": "mean-square displacement", "gk": "Green–Kubo integral",
            "exp": "exponential VACF fit"}
for _m, _words in _METHODS.items():
    for _a in "xyz":
        QUANTITIES[f"D_{_m}_{_a}"] = Quantity(
            f"self-diffusion along {_a} ({_words})", _sub("D", _a) + f" ({_m.upper()})", "m²/s",
            "docs/physics.md §7.1; x peculiar under shear.", "diffusion")
        QUANTITIES[f"D_star_{_m}_{_a}"] = Quantity(
            f"scaled self-diffusion along {_a} ({_words})", _sub("D", _a, True)
            + f" ({_m.upper()})", _STAR_D, f"D<sub>{_a}</sub>/(σ²γ).", "diffusion")

#: keys shown as the ± of another key's value
ERRORS: dict[str, str] = {f"{k}_error": k for k in list(QUANTITIES) if k.startswith("D_")}

#: keys the summary tables leave out on purpose, and where the page says them instead
HIDDEN: dict[str, str] = {
    "case": "the page title",
    "config_id": "the page header",
    "N": "case parameters", "phi": "case parameters", "diameter": "case parameters",
    "mass": "case parameters", "box": "case parameters", "shear_rate": "case parameters",
    "apparent_shear_rate": "case parameters", "wall_velocities": "case parameters",
    "load_pressure": "case parameters", "load_star": "case parameters",
    "start": "case parameters (initial state)",
    "pair_collision_rates": "a (species × species) table: pair_collisions.json (docs/analysis.md, mixtures)",
    "pair_collision_rates_enskog": "a (species × species) table beside the measured one",
    "T_species": "a per-species list (k T_s/m̄); two species: temperature_ratio",
    "recovered": "a warning at the top of the page (a resume that rebuilt a damaged run.h5)",
    "steady_state": "the steady-state section (the run's own trend test)",
    "labelling": "per-probability labelling record (granflow analyse --diffusion)",
    "msd_fit_window": "fit detail of the diffusion report (granflow analyse --diffusion)",
    "vacf_a": "fit detail of the diffusion report", "vacf_b": "fit detail of the diffusion report",
    "vacf_sampling_ratio": "fit detail of the diffusion report",
    "vacf_warnings": "warnings above the tables",
    "msd_skipped": "warnings above the tables", "gk_skipped": "warnings above the tables",
}

#: keys whose value can be null, and what the page says then (``{why}`` may be filled in)
NONE_REASONS: dict[str, str] = {
    "energy_drift": "not defined: energy is conserved only in elastic smooth runs "
                    "(this run dissipates energy in collisions)",
    "T_star": "not defined: no homogeneous shear rate (periodic box, or walls: see the "
              "local T* under Walls)",
    "pxz_star": "not defined: no homogeneous shear (walls: see the wall stresses)",
    "mean_e": "no pair collision in production",
    "slip_velocity_top": "no particle came within σ of the top plate",
    "slip_velocity_bottom": "no particle came within σ of the bottom plate",
    "start_seconds": "not recorded (resumed from an older checkpoint)",
}

#: summary keys with a warning text the page shows above the tables
WARNINGS = ("msd_skipped", "gk_skipped", "vacf_warnings")


def unexplained_keys(summary_keys) -> list[str]:
    """The keys of ``summary_keys`` the page has no definition for (should be empty)."""
    return sorted(k for k in summary_keys
                  if k not in QUANTITIES and k not in HIDDEN and k not in ERRORS)


# --- numbers -------------------------------------------------------------------------------------
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def format_number(x, sig: int = 4, err=None) -> str:
    """``x`` with ``sig`` significant figures (or, given a standard error ``err`` > 0, to the
    decimal place of the error's second significant figure, never fewer than 2 figures nor more
    than 8); integers in full with thin-space thousands; outside [10⁻³, 10⁵) as a × 10ⁿ.
    """
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        s = f"{int(x):,}"
        return s.replace(",", "\u2009") if abs(int(x)) >= 10_000 else s.replace(",", "")
    x = float(x)
    if not math.isfinite(x):
        return "—"
    if x == 0.0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    if err is not None and math.isfinite(err) and err > 0:
        sig = min(8, max(2, mag - math.floor(math.log10(err)) + 2))
    if -3 <= mag < 5:
        decimals = max(0, sig - 1 - mag)
        return f"{x:.{decimals}f}"
    mant = f"{x / 10 ** mag:.{sig - 1}f}"
    return f"{mant} × 10{str(mag).translate(_SUPERSCRIPT)}"


def format_value(v, sig: int = 4, err=None) -> str:
    """A summary value for the page: numbers by :func:`format_number`, vectors as (a, b, c),
    ``None`` as an em dash, strings as they are.
    """
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(format_number(a, sig) for a in v) + ")"
    if isinstance(v, str):
        return v
    s = format_number(v, sig, err)
    if err is not None and v is not None and math.isfinite(float(err)) and err > 0:
        digits = s.split(".")[1] if "." in s and "×" not in s else ""
        s += f" ± {float(err):.{len(digits)}f}" if "×" not in s else f" ± {err:.2g}"
    return s


# --- case parameters -----------------------------------------------------------------------------
def case_parameters(case, summary: dict | None = None) -> list[tuple[str, str, str, str]]:
    """The case's parameters as rows (group, parameter in words with its symbol, value, unit)."""
    s = summary or {}

    def f(x, sig: int = 6) -> str:  # an input as given: up to 6 figures, no trailing zeros
        out = format_number(x, sig)
        if "." in out and "×" not in out:
            out = out.rstrip("0").rstrip(".")
        return out

    rows: list[tuple[str, str, str, str]] = []
    p = case.particles
    sig = case.sigma
    rows.append(("particles", "number of spheres, N", f(case.N), "count"))
    rows.append(("particles", "solid volume fraction, φ", f(p.phi), _ONE))
    rows.append(("particles", "diameter, σ" + (" (number mean)" if case.mixture else
                                               " (mean of the sample)" if case.sized else ""),
                 f(sig), "m"))
    sd = p.size_distribution
    if sd is not None:
        d = case.diameters()
        rows.append(("particles", "size distribution",
                     f"{sd['kind']}, requested mean {f(sd['mean'])} m and polydispersity δ = "
                     f"{f(sd['polydispersity'])} (seed {sd['seed']}); the sample: δ = "
                     f"{f(float(np.std(d) / np.mean(d)), 4)}, σ from {f(float(d.min()), 4)} to "
                     f"{f(float(d.max()), 4)} m", ""))
    if case.mixture:
        for sp, n in zip(p.species, case.species_counts(), strict=True):
            rows.append(("particles", f"species {sp['name']}",
                         f"{n} spheres, σ = {f(sp['diameter'])} m, ρ = {f(sp['density'])} kg/m³",
                         ""))
    else:
        rows.append(("particles", "material density, ρ<sub>s</sub>", f(p.density), "kg/m³"))
    rows.append(("particles", "mass, number mean of m<sub>i</sub> = ρ<sub>s</sub>"
                 "πσ<sub>i</sub>³/6" if case.sized else "mass, m = ρ<sub>s</sub>πσ³/6",
                 f(case.mass), "kg"))
    L = case.L
    rows.append(("box", "edges L<sub>x</sub> × L<sub>y</sub> × H",
                 " × ".join(f(x) for x in L) + " (" + " × ".join(f(x / sig, 3) for x in L)
                 + " σ)", "m"))
    kind = {"periodic": "periodic in x, y, z (no mean flow)",
            "lees-edwards": "Lees–Edwards images: unbounded simple shear u = γ(z − H/2) x̂ "
                            "(docs/physics.md §3.5)",
            "walls": "periodic in x, y; walls of hemispheres at z = 0 and H "
                     "(docs/physics.md §3.6)"}[case.boundary.kind]
    rows.append(("boundary", "kind", kind, ""))
    if case.lees_edwards:
        rows.append(("boundary", "shear rate, γ", f(case.shear_rate), "1/s"))
    if case.walled:
        w = case.walls
        ub, ut = case.wall_velocities
        rows.append(("boundary", "apparent shear rate, γ = (u<sub>top</sub> − "
                     "u<sub>bottom</sub>)/H", f(case.apparent_shear_rate), "1/s"))
        rows.append(("walls", "wall velocities along x (bottom, top)", f"{f(ub)}, {f(ut)}",
                     "m/s"))
        if w is not None:
            count = w.count if w.count is not None else (s.get("start") or {}).get(
                "wall_hemispheres")
            rows.append(("walls", "hemispheres per wall",
                         f"{count if count is not None else 'automatic'} ({w.arrangement}; "
                         f"{'both walls move' if w.moving == 'both' else 'only the top moves'})",
                         ""))
    g = case.gravity.g if case.gravity is not None else 0.0
    rows.append(("body force", "gravity along −z, g", f(g) if g else "none",
                 "m/s²" if g else ""))
    if case.loaded:
        lo = case.load
        rows.append(("load", "normal load on the top wall, P", f(case.load_pressure), "Pa"))
        if case.stress_scale > 0:
            rows.append(("load", "scaled load, P/(ρ<sub>s</sub>σ²γ²)",
                         f(case.load_pressure / case.stress_scale), _ONE))
        if lo.wall_mass_particles is not None:
            rows.append(("load", "top wall mass", f(lo.wall_mass_particles), "particle masses"))
    c = case.collision
    if c.restitution == "constant":
        law = f"constant e = {f(c.e0)}"
        unit = _ONE
    else:
        law = (f"e(V<sub>n</sub>) = 1 − (1 − e<sub>0</sub>)(V<sub>n</sub>/V<sub>0</sub>)"
               f"<sup>α</sup>, e<sub>0</sub> = {f(c.e0)}, V<sub>0</sub> = {f(c.V0)} m/s, "
               f"α = {f(c.alpha)} (docs/physics.md §2)")
        unit = ""
    rows.append(("collisions", "normal restitution", law, unit))
    rows.append(("collisions", "friction coefficient, μ", f(c.mu) + (" (smooth)" if c.mu == 0
                                                                       else ""), _ONE))
    if c.mu > 0:
        rows.append(("collisions", "tangential restitution, β<sub>0</sub>", f(c.beta0), _ONE))
        rows.append(("collisions", "moment of inertia factor, K = 4I/(mσ²)", f(c.K), _ONE))
    if c.tc > 0:
        rows.append(("collisions", "TC model duration, t<sub>c</sub> (docs/physics.md §3.9)",
                     f(c.tc), "s"))
    ini = case.initial
    rows.append(("start", "initial state", ini.kind, ""))
    rows.append(("start", "initial temperature", f(ini.temperature), _T))
    rows.append(("start", "random seed", str(ini.seed), ""))
    r = case.run

    def phase(time, cpp):
        if time is not None:
            return f(time), "s"
        if cpp is not None:
            return f(cpp), "collisions per particle"
        return "none", ""

    rows.append(("run", "equilibration", *phase(r.equilibrate_time,
                                                r.equilibrate_collisions_per_particle)))
    rows.append(("run", "production", *phase(r.time, r.collisions_per_particle)))
    if "production_time" in s:
        gamma = case.apparent_shear_rate
        strain = f" (strain γΔt = {f(gamma * s['production_time'], 3)})" if gamma else ""
        rows.append(("run", "production time as run", format_number(s["production_time"]) + strain,
                     "s"))
    if r.sample_interval is not None:
        rows.append(("run", "sample interval", f(r.sample_interval), "s"))
    if r.frame_interval is not None:
        rows.append(("run", "frame interval", f(r.frame_interval), "s"))
    if case.diffusion is not None and case.diffusion.enabled:
        rows.append(("measurements", "self-diffusion on the fly", "MSD and Green–Kubo", ""))
    if case.labelling is not None:
        lab = case.labelling
        rows.append(("measurements", "labelling slab",
                     f"z<sub>0</sub> = {f(lab.z0)}, ℓ = {f(lab.thickness)}", "m"))
    return rows


# --- kinetic theory ------------------------------------------------------------------------------
#: the g0 forms of the theory columns (docs/physics.md §5)
THEORY_G0 = {"cs": "Carnahan–Starling g<sub>0</sub>", "goldshtein": "Goldshtein g<sub>0</sub>"}


def theory_applicability(case) -> str | None:
    """None if the kinetic theory of steady homogeneous simple shear (docs/physics.md §8)
    applies to ``case``, else the reason (words) why not.
    """
    if case.walled:
        return ("Not applicable: between walls the flow is inhomogeneous (φ, u<sub>x</sub> and T "
                "vary across the gap, with slip and layering at the walls), while the theory of "
                "docs/physics.md §8 is that of homogeneous simple shear. Compare the slice "
                "profiles and the wall stresses instead.")
    if case.mixture:
        return ("Not applicable: the theory of docs/physics.md §8 is for identical spheres; "
                "this run is a mixture.")
    if case.sized:
        return ("Not applicable: the theory of docs/physics.md §8 is for identical spheres; "
                "every sphere of this run has a diameter of its own (a size distribution).")
    if case.collision.mu > 0:
        return ("Not applicable: the theory of docs/physics.md §8 is for smooth spheres; this "
                f"run has friction μ = {format_number(case.collision.mu)}.")
    if not case.lees_edwards:
        return None  # the equilibrium-type rows (Z, collision rate) still apply
    if case.collision.e0 >= 1.0:
        return ("Not applicable: an elastic flow has no steady sheared state (viscous heating "
                "is not balanced by dissipation).")
    return None


def theory_comparison(case, summary: dict) -> dict[str, Any]:
    """Kinetic-theory predictions beside the measured values.

    Lees–Edwards (unbounded simple shear, smooth identical spheres): T*, p*, S*_xz, Γ* and D* of
    docs/physics.md §8.1–8.2 at the self-consistent effective restitution e_eff of the law
    (docs/physics.md §8.6; e_eff = e for a constant e), for the Carnahan–Starling and the
    Goldshtein g0; and, at the measured T, Enskog's Z and collision frequency
    (docs/physics.md (8.1.8), (4.5.3)). Periodic boxes get the last two only.

    Returns ``{"applicable": bool, "reason": str | None, "e_eff": {g0: e}, "rows": [...]}``,
    each row ``{"key", "measured", "error", "theory": {g0: value}, "deviation": {g0: %}}``
    (deviation = measured/theory − 1 in per cent).
    """
    from .. import theory

    reason = theory_applicability(case)
    out: dict[str, Any] = {"applicable": reason is None, "reason": reason, "e_eff": {},
                           "rows": []}
    if reason is not None:
        return out
    phi, sigma = case.particles.phi, case.sigma
    law = case.collision
    alpha = law.alpha if law.restitution == "velocity-dependent" else 0.0
    predicted: dict[str, dict[str, float]] = {}
    T = summary.get("T")
    aniso = None
    if all(summary.get(k) for k in ("T_x", "T_y", "T_z")):
        aniso = (summary["T_x"], summary["T_y"], summary["T_z"])
    for g0 in THEORY_G0:
        pred: dict[str, float] = {}
        e = law.e0
        if case.lees_edwards:
            gamma = case.shear_rate
            sc = theory.effective_restitution(phi, sigma, gamma, law.e0, law.V0, alpha,
                                              g0=g0, anisotropy=aniso)
            e = sc.e_eff
            out["e_eff"][g0] = e
            pred["T_star"] = float(theory.T_star(phi, e, g0=g0))
            pred["p_star"] = float(theory.p_star(phi, e, g0=g0))
            pred["pxz_star"] = float(theory.S_xz_star(phi, e, g0=g0))
            pred["Gamma_star"] = float(theory.Gamma_star(phi, e, g0=g0))
            for key in ("D_star_msd_z", "D_star_gk_z", "D_star_labelling"):
                pred[key] = float(theory.D_star(phi, e, g0=g0))
        pred["Z"] = float(theory.compressibility_factor(phi, e, g0=g0))
        if T:
            pred["collision_rate"] = float(theory.collision_frequency(phi, sigma, T, g0=g0))
        predicted[g0] = pred
    for key in predicted["cs"]:
        if key.startswith("D_star") and key not in summary and key != "D_star_msd_z":
            continue  # one D* row when none was measured
        m = summary.get(key)
        deviation: dict[str, float | None] = {}
        for g in predicted:
            th = predicted[g][key]
            deviation[g] = 100.0 * (m / th - 1.0) if m is not None and th else None
        out["rows"].append({"key": key, "measured": m, "error": summary.get(f"{key}_error"),
                            "theory": {g: predicted[g][key] for g in predicted},
                            "deviation": deviation})
    return out


# --- steady state --------------------------------------------------------------------------------
#: a drift of more than this many standard errors is significant
STEADY_SIGMAS = 3.0
#: blocks per half of the production window
STEADY_BLOCKS = 5
#: a significant drift smaller than this fraction of the mean still counts as steady (the
#: tolerance of granflow.observers.thermo.ThermoObserver.STEADY_DRIFT)
STEADY_TOLERANCE = 0.02


def production_series(run_dir, case) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The production time series the run stores, for the steady-state verdict:
    ``{"T_star" or "T": (t [s], value), "pxz_star": (t, value)}``.

    The thermo observer's per-sample record in ``checkpoint.h5`` gives T [m²/s²] and, under
    shear, the shear stress between consecutive samples S_xz = −(Δ(Σσk_xJ_z)/Δt + mΣC_xC_z)/V
    (docs/physics.md (4.4.4)), both scaled to T*, S*_xz when there is a shear rate; without a
    checkpoint, the ``temperature`` observable of ``run.h5`` from the production start.
    """
    from pathlib import Path

    import h5py

    run_dir = Path(run_dir)
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    gamma = case.shear_rate
    sigma = case.sigma
    tr = None
    ck = run_dir / "checkpoint.h5"
    if ck.exists():
        with h5py.File(ck, "r") as f:
            meta = json.loads(f.attrs["meta"])
        tr = (meta.get("observers") or {}).get("thermo", {}).get("trace")
    if tr and len(tr.get("t", [])) > 0:
        t = np.asarray(tr["t"], float)
        T = np.asarray(tr["T"], float)
        if gamma:
            out["T_star"] = (t, T / (sigma * gamma) ** 2)
            if len(t) > 1 and np.all(np.diff(t) > 0):
                V = float(np.prod(case.L))
                pxz = (np.diff(np.asarray(tr["virial_xz"], float)) / np.diff(t)
                       + np.asarray(tr["kin_xz"], float)[1:]) / V
                scale = case.particles.density * sigma ** 2 * gamma ** 2
                out["pxz_star"] = (t[1:], -pxz / scale)
        else:
            out["T"] = (t, T)
        return out
    with h5py.File(run_dir / "run.h5", "r") as f:
        g = f["observables/temperature"]
        t, T = g["time"][:], g["value"][:]
    s = run_dir / "summary.json"
    summ = json.loads(s.read_text()) if s.exists() else {}
    t0 = (summ["sim_time"] - summ["production_time"] if "production_time" in summ
          else case.equilibrate_time)
    keep = t >= t0 - 1e-9 * max(1.0, abs(t0))
    t, T = t[keep], T[keep]
    out["T_star" if gamma else "T"] = (t, T / (sigma * gamma) ** 2 if gamma else T)
    return out


def half_drift(t, x, n_blocks: int = STEADY_BLOCKS) -> dict[str, Any]:
    """Compare the means of the first and second half of a production series.

    Each half is cut into ``n_blocks`` contiguous blocks; the standard error of a half's mean is
    the scatter of its block means, s/√n_blocks (block averaging, Flyvbjerg & Petersen,
    J. Chem. Phys. 91, 461 (1989)). The drift Δ = m₂ − m₁ has the standard error
    √(se₁² + se₂²). Verdict: "steady" if |Δ| ≤ :data:`STEADY_SIGMAS` standard errors;
    "steady within tolerance" if larger but |Δ|/|mean| < :data:`STEADY_TOLERANCE`; else
    "not steady". Fewer than 2 samples per block: "untested".

    Returns ``verdict``, ``mean``, ``first``, ``second``, ``first_err``, ``second_err``,
    ``drift`` (Δ), ``drift_err``, ``relative_drift`` (Δ/|mean|), ``sigmas`` (|Δ|/se), ``n``.
    """
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    n = len(x)
    if n < 4 * n_blocks:
        return {"verdict": "untested", "n": n}
    half = n // 2
    parts = (x[:half], x[half:2 * half])
    means, errs = [], []
    for part in parts:
        k = len(part) - len(part) % n_blocks
        b = part[len(part) - k:].reshape(n_blocks, -1).mean(axis=1)
        means.append(float(np.mean(part)))
        errs.append(float(np.std(b, ddof=1) / math.sqrt(n_blocks)))
    mean = float(np.mean(x[:2 * half]))
    drift = means[1] - means[0]
    err = math.hypot(*errs)
    rel = drift / abs(mean) if mean else math.nan
    sigmas = abs(drift) / err if err > 0 else (0.0 if drift == 0 else math.inf)
    if sigmas <= STEADY_SIGMAS:
        verdict = "steady"
    elif math.isfinite(rel) and abs(rel) < STEADY_TOLERANCE:
        verdict = "steady within tolerance"
    else:
        verdict = "not steady"
    return {"verdict": verdict, "mean": mean, "first": means[0], "second": means[1],
            "first_err": errs[0], "second_err": errs[1], "drift": drift, "drift_err": err,
            "relative_drift": rel, "sigmas": sigmas, "n": n}
