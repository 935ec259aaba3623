"""Case files: the two example case files load unchanged; bad input gives errors that name the
field, the value and what is allowed; nothing is written on a failed start."""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from granflow.config import Case, builtin_cases, load_case
from granflow.errors import ConfigError, OverlapError

ELASTIC = textwrap.dedent("""
    name = "elastic-0.30"
    [particles]
    N = 4000
    phi = 0.30
    diameter = 1.0
    density = 1.0
    [box]
    shape = "cube"
    [boundary]
    kind = "periodic"
    [collision]
    restitution = "constant"
    e0 = 1.0
    [initial]
    kind = "random"
    temperature = 1.0
    seed = 7
    [run]
    equilibrate_collisions_per_particle = 50
    collisions_per_particle = 200
""")


def test_example_cases_resolve():
    case = Case.from_toml(ELASTIC)
    side = (4000 * np.pi / (6 * 0.30)) ** (1 / 3)
    assert case.sigma == 1.0
    assert case.L == pytest.approx((side, side, side), rel=1e-14)
    shear = load_case("le-demo")
    # σ from N π σ³/6 = φ V (docs/physics.md §8.3: U1 has σ = 0.03317 m)
    assert shear.sigma == pytest.approx(0.03317, abs=5e-6)
    assert shear.lees_edwards and shear.shear_rate == 2.0
    assert set(builtin_cases()) >= {"elastic-demo", "le-demo"}


def test_resolved_case_round_trips():
    case = load_case("le-demo")
    again = Case.from_toml(case.to_toml())
    assert again.to_dict() == case.to_dict()
    assert again.config_id() == case.config_id()


def _with(text, old, new):
    assert old in text
    return text.replace(old, new)


@pytest.mark.parametrize("old,new,words", [
    ("N = 4000", "N = 4000\ncolour = 3", ["colour", "[particles]", "allowed"]),
    ("N = 4000", 'N = "many"', ["[particles] N", "'many'", "integer"]),
    ("phi = 0.30", "phi = 0.55", ["[particles] phi", "0.55", "random", "0.45"]),
    ("e0 = 1.0", "e0 = 1.2", ["[collision] e0", "1.2", "[0, 1]"]),
    ("e0 = 1.0", "e0 = -0.1", ["[collision] e0", "-0.1", "[0, 1]"]),
    ('kind = "periodic"', 'kind = "spherical"', ["[boundary] kind", "spherical", "lees-edwards"]),
    ('kind = "periodic"', 'kind = "lees-edwards"', ["shear_rate", "> 0"]),
    ("temperature = 1.0", "temperature = true", ["[initial] temperature", "True", "wrong type"]),
    ("collisions_per_particle = 200", "", ["exactly one of time or collisions_per_particle"]),
    ("[run]", "[runn]", ["unknown key 'runn'", "allowed"]),
])
def test_bad_input_names_the_problem(old, new, words):
    with pytest.raises(ConfigError) as err:
        Case.from_toml(_with(ELASTIC, old, new))
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_overdetermined_diameter_is_an_error():
    text = _with(ELASTIC, 'shape = "cube"', "Lx = 20.0\nLy = 20.0\nH = 20.0")
    with pytest.raises(ConfigError, match="over-determined"):
        Case.from_toml(text)


def test_overrides():
    case = load_case("le-demo").with_overrides(["particles.N=2000", "run.time=1.5",
                                                  "collision.e0=0.9"])
    assert case.N == 2000 and case.run.time == 1.5 and case.collision.e0 == 0.9
    assert case.sigma == pytest.approx((6 * 0.185 / (np.pi * 2000)) ** (1 / 3))
    with pytest.raises(ConfigError, match="section.key=value"):
        load_case("le-demo").with_overrides(["nonsense"])


def test_overlapping_supplied_state_is_rejected(tmp_path):
    from granflow.simulation import Simulation

    case = Case.from_toml(ELASTIC).with_overrides(["particles.N=200"])
    L = case.L
    rng = np.random.default_rng(0)
    r = rng.random((200, 3)) * L
    r[1] = r[0] + np.array([0.5, 0, 0])  # 0.5 σ apart
    state = tmp_path / "state.npz"
    np.savez(state, position=r)
    bad = case.with_overrides(["initial.kind='file'", f"initial.file='{state}'"])
    with pytest.raises(OverlapError, match="overlap"):
        Simulation(bad, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_cli_bad_case_writes_nothing(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(_with(ELASTIC, "e0 = 1.0", "e0 = 1.5"))
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "granflow.cli", "run", str(bad), "--out",
                           str(out), "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "[collision] e0 = 1.5" in proc.stderr
    assert not out.exists()


def test_auto_neighbour_search_follows_the_case():
    """"auto" stays in the file and is decided from the case as it is now, so an override of φ
    re-decides it; lists are refused with Lees–Edwards."""
    dilute = load_case("elastic-demo")
    dense = dilute.with_overrides(["particles.phi=0.45"])
    assert dilute.neighbour_search == "cells" and dilute.skin is None
    assert dense.neighbour_search == "lists" and dense.skin == pytest.approx(0.4 * dense.sigma)
    assert dense.engine.neighbour_search == "auto"
    assert load_case("le-demo").with_overrides(["particles.phi=0.45"]).neighbour_search == "cells"
    # between walls lists need walls at constant velocity: DB7 and DG1 take them, NL1 (a load)
    # does not
    assert load_case("DB7").neighbour_search == "lists"
    assert load_case("DG1").neighbour_search == "lists"
    assert load_case("NL1").neighbour_search == "cells"
    assert load_case("BL1").neighbour_search == "cells"  # φ = 0.35
    with pytest.raises(ConfigError, match=r"with a \[load\] on the top wall"):
        load_case("NL1").with_overrides(["engine.neighbour_search='lists'"])
    with pytest.raises(ConfigError, match="lists need a plain periodic box"):
        load_case("le-demo").with_overrides(["engine.neighbour_search='lists'"])
