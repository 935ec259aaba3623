"""Case descriptions: TOML in, validated, resolved, TOML out.

A case is validated at load: every error names the field, the value and what is allowed, and is
raised before anything is written. Resolving fills defaults and derives what the file leaves
implicit (the diameter from N, φ and the box; a cube's side from N, φ and σ), so the resolved
``case.toml`` of a run folder describes the run completely. ``config_id()`` hashes the resolved
case and names a run in a sweep. The format is documented in ``docs/cases.md``.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from .errors import ConfigError

# field spec: (type, default, check, description of what is allowed). default REQUIRED = must be
# given; None = optional without default.
REQUIRED = object()


def _positive(x):
    return x > 0


def _nonneg(x):
    return x >= 0


def _unit(x):
    return 0.0 <= x <= 1.0


SCHEMA: dict[str, dict[str, tuple]] = {
    "particles": {
        "N": (int, REQUIRED, lambda x: x >= 2, "an integer ≥ 2"),
        "phi": (float, REQUIRED, lambda x: 0 < x < 0.7405, "a solid fraction in (0, 0.7405)"),
        "diameter": (float, None, _positive, "a length > 0 [m]"),
        "density": (float, 1.0, _positive, "a material density > 0 [kg/m³]"),
    },
    "box": {
        "shape": (str, None, lambda x: x in ("cube", "box"), "'cube' or 'box'"),
        "Lx": (float, None, _positive, "a length > 0 [m]"),
        "Ly": (float, None, _positive, "a length > 0 [m]"),
        "H": (float, None, _positive, "a length > 0 [m]"),
    },
    "boundary": {
        "kind": (str, "periodic", lambda x: x in ("periodic", "lees-edwards", "walls"),
                 "'periodic', 'lees-edwards' or 'walls'"),
        "shear_rate": (float, 0.0, _nonneg,
                       "a shear rate ≥ 0 [1/s] (with walls: the apparent rate U/H)"),
    },
    "walls": {
        "arrangement": (str, "irregular", lambda x: x in ("regular", "irregular"),
                        "'regular' (square array) or 'irregular' (random)"),
        "count": (int, None, lambda x: x >= 1, "hemispheres per wall, an integer ≥ 1"),
        "moving": (str, "both", lambda x: x in ("both", "top"),
                   "'both' (±γH/2) or 'top' (bottom fixed, top at γH)"),
        "seed": (int, 0, _nonneg, "an integer ≥ 0 (irregular layouts)"),
    },
    "labelling": {
        "z0": (float, None, _nonneg, "the slab's lower face z0 ≥ 0 [m]"),
        "thickness": (float, None, _positive, "the slab thickness ℓ > 0 [m]"),
        "direction": (str, "down", lambda x: x in ("down", "up"),
                      "'down' (label entries through the top face) or 'up'"),
        "p": (list, [1.0, 0.5, 0.2], lambda x: len(x) >= 1 and all(
            isinstance(v, (int, float)) and 0 < v <= 1 for v in x),
              "a list of labelling probabilities in (0, 1]"),
        "bins": (int, 10, lambda x: x >= 4, "an integer ≥ 4"),
        "seed": (int, 0, _nonneg, "an integer ≥ 0"),
    },
    "diffusion": {
        "enabled": (bool, False, lambda x: True, "true or false: MSD and Green–Kubo on the fly"),
        "msd_every": (int, 10, lambda x: x >= 1, "keep positions every this many samples, ≥ 1"),
        "vacf_particles": (int, 2000, lambda x: x >= 1,
                           "particles whose velocities are kept for the VACF, ≥ 1"),
        "vacf_samples": (int, 4000, lambda x: x >= 20,
                         "samples (from the start of production) kept for the VACF, ≥ 20"),
    },
    "gravity": {
        "g": (float, 0.0, _nonneg, "an acceleration ≥ 0 [m/s²] along -z on the particles"),
    },
    "load": {
        "pressure_star": (float, None, _positive,
                          "a normal load > 0 on the top wall as S*_z = P/(ρ_s σ² γ²)"),
        "pressure": (float, None, _positive, "a normal load > 0 on the top wall [Pa]"),
        "wall_mass_particles": (float, None, _positive,
                                "the top wall's mass > 0 in particle masses"),
        "update_interval": (float, None, _positive,
                            "a time > 0 [s] between updates of the wall's acceleration"),
        "headroom": (float, 0.25, _positive,
                     "room above the initial gap for the wall to rise, a fraction > 0 of H"),
    },
    "collision": {
        "restitution": (str, "constant", lambda x: x in ("constant", "velocity-dependent"),
                        "'constant' or 'velocity-dependent'"),
        "e0": (float, REQUIRED, _unit, "a restitution coefficient in [0, 1]"),
        "V0": (float, 0.5, _positive, "a reference speed > 0 [m/s]"),
        "alpha": (float, 0.2, _positive, "an exponent > 0"),
        "mu": (float, 0.0, _nonneg, "a friction coefficient ≥ 0"),
        "beta0": (float, 0.0, lambda x: -1.0 <= x <= 1.0, "a tangential restitution in [-1, 1]"),
        "K": (float, 0.4, lambda x: 0 < x <= 2.0 / 3.0, "4I/(mσ²) in (0, 2/3] (0.4 = uniform sphere)"),
        "tc": (float, 0.0, _nonneg, "a TC-model duration ≥ 0 [s] (0 = off)"),
    },
    "initial": {
        "kind": (str, "random", lambda x: x in ("random", "fcc", "file", "packing",
                                                "crystal-fluid"),
                 "'random', 'fcc', 'file', 'packing' or 'crystal-fluid'"),
        "crystal_z": (list, None, lambda x: len(x) == 2 and all(isinstance(v, (int, float))
                                                                  for v in x) and x[0] < x[1],
                      "[z_min, z_max] of the fcc slab [m], z_min < z_max"),
        "crystal_phi": (float, 0.62, lambda x: 0.5 < x < 0.7405,
                        "the fcc slab's target solid fraction in (0.5, 0.7405)"),
        "crystal_orientation": (str, "100", lambda x: x in ("100", "111"),
                                "'100' or '111' (the lattice plane parallel to the walls)"),
        "temperature": (float, REQUIRED, _positive, "a granular temperature > 0 [m²/s²]"),
        "seed": (int, 0, _nonneg, "an integer ≥ 0"),
        "file": (str, None, lambda x: len(x) > 0, "a path to a state file (.h5 or .npz)"),
        "melt_collisions_per_particle": (float, 20.0, _nonneg,
                                         "collisions per particle ≥ 0 to melt a lattice"),
    },
    "engine": {
        "neighbour_search": (str, "auto", lambda x: x in ("auto", "cells", "lists"),
                             "'auto', 'cells' or 'lists'"),
        "skin": (float, 0.4, lambda x: 0 < x <= 2.0, "a neighbour-list skin in (0, 2] diameters"),
    },
    "run": {
        "equilibrate_time": (float, None, _nonneg, "a time ≥ 0 [s]"),
        "equilibrate_collisions_per_particle": (float, None, _nonneg, "a number ≥ 0"),
        "time": (float, None, _positive, "a time > 0 [s]"),
        "collisions_per_particle": (float, None, _positive, "a number > 0"),
        "sample_interval": (float, None, _positive, "a time > 0 [s] between samples"),
        "frame_interval": (float, None, _positive, "a time > 0 [s] between trajectory frames"),
        "checkpoint_seconds": (float, 300.0, _positive, "wall-clock seconds > 0 between checkpoints"),
        "buffer_size": (int, 65536, lambda x: x >= 16, "an integer ≥ 16"),
    },
}
TOP_LEVEL = {"name": (str, REQUIRED, lambda x: len(x) > 0, "a non-empty string"),
             "description": (str, "", lambda x: True, "a string")}

#: random insertion or a melted lattice reach this solid fraction; denser needs a packing builder
RANDOM_PHI_MAX = 0.45
#: Lubachevsky–Stillinger compression (builders/packing.py) reaches this solid fraction
PACKING_PHI_MAX = 0.63
#: "auto" neighbour search uses bounding-sphere lists in periodic boxes from this solid fraction
#: on (benchmarks/README.md: below it cell crossings are cheaper than list rebuilds)
LISTS_PHI_MIN = 0.4


def read_toml(path, what: str = "case") -> dict:
    """Parse a TOML file, turning unreadable or invalid files into a :class:`ConfigError`."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read {what} file {path}: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None


