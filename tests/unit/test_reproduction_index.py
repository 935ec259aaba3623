"""docs/reproduction/README.md: one row per figure and table of the thesis, and every file it names exists."""
import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[2] / "docs" / "reproduction"


def _rows():
    return [line for line in (DOCS / "README.md").read_text().splitlines() if line.startswith("| ")]


def test_one_row_per_thesis_figure_and_table():
    figs = [re.match(r"\| Fig\. (\d+)\.(\d+) \|", r) for r in _rows()]
    figs = [(int(m[1]), int(m[2])) for m in figs if m]
    per_chapter = {1: 2, 2: 6, 3: 9, 4: 31, 5: 5}  # the captions "Figure (c.n)" of the thesis
    expected = [(c, n) for c, k in per_chapter.items() for n in range(1, k + 1)]
    assert figs == expected
    tables = [r.split("|")[1].strip() for r in _rows() if r.startswith("| Table ")]
    assert tables == ["Table 2.1", "Table 4.1", "Table 4.2"]


def test_every_row_names_a_file_or_says_why_not():
    for row in _rows():
        if row.startswith(("| Fig.", "| Table")):
            last = row.rstrip(" |").split(" | ")[-1]
            assert "](" in last or last.startswith(("illustration", "missing:")), row


def test_every_named_file_exists():
    links = re.findall(r"\]\(([^)]+)\)", (DOCS / "README.md").read_text())
    assert len(links) > 40
    missing = [p for p in links if not (DOCS / p).is_file()]
    assert missing == []


def test_the_count_sentence_is_the_rows_count():
    """The page's summary sentence counts its own rows (a row changed without it fails)."""
    text = (DOCS / "README.md").read_text()
    rows = [r for r in _rows() if r.startswith("| Fig.")]
    last = [r.rstrip(" |").split(" | ")[-1] for r in rows]
    illustrations = sum(x.startswith("illustration") for x in last)
    missing = sum(x.startswith("missing:") for x in last)
    with_file = len(rows) - illustrations - missing
    sentence = " ".join(text.split("The thesis has ", 1)[1].split("\n\n", 1)[0].split())
    assert f"{len(rows)} figures and 3 tables" in sentence
    assert f"The 3 tables and {with_file} figures have a file here" in sentence
    assert f"{illustrations} figures are illustrations" in sentence
    assert ("none is missing" in sentence) == (missing == 0)
