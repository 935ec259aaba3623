"""Case descriptions: TOML in, validated, resolved, typed, TOML out.

A case is a frozen :class:`Case` of frozen section dataclasses, one per TOML table
(``case.collision.e0``, ``case.run.time``). Each field declares its type, default and the values
allowed (:func:`spec`); validation at load names the field, the value and what is allowed, and
raises :class:`~granflow.errors.ConfigError` before anything is written. Cross-field rules are
the named functions in :data:`RULES`. Resolving fills defaults and derives what a file leaves
implicit (the diameter from N, φ and the box; a cube's side from N, φ and σ), so the resolved
``case.toml`` of a run folder describes the run completely. ``config_id()`` hashes the resolved
case and names a run in a sweep. The format is documented in ``docs/cases.md``.

Below the CLI the case is read by :mod:`granflow.assembly` (engine inputs) and by each observer's
``from_case``; nothing looks sections up by string.
"""
from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .errors import ConfigError


class _Required:
    """Marker of a field that a case file must give."""

    def __repr__(self) -> str:
        return "REQUIRED"


#: default of a field that must be given
REQUIRED: Any = _Required()


@dataclass(frozen=True)
class FieldSpec:
    """What a case field accepts: its TOML type, default (``REQUIRED``, or None for optional
    without default), a check on the coerced value and the description of what is allowed.
    """

    type: type
    default: Any
    check: Callable[[Any], bool]
    allowed: str

    def __iter__(self) -> Iterator[Any]:  # (type, default, check, allowed): sweep/bench read it
        return iter((self.type, self.default, self.check, self.allowed))

    def __getitem__(self, k: int) -> Any:
        return tuple(self)[k]


def spec(typ: type, default: Any, check: Callable[[Any], bool], allowed: str) -> Any:
    """A dataclass field carrying its :class:`FieldSpec` (the section classes below)."""
    return field(metadata={"spec": FieldSpec(typ, default, check, allowed)})


def _positive(x: float) -> bool:
    return x > 0


def _nonneg(x: float) -> bool:
    return x >= 0


def _unit(x: float) -> bool:
    return 0.0 <= x <= 1.0


def _any(x: Any) -> bool:
    return True


def _probabilities(x: list) -> bool:
    return len(x) >= 1 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                               and 0 < v <= 1 for v in x)


#: the longest ``[run] author`` accepted
MAX_AUTHOR = 200


def _author(x: str) -> bool:
    return 0 < len(x.strip()) and len(x) <= MAX_AUTHOR and x.isprintable()


def _interval(x: list) -> bool:
    return (len(x) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                and math.isfinite(v) for v in x) and x[0] < x[1])


# --- the sections -------------------------------------------------------------------------------
#: what a ``[particles] species`` entry holds (checked by :func:`check_species`)
COMPONENT_KEYS = {"name": "a non-empty name, different for each species",
                "diameter": "a length > 0 [m]",
                "density": "a material density > 0 [kg/m³] (default: [particles] density)",
                "fraction": "a number fraction in (0, 1]; the fractions sum to 1"}


#: what ``[particles] size_distribution`` holds (checked by :func:`check_size_distribution`)
SIZE_DISTRIBUTION_KEYS = {
    "kind": "'uniform' or 'lognormal'",
    "mean": "the mean diameter > 0 [m]",
    "polydispersity": "δ = std(σ)/mean(σ), in [0, 0.5] ('uniform': at most 1/√3 ≈ 0.577 keeps "
                      "every diameter > 0; both kinds are capped at 0.5)",
    "seed": "an integer ≥ 0 seeding the sample of diameters (default 0)"}

#: the largest polydispersity a size distribution may ask for
MAX_POLYDISPERSITY = 0.5


@dataclass(frozen=True)
class Particles:
    """``[particles]``: number, solid fraction, diameter σ [m] and material density ρ_s [kg/m³],
    or a mixture of ``species`` (each a table of name, diameter, density and number fraction;
    ``diameter`` is then their number-mean diameter Σ x_s σ_s, the case's length unit), or a
    continuous ``size_distribution`` (every sphere its own diameter, drawn from it:
    :func:`sample_diameters`; ``diameter`` is then the sample's mean, all of one density).
    """

    N: int = spec(int, REQUIRED, lambda x: 2 <= x <= MAX_PARTICLES,
                  "an integer ≥ 2 (at most 10^9)")
    phi: float = spec(float, REQUIRED, lambda x: 0 < x < 0.7405, "a solid fraction in (0, 0.7405)")
    diameter: float = spec(float, None, _positive, "a length > 0 [m]")
    density: float = spec(float, 1.0, _positive, "a material density > 0 [kg/m³]")
    species: tuple = spec(list, None, _any,
                          "a list of at least two tables {name, diameter, density, fraction}")
    size_distribution: dict = spec(dict, None, _any,
                                   "a table {kind, mean, polydispersity, seed}")


@dataclass(frozen=True)
class BoxSection:
    """``[box]``: edges Lx, Ly (periodic) and H (the gradient direction z) [m]."""

    shape: str = spec(str, None, lambda x: x in ("cube", "box"), "'cube' or 'box'")
    Lx: float = spec(float, None, _positive, "a length > 0 [m]")
    Ly: float = spec(float, None, _positive, "a length > 0 [m]")
    H: float = spec(float, None, _positive, "a length > 0 [m]")


@dataclass(frozen=True)
class Boundary:
    """``[boundary]``: periodic, Lees–Edwards (unbounded shear) or walls; the shear rate γ."""

    kind: str = spec(str, "periodic", lambda x: x in ("periodic", "lees-edwards", "walls"),
                     "'periodic', 'lees-edwards' or 'walls'")
    shear_rate: float = spec(float, 0.0, _nonneg,
                             "a shear rate ≥ 0 [1/s] (with walls: the apparent rate U/H)")


@dataclass(frozen=True)
class Walls:
    """``[walls]``: the hemisphere layout of the two walls (docs/physics.md §3.6)."""

    arrangement: str = spec(str, "irregular", lambda x: x in ("regular", "irregular"),
                            "'regular' (square array) or 'irregular' (random)")
    count: int = spec(int, None, lambda x: 1 <= x <= MAX_PARTICLES,
                      "hemispheres per wall, an integer ≥ 1")
    moving: str = spec(str, "both", lambda x: x in ("both", "top"),
                       "'both' (±γH/2) or 'top' (bottom fixed, top at γH)")
    seed: int = spec(int, 0, _nonneg, "an integer ≥ 0 (irregular layouts)")


