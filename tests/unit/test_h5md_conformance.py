"""run.h5 against the H5MD 1.1 specification and its units module, and read back by MDAnalysis.

:func:`h5md_problems` is written from the specification (https://www.nongnu.org/h5md/h5md.html
and modules/units.html), not from granflow's writer: it walks a file and lists every rule broken.
It is applied to tiny periodic, Lees–Edwards and walled runs (200 spheres, 0.5 s). Then the same
files are read by MDAnalysis's H5MD reader: atoms, frames, positions, times and box of each frame.
"""
from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from granflow.config import Case
from granflow.io.h5md import H5MDWriter, fixed_string, resolve_author
from granflow.simulation import Simulation
from tests.helpers import BINARY_SPECIES, sheared_cube_case

# tiny runs of three boundary kinds: fast compiled, too slow with numba off
pytestmark = pytest.mark.slow

# --- the checker -----------------------------------------------------------------------------------

#: unit symbols of the units module's "SI" system (units and constants)
UNIT_SYMBOLS = {"m", "Ang", "L", "s", "Hz", "kg", "g", "u", "N", "dyn", "Pa", "bar", "atm", "poise",
                "J", "cal", "erg", "eV", "W", "K", "mol", "A", "C", "V", "cd", "rad", "degree",
                "pi", "kB", "Nav", "c", "e"}
#: SI prefixes of the units module
UNIT_PREFIXES = ("da", "E", "P", "T", "G", "M", "k", "h", "d", "c", "m", "u", "n", "p", "f", "a")
_FACTOR = re.compile(r"^([A-Za-z]+)([+-][1-9][0-9]*)?$")
_NUMBER = re.compile(r"^[0-9]+(\.[0-9]+)?([+-][0-9]+)?$")


def _symbol(word: str) -> str | None:
    """The base symbol of a unit symbol with an optional SI prefix, or None."""
    if word in UNIT_SYMBOLS:
        return word
    for p in UNIT_PREFIXES:
        if word.startswith(p) and word[len(p):] in UNIT_SYMBOLS:
            return word
    return None


def unit_string_problems(text: str) -> list[str]:
    """What is wrong with a ``unit`` string: factors separated by one space, at most one
    number and only first, symbols (with an optional SI prefix) each at most once, each
    optionally raised to a non-zero signed integer power."""
    out = []
    factors = text.split(" ")
    seen = set()
    for i, fac in enumerate(factors):
        if _NUMBER.match(fac):
            if i != 0:
                out.append(f"unit {text!r}: the number {fac!r} is not the first factor")
            continue
        m = _FACTOR.match(fac)
        if not m or _symbol(m.group(1)) is None:
            out.append(f"unit {text!r}: {fac!r} is not a unit symbol with an optional power")
            continue
        if m.group(1) in seen:
            out.append(f"unit {text!r}: {m.group(1)!r} occurs twice")
        seen.add(m.group(1))
    return out


def _attr_type(obj, name: str):
    return obj.attrs.get_id(name).get_type()


def _is_fixed_string(obj, name: str) -> bool:
    t = _attr_type(obj, name)
    return isinstance(t, h5py.h5t.TypeStringID) and not t.is_variable_str()


def _is_int(dtype) -> bool:
    return np.issubdtype(dtype, np.integer)


def _string_value(obj, name: str) -> str:
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def _scalar_string(obj, name: str, where: str) -> list[str]:
    if name not in obj.attrs:
        return [f"{where}: attribute {name!r} missing"]
    out = []
    if not _is_fixed_string(obj, name):
        out.append(f"{where}/{name}: not a fixed-length string")
    if obj.attrs.get_id(name).shape != ():
        out.append(f"{where}/{name}: not a scalar")
    return out


def _version(obj, where: str) -> list[str]:
    if "version" not in obj.attrs:
        return [f"{where}: attribute 'version' missing"]
    v = np.asarray(obj.attrs["version"])
    if not _is_int(v.dtype) or v.shape != (2,):
        return [f"{where}/version: not an Integer[2] ({v.dtype}, {v.shape})"]
    return []


