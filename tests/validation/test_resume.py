"""Checkpoint and resume: a stopped and resumed run ends in the same state, bit for bit, as an
uninterrupted one; Ctrl-C writes a checkpoint and exits cleanly."""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from granflow.config import load_case
from granflow.io import checkpoint as ckpt
from granflow.simulation import Simulation
from tests.helpers import assert_same_state

pytestmark = pytest.mark.slow



def _small_rough_case():
    return load_case("le-demo").with_overrides([
        "particles.N=800", "collision.mu=0.123", "collision.beta0=0.4", "run.equilibrate_time=2.0",
        "run.time=3.0"])


def _sliding_case():
    """Lees–Edwards with 18 z layers (19 fit; 18 make 3 slabs) whose grids slide along x."""
    return load_case("le-demo").with_overrides([
        "particles.N=2600", "run.equilibrate_time=2.0", "run.time=3.0"])




def _dense_lists_case():
    return load_case("elastic-demo").with_overrides([
        "particles.N=1000", "particles.phi=0.4", "collision.e0=0.9",
        "initial.kind='fcc'", "run.equilibrate_collisions_per_particle=5",
        "run.collisions_per_particle=40"])


def _loaded_wall_gravity_case():
    return load_case("NL1").with_overrides([
        "particles.N=600", "particles.phi=0.4", "box.Lx=0.25", "box.Ly=0.25", "box.H=0.2",
        "walls.count=49", "walls.arrangement='regular'", "initial.kind='packing'",
        "initial.temperature=0.1", "gravity.g=3.0", "collision.tc=1e-4", "collision.mu=0.123",
        "collision.beta0=0.4", "run.equilibrate_time=0.5", "run.time=1.0"])


def _dense_walled_lists_case():
    """A small dense shear cell between moving walls: neighbour lists (no gravity, no load)."""
    return load_case("DB7").with_overrides([
        "particles.N=600", "particles.phi=0.45", "box.Lx=0.25", "box.Ly=0.25", "box.H=0.2",
        "walls.count=49", "walls.arrangement='regular'", "initial.kind='packing'",
        "initial.temperature=0.1", "collision.mu=0.123", "collision.beta0=0.4",
        "run.equilibrate_time=0.3", "run.time=0.6"])


@pytest.mark.parametrize("make_case,slabs,search", [
    (_small_rough_case, None, "cells"), (_sliding_case, 3, "cells"),
    (_dense_lists_case, None, "lists"), (_loaded_wall_gravity_case, None, "cells"),
    (_dense_walled_lists_case, None, "lists")],
    ids=["lees-edwards-rough-cells", "lees-edwards-sliding-slabs", "periodic-neighbour-lists",
         "loaded-wall-gravity", "walled-neighbour-lists"])
def test_resume_is_bit_for_bit(tmp_path, make_case, slabs, search):
    case = make_case()
    assert case.neighbour_search == search
    sim = Simulation(case, tmp_path / "a", progress=False)
    if slabs:
        assert sim.engine.cells.slabs == slabs
    a = sim.run()
    partial = Simulation(case, tmp_path / "b", progress=False).run(max_samples=25)
    assert partial["status"] == "interrupted"
    assert not (tmp_path / "b" / "summary.json").exists()
    b = Simulation.resume(tmp_path / "b", progress=False).run()
    assert b["status"] == "finished"
    assert_same_state(tmp_path / "a", tmp_path / "b")
    for key in ("collisions", "events", "T", "mean_e", "Z", "pxz_star", "sim_time"):
        assert a[key] == b[key], key
    if case.walled:
        for key in ("wall_stress_top", "wall_stress_bottom", "mean_gap", "load_updates"):
            assert a[key] == b[key], key
        (ta, _), (tb, _) = ckpt.load(tmp_path / "a" / "checkpoint.h5"), ckpt.load(
            tmp_path / "b" / "checkpoint.h5")
        assert np.array_equal(ta["box"].wall, tb["box"].wall)
        import h5py

        with h5py.File(tmp_path / "a" / "run.h5") as fa, h5py.File(tmp_path / "b" / "run.h5") as fb:
            assert np.array_equal(fa["wall_impulses/impulse"][:], fb["wall_impulses/impulse"][:])
    import h5py

    # the image counts of run.h5 continue across the resume as in the uninterrupted run
    with h5py.File(tmp_path / "a" / "run.h5") as fa, h5py.File(tmp_path / "b" / "run.h5") as fb:
        ia, ib = fa["particles/all/image/value"][:], fb["particles/all/image/value"][:]
        assert ia.shape == ib.shape and np.array_equal(ia, ib)
    with_frames = [json.loads((tmp_path / d / "summary.json").read_text())["samples"]
                   for d in ("a", "b")]
    assert with_frames[0] == with_frames[1]


def test_ctrl_c_checkpoints_and_resume_finishes(tmp_path):
    # long enough that the interrupt 2 s in always lands mid-run (run.time=12 finished in 2.0 s
    # once the engine got faster)
    args = ["--set", "run.equilibrate_time=0", "--set", "run.time=36", "--quiet", "--no-figures"]
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "granflow.cli", "run", "le-demo", "--out",
                             str(out)] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    line = proc.stdout.readline()
    assert "kernels ready" in line, line
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, (stdout, stderr)
    assert "checkpoint written" in stdout and "granflow resume" in stdout
    assert (out / "checkpoint.h5").exists() and not (out / "summary.json").exists()
    done = subprocess.run([sys.executable, "-m", "granflow.cli", "resume", str(out), "--quiet",
                           "--no-figures"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["sim_time"] == 36.0
    # the same run without interruption ends in the same state
    case = load_case("le-demo").with_overrides(["run.equilibrate_time=0", "run.time=36"])
    Simulation(case, tmp_path / "ref", progress=False).run()
    assert_same_state(tmp_path / "ref", out)


def test_resume_keeps_the_msd_and_vacf_record(tmp_path):
    """The MSD and Green–Kubo record of an interrupted run is checkpointed: after a resume in
    mid-production the diffusion coefficients and curves equal the uninterrupted run's exactly
    (a resumed run that measured from the resume on would average a shorter record, and its
    D would differ)."""
    case = load_case("le-demo").with_overrides([
        "particles.N=600", "run.equilibrate_time=0.5", "run.time=3.0",
        "run.sample_interval=0.01", "diffusion.enabled=true", "diffusion.msd_every=1",
        "diffusion.vacf_particles=300", "diffusion.vacf_samples=150"])
    a = Simulation(case, tmp_path / "a", progress=False).run()
    n_eq = round(0.5 / 0.01)
    partial = Simulation(case, tmp_path / "b", progress=False).run(max_samples=n_eq + 140)
    assert partial["status"] == "interrupted"
    (_, meta), = [ckpt.load(tmp_path / "b" / "checkpoint.h5")]
    kept = meta["observers"]["diffusion"]
    assert kept["r"].shape[0] >= 30 and kept["C"].shape[0] >= 60  # a record mid-production
    b = Simulation.resume(tmp_path / "b", progress=False).run()
    keys = [k for k in a if k.startswith(("D_msd_", "D_gk_", "D_exp_"))]
    assert len(keys) == 18, (sorted(keys), a.get("msd_skipped"))  # 3 methods × 3 axes × (D, error)
    for key in keys:
        assert a[key] == b[key], key
    ca, cb = (np.load(tmp_path / d / "diffusion_curves.npz") for d in ("a", "b"))
    for name in ("msd_lag", "msd", "vacf_lag", "vacf"):
        assert np.array_equal(ca[name], cb[name]), name