def _coerce(section: str, key: str, value: Any, spec: tuple) -> Any:
    typ, _default, check, allowed = spec
    where = f"[{section}] {key}" if section else key
    if typ is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if typ is int and isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, typ) or (isinstance(value, bool) and typ is not bool):
        raise ConfigError(f"{where} = {value!r}: wrong type {type(value).__name__}; "
                          f"expected {allowed}")
    if typ is list:
        value = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x
                 for x in value]
    if typ is float and not math.isfinite(value):
        raise ConfigError(f"{where} = {value!r}: must be finite; expected {allowed}")
    if not check(value):
        raise ConfigError(f"{where} = {value!r}: not allowed; expected {allowed}")
    return value


def _validate_raw(raw: dict) -> dict:
    out: dict[str, Any] = {}
    for key in raw:
        if key not in TOP_LEVEL and key not in SCHEMA:
            raise ConfigError(f"unknown key {key!r} at top level; allowed: "
                              f"{', '.join(list(TOP_LEVEL) + list(SCHEMA))}")
    for key, spec in TOP_LEVEL.items():
        if key in raw:
            out[key] = _coerce("", key, raw[key], spec)
        elif spec[1] is REQUIRED:
            raise ConfigError(f"missing required key {key!r} ({spec[3]})")
        else:
            out[key] = spec[1]
    for section, fields in SCHEMA.items():
        given = raw.get(section, {})
        if not isinstance(given, dict):
            raise ConfigError(f"[{section}] must be a table, got {given!r}")
        for key in given:
            if key not in fields:
                raise ConfigError(f"unknown key {key!r} in [{section}]; allowed: {', '.join(fields)}")
        sec: dict[str, Any] = {}
        for key, spec in fields.items():
            if key in given:
                sec[key] = _coerce(section, key, given[key], spec)
            elif spec[1] is REQUIRED:
                raise ConfigError(f"missing required key [{section}] {key} ({spec[3]})")
            elif spec[1] is not None:
                sec[key] = spec[1]
        out[section] = sec
    return out