def _element_problems(g, where: str) -> tuple[list[str], int | None]:
    """Problems of a time-dependent element (a group holding ``value``) and its frame count."""
    out = []
    for key in ("step", "value"):
        if key not in g or not isinstance(g[key], h5py.Dataset):
            return [f"{where}: no dataset {key!r}"], None
    step, value = g["step"], g["value"]
    if not _is_int(step.dtype):
        out.append(f"{where}/step: not Integer ({step.dtype})")
    if step.shape == ():  # fixed step storage: value may have any number of rows
        if "time" in g and g["time"].shape != ():
            out.append(f"{where}/time: not a scalar with a scalar step")
        return out, value.shape[0] if value.ndim else None
    if step.ndim != 1:
        return out + [f"{where}/step: rank {step.ndim}, expected 1"], None
    F = step.shape[0]
    if np.any(np.diff(step[:]) < 0):
        out.append(f"{where}/step: not monotonically increasing")
    if "time" in g:
        time = g["time"]
        if not (np.issubdtype(time.dtype, np.floating) or _is_int(time.dtype)):
            out.append(f"{where}/time: neither Float nor Integer ({time.dtype})")
        if time.shape != (F,):
            out.append(f"{where}/time: shape {time.shape}, step has ({F},)")
        elif np.any(np.diff(time[:]) < 0):
            out.append(f"{where}/time: not monotonically increasing")
    if value.ndim < 1 or value.shape[0] != F:
        out.append(f"{where}/value: {value.shape} does not start with the {F} steps")
    return out, F


def _same_object(a, b) -> bool:
    """Two h5py objects are one HDF5 object (hard links to it): same file, same address."""
    ia, ib = h5py.h5o.get_info(a.id), h5py.h5o.get_info(b.id)
    return (ia.fileno, ia.addr) == (ib.fileno, ib.addr)


def _particles_problems(g, where: str) -> list[str]:
    out = []
    if "box" not in g or not isinstance(g["box"], h5py.Group):
        return [f"{where}: no box group"]
    box = g["box"]
    if "dimension" not in box.attrs:
        return [f"{where}/box: attribute 'dimension' missing"]
    D = np.asarray(box.attrs["dimension"])
    if D.shape != () or not _is_int(D.dtype):
        return [f"{where}/box/dimension: not an Integer scalar"]
    D = int(D)
    if "boundary" not in box.attrs:
        return out + [f"{where}/box: attribute 'boundary' missing"]
    if not _is_fixed_string(box, "boundary"):
        out.append(f"{where}/box/boundary: not a fixed-length string")
    boundary = [b.decode() if isinstance(b, bytes) else str(b)
                for b in np.atleast_1d(box.attrs["boundary"])]
    if box.attrs.get_id("boundary").shape != (D,):
        out.append(f"{where}/box/boundary: shape {box.attrs.get_id('boundary').shape}, not ({D},)")
    for b in boundary:
        if b not in ("periodic", "none"):
            out.append(f"{where}/box/boundary: {b!r} is neither 'periodic' nor 'none'")
    position = g.get("position")
    if "edges" not in box:
        if "periodic" in boundary:
            out.append(f"{where}/box: no edges with periodic boundaries")
    elif isinstance(box["edges"], h5py.Dataset):
        if box["edges"].shape not in ((D,), (D, D)):
            out.append(f"{where}/box/edges: shape {box['edges'].shape}, not ({D},) or ({D}, {D})")
    else:
        probs, _ = _element_problems(box["edges"], f"{where}/box/edges")
        out += probs
        shape = box["edges"]["value"].shape[1:]
        if shape not in ((D,), (D, D)):
            out.append(f"{where}/box/edges/value: item shape {shape}, not ({D},) or ({D}, {D})")
        if isinstance(position, h5py.Group):
            for key in ("step", "time"):
                if key in position and not (key in box["edges"]
                                            and _same_object(box["edges"][key], position[key])):
                    out.append(f"{where}/box/edges/{key}: not a hard link to position/{key}")
    N = None
    for name in ("position", "image", "velocity", "force"):
        if name not in g:
            continue
        el = g[name]
        data = el["value"] if isinstance(el, h5py.Group) else el
        if isinstance(el, h5py.Group):
            out += _element_problems(el, f"{where}/{name}")[0]
        if data.shape[-1:] != (D,) or data.ndim not in (2, 3):
            out.append(f"{where}/{name}: shape {data.shape} is not [(variable)][N][{D}]")
            continue
        if not (np.issubdtype(data.dtype, np.floating) or _is_int(data.dtype)):
            out.append(f"{where}/{name}: neither Float nor Integer ({data.dtype})")
        n = data.shape[-2]
        if N is not None and n != N:
            out.append(f"{where}/{name}: {n} particles, another element has {N}")
        N = n
    if "image" in g and isinstance(g["image"], h5py.Group):
        if not isinstance(position, h5py.Group):
            out.append(f"{where}/image: without position")
        else:
            for key in ("step", "time"):
                if key in position and not _same_object(g["image"][key], position[key]):
                    out.append(f"{where}/image/{key}: not a hard link to position/{key}")
    for name, kinds in (("mass", "f"), ("species", "iu"), ("id", "iu"), ("charge", "iuf")):
        if name not in g:
            continue
        el = g[name]
        data = el["value"] if isinstance(el, h5py.Group) else el
        if data.dtype.kind not in kinds:
            out.append(f"{where}/{name}: dtype {data.dtype} not allowed")
        if N is not None and (data.ndim < 1 or data.shape[-1] != N):
            out.append(f"{where}/{name}: shape {data.shape} does not hold {N} particles")
    return out


