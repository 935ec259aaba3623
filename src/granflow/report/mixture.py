"""The species-aware part of ``granflow analyse DIR`` for spheres of several sizes: a mixture of
``[particles] species`` or a continuous ``size_distribution``.

For a mixture the run report adds: profiles per species φ_s(z), u_x,s(z), T_s(z)
(docs/physics.md §4.7), the partial g_st(r) with their contact values at σ_st against BMCSL
(§5.1), the bond order of each species' own bonds (§6, each pair cut at 1.2 σ_st), the
collision rates per species pair against Enskog (§4.6) and the dissipation of each pair type
per slice (§4.4, §4.6). What still uses one diameter, the number-mean σ̄, is listed by
:func:`mean_diameter_notes` with the reason, and the page says so.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from . import figures

#: captions (trusted HTML) of the mixture figures, and of the standard ones whose meaning changes
CAPTIONS = {
    "profiles_species": "Slice profiles per species (docs/physics.md §4.7): solid fraction "
                        "φ<sub>s</sub>, mean streamwise velocity u<sub>x,s</sub> and "
                        "temperature T<sub>s</sub> (per unit mass of the mean mass, about the "
                        "mixture's flow) of each species in its colour, the mixture's in black "
                        "dashes. Σ<sub>s</sub> φ<sub>s</sub> = φ in every slice. Look for a "
                        "species gathering at one wall or in the middle (segregation) and for "
                        "T<sub>s</sub> that differ (no equipartition).",
    "partial_rdf": "Partial radial distributions g<sub>st</sub>(r) of each species pair against "
                   "r/σ̄ (σ̄ the number-mean diameter); dotted lines at the pair contact "
                   "distances σ<sub>st</sub> = (σ<sub>s</sub> + σ<sub>t</sub>)/2, dots the "
                   "contact values extrapolated from the first bins, squares the BMCSL values "
                   "(docs/physics.md §1.5, §5.1). Each g<sub>st</sub> starts at its own "
                   "σ<sub>st</sub>; look for contact values far from BMCSL, and for split "
                   "second peaks of the like pairs (one species ordering).",
    "scaled_rdf": "Pair correlation of the spheres of all sizes against r/σ<sub>ij</sub>, each "
                  "pair's distance over its own contact distance σ<sub>ij</sub> = "
                  "(σ<sub>i</sub> + σ<sub>j</sub>)/2, so that every contact is at 1 "
                  "(docs/physics.md §5.2). Dot: the contact value extrapolated from the first "
                  "bins; square: BMCSL for the sample; triangle (elastic runs): the value the "
                  "measured pressure implies through the virial. Look for the dot off the "
                  "square, and for split second peaks (ordering).",
    "q6_species": "Bond order Q<sub>6</sub> of each species' own bonds (pairs of that species "
                  "closer than 1.2 σ<sub>ss</sub>) over the run, with the fcc level. One "
                  "species rising toward the line while the others stay low means that species "
                  "orders on its own.",
    "collisions_pairs": "Dissipation Γ*(z) of the collisions of each species pair (contact "
                        "point binned by height; docs/physics.md §4.4, §4.6), their sum "
                        "(black) and the profile of all collisions (open circles), which it "
                        "equals in a periodic box; between walls the difference is the "
                        "dissipation in collisions with the wall hemispheres. Shows which pairs "
                        "carry the dissipation, and where.",
    "snapshot": "Particle centres of the last frame projected on the y–z plane, each disc at "
                "its sphere's own diameter, one colour per species. Look for voids, clusters, "
                "bands across z, or one species gathering in a band (segregation).",
    "snapshot_layer": "y–z projection of the layer around x = L<sub>x</sub>/2, one mean "
                      "diameter thick on either side, each disc at its own size and in its "
                      "species' colour: the local packing of the species.",
    "view3d": "3D view of the last frame, one colour per species.",
    "q6": "Global bond-orientational order Q<sub>6</sub> over the run, a pair being a bond "
          "when closer than 1.2 σ<sub>ij</sub> (its own contact distance), with the fcc level "
          "0.575. A disordered fluid of a few thousand spheres stays near 0.02–0.05; a rise "
          "toward the fcc line means ordering.",
}

#: captions of a continuous size distribution (one species, every sphere its own size)
SIZED_CAPTIONS = {
    "snapshot": CAPTIONS["snapshot"].replace(", one colour per species", ""),
    "snapshot_layer": "y–z projection of the layer around x = L<sub>x</sub>/2, one mean "
                      "diameter thick on either side, each disc at its sphere's own diameter.",
    "q6": CAPTIONS["q6"],
}


def species_names(case) -> list[str]:
    """The names of a mixture's species, in the order of ``[particles] species``."""
    return [str(sp["name"]) for sp in case.particles.species]


