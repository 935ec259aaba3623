"""`granflow export`: extended XYZ, GSD and LAMMPS text dump, read back by ASE, gsd, freud (and
OVITO when it is installed), the frame selection, and the command end to end.

The run folders here are written directly with :class:`granflow.io.h5md.H5MDWriter` (a resolved
case plus frames of random positions), so no simulation runs: a sheared mixture (Lees–Edwards,
two species of diameters 1.4 and 1.0) whose frame times put the image offset Δx on both sides of
Lx/2, and a walled cell of one species.
"""
from __future__ import annotations

import numpy as np
import pytest

from granflow.box import lees_edwards_offset
from granflow.config import Case
from granflow.errors import ConfigError
from granflow.io.export import (
    ParticleTypes,
    export,
    lammps_box,
    read_xyz,
    reduced_offset,
    select_frames,
)
from granflow.io.h5md import H5MDWriter
from granflow.io.run_folder import RunFolder
from tests.helpers import BINARY_SPECIES, sheared_cube_case

MIX = sheared_cube_case("mix-export", "N = 60\nphi = 0.2\n" + BINARY_SPECIES, 1.0, "time = 10.0\n")

WALLS = """name = "walls-export"
[particles]
N = 40
phi = 0.2
[box]
Lx = 1.0
Ly = 0.9
H = 1.1
[boundary]
kind = "walls"
shear_rate = 2.0
[walls]
count = 16
[collision]
restitution = "constant"
e0 = 0.9
[initial]
kind = "random"
temperature = 0.01
[run]
time = 1.0
"""

#: frame times of the sheared run: Δx = (γ H t) mod Lx below and above Lx/2
TIMES = np.array([0.0, 0.3, 1.1, 1.7, 2.9])