def h5md_problems(f: h5py.File) -> list[str]:
    """Every H5MD 1.1 rule (and units-module rule) the file breaks, as messages."""
    out: list[str] = []
    if "h5md" not in f or not isinstance(f["h5md"], h5py.Group):
        return ["no /h5md group"]
    h5md = f["h5md"]
    out += _version(h5md, "/h5md")
    if "version" in h5md.attrs and list(np.asarray(h5md.attrs["version"])) != [1, 1]:
        out.append(f"/h5md/version is {list(h5md.attrs['version'])}, not [1, 1]")
    for grp, names in (("author", ("name",)), ("creator", ("name", "version"))):
        if grp not in h5md:
            out.append(f"/h5md/{grp} missing")
            continue
        for name in names:
            out += _scalar_string(h5md[grp], name, f"/h5md/{grp}")
    if "author" in h5md and "email" in h5md["author"].attrs:
        out += _scalar_string(h5md["author"], "email", "/h5md/author")
    modules = h5md.get("modules", {})
    for name in modules:
        out += _version(modules[name], f"/h5md/modules/{name}")
    units_module = "units" in modules
    if units_module:
        out += _scalar_string(modules["units"], "system", "/h5md/modules/units")

    # every string attribute in the file is fixed-length; unit attributes are ASCII unit strings
    def visit(name, obj):
        for key in obj.attrs:
            t = _attr_type(obj, key)
            if isinstance(t, h5py.h5t.TypeStringID) and t.is_variable_str():
                out.append(f"/{name}@{key}: variable-length string")
            if key == "unit":
                if not units_module:
                    out.append(f"/{name}@unit without the units module in /h5md/modules")
                out.extend(_scalar_string(obj, "unit", f"/{name}"))
                if isinstance(t, h5py.h5t.TypeStringID) and t.get_cset() != h5py.h5t.CSET_ASCII:
                    out.append(f"/{name}@unit: not ASCII")
                out.extend(f"/{name}: {p}" for p in unit_string_problems(_string_value(obj, "unit")))
    for key in f.attrs:
        t = _attr_type(f, key)
        if isinstance(t, h5py.h5t.TypeStringID) and t.is_variable_str():
            out.append(f"/@{key}: variable-length string")
    f.visititems(visit)

    for name, g in f.get("particles", {}).items():
        out += _particles_problems(g, f"/particles/{name}")

    def observables(g, where):
        for name, item in g.items():
            if isinstance(item, h5py.Group):
                if "value" in item:
                    out.extend(_element_problems(item, f"{where}/{name}")[0])
                else:
                    observables(item, f"{where}/{name}")
    if "observables" in f:
        observables(f["observables"], "/observables")
    return out