@dataclass(frozen=True)
class Labelling:
    """``[labelling]``: the slab of the nonequilibrium labelling method (docs/physics.md §7.2)."""

    z0: float = spec(float, None, _nonneg, "the slab's lower face z0 ≥ 0 [m]")
    thickness: float = spec(float, None, _positive, "the slab thickness ℓ > 0 [m]")
    direction: str = spec(str, "down", lambda x: x in ("down", "up"),
                          "'down' (label entries through the top face) or 'up'")
    p: tuple = spec(list, [1.0, 0.5, 0.2], _probabilities,
                    "a list of labelling probabilities in (0, 1]")
    bins: int = spec(int, 10, lambda x: 4 <= x <= 100_000, "an integer ≥ 4")
    seed: int = spec(int, 0, _nonneg, "an integer ≥ 0")


@dataclass(frozen=True)
class Diffusion:
    """``[diffusion]``: MSD and Green–Kubo on the fly (docs/physics.md §7.1)."""

    enabled: bool = spec(bool, False, _any, "true or false: MSD and Green–Kubo on the fly")
    msd_every: int = spec(int, 10, lambda x: x >= 1,
                          "keep positions every this many samples, ≥ 1")
    vacf_particles: int = spec(int, 2000, lambda x: x >= 1,
                               "particles whose velocities are kept for the VACF, ≥ 1")
    vacf_samples: int = spec(int, 4000, lambda x: x >= 20,
                             "samples (from the start of production) kept for the VACF, ≥ 20")


@dataclass(frozen=True)
class Gravity:
    """``[gravity]``: g [m/s²] along −z on the particles (walled cells only)."""

    g: float = spec(float, 0.0, _nonneg, "an acceleration ≥ 0 [m/s²] along -z on the particles")


@dataclass(frozen=True)
class Load:
    """``[load]``: a normal load on the top wall (docs/physics.md §3.7)."""

    pressure_star: float = spec(float, None, _positive,
                                "a normal load > 0 on the top wall as S*_z = P/(ρ_s σ² γ²)")
    pressure: float = spec(float, None, _positive, "a normal load > 0 on the top wall [Pa]")
    wall_mass_particles: float = spec(float, None, _positive,
                                      "the top wall's mass > 0 in particle masses")
    update_interval: float = spec(float, None, _positive,
                                  "a time > 0 [s] between updates of the wall's acceleration")
    headroom: float = spec(float, 0.25, _positive,
                           "room above the initial gap for the wall to rise, a fraction > 0 of H")


@dataclass(frozen=True)
class Collision:
    """``[collision]``: the collision law (docs/physics.md §1–§2)."""

    restitution: str = spec(str, "constant", lambda x: x in ("constant", "velocity-dependent"),
                            "'constant' or 'velocity-dependent'")
    e0: float = spec(float, REQUIRED, _unit, "a restitution coefficient in [0, 1]")
    V0: float = spec(float, 0.5, _positive, "a reference speed > 0 [m/s]")
    alpha: float = spec(float, 0.2, _positive, "an exponent > 0")
    mu: float = spec(float, 0.0, _nonneg, "a friction coefficient ≥ 0")
    beta0: float = spec(float, 0.0, lambda x: -1.0 <= x <= 1.0,
                        "a tangential restitution in [-1, 1]")
    K: float = spec(float, 0.4, lambda x: 0 < x <= 2.0 / 3.0,
                    "4I/(mσ²) in (0, 2/3] (0.4 = uniform sphere)")
    tc: float = spec(float, 0.0, _nonneg, "a TC-model duration ≥ 0 [s] (0 = off)")


@dataclass(frozen=True)
class Initial:
    """``[initial]``: how the run starts (positions, temperature, seed)."""

    kind: str = spec(str, "random", lambda x: x in ("random", "fcc", "file", "packing",
                                                    "crystal-fluid", "sheared-packing"),
                     "'random', 'fcc', 'file', 'packing', 'crystal-fluid' or 'sheared-packing'")
    crystal_z: tuple = spec(list, None, _interval,
                            "[z_min, z_max] of the crystal region [m], z_min < z_max")
    crystal_phi: float = spec(float, 0.62, lambda x: 0.5 < x < 0.7405,
                              "the fcc slab's target solid fraction in (0.5, 0.7405)")
    crystal_orientation: str = spec(str, "100", lambda x: x in ("100", "111"),
                                    "'100' or '111' (the lattice plane parallel to the walls)")
    q6_threshold: float = spec(float, 0.3, lambda x: 0 < x < 1,
                               "a Q6 in (0, 1) that ends a sheared-packing start (fcc 0.5745)")
    max_strain: float = spec(float, 40.0, _positive,
                             "the largest shear strain γt > 0 of a sheared-packing start")
    temperature: float = spec(float, REQUIRED, _positive, "a granular temperature > 0 [m²/s²]")
    seed: int = spec(int, 0, lambda x: 0 <= x < 2 ** 63, "an integer ≥ 0")
    file: str = spec(str, None, lambda x: len(x) > 0, "a path to a state file (.h5 or .npz)")
    melt_collisions_per_particle: float = spec(float, 20.0, _nonneg,
                                               "collisions per particle ≥ 0 to melt a lattice")


@dataclass(frozen=True)
class EngineSection:
    """``[engine]``: neighbour search (cells or bounding-sphere lists) and the list skin."""

    neighbour_search: str = spec(str, "auto", lambda x: x in ("auto", "cells", "lists"),
                                 "'auto', 'cells' or 'lists'")
    skin: float = spec(float, 0.4, lambda x: 0 < x <= 2.0,
                       "a neighbour-list skin in (0, 2] diameters")


@dataclass(frozen=True)
class Run:
    """``[run]``: the two phases (equilibrate, production), sampling, checkpoints and who ran it."""

    equilibrate_time: float = spec(float, None, _nonneg, "a time ≥ 0 [s]")
    equilibrate_collisions_per_particle: float = spec(float, None, _nonneg, "a number ≥ 0")
    time: float = spec(float, None, _positive, "a time > 0 [s]")
    collisions_per_particle: float = spec(float, None, _positive, "a number > 0")
    sample_interval: float = spec(float, None, _positive, "a time > 0 [s] between samples")
    frame_interval: float = spec(float, None, _positive,
                                 "a time > 0 [s] between trajectory frames")
    checkpoint_seconds: float = spec(float, 300.0, _positive,
                                     "wall-clock seconds > 0 between checkpoints")
    buffer_size: int = spec(int, 65536, lambda x: 16 <= x <= 1 << 26,
                            "an integer in [16, 2^26]")
    author: str = spec(str, None, _author,
                       f"a printable name of at most {MAX_AUTHOR} characters (the H5MD author of run.h5)")