def _write_run(folder, case: Case, times, rng):
    """A run folder of ``case`` with frames of random positions (wrapped into the box) at
    ``times``; returns the (F, N, 3) positions, velocities and angular velocities written."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "case.toml").write_text(case.to_toml())
    N, L = case.N, np.asarray(case.L)
    F = len(times)
    r = rng.random((F, N, 3)) * L
    if case.walled:  # centres between the plates, a radius away
        r[..., 2] = 0.5 * case.sigma + rng.random((F, N)) * (L[2] - case.sigma)
    v = rng.normal(size=(F, N, 3))
    w = rng.normal(size=(F, N, 3))
    species = case.particles.species
    names = [s["name"] for s in species] if species else ["A"]
    wr = H5MDWriter(folder / "run.h5", N, L, case.to_toml(), case.shear_rate, case.lees_edwards,
                    mode="x", walls=case.walled, mass=case.masses(), diameter=case.diameters(),
                    species=case.species_of_particles(), species_names=names, image=True,
                    author="test")
    for k, t in enumerate(times):
        wr.write_frame(10 * k, float(t), r[k], v[k], w[k],
                       image=np.zeros((N, 3), np.int32))
    wr.close()
    return r, v, w


@pytest.fixture(scope="module")
def sheared(tmp_path_factory):
    case = Case.from_toml(MIX)
    folder = tmp_path_factory.mktemp("sheared")
    r, v, w = _write_run(folder, case, TIMES, np.random.default_rng(1))
    return {"dir": folder, "case": case, "r": r, "v": v, "w": w}


@pytest.fixture(scope="module")
def walled(tmp_path_factory):
    case = Case.from_toml(WALLS)
    folder = tmp_path_factory.mktemp("walled")
    r, v, w = _write_run(folder, case, TIMES[:3], np.random.default_rng(2))
    return {"dir": folder, "case": case, "r": r, "v": v, "w": w}


def _nearest_image(d, L, offset):
    """Displacements reduced to the nearest Lees–Edwards image (offset Δx), (N, 3)."""
    d = np.array(d, dtype=float)
    nz = np.round(d[:, 2] / L[2])
    d[:, 2] -= nz * L[2]
    d[:, 0] -= nz * offset
    d[:, :2] -= np.round(d[:, :2] / L[:2]) * L[:2]
    return d


def test_the_sheared_fixture_spans_both_halves_of_the_offset(sheared) -> None:
    """Δx/Lx takes values below and above 1/2, so the reduced tilt is negative in some frames."""
    L = np.asarray(sheared["case"].L)
    off = np.array([lees_edwards_offset(1.0, L, t) for t in TIMES])
    assert np.any(off > 0.5 * L[0]) and np.any((off > 0) & (off < 0.5 * L[0]))


# --- frame selection ------------------------------------------------------------------------------

@pytest.mark.parametrize("spec, stride, expected", [
    ("all", 1, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]),
    ("all", 3, [0, 3, 6, 9]),
    ("last", 1, [9]),
    ("4", 1, [4]),
    ("-2", 1, [8]),
    (7, 1, [7]),
    ("2:5", 1, [2, 3, 4]),
    ("::4", 1, [0, 4, 8]),
    ("1::3", 2, [1, 7]),
    ("-3:", 1, [7, 8, 9]),
    (" 3 : 9 : 2 ", 1, [3, 5, 7]),
    ([5, 1], 1, [5, 1]),
])
def test_select_frames(spec, stride, expected) -> None:
    assert select_frames(spec, 10, stride).tolist() == expected


@pytest.mark.parametrize("spec, stride, message", [
    ("first", 1, r"frames = 'first': expected 'all', 'last', a frame index or START:STOP"),
    ("10", 1, r"frames = '10': frame 10 does not exist.*indices 0..9"),
    ("-11", 1, r"frame -11 does not exist"),
    ("5:2", 1, r"frames = '5:2' selects no frame"),
    ("::0", 1, r"STEP 0 must be ≥ 1"),
    ("1:2:3:4", 1, r"frames = '1:2:3:4': expected"),
    ("1.5", 1, r"frames = '1.5': expected"),
    ([3, 12], 1, r"indices must lie in 0..9"),
    ("all", 0, r"stride = 0: expected an integer ≥ 1"),
])
def test_select_frames_errors_name_the_value(spec, stride, message) -> None:
    with pytest.raises(ConfigError, match=message):
        select_frames(spec, 10, stride)


# --- per-particle sizes and species -----------------------------------------------------------------

def test_particle_types_of_a_mixture(sheared) -> None:
    t = ParticleTypes.of_case(sheared["case"])
    assert t.names == ("large", "small")
    assert np.array_equal(t.typeid, np.repeat([0, 1], 30))
    assert np.array_equal(t.radius, np.repeat([0.7, 0.5], 30))
    assert list(t.species_names[[0, 59]]) == ["large", "small"]


def test_run_h5_holds_species_diameters_masses(sheared) -> None:
    """The writer stores each particle's species (with the names), diameter and mass."""
    case = sheared["case"]
    with RunFolder(sheared["dir"]) as run:
        parts = run.h5["particles/all"]
        assert np.array_equal(parts["species"][:], case.species_of_particles())
        assert [n.decode() for n in parts["species"].attrs["names"]] == ["large", "small"]
        assert np.array_equal(parts["diameter"][:], case.diameters())
        assert np.allclose(parts["mass"][:], case.masses())
        assert parts["image/value"].shape == (len(TIMES), case.N, 3)


# --- extended XYZ ---------------------------------------------------------------------------------

def test_xyz_round_trip_with_radius_and_species(sheared, tmp_path) -> None:
    """Our reader: the Lattice's third vector is (Δx, 0, H), positions are the run's to the
    nearest image (1e-8 m), every particle has its own radius and species name."""
    path = export(sheared["dir"], "xyz", tmp_path / "t.xyz")
    frames = read_xyz(path)
    case = sheared["case"]
    L = np.asarray(case.L)
    assert len(frames) == len(TIMES)
    for k, fr in enumerate(frames):
        off = lees_edwards_offset(1.0, L, TIMES[k])
        np.testing.assert_allclose(fr["lattice"][2], [off, 0, L[2]], rtol=1e-9)
        d = _nearest_image(fr["positions"] - sheared["r"][k], L, off)
        assert np.max(np.abs(d)) < 1e-8
        assert np.array_equal(fr["radius"], case.diameters() / 2)
        assert list(fr["species_name"]) == ["large"] * 30 + ["small"] * 30