# --- tiny runs ---------------------------------------------------------------------------------------

TINY = """name = "tiny-{kind}"
[particles]
N = 200
phi = 0.2
[box]
Lx = 1.0
Ly = 0.9
H = 1.1
[boundary]
kind = "{kind}"
shear_rate = {rate}
{walls}
[collision]
restitution = "constant"
e0 = 0.9
[initial]
kind = "random"
temperature = 0.01
seed = 3
[run]
equilibrate_time = 0.0
time = 0.5
sample_interval = 0.02
frame_interval = 0.05
author = "{author}"
"""

KINDS = {"periodic": (0.0, ""), "lees-edwards": (2.0, ""), "walls": (2.0, "[walls]\ncount = 16")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple[Case, Path]]:
    """Each boundary kind run once: {kind: (case, run.h5)}."""
    out = {}
    for kind, (rate, walls) in KINDS.items():
        case = Case.from_toml(TINY.format(kind=kind, rate=rate, walls=walls, author="Ada Lovelace"))
        folder = tmp_path_factory.mktemp(kind)
        assert Simulation(case, folder, progress=False).run()["status"] == "finished"
        out[kind] = (case, folder / "run.h5")
    return out


@pytest.mark.parametrize("kind", list(KINDS))
def test_run_h5_conforms_to_h5md(runs, kind) -> None:
    case, path = runs[kind]
    with h5py.File(path, "r") as f:
        assert h5md_problems(f) == []
        parts = f["particles/all"]
        F = parts["position/value"].shape[0]
        assert F >= 5
        # boundaries: z is "none" between walls only
        expected = ["periodic", "periodic", "none" if kind == "walls" else "periodic"]
        assert [b.decode() for b in parts["box"].attrs["boundary"]] == expected
        # the box is sampled with the positions; H5MD asks for hard links
        assert parts["box/edges/value"].shape == ((F, 3, 3) if kind == "lees-edwards" else (F, 3))
        # units (SI, units-module notation)
        units = {"position/value": "m", "position/time": "s", "velocity/value": "m s-1",
                 "box/edges/value": "m", "mass": "kg", "diameter": "m"}
        for item, unit in units.items():
            assert parts[item].attrs["unit"] == unit.encode(), item
        assert f["h5md/modules/units"].attrs["system"] == b"SI"
        # the per-particle constants (one species, named A)
        assert parts["species"].shape == (case.N,) and not parts["species"][:].any()
        assert list(parts["species"].attrs["names"]) == [b"A"]
        # image counts: integers, hard-linked to the positions' clock; none along walled z
        image = parts["image/value"]
        assert image.shape == (F, case.N, 3) and image.dtype.kind == "i"
        assert not image[0].any()  # the first frame is the image followed
        if kind == "walls":
            assert not image[:, :, 2].any()
            # the wall-collision records carry their units
            rec = f["wall_impulses"]
            assert rec["time"].shape[0] > 0
            for field, unit in (("time", "s"), ("impulse", "kg m s-1"), ("x", "m"), ("y", "m")):
                assert rec[field].attrs["unit"] == unit.encode(), field
            assert "unit" not in rec["wall"].attrs
        assert np.allclose(parts["mass"][:], case.particles.density * math.pi * case.sigma ** 3 / 6)
        assert np.allclose(parts["diameter"][:], case.sigma)
        # who ran it and what wrote it
        assert f["h5md/author"].attrs["name"] == b"Ada Lovelace"
        assert f["h5md/creator"].attrs["name"] == b"granflow"