#: TOML table name → section class, in file order
SECTIONS: dict[str, type] = {
    "particles": Particles, "box": BoxSection, "boundary": Boundary, "walls": Walls,
    "labelling": Labelling, "diffusion": Diffusion, "gravity": Gravity, "load": Load,
    "collision": Collision, "initial": Initial, "engine": EngineSection, "run": Run,
}
#: sections left out of a resolved case where they do not apply
OPTIONAL_SECTIONS = ("walls", "labelling", "diffusion", "gravity", "load")

#: table → key → (type, default, check, allowed): the field specs, read by sweeps and benchmarks
SCHEMA: dict[str, dict[str, FieldSpec]] = {
    name: {f.name: f.metadata["spec"] for f in fields(cls)} for name, cls in SECTIONS.items()}
TOP_LEVEL: dict[str, FieldSpec] = {
    "name": FieldSpec(str, REQUIRED, lambda x: len(x) > 0, "a non-empty string"),
    "description": FieldSpec(str, "", _any, "a string"),
}

#: the largest particle count a case may ask for (memory is checked against the machine later)
MAX_PARTICLES = 10 ** 9
#: random insertion or a melted lattice reach this solid fraction; denser needs a packing builder
RANDOM_PHI_MAX = 0.45
#: Lubachevsky–Stillinger compression (builders/packing.py) reaches this solid fraction
PACKING_PHI_MAX = 0.63
#: "auto" neighbour search uses bounding-sphere lists from this solid fraction on, in periodic
#: boxes and between walls without a load (benchmarks/README.md: below it cell crossings are
#: cheaper than list rebuilds)
LISTS_PHI_MIN = 0.4