def test_ase_reads_xyz_cell_positions_radius(sheared, tmp_path) -> None:
    """ASE reads the triclinic cell (Δx, 0, H), pbc, positions and the per-particle radius."""
    ase_io = pytest.importorskip("ase.io")
    path = export(sheared["dir"], "xyz", tmp_path / "t.xyz", frames="1:4")
    atoms = ase_io.read(path, index=":")
    L = np.asarray(sheared["case"].L)
    assert len(atoms) == 3
    for at, k in zip(atoms, [1, 2, 3], strict=True):
        off = lees_edwards_offset(1.0, L, TIMES[k])
        np.testing.assert_allclose(at.get_cell()[2], [off, 0, L[2]], rtol=1e-9, atol=1e-12)
        assert list(at.pbc) == [True, True, True]
        d = _nearest_image(at.get_positions() - sheared["r"][k], L, off)
        assert np.max(np.abs(d)) < 1e-8
        np.testing.assert_allclose(at.arrays["radius"], np.repeat([0.7, 0.5], 30))
        assert list(at.arrays["species_name"][[0, -1]]) == ["large", "small"]


# --- LAMMPS dump ------------------------------------------------------------------------------------

def _dump_headers(path):
    """(time, timestep, box-bounds line, 3 bound rows, column names) of each frame of a dump."""
    lines = path.read_text().splitlines()
    out = []
    for i, line in enumerate(lines):
        if line == "ITEM: TIME":
            assert lines[i + 2] == "ITEM: TIMESTEP" and lines[i + 4] == "ITEM: NUMBER OF ATOMS"
            rows = np.array([lines[i + 7 + j].split() for j in range(3)], float)
            out.append((float(lines[i + 1]), int(lines[i + 3]), lines[i + 6], rows,
                        lines[i + 10].split()[2:]))
    return out


def test_lammps_dump_header_tilt_and_bounds(sheared, tmp_path) -> None:
    """Timestep = frame index, TIME = the frame time, the tilt xz = Δx reduced to [-Lx/2, Lx/2)
    and the bounds xlo + min(0, xy, xz, xy+xz), xhi + max(0, xy, xz, xy+xz)."""
    path = export(sheared["dir"], "lammps-dump", tmp_path / "t.dump", frames="::2")
    heads = _dump_headers(path)
    L = np.asarray(sheared["case"].L)
    assert [h[1] for h in heads] == [0, 2, 4]
    tilts = []
    for (t, k, bounds_line, rows, cols) in heads:
        assert t == TIMES[k]
        assert bounds_line == "ITEM: BOX BOUNDS xy xz yz pp pp pp"
        assert cols == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass",
                        "omegax", "omegay", "omegaz"]
        xz = reduced_offset(lees_edwards_offset(1.0, L, t), L[0])
        assert -0.5 * L[0] <= xz < 0.5 * L[0]
        np.testing.assert_allclose(rows[:, 2], [0.0, xz, 0.0], atol=1e-12)
        np.testing.assert_allclose(rows[0, :2], [min(0.0, xz), L[0] + max(0.0, xz)], atol=1e-12)
        np.testing.assert_allclose(rows[1:, :2], [[0, L[1]], [0, L[2]]], atol=1e-12)
        tilts.append(xz)
    assert min(tilts) < 0 < max(tilts)  # both signs of the tilt are exercised


def test_ase_reads_the_lammps_dump(sheared, tmp_path) -> None:
    """ASE's lammps-dump-text reader: its cell has the tilt xz = reduced Δx, and its positions
    (which it wraps into that cell) are ours to the nearest image, with types 1 and 2."""
    ase_io = pytest.importorskip("ase.io")
    path = export(sheared["dir"], "lammps-dump", tmp_path / "t.dump")
    atoms = ase_io.read(path, index=":", format="lammps-dump-text")
    L = np.asarray(sheared["case"].L)
    assert len(atoms) == len(TIMES)
    for k, at in enumerate(atoms):
        off = lees_edwards_offset(1.0, L, TIMES[k])
        xz = reduced_offset(off, L[0])
        np.testing.assert_allclose(at.get_cell()[:], [[L[0], 0, 0], [0, L[1], 0], [xz, 0, L[2]]],
                                   atol=1e-9)
        frac = at.get_scaled_positions(wrap=False)
        assert np.all(frac > -1e-9) and np.all(frac < 1 + 1e-9)  # inside the tilted cell
        d = _nearest_image(at.get_positions() - sheared["r"][k], L, off)
        assert np.max(np.abs(d)) < 1e-9
        assert np.array_equal(at.arrays["type"], np.repeat([1, 2], 30))
        assert at.info["timestep"] == k