@pytest.mark.parametrize("kind", list(KINDS))
def test_image_counts_unwrap_the_trajectory(runs, kind) -> None:
    """position + image · edges is the continuous trajectory: it equals the unwrapping of the
    frames by the analysis (granflow.analysis.diffusion.unwrap, an independent construction
    from frame-to-frame displacements), and particles did cross the box faces."""
    from granflow.analysis.diffusion import unwrap
    from granflow.io.run_folder import RunFolder

    case, path = runs[kind]
    with h5py.File(path, "r") as f:
        parts = f["particles/all"]
        r = parts["position/value"][:]
        image = parts["image/value"][:].astype(float)
        edges = parts["box/edges/value"][:]
    if edges.ndim == 2:  # (F, 3) edges of a rectangular box
        edges = np.einsum("fi,ij->fij", edges, np.eye(3))
    u = r + np.einsum("fni,fij->fnj", image, edges)
    with RunFolder(path.parent) as run:
        expect = unwrap(list(run.frames("all")))
    assert np.abs(image).max() >= 1
    assert np.max(np.abs((u - u[0]) - (expect - expect[0]))) < 1e-9


MIXTURE = sheared_cube_case(
    "tiny-mixture",
    "N = 200\nphi = 0.25\n" + BINARY_SPECIES.replace("0.5}", "0.25}", 1).replace("0.5}", "0.75}"),
    1.0,
    "equilibrate_time = 0.0\ntime = 2.0\nsample_interval = 0.05\nframe_interval = 0.25\n", seed=4)


def test_mixture_run_stores_each_particles_species_diameter_mass(tmp_path) -> None:
    """A sheared mixture's run.h5: species indices with their names, per-particle diameters and
    masses (not the mean ones), and a file that still conforms."""
    case = Case.from_toml(MIXTURE)
    assert Simulation(case, tmp_path, progress=False).run()["status"] == "finished"
    with h5py.File(tmp_path / "run.h5", "r") as f:
        assert h5md_problems(f) == []
        parts = f["particles/all"]
        assert np.array_equal(parts["species"][:], np.repeat([0, 1], [50, 150]))
        assert [n.decode() for n in parts["species"].attrs["names"]] == ["large", "small"]
        assert np.array_equal(parts["diameter"][:], np.repeat([1.4, 1.0], [50, 150]))
        np.testing.assert_allclose(parts["mass"][:], case.masses(), rtol=1e-12)
        assert parts["mass"][0] == pytest.approx(0.7289 * math.pi * 1.4 ** 3 / 6)


def test_lees_edwards_edges_are_the_sheared_cell(runs) -> None:
    """Rows a = (Lx, 0, 0), b = (0, Ly, 0), c = ((γ Lz t) mod Lx, 0, Lz) at each frame time."""
    case, path = runs["lees-edwards"]
    Lx, Ly, Lz = case.L
    with h5py.File(path, "r") as f:
        t = f["particles/all/position/time"][:]
        edges = f["particles/all/box/edges/value"][:]
        obs_t = f["observables/lees_edwards_offset/time"][:]
        obs = f["observables/lees_edwards_offset/value"][:]
    delta = np.mod(2.0 * Lz * t, Lx)
    assert delta.max() > 0.5  # the offset wrapped at least once past the middle of the box
    expect = np.zeros((len(t), 3, 3))
    expect[:, 0, 0], expect[:, 1, 1], expect[:, 2, 2] = Lx, Ly, Lz
    expect[:, 2, 0] = delta
    assert np.allclose(edges, expect, rtol=0, atol=1e-12)
    # the offset observable (kept for older readers) agrees at the frame times
    assert np.allclose(np.interp(t, obs_t, obs), delta, atol=1e-12)


@pytest.mark.parametrize("kind", list(KINDS))
def test_the_checker_catches_breaches(runs, kind, tmp_path) -> None:
    """The checker is not vacuous: each breach of a copy of run.h5 is reported."""
    breaches = {
        "/h5md/version is": lambda f: f["h5md"].attrs.__setitem__("version", np.array([1, 0])),
        "/h5md/author@name: variable-length": lambda f: f["h5md/author"].attrs.__setitem__(
            "name", "somebody"),
        "neither 'periodic' nor 'none'": lambda f: f["particles/all/box"].attrs.__setitem__(
            "boundary", np.array([b"periodic", b"closed", b"none"])),
        "not a hard link to position/time": lambda f: _unlink_time(f["particles/all/box/edges"]),
        "does not start with the": lambda f: f["particles/all/velocity/value"].resize(1, axis=0),
        "is not a unit symbol": lambda f: f["particles/all/velocity/value"].attrs.__setitem__(
            "unit", np.bytes_("m/s")),
        "not monotonically increasing": lambda f: f["observables/temperature/step"].__setitem__(
            1, -5),
    }
    for message, breach in breaches.items():
        copy = tmp_path / "copy.h5"
        shutil.copy(runs[kind][1], copy)
        with h5py.File(copy, "r+") as f:
            breach(f)
            problems = h5md_problems(f)
        assert any(message in p for p in problems), (message, problems)


