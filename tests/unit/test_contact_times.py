"""The contact-time reproduction (thesis Table 2.1, docs/physics.md §3.1–§3.4): the engine's roots
against closed forms, numpy.roots and brentq, and the thesis's closed form against numpy.roots."""
import math

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from granflow.reproduction import STUDIES
from granflow.reproduction.contact_times import CASES, engine_root, evaluate, ferrari_roots, reference_roots


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_engine_root_against_independent_references(case):
    t = engine_root(case)
    ref = reference_roots(case)
    for name, x in ref.items():
        if name.startswith("ferrari"):
            continue
        if math.isinf(x):
            assert math.isinf(t), name
        else:
            assert t == pytest.approx(x, rel=1e-10, abs=0), name
    assert ref["numpy_roots"] == pytest.approx(ref["brentq"], rel=1e-10)


def test_cases_cover_both_equations_contacts_and_misses():
    kinds = {(c.equation, math.isinf(engine_root(c))) for c in CASES}
    assert kinds >= {("quadratic", False), ("quartic", False), ("quartic", True)}
    assert sum(c.exact is not None for c in CASES) >= 3


@pytest.mark.parametrize("case", [c for c in CASES if c.equation == "quartic"], ids=lambda c: c.name)
def test_thesis_closed_form_roots_are_the_quartic_roots(case):
    # with the cube-root branch of largest |k4 + k5|, eq. 2.17 gives the four roots of eq. 2.16
    q = [0.25 * case.a @ case.a, case.a @ case.v, np.dot(case.v, case.v) + case.a @ case.r,
         2 * np.dot(case.r, case.v), np.dot(case.r, case.r) - case.sigma**2]
    ours = ferrari_roots(case.r, case.v, case.a, case.sigma, None)
    ref = np.roots(q)
    # pair each root with its nearest counterpart: sorting would order a conjugate pair by the
    # rounding of its (equal) real parts and could swap its two members
    rows, cols = linear_sum_assignment(np.abs(ours[:, None] - ref[None, :]))
    scale = max(1e-3, np.max(np.abs(ref)))
    assert len(rows) == 4
    assert np.max(np.abs(ours[rows] - ref[cols])) < 1e-7 * scale


def test_principal_branch_fails_on_a_vertical_rise():
    # W6: the path is symmetric about its vertex, k4 + k5 = 0 on the principal branch
    rows = {r["case"]: r for r in evaluate()}
    assert math.isinf(rows["W6"]["ferrari"]) and not math.isinf(rows["W6"]["engine"])
    assert rows["W6"]["ferrari_branch_rel_diff"] < 1e-10


def test_study_writes_its_table(tmp_path):
    rows = STUDIES["contact-times"].run(tmp_path, log=lambda m: None)
    assert STUDIES["contact-times"].unfinished(rows) == []
    text = (tmp_path / "README.md").read_text()
    assert all(f"| {c.name} |" in text for c in CASES)
    assert (tmp_path / "contact_times.csv").read_text().count("\n") == len(CASES) + 1
