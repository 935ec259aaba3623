"""granflow analyse: figures, analysis.json and report.html, checked in headless Chromium.

CI needs a Chromium binary at /usr/bin/chromium (Debian: ``apt-get install chromium``); without
it the browser test is skipped (the test installs nothing itself)."""
import ast
import itertools
import json
import math
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from granflow import theory
from granflow.cli import main as cli_main
from granflow.config import Case
from granflow.report import quantities as Q

from .conftest import le_case

CHROMIUM = "/usr/bin/chromium"
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def analysed(le_run, tmp_path_factory):
    d = tmp_path_factory.mktemp("report") / "run"
    shutil.copytree(le_run["dir"], d)
    assert cli_main(["analyse", str(d)]) == 0
    return d


def test_analyse_writes_everything(analysed):
    """report.html references every figure, every figure exists as PNG, analysis.json holds
    the headline numbers (Γ*/S*_xz within 3 % of 1, u_x slope/γ within 2 % of 1)."""
    res = json.loads((analysed / "analysis.json").read_text())
    html = (analysed / "report.html").read_text()
    figs = res["figures"]
    assert {"temperature", "profiles", "rdf", "q6", "snapshot", "snapshot_layer",
            "snapshot_labelled", "velocity_field", "view3d"} <= set(figs)
    for rel in figs.values():
        assert (analysed / rel).read_bytes()[:4] == b"\x89PNG"
        assert f"src='{rel}'" in html
    assert res["collisions"]["gamma_over_pxz_star"] == pytest.approx(1.0, abs=0.03)
    assert res["profiles"]["ux_slope_over_gamma"] == pytest.approx(1.0, abs=0.02)
    assert "le-analysis-test" in html and "pxz_star" in html
    # the verdict and the theory comparison are kept machine-readable too
    assert res["steady_state"]["T_star"]["verdict"] in ("steady", "steady within tolerance")
    assert res["theory"]["applicable"] is True


# --- every summary key has a definition ------------------------------------------------------------
def _documented_summary_keys() -> set[str]:
    """The keys of the summary.json tables of docs/output.md, with {x,y,z} and _* expanded."""
    text = (ROOT / "docs" / "output.md").read_text()
    part = text.split("## summary.json", 1)[1].split("## Files that say", 1)[0]
    keys = set()
    errors = False
    for line in part.splitlines():
        if not line.startswith("| `"):
            continue
        first = line.split("|")[1]
        errors |= "(each with `_error`)" in first
        for k in re.findall(r"`([^`]+)`", first):
            if k.startswith("_"):
                continue
            k = k.replace("_*", "_{x,y,z}")
            m = re.search(r"\{([^}]*)\}", k)
            alts = m.group(1).split(",") if m else [""]
            for a in alts:
                keys.add(k[:m.start()] + a + k[m.end():] if m else k)
    if errors:  # "(each with `_error`)", and the starred ones are "the same"
        keys |= {f"{k}_error" for k in list(keys) if k.startswith("D_")}
    keys |= set(re.findall(r"`(D_star_labelling\w*)`", part))
    return keys


def _literal_summary_keys() -> set[str]:
    """String keys written by the summary code: ``out["k"] = …`` and ``{"k": …}`` literals in
    every function named ``summary`` or ``*_summary`` of granflow.simulation and the
    observers."""
    files = [ROOT / "src/granflow/simulation.py",
             *sorted((ROOT / "src/granflow/observers").glob("*.py"))]
    keys = set()
    for path in files:
        for fn in ast.walk(ast.parse(path.read_text())):
            if not (isinstance(fn, ast.FunctionDef)
                    and (fn.name == "summary" or fn.name.endswith("_summary"))):
                continue
            for node in ast.walk(fn):
                if (isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store)
                        and isinstance(node.slice, ast.Constant)
                        and isinstance(node.slice.value, str)):
                    keys.add(node.slice.value)
                if isinstance(node, ast.Tuple) and isinstance(node.ctx, ast.Store):
                    for elt in node.elts:  # out["a"], out["b"] = …
                        if isinstance(elt, ast.Subscript) and isinstance(elt.slice, ast.Constant):
                            keys.add(elt.slice.value)
                if isinstance(node, ast.Dict):
                    keys |= {k.value for k in node.keys
                             if isinstance(k, ast.Constant) and isinstance(k.value, str)}
    # the inner keys of the nested records (labelling, steady_state) are not summary keys
    nested = {"p", "D", "D_star", "D_star_error", "D_velocity", "n_plateau", "t_steady",
              "gradient", "flux", "curvature", "hyperbolic", "z", "concentration", "velocity",
              "steady", "untested", "relative_drift", "p_value", "slope"}
    return keys - nested