def _resolve(d: dict) -> dict:
    """Derive the implicit quantities and check the combinations."""
    p, b, bc, col, ini, run = (d[s] for s in ("particles", "box", "boundary", "collision",
                                              "initial", "run"))
    N, phi = p["N"], p["phi"]
    shape = b.get("shape")
    edges = [b.get(k) for k in ("Lx", "Ly", "H")]
    if shape == "cube":
        given = [e for e in edges if e is not None]
        if given:
            if any(abs(e - given[0]) > 1e-12 * given[0] for e in given):
                raise ConfigError(f"[box] shape = 'cube' with unequal edges {edges}")
            edges = [given[0]] * 3
        elif "diameter" in p:
            side = (N * math.pi * p["diameter"] ** 3 / (6 * phi)) ** (1 / 3)
            edges = [side] * 3
        else:
            raise ConfigError("[box] shape = 'cube' needs [particles] diameter or one edge length")
    if any(e is None for e in edges):
        missing = [k for k, e in zip(("Lx", "Ly", "H"), edges) if e is None]
        raise ConfigError(f"[box] {', '.join(missing)} missing: give Lx, Ly and H, or shape = 'cube'")
    volume = edges[0] * edges[1] * edges[2]
    sigma_phi = (6 * phi * volume / (math.pi * N)) ** (1 / 3)
    if "diameter" in p:
        if abs(p["diameter"] - sigma_phi) > 1e-9 * sigma_phi:
            raise ConfigError(
                f"[particles] diameter = {p['diameter']!r} with phi = {phi!r}, N = {N} and box "
                f"{edges}: over-determined and inconsistent (phi implies diameter "
                f"{sigma_phi:.10g}); drop one of them")
    p.setdefault("diameter", sigma_phi)
    b["Lx"], b["Ly"], b["H"] = (float(e) for e in edges)
    b["shape"] = shape or "box"
    if min(edges) < 3 * sigma_phi:
        raise ConfigError(f"[box] edges {edges} are shorter than 3 diameters ({3 * sigma_phi:.4g}); "
                          "use more particles or a larger box")
    if bc["kind"] == "lees-edwards" and bc["shear_rate"] <= 0:
        raise ConfigError(f"[boundary] shear_rate = {bc['shear_rate']!r}: Lees–Edwards needs a "
                          "shear rate > 0 [1/s]")
    walls = bc["kind"] == "walls"
    if walls:
        w = d["walls"]
        w.setdefault("count", 625 if w["arrangement"] == "regular" else 400)
    lo = d["load"]
    if "pressure_star" in lo and "pressure" in lo:
        raise ConfigError("[load] give pressure_star or pressure, not both")
    loaded = "pressure_star" in lo or "pressure" in lo
    if loaded and not walls:
        raise ConfigError("[load] a normal load needs [boundary] kind = 'walls'")
    if loaded and "pressure_star" in lo and bc["shear_rate"] <= 0:
        raise ConfigError("[load] pressure_star needs [boundary] shear_rate > 0 (it scales "
                          "with γ²); give pressure [Pa] instead")
    if not loaded and any(k in lo for k in ("wall_mass_particles", "update_interval")):
        raise ConfigError("[load] wall_mass_particles/update_interval without a load: give "
                          "pressure_star or pressure")
    if d["gravity"]["g"] > 0 and not walls:
        raise ConfigError(f"[gravity] g = {d['gravity']['g']!r} needs [boundary] kind = 'walls' "
                          "(a periodic z has no floor)")
    if ini["kind"] == "crystal-fluid":
        if not walls:
            raise ConfigError("[initial] kind = 'crystal-fluid' needs [boundary] kind = 'walls'")
        if "crystal_z" not in ini:
            raise ConfigError("[initial] kind = 'crystal-fluid' needs [initial] crystal_z = "
                              "[z_min, z_max]")
        z0, z1 = ini["crystal_z"]
        if z0 < 0 or z1 > edges[2]:
            raise ConfigError(f"[initial] crystal_z = {ini['crystal_z']}: outside the gap "
                              f"[0, {edges[2]}]")
    if bc["kind"] == "periodic" and bc["shear_rate"] != 0:
        raise ConfigError(f"[boundary] shear_rate = {bc['shear_rate']!r} with kind = 'periodic': "
                          "a shear rate needs kind = 'lees-edwards'")
    if ini["kind"] == "random" and phi > RANDOM_PHI_MAX and not walls:
        raise ConfigError(f"[particles] phi = {phi!r}: too dense for [initial] kind = 'random' "
                          f"(at most {RANDOM_PHI_MAX}); use kind = 'fcc' or a dense packing")
    if ini["kind"] == "fcc" and phi > 0.74:
        raise ConfigError(f"[particles] phi = {phi!r}: above close packing for an fcc lattice")
    if ini["kind"] == "file" and "file" not in ini:
        raise ConfigError("[initial] kind = 'file' needs [initial] file = PATH")
    n_eq = sum(k in run for k in ("equilibrate_time", "equilibrate_collisions_per_particle"))
    n_pr = sum(k in run for k in ("time", "collisions_per_particle"))
    if n_eq > 1:
        raise ConfigError("[run] give equilibrate_time or equilibrate_collisions_per_particle, not both")
    if n_pr != 1:
        raise ConfigError("[run] give exactly one of time or collisions_per_particle "
                          "(the production part)")
    eng = d["engine"]
    # sections that do not apply are left out, so the resolved case stays short
    if not walls:
        d.pop("walls")
    if d["gravity"]["g"] == 0 and not walls:
        d.pop("gravity")
    if not loaded:
        d.pop("load")
    if not d["diffusion"]["enabled"]:
        d.pop("diffusion")
    lab = d["labelling"]
    if "z0" in lab or "thickness" in lab:
        if "z0" not in lab or "thickness" not in lab:
            raise ConfigError("[labelling] needs both z0 and thickness [m]")
        if lab["z0"] + lab["thickness"] > edges[2]:
            raise ConfigError(f"[labelling] z0 + thickness = {lab['z0'] + lab['thickness']!r} "
                              f"exceeds the box height {edges[2]!r}")
        if eng["neighbour_search"] == "lists":
            raise ConfigError("[labelling] needs cell search: set [engine] neighbour_search = "
                              "'cells' or 'auto'")
    else:
        d.pop("labelling")
    if ini["kind"] == "packing" and phi > PACKING_PHI_MAX:
        raise ConfigError(f"[particles] phi = {phi!r}: above what a Lubachevsky–Stillinger "
                          f"packing reaches here ({PACKING_PHI_MAX})")
    if walls and phi > PACKING_PHI_MAX:
        raise ConfigError(f"[particles] phi = {phi!r}: too dense for a walled cell (at most "
                          f"{PACKING_PHI_MAX})")
    if eng["neighbour_search"] == "lists" and walls:
        raise ConfigError("[engine] neighbour_search = 'lists' with walls: lists need a plain "
                          "periodic box; use 'cells' or 'auto'")
    if eng["neighbour_search"] == "lists" and bc["kind"] == "lees-edwards":
        raise ConfigError("[engine] neighbour_search = 'lists' with [boundary] kind = "
                          "'lees-edwards': lists need a plain periodic box; use 'cells' or 'auto'")
    return d