def read_toml(path: str | Path, what: str = "case") -> dict:
    """Parse a TOML file, turning unreadable or invalid files into a :class:`ConfigError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file (TOML must be UTF-8)") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what} file {path}: {exc.strerror}") from None
    return _parse_toml(text, str(path))


def _parse_toml(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None


# --- validation of single fields ----------------------------------------------------------------
def _numeric(typ: type, value: Any) -> Any:
    """An int given for a float field as a float (OverflowError if out of float range)."""
    if typ is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _coerce(section: str, key: str, value: Any, fs: FieldSpec) -> Any:
    where = f"[{section}] {key}" if section else key
    typ = fs.type
    try:
        value = _numeric(typ, value)
    except OverflowError:
        raise ConfigError(f"{where} = {value!r}: too large; expected {fs.allowed}") from None
    if typ is int and isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if not isinstance(value, typ) or (isinstance(value, bool) and typ is not bool):
        raise ConfigError(f"{where} = {value!r}: wrong type {type(value).__name__}; "
                          f"expected {fs.allowed}")
    if typ is list and isinstance(value, list):  # (a list: the type was checked above)
        try:
            value = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x
                     for x in value]
        except OverflowError:
            raise ConfigError(f"{where} = {value!r}: an entry is too large; expected "
                              f"{fs.allowed}") from None
    if typ is float and not math.isfinite(value):
        raise ConfigError(f"{where} = {value!r}: must be finite; expected {fs.allowed}")
    if typ is str and "\x00" in value:
        raise ConfigError(f"{where} = {value!r}: contains a NUL character; expected {fs.allowed}")
    try:
        ok = fs.check(value)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ConfigError(f"{where} = {value!r}: not allowed; expected {fs.allowed}")
    return value


def _validate_raw(raw: Any) -> dict:
    """Known keys only, right types, allowed values, defaults filled: the nested dict form."""
    if not isinstance(raw, dict):
        raise ConfigError(f"a case must be a table of sections, got {type(raw).__name__}")
    out: dict[str, Any] = {}
    for key in raw:
        if key not in TOP_LEVEL and key not in SCHEMA:
            raise ConfigError(f"unknown key {key!r} at top level; allowed: "
                              f"{', '.join(list(TOP_LEVEL) + list(SCHEMA))}")
    for key, fs in TOP_LEVEL.items():
        if key in raw:
            out[key] = _coerce("", key, raw[key], fs)
        elif fs.default is REQUIRED:
            raise ConfigError(f"missing required key {key!r} ({fs.allowed})")
        else:
            out[key] = fs.default
    for section, specs in SCHEMA.items():
        given = raw.get(section, {})
        if not isinstance(given, dict):
            raise ConfigError(f"[{section}] must be a table, got {given!r}")
        for key in given:
            if key not in specs:
                raise ConfigError(f"unknown key {key!r} in [{section}]; allowed: {', '.join(specs)}")
        sec: dict[str, Any] = {}
        for key, fs in specs.items():
            if key in given:
                sec[key] = _coerce(section, key, given[key], fs)
            elif fs.default is REQUIRED:
                raise ConfigError(f"missing required key [{section}] {key} ({fs.allowed})")
            elif fs.default is not None:
                sec[key] = copy.deepcopy(fs.default)
        out[section] = sec
    return out


# --- cross-field rules: each derives or checks one thing on the nested dict ---------------------
def check_species(d: dict) -> None:
    """A mixture's species: each a table of the :data:`COMPONENT_KEYS`, names unique, number
    fractions summing to 1 with a whole number of spheres of each; density defaults to
    [particles] density. Mixtures run in every box (periodic, Lees–Edwards, walls); they
    have no crystal start.
    """
    p = d["particles"]
    if "species" not in p:
        return
    if "size_distribution" in p:
        raise ConfigError("[particles] size_distribution with [particles] species: give one "
                          "of them (species for a few sizes, size_distribution for a "
                          "continuous spread)")
    sp = p["species"]
    if len(sp) < 2:
        raise ConfigError(f"[particles] species = {sp!r}: give at least two species (one "
                          "species is [particles] diameter and density)")
    names: set[str] = set()
    out = []
    for k, entry in enumerate(sp):
        where = f"[particles] species[{k}]"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} = {entry!r}: expected a table {{name, diameter, density, "
                              "fraction}")
        for key in entry:
            if key not in COMPONENT_KEYS:
                raise ConfigError(f"unknown key {key!r} in {where}; allowed: "
                                  f"{', '.join(COMPONENT_KEYS)}")
        for key in ("name", "diameter", "fraction"):
            if key not in entry:
                raise ConfigError(f"missing key {key!r} in {where} ({COMPONENT_KEYS[key]})")
        e = {"name": entry["name"], "diameter": entry["diameter"],
             "density": entry.get("density", p["density"]), "fraction": entry["fraction"]}
        name = e["name"]
        if not isinstance(name, str) or not name.strip() or "\x00" in name:
            raise ConfigError(f"{where} name = {name!r}: not allowed; expected "
                              f"{COMPONENT_KEYS['name']}")
        if name in names:
            raise ConfigError(f"{where} name = {name!r}: two species have this name; expected "
                              f"{COMPONENT_KEYS['name']}")
        names.add(name)
        for key, check in (("diameter", _positive), ("density", _positive),
                           ("fraction", lambda x: 0 < x <= 1)):
            v = e[key]
            if (not isinstance(v, (int, float)) or isinstance(v, bool)
                    or not math.isfinite(v) or not check(v)):
                raise ConfigError(f"{where} {key} = {v!r}: not allowed; expected "
                                  f"{COMPONENT_KEYS[key]}")
            e[key] = float(v)
        out.append(e)
    total = sum(e["fraction"] for e in out)
    if abs(total - 1.0) > 1e-9:
        raise ConfigError(f"[particles] species fractions {[e['fraction'] for e in out]} sum to "
                          f"{total:.10g}; they must sum to 1")
    N = p["N"]
    for k, e in enumerate(out):
        count = e["fraction"] * N
        if abs(count - round(count)) > 1e-6 * max(1.0, count) or round(count) < 1:
            raise ConfigError(f"[particles] species[{k}] fraction = {e['fraction']!r}: "
                              f"fraction × N = {count:.6g} spheres; it must be a whole number "
                              f"≥ 1 (N = {N})")
    if d["initial"].get("kind") in ("fcc", "crystal-fluid", "sheared-packing"):
        raise ConfigError(f"[initial] kind = {d['initial']['kind']!r} with [particles] species: "
                          "a mixture has no crystal start; it starts from 'random', 'packing' "
                          "or 'file'")
    p["species"] = out
    mean = sum(e["fraction"] * e["diameter"] for e in out)
    if "diameter" in p and abs(p["diameter"] - mean) > 1e-9 * mean:
        raise ConfigError(f"[particles] diameter = {p['diameter']!r} with species: the diameter "
                          f"of a mixture is its number-mean diameter Σ x_s σ_s = {mean:.10g}; "
                          "drop [particles] diameter and give each species its own")
    p["diameter"] = mean


def sample_diameters(kind: str, mean: float, polydispersity: float, N: int,
                     seed: int) -> np.ndarray:
    """N diameters [m] drawn from a size distribution, largest first, (N,).

    ``uniform``: σ uniform on [μ(1 − √3 δ), μ(1 + √3 δ)]; ``lognormal``: ln σ normal with
    s² = ln(1 + δ²) and mean ln μ − s²/2, so that E[σ] = μ and std(σ)/E[σ] = δ
    (μ = ``mean``, δ = ``polydispersity``). Drawn with ``numpy.random.default_rng(seed)``, so a
    case always has the same diameters; the sample's mean and δ differ from μ and δ by the
    sampling error, ≈ δ/√N and δ/√(2N) relative.
    """
    rng = np.random.default_rng(seed)
    if polydispersity == 0:
        d = np.full(N, float(mean))
    elif kind == "uniform":
        half = math.sqrt(3.0) * polydispersity
        d = mean * (1 + half * (2 * rng.random(N) - 1))
    else:
        s2 = math.log1p(polydispersity ** 2)
        d = np.exp(rng.normal(math.log(mean) - s2 / 2, math.sqrt(s2), N))
    return np.sort(d)[::-1].copy()


def read_file_sizes(path: str) -> tuple[np.ndarray, np.ndarray | None] | None:
    """Per-particle diameters σ_i [m] (N,) and masses m_i [kg] (N,) or None saved in a state
    file (``.npz`` arrays ``diameter``, ``mass``; H5MD ``particles/all/diameter`` and ``mass``,
    as granflow's writer stores them), or None when the file has no diameters (or cannot be
    read: the start reports that). Every diameter must be finite and > 0, every mass too.
    """
    file = Path(path)
    if not file.exists():
        return None
    stat = file.stat()
    resolved = str(file.resolve())
    try:
        return _read_file_sizes(resolved, stat.st_mtime_ns, stat.st_size)
    except ConfigError as exc:  # name the file as the case gives it
        raise ConfigError(str(exc).replace(repr(resolved), repr(path))) from None


@functools.lru_cache(maxsize=8)
def _read_file_sizes(path: str, mtime_ns: int, size: int
                     ) -> tuple[np.ndarray, np.ndarray | None] | None:
    """:func:`read_file_sizes` of one version of a file (cached: a case asks for its diameters
    and masses many times); the arrays are read-only.
    """
    file = Path(path)
    try:
        if file.suffix == ".npz":
            with np.load(file) as data:
                diam = np.asarray(data["diameter"], float) if "diameter" in data else None
                mass = np.asarray(data["mass"], float) if "mass" in data else None
        elif file.suffix in (".h5", ".hdf5"):
            import h5py

            with h5py.File(file, "r") as f:
                g = f.get("particles/all")
                if g is None:
                    return None
                diam = np.asarray(g["diameter"], float) if "diameter" in g else None
                mass = np.asarray(g["mass"], float) if "mass" in g else None
        else:
            return None
    except Exception:  # a damaged or foreign file: the start names the problem
        return None
    if diam is None:
        return None
    for name, a in (("diameter", diam), ("mass", mass)):
        if a is None:
            continue
        if a.ndim == 0:  # one value for all (granflow's writer with one diameter)
            continue
        bad = ~(np.isfinite(a) & (a > 0))
        if a.ndim != 1 or np.any(bad):
            k = int(np.argmax(bad)) if a.ndim == 1 else -1
            raise ConfigError(f"[initial] file = {path!r}: {name} must be one value > 0 per "
                              f"particle; got shape {a.shape}"
                              + (f", particle {k} has {float(a[k])!r}" if k >= 0 else ""))
    for a in (diam, mass):
        if a is not None:
            a.setflags(write=False)
    return diam, mass


def check_file_sizes(d: dict) -> None:
    """A start from a file that holds per-particle diameters (:func:`read_file_sizes`): with
    ``species`` or a ``size_distribution`` the file's diameters must be the case's (checked
    when the start is built); with neither they define the sizes (one species), the case's
    diameter being their mean and φ = Σ π σ_i³/(6 V).
    """
    ini, p = d["initial"], d["particles"]
    if ini.get("kind") != "file" or "file" not in ini:
        return
    if "species" in p or "size_distribution" in p:
        return
    sizes = read_file_sizes(ini["file"])
    if sizes is None or np.ndim(sizes[0]) == 0:
        return
    diam = sizes[0]
    if len(diam) != p["N"]:
        raise ConfigError(f"[initial] file = {ini['file']!r} holds {len(diam)} diameters; the "
                          f"case has [particles] N = {p['N']}")
    if np.all(diam == diam[0]):
        return
    mean = float(np.mean(diam))
    if "diameter" in p and abs(p["diameter"] - mean) > 1e-9 * mean:
        raise ConfigError(f"[particles] diameter = {p['diameter']!r} with [initial] file "
                          f"{ini['file']!r}: the file's diameters have the mean {mean:.10g}; "
                          "drop [particles] diameter")
    p["diameter"] = mean
    p["_mean_cube"] = float(np.mean(diam ** 3))
    p["_largest"] = float(np.max(diam))


def check_size_distribution(d: dict) -> None:
    """A continuous size distribution (:data:`SIZE_DISTRIBUTION_KEYS`): not with species, the
    diameter derived as the sample's mean; like a mixture, no crystal start.
    """
    p = d["particles"]
    if "size_distribution" not in p:
        return
    sd = p["size_distribution"]
    where = "[particles] size_distribution"
    for key in sd:
        if key not in SIZE_DISTRIBUTION_KEYS:
            raise ConfigError(f"unknown key {key!r} in {where}; allowed: "
                              f"{', '.join(SIZE_DISTRIBUTION_KEYS)}")
    for key in ("kind", "mean", "polydispersity"):
        if key not in sd:
            raise ConfigError(f"missing key {key!r} in {where} ({SIZE_DISTRIBUTION_KEYS[key]})")
    kind = sd["kind"]
    if kind not in ("uniform", "lognormal"):
        raise ConfigError(f"{where} kind = {kind!r}: not allowed; expected "
                          f"{SIZE_DISTRIBUTION_KEYS['kind']}")
    out: dict = {"kind": kind}
    for key, check in (("mean", _positive),
                       ("polydispersity", lambda x: 0 <= x <= MAX_POLYDISPERSITY)):
        v = sd[key]
        if (not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v)
                or not check(v)):
            raise ConfigError(f"{where} {key} = {v!r}: not allowed; expected "
                              f"{SIZE_DISTRIBUTION_KEYS[key]}")
        out[key] = float(v)
    seed = sd.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"{where} seed = {seed!r}: not allowed; expected "
                          f"{SIZE_DISTRIBUTION_KEYS['seed']}")
    out["seed"] = seed
    if d["initial"].get("kind") in ("fcc", "crystal-fluid", "sheared-packing"):
        raise ConfigError(f"[initial] kind = {d['initial']['kind']!r} with {where}: spheres "
                          "of many sizes have no crystal start; they start from 'random', "
                          "'packing' or 'file'")
    p["size_distribution"] = out
    sample = sample_diameters(kind, out["mean"], out["polydispersity"], p["N"], seed)
    mean = float(np.mean(sample))
    if "diameter" in p and abs(p["diameter"] - mean) > 1e-9 * mean:
        raise ConfigError(f"[particles] diameter = {p['diameter']!r} with size_distribution: "
                          f"the diameter is the sample's mean diameter {mean:.10g}; drop "
                          "[particles] diameter")
    p["diameter"] = mean
    # read (and dropped) by derive_box_and_diameter
    p["_mean_cube"] = float(np.mean(sample ** 3))
    p["_largest"] = float(sample[0])


def _mean_cube(p: dict) -> float:
    """⟨σ³⟩ [m³]: σ³ with one diameter, Σ x_s σ_s³ for a mixture, the sample's mean of σ_i³
    for a size distribution (φ = N π ⟨σ³⟩/(6 V)).
    """
    if "_mean_cube" in p:
        return p["_mean_cube"]
    if "species" in p:
        return sum(e["fraction"] * e["diameter"] ** 3 for e in p["species"])
    return p["diameter"] ** 3


def derive_box_and_diameter(d: dict) -> None:
    """Box edges from a cube's side or the diameter; σ from N, φ and the box volume,
    σ = (6 φ V / (π N))^(1/3); an over-determined, inconsistent diameter is an error.
    """
    p, b = d["particles"], d["box"]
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
            side = (N * math.pi * _mean_cube(p) / (6 * phi)) ** (1 / 3)
            edges = [side] * 3
        else:
            raise ConfigError("[box] shape = 'cube' needs [particles] diameter or one edge length")
    if any(e is None for e in edges):
        missing = [k for k, e in zip(("Lx", "Ly", "H"), edges, strict=True) if e is None]
        raise ConfigError(f"[box] {', '.join(missing)} missing: give Lx, Ly and H, or shape = 'cube'")
    volume = edges[0] * edges[1] * edges[2]
    if not (math.isfinite(volume) and volume > 0):
        raise ConfigError(f"[box] edges {edges}: the volume {volume!r} is not a finite "
                          "positive number; give edges between 1e-100 and 1e100 m")
    sigma_phi = (6 * phi * volume / (math.pi * N)) ** (1 / 3)
    if "species" in p or "_mean_cube" in p:
        # the species' diameters are given: φ and the box must agree
        phi_box = N * math.pi * _mean_cube(p) / (6 * volume)
        what = ("species" if "species" in p else "size_distribution"
                if "size_distribution" in p else "[initial] file")
        whose = {"species": "species'", "size_distribution": "sample's"}.get(what, "file's")
        p.pop("_mean_cube", None)
        if abs(phi_box - phi) > 1e-9 * phi:
            raise ConfigError(
                f"[particles] phi = {phi!r} with {what} and box {edges}: the {whose} "
                f"diameters fill the box to phi = {phi_box:.10g}; give shape = 'cube' without "
                f"edges (the side follows from N, phi and the {what}) or matching edges")
        sigma_phi = p["diameter"]
    if "diameter" in p:
        if abs(p["diameter"] - sigma_phi) > 1e-9 * sigma_phi:
            raise ConfigError(
                f"[particles] diameter = {p['diameter']!r} with phi = {phi!r}, N = {N} and box "
                f"{edges}: over-determined and inconsistent (phi implies diameter "
                f"{sigma_phi:.10g}); drop one of them")
    p.setdefault("diameter", sigma_phi)
    b["Lx"], b["Ly"], b["H"] = (float(e) for e in edges)
    b["shape"] = shape or "box"
    largest = max((e["diameter"] for e in p.get("species", ())),
                  default=p.pop("_largest", sigma_phi))
    if min(edges) < 3 * largest:
        raise ConfigError(f"[box] edges {edges} are shorter than 3 diameters ({3 * largest:.4g}); "
                          "use more particles or a larger box")


def check_boundary(d: dict) -> None:
    """Lees–Edwards needs γ > 0; a periodic box has none; walls get their default count."""
    bc = d["boundary"]
    if bc["kind"] == "lees-edwards" and bc["shear_rate"] <= 0:
        raise ConfigError(f"[boundary] shear_rate = {bc['shear_rate']!r}: Lees–Edwards needs a "
                          "shear rate > 0 [1/s]")
    # the velocity across the box, and its square in the kinetic-theory temperature, must be
    # numbers: a shear rate of 1e300 overflowed in the sampling plan (an OverflowError)
    U = bc["shear_rate"] * max(d["box"]["Lx"], d["box"]["H"])
    if not (math.isfinite(U) and U <= 1e100):
        raise ConfigError(f"[boundary] shear_rate = {bc['shear_rate']!r}: the velocity across "
                          f"the box ({U:.3g} m/s) is beyond any simulation; give a shear rate "
                          "with shear_rate * H below 1e100 m/s")
    if bc["kind"] == "periodic" and bc["shear_rate"] != 0:
        raise ConfigError(f"[boundary] shear_rate = {bc['shear_rate']!r} with kind = 'periodic': "
                          "a shear rate needs kind = 'lees-edwards'")
    if bc["kind"] == "walls":
        w = d["walls"]
        w.setdefault("count", 625 if w["arrangement"] == "regular" else 400)


def check_load(d: dict) -> None:
    """A load needs walls and exactly one of pressure_star (needs γ > 0) or pressure."""
    lo, walls = d["load"], d["boundary"]["kind"] == "walls"
    if "pressure_star" in lo and "pressure" in lo:
        raise ConfigError("[load] give pressure_star or pressure, not both")
    loaded = "pressure_star" in lo or "pressure" in lo
    if loaded and not walls:
        raise ConfigError("[load] a normal load needs [boundary] kind = 'walls'")
    if loaded and "pressure_star" in lo and d["boundary"]["shear_rate"] <= 0:
        raise ConfigError("[load] pressure_star needs [boundary] shear_rate > 0 (it scales "
                          "with γ²); give pressure [Pa] instead")
    if not loaded and any(k in lo for k in ("wall_mass_particles", "update_interval")):
        raise ConfigError("[load] wall_mass_particles/update_interval without a load: give "
                          "pressure_star or pressure")


def check_gravity(d: dict) -> None:
    """Gravity needs a floor: walls."""
    if d["gravity"]["g"] > 0 and d["boundary"]["kind"] != "walls":
        raise ConfigError(f"[gravity] g = {d['gravity']['g']!r} needs [boundary] kind = 'walls' "
                          "(a periodic z has no floor)")


def check_initial(d: dict) -> None:
    """Each start kind's needs: a crystal slab inside the gap, a file, a reachable density."""
    ini, phi = d["initial"], d["particles"]["phi"]
    walls = d["boundary"]["kind"] == "walls"
    H = d["box"]["H"]
    # velocities ~ sqrt(T) and their squares must stay numbers: T = 1e308 overflowed in the
    # Maxwellian, and the sampling plan then read "sample_interval = 0.0"
    if (ini.get("temperature") or 0.0) > 1e100:
        raise ConfigError(f"[initial] temperature = {ini['temperature']!r} m²/s²: velocities of "
                          f"~{math.sqrt(ini['temperature']):.3g} m/s are beyond any simulation; "
                          "give a temperature below 1e100 m²/s²")
    if ini["kind"] in ("crystal-fluid", "sheared-packing"):
        if not walls:
            raise ConfigError(f"[initial] kind = {ini['kind']!r} needs [boundary] kind = 'walls'")
        if "crystal_z" not in ini:
            raise ConfigError(f"[initial] kind = {ini['kind']!r} needs [initial] crystal_z = "
                              "[z_min, z_max] (the crystal's region)")
        z0, z1 = ini["crystal_z"]
        if z0 < 0 or z1 > H:
            raise ConfigError(f"[initial] crystal_z = {ini['crystal_z']}: outside the gap "
                              f"[0, {H}]")
    if ini["kind"] == "random" and phi > RANDOM_PHI_MAX and not walls:
        raise ConfigError(f"[particles] phi = {phi!r}: too dense for [initial] kind = 'random' "
                          f"(at most {RANDOM_PHI_MAX}); use kind = 'fcc' or a dense packing")
    if ini["kind"] == "fcc" and phi > 0.74:
        raise ConfigError(f"[particles] phi = {phi!r}: above close packing for an fcc lattice")
    if ini["kind"] == "file" and "file" not in ini:
        raise ConfigError("[initial] kind = 'file' needs [initial] file = PATH")
    if ini["kind"] in ("packing", "sheared-packing") and phi > PACKING_PHI_MAX:
        raise ConfigError(f"[particles] phi = {phi!r}: above what a Lubachevsky–Stillinger "
                          f"packing reaches here ({PACKING_PHI_MAX})")
    if walls and phi > PACKING_PHI_MAX:
        raise ConfigError(f"[particles] phi = {phi!r}: too dense for a walled cell (at most "
                          f"{PACKING_PHI_MAX})")