def test_lammps_dump_columns_carry_radius_mass_velocity(sheared, tmp_path) -> None:
    path = export(sheared["dir"], "lammps-dump", tmp_path / "t.dump", frames="last")
    lines = path.read_text().splitlines()
    data = np.array([row.split() for row in lines[-60:]], float)
    case = sheared["case"]
    assert np.array_equal(data[:, 0], np.arange(1, 61))
    np.testing.assert_allclose(data[:, 8], case.diameters() / 2)
    np.testing.assert_allclose(data[:, 9], case.masses(), rtol=1e-8)
    np.testing.assert_allclose(data[:, 5:8], sheared["v"][-1], rtol=1e-8)
    np.testing.assert_allclose(data[:, 10:13], sheared["w"][-1], rtol=1e-8)


def test_lammps_dump_between_walls(walled, tmp_path) -> None:
    """A walled cell: z is ``ff`` and orthogonal, positions unchanged."""
    path = export(walled["dir"], "lammps-dump", tmp_path / "w.dump")
    heads = _dump_headers(path)
    L = np.asarray(walled["case"].L)
    assert len(heads) == 3
    for _, _, line, rows, _ in heads:
        assert line == "ITEM: BOX BOUNDS xy xz yz pp pp ff"
        np.testing.assert_allclose(rows, [[0, L[0], 0], [0, L[1], 0], [0, L[2], 0]])
    ase_io = pytest.importorskip("ase.io")
    atoms = ase_io.read(path, index=":", format="lammps-dump-text")
    assert list(atoms[0].pbc) == [True, True, False]
    for k, at in enumerate(atoms):
        np.testing.assert_allclose(at.get_positions(), walled["r"][k], atol=1e-10)


def test_lammps_box_of_an_orthogonal_periodic_frame() -> None:
    from granflow.frame import Frame, FrameBox

    bounds, tilt, flags = lammps_box(Frame(FrameBox([2.0, 3.0, 4.0]), np.zeros((1, 3))))
    assert flags == "pp pp pp" and not tilt.any()
    assert bounds.tolist() == [[0, 2], [0, 3], [0, 4]]


# --- GSD and freud ------------------------------------------------------------------------------------

def test_gsd_box_positions_diameters_types(sheared, tmp_path) -> None:
    """gsd.hoomd reads the box [Lx, Ly, Lz, 0, xz, 0] with xz = reduced Δx / H, positions that
    are the run's (float32) to the nearest image, per-particle diameters and the species."""
    hoomd = pytest.importorskip("gsd.hoomd")
    path = export(sheared["dir"], "gsd", tmp_path / "t.gsd")
    L = np.asarray(sheared["case"].L)
    with hoomd.open(str(path), "r") as traj:
        assert len(traj) == len(TIMES)
        for k, fr in enumerate(traj):
            off = lees_edwards_offset(1.0, L, TIMES[k])
            box = fr.configuration.box
            np.testing.assert_allclose(box[:3], L, rtol=1e-6)
            assert box[4] == pytest.approx(reduced_offset(off, L[0]) / L[2], abs=1e-6)
            assert box[3] == box[5] == 0
            p = fr.particles.position.astype(float) + 0.5 * L
            d = _nearest_image(p - sheared["r"][k], L, off)
            assert np.max(np.abs(d)) < 2e-5 * L.max()
            np.testing.assert_allclose(fr.particles.diameter, np.repeat([1.4, 1.0], 30), rtol=1e-6)
            assert list(fr.particles.types) == ["large", "small"]
            assert np.array_equal(fr.particles.typeid, np.repeat([0, 1], 30))


def test_freud_box_and_neighbour_counts_from_the_gsd(sheared, tmp_path) -> None:
    """freud builds its box from the GSD frame and counts the neighbours within r_max of every
    particle exactly as a brute-force Lees–Edwards minimum-image count of the run's positions."""
    freud = pytest.importorskip("freud")
    hoomd = pytest.importorskip("gsd.hoomd")
    path = export(sheared["dir"], "gsd", tmp_path / "t.gsd")
    L = np.asarray(sheared["case"].L)
    r_max = 2.5
    with hoomd.open(str(path), "r") as traj:
        for k in (1, 3):  # Δx below and above Lx/2
            fr = traj[k]
            box = freud.box.Box.from_box(fr.configuration.box)
            assert box.xz == pytest.approx(reduced_offset(
                lees_edwards_offset(1.0, L, TIMES[k]), L[0]) / L[2], abs=1e-6)
            nl = freud.locality.AABBQuery(box, fr.particles.position).query(
                fr.particles.position, {"r_max": r_max, "exclude_ii": True}).toNeighborList()
            theirs = np.bincount(nl.query_point_indices, minlength=60)
            r = sheared["r"][k]
            off = lees_edwards_offset(1.0, L, TIMES[k])
            d = _nearest_image((r[None] - r[:, None]).reshape(-1, 3), L, off).reshape(60, 60, 3)
            dist = np.linalg.norm(d, axis=2)
            ours = np.sum((dist < r_max) & ~np.eye(60, dtype=bool), axis=1)
            assert ours.sum() > 60  # not an empty comparison
            assert np.array_equal(theirs, ours)