def species_diameters(case) -> np.ndarray:
    """σ_s of each species [m], (S,)."""
    return np.array([float(sp["diameter"]) for sp in case.particles.species])


def mean_diameter_notes(case) -> list[str]:
    """Where the report of spheres of several sizes still uses the number-mean diameter σ̄, and
    why it is the right quantity there (sentences, trusted HTML).
    """
    notes = [
        "The starred quantities (T*, S*, Γ*, D*) and the strain are scaled by σ̄ and by "
        "ρ<sub>s</sub> = [particles] density: a unit, not a physical claim; with one σ̄ per run "
        "they compare runs of the same mixture.",
        "The slices across z are chosen from the number of spheres and the temperature "
        "(Loose–Ciccotti, docs/physics.md §4.3), not from a diameter; each sphere enters them "
        "with its own radius and mass (docs/physics.md §4.7).",
        "The temperature history and the summary's T are per unit mass of the mean mass "
        "m̄ (k T/m̄), so that a mixture in equipartition has T<sub>s</sub> = T for every "
        "species.",
        "The layer snapshot is ±σ̄ thick and the labelled subset the lowest fifth of the box: "
        "geometric choices of what to draw.",
    ]
    if case.mixture:
        notes.append("The partial g<sub>st</sub>(r) are drawn against r/σ̄ so that all pairs "
                     "share one axis; each is cut and extrapolated at its own σ<sub>st</sub>.")
    elif case.walled:
        notes.append("A continuous size distribution has no species to split g(r), the "
                     "profiles or the MSD by. Between walls g(r) is that of all pairs against "
                     "r/σ̄ (the contact-scaled g(r/σ<sub>ij</sub>) of docs/physics.md §5.2 needs "
                     "a periodic z), its contact peak spread over the pair distances "
                     "σ<sub>ij</sub> of the sample, so no contact value is extracted.")
    else:
        notes.append("A continuous size distribution has no species to split the profiles or "
                     "the MSD by; g is taken against r/σ<sub>ij</sub>, each pair over its own "
                     "contact distance (docs/physics.md §5.2), not against r/σ̄.")
    notes.append("The kinetic-theory comparison is left out: the theory of docs/physics.md §8 "
                 "is for spheres of one size."
                 + (" The mixture's own theory is the collision rates (Enskog with BMCSL, §4.6) "
                    "and the contact values (BMCSL, §1.5) above." if case.mixture else ""))
    return notes


def species_profiles(prof, res: dict, figdir: Path, title: str, gamma: float) -> None:
    """Per-species profiles into ``res["species_profiles"]`` and the figure."""
    S = prof.n_species
    n_s = prof.species_particles_per_slice
    res["species_profiles"] = {
        "names": prof.species_names, "z": prof.z, "phi": prof.phi,
        "species_phi": prof.species_phi, "temperature": prof.temperature,
        "species_temperature": prof.species_temperature,
        "species_particles_per_slice": n_s, "ux": prof.velocity[:, 0],
        "species_ux": prof.species_velocity[:, :, 0],
        "phi_mean": [float(np.mean(prof.species_phi[k])) for k in range(S)],
        "T_mean": [float(np.nansum(n_s[k] * prof.species_temperature[k]) / np.sum(n_s[k]))
                   for k in range(S)]}
    res["figures"]["profiles_species"] = figures.species_profiles_figure(
        prof, figdir / "profiles_species.png", title, gamma)


