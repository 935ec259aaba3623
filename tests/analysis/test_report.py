"""granflow analyse: figures, analysis.json and report.html, checked in headless Chromium.

CI needs a Chromium binary at /usr/bin/chromium (Debian: ``apt-get install chromium``); without
it the browser test is skipped (the test installs nothing itself)."""
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from granflow.cli import main as cli_main

CHROMIUM = "/usr/bin/chromium"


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


@pytest.mark.skipif(not Path(CHROMIUM).exists(),
                    reason="no browser: /usr/bin/chromium is absent (apt-get install chromium)")
def test_report_opens_in_headless_chromium(analysed, tmp_path):
    """Chromium loads report.html; the page's load handler counts the images with a decoded
    natural width; every one must have loaded."""
    out = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=15000",
         f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
         (analysed / "report.html").as_uri()],
        capture_output=True, text=True, timeout=120)
    m = re.search(r'<body[^>]*data-images-total="(\d+)"[^>]*data-images-loaded="(\w+)"',
                  out.stdout)
    assert m, out.stdout[:500] + out.stderr[-2000:]
    total, loaded = m.groups()
    assert int(total) >= 9
    assert loaded == total, (total, loaded)