def check_run(d: dict) -> None:
    """At most one equilibration target and exactly one production target."""
    run = d["run"]
    n_eq = sum(k in run for k in ("equilibrate_time", "equilibrate_collisions_per_particle"))
    n_pr = sum(k in run for k in ("time", "collisions_per_particle"))
    if n_eq > 1:
        raise ConfigError("[run] give equilibrate_time or equilibrate_collisions_per_particle, not both")
    if n_pr != 1:
        raise ConfigError("[run] give exactly one of time or collisions_per_particle "
                          "(the production part)")


def check_labelling(d: dict) -> None:
    """A labelling slab needs both faces inside the box and cell search."""
    lab = d["labelling"]
    if "z0" not in lab and "thickness" not in lab:
        return
    if "z0" not in lab or "thickness" not in lab:
        raise ConfigError("[labelling] needs both z0 and thickness [m]")
    if lab["z0"] + lab["thickness"] > d["box"]["H"]:
        raise ConfigError(f"[labelling] z0 + thickness = {lab['z0'] + lab['thickness']!r} "
                          f"exceeds the box height {d['box']['H']!r}")
    if d["engine"]["neighbour_search"] == "lists":
        raise ConfigError("[labelling] needs cell search: set [engine] neighbour_search = "
                          "'cells' or 'auto'")