def partial_rdf(run, case, prod_idx, res: dict, figdir: Path, title: str) -> None:
    """Partial g_st(r) over the frames ``prod_idx``, contact values against BMCSL."""
    from ..analysis import PartialRDF, feed
    from ..theory.mixture import bmcsl_contact_values

    d = species_diameters(case)
    widths = run.L if run.periodic_z else run.L[:2]
    r_max = min(3.0 * float(d.max()), 0.49 * float(np.min(widths)))
    prdf = feed(run.frames(prod_idx, ("position",)), PartialRDF(d, run.species, r_max=r_max))
    fractions = np.array([sp["fraction"] for sp in case.particles.species])
    bmcsl = bmcsl_contact_values(case.particles.phi, d, fractions)
    try:
        contact, err = prdf.contact_values()
    except ValueError:
        contact, err = None, None
    res["partial_rdf"] = {"n_frames": prdf.n_frames, "names": species_names(case),
                          "contact_distances": prdf.contact_distances,
                          "contact": contact, "contact_error": err, "bmcsl": bmcsl}
    res["figures"]["partial_rdf"] = figures.partial_rdf_figure(
        prdf, figdir / "partial_rdf.png", species_names(case), case.sigma, contact, bmcsl, title)


def scaled_rdf(run, case, prod_idx, res: dict, figdir: Path, title: str,
               summary: dict) -> None:
    """The contact-scaled g(r/σ_ij) of a size distribution over the frames ``prod_idx``, its
    contact value against BMCSL for the sample and, for an elastic run, against the value the
    measured Z implies (docs/physics.md §5.2).
    """
    from ..analysis import feed
    from ..analysis.mixture import ContactScaledRDF
    from ..theory.mixture import bmcsl_scaled_contact

    d = case.diameters()
    x_max = min(2.5, 0.49 * float(np.min(run.L)) / float(d.max()))
    a = feed(run.frames(prod_idx, ("position",)), ContactScaledRDF(d, x_max=x_max))
    try:
        g, err = a.contact_value()
    except ValueError:
        g, err = None, None
    th = bmcsl_scaled_contact(case.particles.phi, d)
    virial = None
    if summary.get("Z") is not None and case.collision.e0 >= 1.0 and not case.shear_rate:
        virial = a.pressure_contact(summary["Z"])
    res["scaled_rdf"] = {"n_frames": a.n_frames, "contact": g, "contact_error": err,
                         "bmcsl": th, "from_pressure": virial,
                         "mean_pair_cube": a.mean_pair_cube}
    res["figures"]["scaled_rdf"] = figures.scaled_rdf_figure(
        a, figdir / "scaled_rdf.png", g, th, virial, title)


def pair_collisions(run_dir: Path, case, cp, res: dict, figdir: Path, title: str,
                    summary: dict) -> None:
    """Collision rates per species pair (measured and Enskog) and the per-pair dissipation
    profiles of ``pair_collisions.json``, when the run recorded them.
    """
    from ..observers.pair_collisions import load_pair_profiles

    out: dict[str, Any] = {}
    if summary.get("pair_collision_rates") is not None:
        out["rates"] = summary["pair_collision_rates"]
        out["rates_enskog"] = summary.get("pair_collision_rates_enskog")
    path = run_dir / "pair_collisions.json"
    names = species_names(case)
    if path.exists():
        loaded = load_pair_profiles(path)
        if loaded is not None and loaded[1][0].n_windows:
            pairs, profs = loaded
            pair_names = [f"{names[a]}–{names[b]}" for a, b in pairs]
            gam = np.array([p.gamma_star for p in profs])
            D = np.array([p.dissipation_rate for p in profs])
            total_D = cp.dissipation_rate if cp is not None else None
            out.update(pairs=pair_names, z=profs[0].z, gamma_star=gam, dissipation_rate=D,
                       collisions=np.array([p.collisions for p in profs]),
                       dissipation_share=[float(x) for x in D.sum(axis=1) / D.sum()])
            if total_D is not None and len(total_D) == D.shape[1]:
                out["sum_over_total"] = float(D.sum() / total_D.sum())
            sheared = bool(case.apparent_shear_rate)
            res["figures"]["collisions_pairs"] = figures.pair_collisions_figure(
                profs[0].z, gam if sheared else D,
                None if cp is None else (cp.gamma_star if sheared else cp.dissipation_rate),
                pair_names, figdir / "collisions_pairs.png", title, case.L[2],
                label=r"$\Gamma^*$" if sheared else r"$D$ [W/m$^3$]")
    if out:
        res["pair_collisions"] = out