def _unlink_time(edges) -> None:
    t = edges["time"][:]
    del edges["time"]
    edges["time"] = t


def test_unit_strings() -> None:
    for ok in ("m", "m s-1", "m+2 s-2", "rad s-1", "kg", "nm+3", "um+2 s-1", "60 s", "10+3 m"):
        assert unit_string_problems(ok) == [], ok
    for bad in ("m/s", "m s^-1", "s 60", "m m", "furlong", "m+0", "m  s"):
        assert unit_string_problems(bad), bad


# --- writer details ---------------------------------------------------------------------------------

def test_resume_keeps_the_shared_time_axis(tmp_path) -> None:
    """Truncating to a checkpoint and writing again leaves every element the same length."""
    path = tmp_path / "run.h5"
    z = np.zeros((4, 3))
    w = H5MDWriter(path, 4, [1.0, 1.0, 1.0], "", 1.0, True, mode="x", mass=2.0, diameter=0.1,
                   author="A. N. Other")
    for k in range(3):
        w.write_frame(10 * k, 0.25 * k, z, z, z)
    w.close()
    w = H5MDWriter(path, 4, [1.0, 1.0, 1.0], "", 1.0, True, resume_frames=2, mode="r+")
    w.write_frame(25, 0.5, z + 0.5, z, z)
    w.close()
    with h5py.File(path, "r") as f:
        assert h5md_problems(f) == []
        parts = f["particles/all"]
        assert list(parts["position/step"][:]) == [0, 10, 25]
        for name in ("position", "velocity", "angular_velocity", "box/edges"):
            assert parts[f"{name}/value"].shape[0] == 3, name
        assert parts["box/edges/value"][2, 2, 0] == pytest.approx(0.5)  # (1 · 1 · 0.5) mod 1


def test_non_ascii_author_is_a_fixed_length_utf8_string(tmp_path) -> None:
    path = tmp_path / "run.h5"
    H5MDWriter(path, 2, [1.0] * 3, "", mode="x", author="Zoë Ångström").close()
    with h5py.File(path, "r") as f:
        a = f["h5md/author"]
        assert h5md_problems(f) == []
        t = a.attrs.get_id("name").get_type()
        assert t.get_cset() == h5py.h5t.CSET_UTF8 and not t.is_variable_str()
        assert a.attrs["name"].decode("utf-8") == "Zoë Ångström"
    assert fixed_string("").dtype.itemsize == 1  # HDF5 has no zero-length strings


def test_author_falls_back_to_the_environment_then_the_login(monkeypatch) -> None:
    monkeypatch.setenv("GRANFLOW_AUTHOR", "From Env")
    assert resolve_author("From Case") == "From Case"
    assert resolve_author(None) == "From Env"
    monkeypatch.delenv("GRANFLOW_AUTHOR")
    monkeypatch.setattr("getpass.getuser", lambda: "login")
    assert resolve_author(None) == "login"

    def no_login():
        raise OSError("no login name")
    monkeypatch.setattr("getpass.getuser", no_login)
    assert resolve_author(None) == "unknown"


