"""The study pages are generated from the data they describe: rebuilding each committed page
from its committed table gives the committed text, so a number on a page cannot drift from the
table it came from."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

DOCS = Path(__file__).resolve().parents[2] / "docs" / "reproduction"


@pytest.mark.parametrize("study, table, pages", [
    ("phase_diagram", "phase-diagram/phase_diagram.csv", ("README.md", "phase_diagram.md")),
    ("phi_grid", "phi-grid/comparison.csv", ("comparison.md",)),
    ("unbounded", "unbounded/comparison.csv", ("comparison.md",)),
    ("segregation", "segregation/segregation.csv", ("README.md",)),
])
def test_a_committed_page_is_its_table_rebuilt(study, table, pages, tmp_path):
    import importlib

    mod = importlib.import_module(f"granflow.reproduction.{study}")
    csv_path = DOCS / table
    # a study may read its neighbours' tables (the unbounded one reads the φ-grid's)
    for other in DOCS.glob("*/*.csv"):
        (tmp_path / other.parent.name).mkdir(exist_ok=True)
        shutil.copy(other, tmp_path / other.parent.name / other.name)
    out = tmp_path / csv_path.parent.name
    mod.run(out, from_csv=out / csv_path.name)
    for page in pages:
        assert (out / page).read_text() == (csv_path.parent / page).read_text(), page
