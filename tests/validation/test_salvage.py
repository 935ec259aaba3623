"""A run.h5 damaged by a kill while HDF5 was writing: resume keeps what reads back, sets the
damaged file aside, and finishes the run in the same state as an uninterrupted one."""
import json
import os

import h5py
import numpy as np
import pytest

from granflow.config import load_case
from granflow.io import salvage
from granflow.simulation import Simulation
from tests.helpers import assert_same_state
from tests.unit.test_h5md_conformance import h5md_problems

pytestmark = pytest.mark.slow


def _case():
    return load_case("le-demo").with_overrides([
        "particles.N=600", "run.equilibrate_time=0.2", "run.time=1.5",
        "run.sample_interval=0.01", "run.frame_interval=0.02"])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "a"
    Simulation(_case(), out, progress=False).run()
    return out


def _interrupted(path):
    partial = Simulation(_case(), path, progress=False).run(max_samples=90)
    assert partial["status"] == "interrupted"
    return path


def _break_chunk_index(path, n_frames):
    """Overwrite the signature of the first v1 B-tree node ("TREE") that indexes the chunks of a
    frame element: reading it then fails with "wrong B-tree signature", as in a file whose
    writer was killed before HDF5 flushed its metadata. (The nodes of groups come first and
    break the file's structure instead; they are skipped.)"""
    import re

    data = path.read_bytes()
    for m in re.finditer(b"TREE", data):
        broken = bytearray(data)
        broken[m.start():m.start() + 4] = b"XXXX"
        path.write_bytes(bytes(broken))
        why = salvage.damage(path, n_frames, {})
        if why and "read data" in why:
            return why
    raise AssertionError("no chunk index found")


def _frames(path):
    with h5py.File(path, "r") as f:
        g = f["particles/all/position"]
        return g["time"][:], g["value"][:]


def test_broken_chunk_index_is_rebuilt_and_the_run_finishes(tmp_path, reference):
    b = _interrupted(tmp_path / "b")
    n_before = _frames(b / "run.h5")[0].size
    why = _break_chunk_index(b / "run.h5", n_before)
    assert "wrong B-tree signature" in why, why
    done = Simulation.resume(b, progress=False).run()
    assert done["status"] == "finished"
    assert_same_state(reference, b)
    (rec,) = done["recovered"]
    assert rec["damaged_file"] == "run.h5.damaged" and (b / "run.h5.damaged").exists()
    assert rec["frames_kept"] + rec["frames_lost"] == n_before
    assert json.loads((b / "summary.json").read_text())["recovered"] == [rec]
    # every frame in the rebuilt file is a frame of the uninterrupted run, at its time
    t_ref, r_ref = _frames(reference / "run.h5")
    t, r = _frames(b / "run.h5")
    assert np.all(np.diff(t) > 0)
    idx = np.searchsorted(t_ref, t)
    assert np.array_equal(t_ref[idx], t)
    assert np.array_equal(r_ref[idx], r)
    # frames lost before the checkpoint stay lost, the rest are all there
    assert t.size == t_ref.size - rec["frames_lost"]
    assert salvage.damage(b / "run.h5", t.size, {}) is None
    # the rebuilt file is still H5MD 1.1, its shared step and time links restored
    with h5py.File(b / "run.h5", "r") as f:
        assert h5md_problems(f) == []


def test_truncated_file_is_replaced_and_the_run_finishes(tmp_path, reference):
    b = _interrupted(tmp_path / "b")
    n_before = _frames(b / "run.h5")[0].size
    os.truncate(b / "run.h5", (b / "run.h5").stat().st_size // 3)
    done = Simulation.resume(b, progress=False).run()
    assert done["status"] == "finished"
    assert_same_state(reference, b)
    (rec,) = done["recovered"]
    assert rec["frames_kept"] == 0 and rec["frames_lost"] == n_before
    t_ref, r_ref = _frames(reference / "run.h5")
    t, r = _frames(b / "run.h5")
    assert t.size == t_ref.size - n_before
    assert np.array_equal(t_ref[n_before:], t) and np.array_equal(r_ref[n_before:], r)


def test_healthy_file_is_left_alone(tmp_path, reference):
    b = _interrupted(tmp_path / "b")
    done = Simulation.resume(b, progress=False).run()
    assert "recovered" not in done and not (b / "run.h5.damaged").exists()
    t_ref, _ = _frames(reference / "run.h5")
    assert np.array_equal(_frames(b / "run.h5")[0], t_ref)