def check_neighbour_search(d: dict) -> None:
    """Bounding-sphere lists need a periodic box, or walls without a load (a hemisphere's
    bounding sphere follows its wall's constant velocity).
    """
    if d["engine"]["neighbour_search"] != "lists":
        return
    kind = d["boundary"]["kind"]
    lo = d["load"]
    if kind == "walls" and ("pressure_star" in lo or "pressure" in lo):
        raise ConfigError("[engine] neighbour_search = 'lists' with a [load] on the top wall: "
                          "lists need walls at constant velocity; use 'cells' or 'auto'")
    if kind == "lees-edwards":
        raise ConfigError("[engine] neighbour_search = 'lists' with [boundary] kind = "
                          "'lees-edwards': lists need a plain periodic box; use 'cells' or 'auto'")


def drop_unused_sections(d: dict) -> None:
    """Sections that do not apply are left out, so the resolved case stays short."""
    walls = d["boundary"]["kind"] == "walls"
    lo = d["load"]
    if not walls:
        d.pop("walls")
    if d["gravity"]["g"] == 0 and not walls:
        d.pop("gravity")
    if not ("pressure_star" in lo or "pressure" in lo):
        d.pop("load")
    if not d["diffusion"]["enabled"]:
        d.pop("diffusion")
    if "z0" not in d["labelling"]:
        d.pop("labelling")