def species_order(Q_species: np.ndarray, tq: np.ndarray, prod_start: float, res: dict,
                  names: list[str], figdir: Path, title: str, gamma: float) -> None:
    """Per-species Q6 series (like bonds) into ``res`` and its figure."""
    Qs = np.asarray(Q_species, float)  # (S, F)
    prod = tq >= prod_start
    with np.errstate(invalid="ignore"):
        means = [float(np.nanmean(q[prod])) if np.any(prod & np.isfinite(q)) else None
                 for q in Qs]
    res["q6_series"]["species_mean_production"] = means
    res["figures"]["q6_species"] = figures.species_order_figure(
        tq, Qs, names, figdir / "q6_species.png", 6, title, gamma)


def _fmt(x, err=None) -> str:
    from .quantities import format_value

    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return format_value(x, err=err)


def _esc(x) -> str:
    import html

    return html.escape(str(x))


def html_section(res: dict, notes: list[str]) -> str:
    """The page's "Sizes and species" section (trusted HTML): per-species tables and the notes
    on the mean diameter.
    """
    parts: list[str] = []
    rows: list[str] = []
    sp = res.get("species_profiles")
    if sp:
        rows_html = "".join(
            f"<tr data-species='{_esc(n)}'><td>{_esc(n)}</td><td class='num'>{_esc(_fmt(p))}"
            f"</td><td class='num'>{_esc(_fmt(t))}</td></tr>"
            for n, p, t in zip(sp["names"], sp["phi_mean"], sp["T_mean"], strict=True))
        parts.append("<h3>Profiles per species</h3><table class='q' id='species-profiles'>"
                     "<thead><tr><th>species</th><th>mean of the slices' φ<sub>s</sub></th>"
                     "<th>T<sub>s</sub>, slices weighted by n<sub>s</sub> [m²/s²]</th></tr>"
                     f"</thead><tbody>{rows_html}</tbody></table>")
    pr = res.get("partial_rdf")
    if pr:
        names = pr["names"]
        rows = []
        S = len(names)
        for a in range(S):
            for b in range(a, S):
                c = pr["contact"][a][b] if pr.get("contact") else None
                e = pr["contact_error"][a][b] if pr.get("contact_error") else None
                t = pr["bmcsl"][a][b]
                dev = f"{100 * (c / t - 1):+.1f} %" if c is not None and t else "—"
                rows.append(f"<tr><td>{_esc(names[a])}–{_esc(names[b])}</td>"
                            f"<td class='num'>{_esc(_fmt(pr['contact_distances'][a][b]))}</td>"
                            f"<td class='num'>{_esc(_fmt(c, e))}</td>"
                            f"<td class='num'>{_esc(_fmt(t))}</td><td class='num'>{dev}</td>"
                            "</tr>")
        parts.append("<h3>Partial pair correlations at contact (docs/physics.md §5.1)</h3>"
                     "<table class='q' id='partial-rdf'><thead><tr><th>pair</th>"
                     "<th>σ<sub>st</sub> [m]</th><th>g<sub>st</sub>(σ<sub>st</sub><sup>+</sup>)"
                     "</th><th>BMCSL</th><th>Δ</th></tr></thead><tbody>"
                     + "".join(rows) + "</tbody></table>")
    sr = res.get("scaled_rdf")
    if sr:
        c, t, v = sr.get("contact"), sr.get("bmcsl"), sr.get("from_pressure")
        dev = f"{100 * (c / t - 1):+.1f} %" if c is not None and t else "—"
        parts.append("<h3>Pair correlation at contact, all sizes (docs/physics.md §5.2)</h3>"
                     "<table class='q' id='scaled-rdf'><thead><tr><th>ḡ = g(r/σ<sub>ij</sub> → "
                     "1<sup>+</sup>)</th><th>BMCSL for the sample</th><th>Δ</th><th>from the "
                     "measured Z (virial)</th></tr></thead><tbody><tr>"
                     f"<td class='num'>{_esc(_fmt(c, sr.get('contact_error')))}</td>"
                     f"<td class='num'>{_esc(_fmt(t))}</td><td class='num'>{dev}</td>"
                     f"<td class='num'>{_esc(_fmt(v))}</td></tr></tbody></table>")
    st = res.get("steinhardt_last_frame") or {}
    q6s = (res.get("q6_series") or {}).get("species_mean_production")
    if st.get("Q_species") is not None:
        l6 = st["l"].index(6) if 6 in st["l"] else None
        names = (sp or pr or {}).get("names") or [str(k) for k in range(len(st["Q_species"]))]
        rows = []
        for k, n in enumerate(names):
            last = st["Q_species"][k][l6] if l6 is not None else None
            mean = q6s[k] if q6s else None
            rows.append(f"<tr><td>{_esc(n)}</td><td class='num'>{_esc(_fmt(last))}</td>"
                        f"<td class='num'>{_esc(_fmt(mean))}</td>"
                        f"<td class='num'>{st['n_bonds_species'][k]}</td></tr>")
        parts.append("<h3>Bond order per species (docs/physics.md §6)</h3>"
                     "<p>Bonds of a sphere of species s to spheres of the same species closer "
                     "than 1.2 σ<sub>ss</sub>: the order of each species' own arrangement "
                     "(fcc: 0.575).</p><table class='q' id='species-order'><thead><tr>"
                     "<th>species</th><th>Q<sub>6,s</sub>, last frame</th>"
                     "<th>⟨Q<sub>6,s</sub>⟩, production</th><th>bonds, last frame</th></tr>"
                     "</thead><tbody>" + "".join(rows) + "</tbody></table>")
    pc = res.get("pair_collisions")
    if pc:
        names = (sp or pr or {}).get("names") or []
        rows = []
        S = len(names)
        rates, th = pc.get("rates"), pc.get("rates_enskog")
        k = 0
        for a in range(S):
            for b in range(a, S):
                m = rates[a][b] if rates else None
                t = th[a][b] if th else None
                dev = f"{100 * (m / t - 1):+.1f} %" if m is not None and t else "—"
                share = pc.get("dissipation_share")
                rows.append(f"<tr><td>{_esc(names[a])}–{_esc(names[b])}</td>"
                            f"<td class='num'>{_esc(_fmt(m))}</td>"
                            f"<td class='num'>{_esc(_fmt(t))}</td><td class='num'>{dev}</td>"
                            f"<td class='num'>{_esc(_fmt(share[k]) if share else '—')}</td>"
                            "</tr>")
                k += 1
        extra = ""
        if pc.get("sum_over_total") is not None:
            extra = (f"<p>Dissipation of the species pairs summed over the whole box, over that "
                     f"of all collisions: {_esc(_fmt(pc['sum_over_total']))} (1 in a periodic "
                     "box, where every collision is of one pair type; between walls the rest "
                     "is dissipated at the wall hemispheres).</p>")
        parts.append("<h3>Collisions per species pair (docs/physics.md §4.6)</h3>"
                     "<table class='q' id='pair-collisions'><thead><tr><th>pair</th>"
                     "<th>ν<sub>st</sub> measured [1/(m³ s)]</th><th>Enskog with BMCSL "
                     "[1/(m³ s)]</th><th>Δ</th><th>share of the dissipation</th></tr>"
                     "</thead><tbody>" + "".join(rows) + "</tbody></table>" + extra)
    parts.append("<h3>Where one mean diameter σ̄ is still used, and why</h3><ul id='mean-sigma'>"
                 + "".join(f"<li>{n}</li>" for n in notes) + "</ul>")
    return "".join(parts)