# --- OVITO (optional: not in the test extra) -------------------------------------------------------

@pytest.mark.parametrize("fmt, name", [("xyz", "t.xyz"), ("gsd", "t.gsd"),
                                       ("lammps-dump", "t.dump")])
def test_ovito_reads_every_format(sheared, tmp_path, fmt, name) -> None:
    """OVITO imports each export: particle count, per-particle radii and the sheared cell."""
    ovito_io = pytest.importorskip("ovito.io")
    if fmt == "gsd":
        pytest.importorskip("gsd.hoomd")
    path = export(sheared["dir"], fmt, tmp_path / name)
    pipeline = ovito_io.import_file(str(path))
    L = np.asarray(sheared["case"].L)
    assert pipeline.source.num_frames == len(TIMES)
    k = 3
    data = pipeline.compute(k)
    assert data.particles.count == 60
    np.testing.assert_allclose(np.asarray(data.particles["Radius"]), np.repeat([0.7, 0.5], 30),
                               rtol=1e-6)
    cell = np.asarray(data.cell[:, :3])  # columns are the cell vectors
    off = lees_edwards_offset(1.0, L, TIMES[k])
    xz = off if fmt == "xyz" else reduced_offset(off, L[0])
    np.testing.assert_allclose(cell[:, 2], [xz, 0, L[2]], atol=1e-5)
    np.testing.assert_allclose(np.diag(cell), L, rtol=1e-6)


# --- the command --------------------------------------------------------------------------------------

@pytest.mark.parametrize("fmt, suffix", [("xyz", "xyz"), ("gsd", "gsd"), ("lammps-dump", "dump")])
def test_export_command_writes_each_format(sheared, tmp_path, fmt, suffix, capsys) -> None:
    from granflow.cli import main

    if fmt == "gsd":
        pytest.importorskip("gsd.hoomd")
    out = tmp_path / f"frames.{suffix}"
    assert main(["export", str(sheared["dir"]), "--format", fmt, "--out", str(out),
                 "--frames", "1:", "--stride", "2"]) == 0
    assert str(out) in capsys.readouterr().out
    if fmt == "lammps-dump":
        assert [h[1] for h in _dump_headers(out)] == [1, 3]
    elif fmt == "xyz":
        assert [f["time"] for f in read_xyz(out)] == list(TIMES[[1, 3]])


def test_export_command_default_file_in_the_run_folder(walled) -> None:
    from granflow.cli import main

    assert main(["export", str(walled["dir"]), "--format", "lammps-dump", "--frames", "last"]) == 0
    path = walled["dir"] / "trajectory.dump"
    assert [h[1] for h in _dump_headers(path)] == [2]


@pytest.mark.parametrize("frames, message", [
    ("first", "--frames 'first': expected 'all', 'last', a frame index or START:STOP[:STEP]"),
    ("99", "--frames '99': frame 99 does not exist"),
    ("3:1", "--frames '3:1' selects no frame"),
])
def test_export_command_bad_frames_is_exit_2_without_traceback(sheared, tmp_path, frames,
                                                                message, capsys) -> None:
    from granflow.cli import main

    out = tmp_path / "x.xyz"
    assert main(["export", str(sheared["dir"]), "--out", str(out), "--frames", frames]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_export_command_runs_as_a_process(sheared, tmp_path) -> None:
    """The installed entry point: a bad --frames exits 2 with one message line on stderr."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "granflow.cli", "export", str(sheared["dir"]),
                           "--frames", "1:2:0", "--out", str(tmp_path / "x.xyz")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "STEP 0 must be ≥ 1" in proc.stderr and "Traceback" not in proc.stderr