#: the cross-field rules, applied in this order to the validated nested dict
RULES: tuple[Callable[[dict], None], ...] = (
    check_species, check_size_distribution, check_file_sizes, derive_box_and_diameter,
    check_boundary, check_load, check_gravity, check_initial, check_run, check_labelling,
    check_neighbour_search, drop_unused_sections)


def _resolve(d: dict) -> dict:
    """Derive the implicit quantities and check the combinations (:data:`RULES`)."""
    for rule in RULES:
        rule(d)
    return d


def _section(cls: type, values: dict) -> Any:
    kw = {f.name: values.get(f.name) for f in fields(cls)}
    for k, v in kw.items():
        if isinstance(v, list):
            kw[k] = tuple(v)
    return cls(**kw)


def _plain(sec: Any) -> dict:
    """A section as its TOML table: fields left unset are omitted, tuples become lists."""
    out = {}
    for f in fields(sec):
        v = getattr(sec, f.name)
        if v is not None:
            out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


@dataclass(frozen=True)
class Case:
    """A validated, resolved case: one frozen section per TOML table.

    Sections that do not apply to the case (``walls``, ``labelling``, ``diffusion``,
    ``gravity``, ``load``) are None. Optional fields left unset are None.
    """

    name: str
    description: str
    particles: Particles
    box: BoxSection
    boundary: Boundary
    collision: Collision
    initial: Initial
    engine: EngineSection
    run: Run
    walls: Walls | None = None
    labelling: Labelling | None = None
    diffusion: Diffusion | None = None
    gravity: Gravity | None = None
    load: Load | None = None

    # --- construction ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, raw: dict) -> Case:
        """Validate and resolve a case given as nested dicts (the TOML layout)."""
        d = _resolve(_validate_raw(copy.deepcopy(raw)))
        return cls(name=d["name"], description=d["description"],
                   **{k: _section(c, d[k]) for k, c in SECTIONS.items() if k in d})

    @classmethod
    def from_toml(cls, text: str, source: str = "<string>") -> Case:
        """Validate and resolve a case from TOML text."""
        return cls.from_dict(_parse_toml(text, source))

    @classmethod
    def from_file(cls, path: str | Path) -> Case:
        """Validate and resolve a case file. A relative ``[initial] file`` is taken relative to
        the case file's folder (and stored resolved).
        """
        raw = read_toml(path, "case")
        ini = raw.get("initial")
        if isinstance(ini, dict) and isinstance(ini.get("file"), str) and ini["file"]:
            f = Path(ini["file"]).expanduser()
            if not f.is_absolute():
                ini["file"] = str(Path(path).resolve().parent / f)
        return cls.from_dict(raw)

    def with_overrides(self, assignments: list[str]) -> Case:
        """Apply ``section.key=value`` overrides (value in TOML syntax; bare words are strings)."""
        raw = self.to_dict()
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
                _drop_derived(raw, parts[0], parts[1])
            else:
                raise ConfigError(f"--set {item!r}: expected section.key=value")
        return Case.from_dict(raw)

    # --- output ---------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The resolved case in the TOML layout (nested dicts of plain values)."""
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        for key in SECTIONS:
            sec = getattr(self, key)
            if sec is not None:
                out[key] = _plain(sec)
        return out

    def to_toml(self) -> str:
        """The resolved case as TOML text (what a run folder's ``case.toml`` holds)."""
        return tomli_w.dumps(self.to_dict())

    def config_id(self) -> str:
        """Short hash of the resolved case, naming a run folder in a sweep; the name, the
        description and ``[run] author`` (who ran it, not what was run) are left out.
        """
        d = {k: v for k, v in self.to_dict().items() if k not in ("name", "description")}
        d["run"] = {k: v for k, v in d["run"].items() if k != "author"}
        blob = json.dumps(d, sort_keys=True, default=float).encode()
        return hashlib.sha256(blob).hexdigest()[:12]

    # --- derived quantities ------------------------------------------------------------------
    @property
    def N(self) -> int:
        """Number of particles (wall hemispheres excluded)."""
        return self.particles.N

    @property
    def sigma(self) -> float:
        """Particle diameter σ [m]."""
        return self.particles.diameter

    @property
    def L(self) -> tuple[float, float, float]:
        """(Lx, Ly, H) [m]: the periodic edges and the gap (or the z period)."""
        return (self.box.Lx, self.box.Ly, self.box.H)

    @property
    def mixture(self) -> bool:
        """Whether the particles are a mixture of ``[particles] species``."""
        return self.particles.species is not None

    @property
    def sized(self) -> bool:
        """Whether each particle has a diameter of its own: a mixture of species, a
        ``[particles] size_distribution`` or a start file with diameters of its own (one
        species, many sizes).
        """
        return (self.particles.species is not None
                or self.particles.size_distribution is not None
                or self._file_sizes() is not None)

    def _file_sizes(self) -> tuple[np.ndarray, np.ndarray | None] | None:
        """The start file's own diameters and masses (:func:`check_file_sizes`), or None."""
        if (self.initial.kind != "file" or self.initial.file is None
                or self.particles.species is not None
                or self.particles.size_distribution is not None):
            return None
        sizes = read_file_sizes(self.initial.file)
        if sizes is None or np.ndim(sizes[0]) == 0 or np.all(sizes[0] == sizes[0][0]):
            return None
        return sizes

    def species_counts(self) -> list[int]:
        """Spheres of each species, in the order given (one species: [N])."""
        if self.particles.species is None:
            return [self.N]
        return [int(round(s["fraction"] * self.N)) for s in self.particles.species]

    def species_of_particles(self) -> np.ndarray:
        """(N,) int: the species index of each particle; particles are numbered species by
        species, in the order of ``[particles] species``.
        """
        return np.repeat(np.arange(len(self.species_counts())), self.species_counts())

    def diameters(self) -> np.ndarray:
        """(N,) diameter σ_i of each particle [m] (a size distribution: its sample, largest
        first).
        """
        sd = self.particles.size_distribution
        if sd is not None:
            return sample_diameters(sd["kind"], sd["mean"], sd["polydispersity"], self.N,
                                    sd["seed"])
        sizes = self._file_sizes()
        if sizes is not None:
            return sizes[0].copy()
        if self.particles.species is None:
            return np.full(self.N, self.sigma)
        return np.array([s["diameter"] for s in self.particles.species])[
            self.species_of_particles()]

    def masses(self) -> np.ndarray:
        """(N,) mass m_i = ρ_s π σ_i³/6 of each particle [kg]."""
        if self.particles.size_distribution is not None:
            return self.particles.density * math.pi * self.diameters() ** 3 / 6
        sizes = self._file_sizes()
        if sizes is not None:
            if sizes[1] is not None and np.ndim(sizes[1]) == 1:
                if len(sizes[1]) != self.N:
                    raise ConfigError(f"[initial] file = {self.initial.file!r} holds "
                                      f"{len(sizes[1])} masses; the case has N = {self.N}")
                return sizes[1].copy()
            return self.particles.density * math.pi * sizes[0] ** 3 / 6
        if self.particles.species is None:
            return np.full(self.N, self.mass)
        rho = np.array([s["density"] for s in self.particles.species])[
            self.species_of_particles()]
        return rho * math.pi * self.diameters() ** 3 / 6

    @property
    def mass(self) -> float:
        """Particle mass m = ρ_s π σ³/6 [kg]; of a mixture, the number-mean mass Σ x_s m_s."""
        if self.particles.species is not None:
            return sum(sp["fraction"] * sp["density"] * math.pi * sp["diameter"] ** 3 / 6
                       for sp in self.particles.species)
        if self.particles.size_distribution is not None or self._file_sizes() is not None:
            return float(np.mean(self.masses()))
        return self.particles.density * math.pi * self.sigma ** 3 / 6

    @property
    def shear_rate(self) -> float:
        """γ [1/s] of the Lees–Edwards images (0 unless Lees–Edwards)."""
        return self.boundary.shear_rate if self.lees_edwards else 0.0

    @property
    def lees_edwards(self) -> bool:
        """Unbounded shear by Lees–Edwards images (docs/physics.md §3.5)."""
        return self.boundary.kind == "lees-edwards"

    @property
    def walled(self) -> bool:
        """Bounded by two walls of hemispheres at z = 0 and z = H (docs/physics.md §3.6)."""
        return self.boundary.kind == "walls"

    @property
    def apparent_shear_rate(self) -> float:
        """γ [1/s]: the Lees–Edwards rate, or (u_top - u_bottom)/H of a walled cell."""
        return self.boundary.shear_rate

    @property
    def wall_velocities(self) -> tuple[float, float]:
        """x velocities (bottom, top) of the walls [m/s]: ±γH/2, or 0 and γH."""
        U = self.apparent_shear_rate * self.L[2]
        if self.walls is not None and self.walls.moving == "top":
            return 0.0, U
        return -U / 2, U / 2

    @property
    def gravity_z(self) -> float:
        """g_z [m/s²] on the particles (≤ 0)."""
        return -self.gravity.g if self.gravity is not None else 0.0

    @property
    def loaded(self) -> bool:
        """True if the top wall carries a normal load (docs/physics.md §3.7)."""
        return self.load is not None

    @property
    def load_pressure(self) -> float:
        """Normal load on the top wall [Pa]: P, or S*_z ρ_s σ² γ²."""
        lo = self.load
        if lo is None:
            return 0.0
        if lo.pressure is not None:
            return lo.pressure
        return lo.pressure_star * self.stress_scale

    @property
    def stress_scale(self) -> float:
        """ρ_s σ² γ² [Pa], the unit of the starred stresses S* (γ the apparent rate)."""
        return self.particles.density * self.sigma ** 2 * self.apparent_shear_rate ** 2

    @property
    def box_height(self) -> float:
        """Height of the simulation box [m]: H, plus headroom above a loaded wall."""
        if self.load is not None:
            return self.L[2] * (1.0 + self.load.headroom)
        return self.L[2]

    @property
    def neighbour_search(self) -> str:
        """"cells" or "lists": "auto" means lists from φ = LISTS_PHI_MIN on, in periodic boxes
        and between walls without a load.
        """
        choice = self.engine.neighbour_search
        if choice == "auto":
            dense = self.particles.phi >= LISTS_PHI_MIN
            lists_ok = not (self.lees_edwards or self.labelling or self.loaded)
            return "lists" if (dense and lists_ok) else "cells"
        return choice

    @property
    def skin(self) -> float | None:
        """Neighbour-list skin δ [m], or None for cell search."""
        if self.neighbour_search != "lists":
            return None
        return self.engine.skin * self.sigma

    @property
    def is_elastic(self) -> bool:
        """e0 = 1 and μ = 0: energy is conserved."""
        return self.collision.e0 == 1.0 and self.collision.mu == 0.0

    @property
    def equilibrate_time(self) -> float:
        """Simulated time of the equilibration phase [s] (0 when it is set by collisions or
        absent).
        """
        return self.run.equilibrate_time or 0.0


def _drop_derived(raw: dict, section: str, key: str) -> None:
    """Changing N, φ or an edge re-derives the diameter (or the cube side)."""
    if "species" in raw.get("particles", {}) or "size_distribution" in raw.get("particles", {}):
        # a mixture's diameter is always derived from its species, a cube's side from N, φ
        # and the species
        raw["particles"].pop("diameter", None)
        if (section == "particles" and key in ("N", "phi", "species", "size_distribution")
                and raw.get("box", {}).get("shape") == "cube"):
            for k in ("Lx", "Ly", "H"):
                raw["box"].pop(k, None)
        return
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


CASES_DIR = Path(__file__).parent / "cases"


def builtin_cases() -> dict[str, Path]:
    """Built-in case names and their TOML files."""
    return {p.stem: p for p in sorted(CASES_DIR.glob("*.toml"))}


def load_case(name_or_path: str) -> Case:
    """A built-in case by name, or a TOML file by path."""
    cases = builtin_cases()
    if name_or_path in cases:
        return Case.from_file(cases[name_or_path])
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return Case.from_file(path)
    raise ConfigError(f"unknown case {name_or_path!r}: not a file and not a built-in case "
                      f"({', '.join(cases)})")