def test_author_field_is_validated_and_not_part_of_the_config_id() -> None:
    from granflow.errors import ConfigError

    rate, walls = KINDS["periodic"]
    a = Case.from_toml(TINY.format(kind="periodic", rate=rate, walls=walls, author="A"))
    b = Case.from_toml(TINY.format(kind="periodic", rate=rate, walls=walls, author="B"))
    assert a.run.author == "A" and a.config_id() == b.config_id()
    for bad in ("", "   ", "tab\there", "x" * 201):
        with pytest.raises(ConfigError, match=r"\[run\] author"):
            Case.from_toml(TINY.format(kind="periodic", rate=rate, walls=walls, author=bad))


# --- MDAnalysis ------------------------------------------------------------------------------------

def _mdanalysis_readable(path: Path, tmp_path: Path) -> tuple[Path, bool]:
    """``path`` if MDAnalysis's H5MD reader opens it, else a copy without the ``unit``
    attributes (this MDAnalysis reads fixed-length unit strings as bytes, which it does not
    recognise, and knows no length unit "m"), to be read with ``convert_units=False``: the
    numbers are then our SI values as stored. The flag says whether the original was read."""
    from MDAnalysis.coordinates.H5MD import H5MDReader

    try:
        H5MDReader(str(path), convert_units=False).close()
        return path, True
    except RuntimeError as exc:
        if "unit" not in str(exc):
            raise
    copy = tmp_path / "no_units.h5"
    shutil.copy(path, copy)
    with h5py.File(copy, "r+") as f:
        f.visititems(lambda name, obj: obj.attrs.__delitem__("unit") if "unit" in obj.attrs
                     else None)
    return copy, False


@pytest.mark.parametrize("kind", list(KINDS))
def test_mdanalysis_reads_run_h5(runs, kind, tmp_path) -> None:
    mda = pytest.importorskip("MDAnalysis")
    case, path = runs[kind]
    readable, _ = _mdanalysis_readable(path, tmp_path)
    u = mda.Universe.empty(case.N, trajectory=False)
    u.load_new(str(readable), format="H5MD", convert_units=False)
    with h5py.File(path, "r") as f:
        r = f["particles/all/position/value"][:]
        v = f["particles/all/velocity/value"][:]
        t = f["particles/all/position/time"][:]
    Lx, Ly, Lz = case.L
    assert u.atoms.n_atoms == case.N
    assert len(u.trajectory) == len(t) >= 5
    for k, ts in enumerate(u.trajectory):
        assert ts.frame == k
        assert ts.time == pytest.approx(t[k], rel=1e-12, abs=1e-15)
        assert np.allclose(ts.positions, r[k], rtol=1e-6, atol=1e-6)  # MDAnalysis keeps float32
        assert np.allclose(ts.velocities, v[k], rtol=1e-6, atol=1e-6)
        if kind == "lees-edwards":
            delta = math.fmod(2.0 * Lz * t[k], Lx)
            c = math.hypot(delta, Lz)
            beta = math.degrees(math.acos(delta / c))  # angle between a and c
            assert np.allclose(ts.dimensions, [Lx, Ly, c, 90.0, beta, 90.0], rtol=1e-5)
            assert np.allclose(ts.triclinic_dimensions,
                               [[Lx, 0, 0], [0, Ly, 0], [delta, 0, Lz]], atol=1e-5)
        else:
            assert np.allclose(ts.dimensions, [Lx, Ly, Lz, 90.0, 90.0, 90.0], rtol=1e-6)
    u.trajectory.close()


@pytest.mark.parametrize("kind", list(KINDS))
def test_pyh5md_reads_run_h5(runs, kind) -> None:
    """pyh5md (the H5MD authors' Python module) opens the file and classifies its elements."""
    pyh5md = pytest.importorskip("pyh5md")
    case, path = runs[kind]
    with pyh5md.File(str(path), "r") as f:
        parts = f.particles_group("all")
        position = pyh5md.element(parts, "position")
        edges = pyh5md.element(parts["box"], "edges")
        assert position.element_type == edges.element_type == "TimeElement"
        assert pyh5md.element(parts, "species").element_type == "FixedElement"
        F = position.value.shape[0]
        assert position.value.shape == (F, case.N, 3) and edges.value.shape[0] == F
        assert np.array_equal(edges.step[:], position.step[:])
        assert np.array_equal(edges.time[:], position.time[:])