@dataclass(frozen=True)
class Case:
    """A validated, resolved case. ``data`` is the nested dict of the resolved TOML."""

    data: dict

    # --- construction ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, raw: dict) -> "Case":
        return cls(_resolve(_validate_raw(copy.deepcopy(raw))))

    @classmethod
    def from_toml(cls, text: str, source: str = "<string>") -> "Case":
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{source}: not valid TOML: {exc}") from None
        return cls.from_dict(raw)

    @classmethod
    def load(cls, path) -> "Case":
        return cls.from_dict(read_toml(path, "case"))

    def with_overrides(self, assignments: list[str]) -> "Case":
        """Apply ``section.key=value`` overrides (value in TOML syntax; bare words are strings)."""
        raw = copy.deepcopy(self._unresolved())
        for item in assignments:
            if "=" not in item:
                raise ConfigError(f"--set {item!r}: expected section.key=value")
            lhs, rhs = item.split("=", 1)
            parts = lhs.strip().split(".")
            try:
                value = tomllib.loads(f"v = {rhs.strip()}")["v"]
            except tomllib.TOMLDecodeError:
                value = rhs.strip()
            if len(parts) == 1:
                raw[parts[0]] = value
            elif len(parts) == 2:
                raw.setdefault(parts[0], {})
                if not isinstance(raw[parts[0]], dict):
                    raise ConfigError(f"--set {item!r}: {parts[0]!r} is not a section")
                raw[parts[0]][parts[1]] = value
                self._drop_derived(raw, parts[0], parts[1])
            else:
                raise ConfigError(f"--set {item!r}: expected section.key=value")
        return Case.from_dict(raw)

    def _unresolved(self) -> dict:
        """The data minus what resolving derived, so overrides can change N, phi or the box."""
        raw = copy.deepcopy(self.data)
        raw.setdefault("_derived", None)
        raw.pop("_derived")
        return raw

    @staticmethod
    def _drop_derived(raw: dict, section: str, key: str) -> None:
        # changing N, phi or an edge re-derives the diameter (or the cube side)
        if section == "particles" and key in ("N", "phi"):
            if raw.get("box", {}).get("shape") == "cube" and "diameter" in raw["particles"]:
                for k in ("Lx", "Ly", "H"):
                    raw["box"].pop(k, None)
            else:
                raw["particles"].pop("diameter", None)
        if section == "box" and key in ("Lx", "Ly", "H"):
            raw["particles"].pop("diameter", None)
        if section == "particles" and key == "diameter":
            if raw.get("box", {}).get("shape") == "cube":
                for k in ("Lx", "Ly", "H"):
                    raw["box"].pop(k, None)

    # --- output ---------------------------------------------------------------------------------
    def to_toml(self) -> str:
        return tomli_w.dumps(self.data)

    def config_id(self) -> str:
        """Short hash of the resolved case (name excluded), naming a run folder in a sweep."""
        d = {k: v for k, v in self.data.items() if k not in ("name", "description")}
        blob = json.dumps(d, sort_keys=True, default=float).encode()
        return hashlib.sha256(blob).hexdigest()[:12]

    # --- convenient views ---------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.data["name"]

    def __getitem__(self, section: str) -> dict:
        return self.data[section]

    @property
    def N(self) -> int:
        return self.data["particles"]["N"]

    @property
    def sigma(self) -> float:
        return self.data["particles"]["diameter"]

    @property
    def L(self) -> tuple[float, float, float]:
        b = self.data["box"]
        return (b["Lx"], b["Ly"], b["H"])

    @property
    def mass(self) -> float:
        return self.data["particles"]["density"] * math.pi * self.sigma ** 3 / 6

    @property
    def shear_rate(self) -> float:
        return self.data["boundary"]["shear_rate"] if self.lees_edwards else 0.0

    @property
    def lees_edwards(self) -> bool:
        return self.data["boundary"]["kind"] == "lees-edwards"

    @property
    def labelling(self) -> dict | None:
        """The ``[labelling]`` section (SPEC §7.2), or None."""
        return self.data.get("labelling")

    @property
    def walls(self) -> bool:
        """Bounded by two walls of hemispheres at z = 0 and z = H (SPEC §3.6)."""
        return self.data["boundary"]["kind"] == "walls"

    @property
    def apparent_shear_rate(self) -> float:
        """γ [1/s]: the Lees–Edwards rate, or (u_top - u_bottom)/H of a walled cell."""
        return self.data["boundary"]["shear_rate"]

    @property
    def wall_velocities(self) -> tuple[float, float]:
        """x velocities (bottom, top) of the walls [m/s]: ±γH/2, or 0 and γH."""
        U = self.apparent_shear_rate * self.L[2]
        if self.data["walls"]["moving"] == "top":
            return 0.0, U
        return -U / 2, U / 2

    @property
    def gravity(self) -> float:
        """g_z [m/s²] on the particles (≤ 0)."""
        return -self.data.get("gravity", {}).get("g", 0.0)

    @property
    def loaded(self) -> bool:
        return "load" in self.data

    @property
    def load_pressure(self) -> float:
        """Normal load on the top wall [Pa]."""
        lo = self.data["load"]
        if "pressure" in lo:
            return lo["pressure"]
        return lo["pressure_star"] * self.data["particles"]["density"] * self.sigma ** 2 * (
            self.apparent_shear_rate ** 2)

    @property
    def box_height(self) -> float:
        """Height of the simulation box [m]: H, plus headroom above a loaded wall."""
        if self.loaded:
            return self.L[2] * (1.0 + self.data["load"]["headroom"])
        return self.L[2]

    @property
    def neighbour_search(self) -> str:
        """"cells" or "lists": "auto" means lists in periodic boxes from φ = LISTS_PHI_MIN on."""
        choice = self.data["engine"]["neighbour_search"]
        if choice == "auto":
            dense = self.data["particles"]["phi"] >= LISTS_PHI_MIN
            lists_ok = not (self.lees_edwards or self.walls or self.labelling)
            return "lists" if (dense and lists_ok) else "cells"
        return choice

    @property
    def skin(self) -> float | None:
        """Neighbour-list skin δ [m], or None for cell search."""
        if self.neighbour_search != "lists":
            return None
        return self.data["engine"]["skin"] * self.sigma

    @property
    def is_elastic(self) -> bool:
        c = self.data["collision"]
        return c["e0"] == 1.0 and c["mu"] == 0.0


CASES_DIR = Path(__file__).parent / "cases"


def builtin_cases() -> dict[str, Path]:
    """Built-in case names and their TOML files."""
    return {p.stem: p for p in sorted(CASES_DIR.glob("*.toml"))}


def load_case(name_or_path: str) -> Case:
    """A built-in case by name, or a TOML file by path."""
    cases = builtin_cases()
    if name_or_path in cases:
        return Case.load(cases[name_or_path])
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return Case.load(path)
    raise ConfigError(f"unknown case {name_or_path!r}: not a file and not a built-in case "
                      f"({', '.join(cases)})")