def test_every_summary_key_has_a_definition_or_is_hidden():
    """Each key docs/output.md documents and each literal key the summary code writes has a
    Quantity, is the ± of one, or is hidden on purpose; a new key fails here until it gets one."""
    documented = _documented_summary_keys()
    literal = _literal_summary_keys()
    assert {"T_star", "pxz_star", "energy_drift", "D_star_msd_z_error", "wall_stress_top",
            "T_local_star"} <= documented
    assert {"T_star", "pxz_star", "energy_drift", "wall_shear_top_star", "mean_gap",
            "D_star_labelling", "events_per_second"} <= literal
    assert Q.unexplained_keys(documented | literal) == []
    # the check itself sees an unknown key
    assert Q.unexplained_keys({"T_star", "brand_new_key"}) == ["brand_new_key"]
    # every quantity the page can show has words, a unit column and a description
    for key, q in Q.QUANTITIES.items():
        assert q.label and q.group in Q.GROUPS, key
        assert "_" not in q.label, key


def test_the_run_summary_has_no_unexplained_key(analysed):
    summary = json.loads((analysed / "summary.json").read_text())
    assert Q.unexplained_keys(summary) == []


# --- numbers, theory and the steady-state rule -----------------------------------------------------
def test_format_number():
    f = Q.format_number
    assert f(1.8817817) == "1.882"
    assert f(1.8817817, err=0.0098) == "1.8818"  # to the error's second figure
    assert f(0.000123456) == "1.235 × 10⁻⁴"
    assert f(600000) == "600\u2009000" and f(2000) == "2000"
    assert f(None) == "—" and f(float("nan")) == "—"
    assert Q.format_value(0.2447, err=0.0014) == "0.2447 ± 0.0014"
    assert Q.format_value([1.0, -0.5, 2.0]) == "(1.000, -0.5000, 2.000)"


def test_theory_comparison_of_an_unbounded_and_a_walled_case():
    """Lees–Edwards with constant e: e_eff = e and the theory columns are docs/physics.md §8.1's
    T*, p*, S*_xz at that e; deviations are measured/theory − 1. Walls: not applicable, because
    the flow is inhomogeneous."""
    case = le_case()
    summary = {"T": 2.0, "T_x": 2.2, "T_y": 1.9, "T_z": 1.9, "T_star": 2.0, "p_star": 0.9,
               "pxz_star": 0.25, "Gamma_star": 0.25, "Z": 2.3, "collision_rate": 6.5}
    th = Q.theory_comparison(case, summary)
    assert th["applicable"] and th["e_eff"]["cs"] == pytest.approx(0.9)
    rows = {r["key"]: r for r in th["rows"]}
    assert rows["T_star"]["theory"]["cs"] == pytest.approx(float(theory.T_star(0.2, 0.9, "cs")))
    assert rows["pxz_star"]["theory"]["goldshtein"] == pytest.approx(
        float(theory.S_xz_star(0.2, 0.9, "goldshtein")))
    dev = rows["T_star"]["deviation"]["cs"]
    assert dev == pytest.approx(100 * (2.0 / float(theory.T_star(0.2, 0.9, "cs")) - 1))
    assert rows["D_star_msd_z"]["measured"] is None  # no [diffusion]: shown as not measured
    walled = Case.from_dict({
        "name": "w", "particles": {"N": 200, "phi": 0.2}, "box": {"Lx": 1.0, "Ly": 1.0, "H": 1.0},
        "boundary": {"kind": "walls", "shear_rate": 2.0}, "walls": {"count": 16},
        "collision": {"e0": 0.9}, "initial": {"temperature": 0.01}, "run": {"time": 1.0}})
    th = Q.theory_comparison(walled, summary)
    assert not th["applicable"] and "inhomogeneous" in th["reason"] and th["rows"] == []


def test_half_drift_rule():
    """Stationary noise is steady; a 10 % ramp is not and its drift is reported; a significant
    but 1 % ramp is steady within the 2 % tolerance; a short series is untested."""
    rng = np.random.default_rng(1)
    t = np.arange(400.0)
    noise = rng.normal(0.0, 0.05, t.size)
    assert Q.half_drift(t, 1.0 + noise)["verdict"] == "steady"
    ramp = Q.half_drift(t, 1.0 + 0.2 * (t / t[-1] - 0.5) + noise)
    assert ramp["verdict"] == "not steady"
    assert ramp["relative_drift"] == pytest.approx(0.1, abs=0.02)
    assert ramp["sigmas"] > Q.STEADY_SIGMAS
    small = Q.half_drift(t, 1.0 + 0.02 * (t / t[-1] - 0.5) + 0.1 * noise)
    assert small["verdict"] == "steady within tolerance" and small["sigmas"] > Q.STEADY_SIGMAS
    assert Q.half_drift(t[:10], 1.0 + noise[:10])["verdict"] == "untested"


# --- the rendered page -----------------------------------------------------------------------------
class _Page(HTMLParser):
    """The visible text of a page (no script, style, title or the collapsed case.toml), the
    cells of each <tr data-key> by key, and the <body> attributes."""

    SKIP = {"script", "style", "title", "pre"}

    def __init__(self):
        super().__init__()
        self.text: list[str] = []
        self.rows: dict[str, dict[str, list[str]]] = {}
        self.body: dict[str, str] = {}
        self._skip = 0
        self._row: str | None = None
        self._table: str | None = None
        self._cells: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in self.SKIP:
            self._skip += 1
        if tag == "body":
            self.body = {k: v or "" for k, v in a.items()}
        if tag == "table":
            self._table = a.get("id") or "table"
        if tag == "tr":
            self._row = a.get("data-key")
            if self._row:
                self.rows.setdefault(f"{self._table}:{self._row}", {"cells": []})
        if tag in ("td", "th") and self._row:
            self.rows[f"{self._table}:{self._row}"]["cells"].append("")

    def handle_endtag(self, tag):
        if tag in self.SKIP:
            self._skip -= 1
        if tag == "tr":
            self._row = None

    def handle_data(self, data):
        if self._skip:
            return
        self.text.append(data)
        if self._row:
            cells = self.rows[f"{self._table}:{self._row}"]["cells"]
            if cells:
                cells[-1] += data


def _dump_dom(page: Path, profile: Path) -> str:
    out = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", "--virtual-time-budget=15000", f"--user-data-dir={profile}",
         "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=180)
    assert "<body" in out.stdout, out.stderr[-2000:]
    return out.stdout


def _shown_equals(shown: str, value: float) -> bool:
    """``shown`` (a fixed-point number, maybe with ± error) is ``value`` rounded to its digits."""
    number = shown.split("±")[0].strip().replace("\u2009", "")
    decimals = len(number.split(".")[1]) if "." in number else 0
    return float(number) == pytest.approx(round(value, decimals), abs=0.51 * 10 ** -decimals)


@pytest.mark.skipif(not Path(CHROMIUM).exists(),
                    reason="no browser: /usr/bin/chromium is absent (apt-get install chromium)")
def test_report_reads_as_a_results_page_in_headless_chromium(analysed, tmp_path):
    """Chromium renders report.html (no network); from the rendered DOM: every image decoded;
    the measured T*, S*_xz printed equal summary.json's to the shown digits, with the
    Carnahan–Starling theory value of docs/physics.md §8.1 and the deviation beside them; units
    are printed; no summary key is visible as a label; null values are explained; the
    steady-state verdict and its rule are stated."""
    page = _Page()
    page.feed(_dump_dom(analysed / "report.html", tmp_path / "profile"))
    total, loaded = page.body.get("data-images-total"), page.body.get("data-images-loaded")
    assert total is not None and int(total) >= 9
    assert loaded == total, (total, loaded)
    summary = json.loads((analysed / "summary.json").read_text())
    case = Case.from_file(analysed / "case.toml")
    e = case.collision.e0
    visible = " ".join(page.text)
    for key, predict in (("T_star", theory.T_star), ("pxz_star", theory.S_xz_star),
                         ("p_star", theory.p_star)):
        cells = page.rows[f"theory:{key}"]["cells"]
        # quantity | symbol | measured | theory CS | Δ | theory GS | Δ | unit
        label, measured, th_cs, dev_cs, unit = cells[0], cells[2], cells[3], cells[4], cells[7]
        assert "_" not in label and label.strip()
        assert _shown_equals(measured, summary[key]), (key, measured, summary[key])
        expected = float(predict(case.particles.phi, e, g0="cs"))
        assert _shown_equals(th_cs, expected), (key, th_cs, expected)
        dev = float(dev_cs.replace("%", "").replace("+", ""))
        assert dev == pytest.approx(100 * (summary[key] / expected - 1), abs=0.051)
        assert "dimensionless" in unit and "σ" in unit
    # the summary table: units beside the values, T in SI
    assert page.rows["table:T"]["cells"][3].strip() == "m²/s²"
    assert page.rows["table:P"]["cells"][3].strip() == "Pa"
    assert page.rows["table:collision_rate"]["cells"][3].strip() == "1/s"
    assert _shown_equals(page.rows["table:T_star"]["cells"][2], summary["T_star"])
    # no raw key visible anywhere (case.toml is collapsed in <details><pre>, not counted)
    raw = [k for k in itertools.chain(summary, Q.QUANTITIES) if "_" in k
           and re.search(rf"(?<![\w/]){re.escape(k)}(?!\w)", visible)]
    assert raw == []
    assert "None" not in visible.split() and "null" not in visible.split()
    assert summary["energy_drift"] is None
    assert "energy is conserved only in elastic smooth runs" in page.rows[
        "table:energy_drift"]["cells"][2]
    # the case parameters and the steady-state verdict
    assert "Case parameters" in visible and "Lees–Edwards" in visible
    assert re.search(r"Steady state:\s+(steady|not steady)", visible)
    assert f"larger than {Q.STEADY_SIGMAS:g} standard errors" in visible
    steady = page.rows["steady:T_star"]["cells"]
    assert steady[5].startswith(("steady", "not steady"))
    # captions say what to look for
    assert visible.count("Figure ") >= int(total) and "Look for" in visible
    assert math.isfinite(summary["T_star"])
