"""What a user's probing found when runs are interrupted, share a folder, are fed bad states or
hit a full disk; each finding is a test, and its docstring says what went wrong before.

The multi-process and signal tests are ``slow`` (they run in CI); the in-process ones are quick.
"""
from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from granflow.cli import main
from granflow.config import load_case
from granflow.io import checkpoint as ckpt
from granflow.io.run_lock import LOCK_NAME
from granflow.io.validate import check_checkpoint
from granflow.simulation import Simulation
from tests.helpers import assert_same_state, write_file_case


def _small(N: int = 200, t: float = 0.5) -> list[str]:
    return ["--set", f"particles.N={N}", "--set", "run.equilibrate_time=0", "--set",
            f"run.time={t}", "--quiet", "--no-figures"]


def _cli(*argv, timeout: float = 120, env: dict | None = None, cwd=None
         ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "granflow.cli", *map(str, argv)],
                          capture_output=True, text=True, timeout=timeout, cwd=cwd,
                          env={**os.environ, **(env or {})})


def _popen(*argv, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "granflow.cli", *map(str, argv)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})})


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 60) -> None:
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.02)


def _one_line_error(proc, match: str | None = None) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    if match is not None:
        assert match.lower() in lines[0].lower(), lines[0]
    return lines[0]


class _Hung(Exception):
    pass


def _main(capsys, *argv, deadline: float = 60) -> tuple[int, str, str]:
    """``granflow ARGV`` in this process; a run still going after ``deadline`` seconds fails the
    test (the old behaviour of several findings was to spin for ever)."""

    def hung(signum, frame):
        raise _Hung(f"granflow {' '.join(map(str, argv))} still running after {deadline} s")

    old = signal.signal(signal.SIGALRM, hung)
    signal.setitimer(signal.ITIMER_REAL, deadline)
    try:
        rc = main([str(a) for a in argv])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    out, err = capsys.readouterr()
    return rc, out, err


def _frames(path: Path) -> np.ndarray:
    with h5py.File(path, "r") as f:
        return np.array(f["particles/all/position/value"])


def _initial_arrays(N: int = 200):
    from granflow.assembly import initial_state

    start = initial_state(load_case("le-demo").with_overrides([f"particles.N={N}"]))
    return np.array(start.r[:N]), np.array(start.v[:N])


# --- 1. two runs into one folder ----------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("file_locking", [None, "FALSE"], ids=["hdf5-locking", "no-hdf5-locking"])
def test_second_run_into_a_busy_folder_is_refused(tmp_path, file_locking):
    """Before: a second ``granflow run --out SAME`` truncated the first run's run.h5 (h5py mode
    "w"; with HDF5_USE_FILE_LOCKING=FALSE not even HDF5 noticed) and rewrote its case.toml: the
    first run went on writing frames into a file that was no longer its own."""
    env = {"HDF5_USE_FILE_LOCKING": file_locking} if file_locking else {}
    out = tmp_path / "run"
    first = _popen("run", "le-demo", "--out", out, *_small(1000, 100), env=env)
    try:
        _wait_for(out / LOCK_NAME, first)
        pid = json.loads((out / LOCK_NAME).read_text())["pid"]
        second = _cli("run", "le-demo", "--out", out, *_small(300, 1), env=env)
        line = _one_line_error(second)
        assert str(first.pid) in line and str(pid) == str(first.pid), line
        assert first.poll() is None, "the first run ended before the second was refused"
        # not even --force takes a folder from a live run
        forced = _cli("run", "le-demo", "--out", out, "--force", *_small(300, 1), env=env)
        _one_line_error(forced, match=str(first.pid))
        stdout, stderr = first.communicate(timeout=150)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert first.returncode == 0, (stdout, stderr)
    assert "N = 1000" in (out / "case.toml").read_text().replace("N=", "N = ")
    frames = _frames(out / "run.h5")
    summary = json.loads((out / "summary.json").read_text())
    assert frames.shape[0] > 1 and frames.shape[1:] == (1000, 3)
    assert np.isfinite(frames).all() and np.any(frames[-1] != 0)
    assert summary["N"] == 1000 and summary["status"] == "finished"
    assert not list(out.glob("previous-*")) and not (out / LOCK_NAME).exists()


# --- 2. --force and a user's own files ----------------------------------------------------------
def test_force_moves_the_previous_run_aside(tmp_path, capsys):
    """Before: --force deleted or overwrote summary.json, report.html and figures/ of the run
    before; without --force a folder with any files was silently reused (the old report beside
    the new run.h5)."""
    out = tmp_path / "run"
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small(200, 0.3))
    assert rc == 0, err
    (out / "report.html").write_text("<html>old report</html>")
    (out / "figures").mkdir()
    (out / "figures" / "temperature.png").write_bytes(b"old png")
    old_summary = (out / "summary.json").read_text()
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small(250, 0.3))
    assert rc == 2 and "--force" in err and "Traceback" not in err, err
    assert (out / "summary.json").read_text() == old_summary
    rc, stdout, err = _main(capsys, "run", "le-demo", "--out", out, "--force", *_small(250, 0.3))
    assert rc == 0, err
    prev = list(out.glob("previous-*"))
    assert len(prev) == 1 and str(prev[0]) in stdout
    assert (prev[0] / "summary.json").read_text() == old_summary
    assert (prev[0] / "report.html").read_text() == "<html>old report</html>"
    assert (prev[0] / "figures" / "temperature.png").read_bytes() == b"old png"
    assert not (out / "report.html").exists() and not (out / "figures").exists()
    assert json.loads((out / "summary.json").read_text())["N"] == 250


def test_folder_with_a_users_file(tmp_path, capsys):
    """Before: ``--out`` a folder of the user's own files wrote the run among them (and --force
    deleted them with the folder)."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes\n")
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small())
    assert rc == 2 and "notes.txt" in err and "Traceback" not in err, err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, "--force", *_small())
    assert rc == 0, err
    kept = [p for p in out.rglob("notes.txt")]
    assert len(kept) == 1 and kept[0].read_text() == "my notes\n"


# --- 3. SIGTERM ------------------------------------------------------------------------------
@pytest.mark.slow
def test_sigterm_mid_run_then_resume_is_bit_for_bit(tmp_path):
    """SIGTERM (a batch scheduler's stop, ``kill``) mid-run: exit 143, a checkpoint, and the
    resumed run ends bit for bit where an unbroken one does, frames included. Handled since
    SIGTERM became a stop signal (it then killed the run without a checkpoint); kept so it
    stays so. Its early-signal sibling below did fail on the old code."""
    out = tmp_path / "run"
    overrides = ["particles.N=1000", "run.equilibrate_time=0", "run.time=60"]
    args = [a for o in overrides for a in ("--set", o)] + ["--quiet", "--no-figures"]
    proc = _popen("run", "le-demo", "--out", out, *args)
    line = proc.stdout.readline()
    assert "kernels ready" in line, (line, proc.stderr.read() if proc.poll() else "")
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM == 143, (stdout, stderr)
    assert "checkpoint written" in stdout and "Traceback" not in stderr
    assert (out / "checkpoint.h5").exists() and not (out / "summary.json").exists()
    check_checkpoint(out / "checkpoint.h5")
    done = _cli("resume", out, "--quiet", "--no-figures", timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["sim_time"] == 60.0
    Simulation(load_case("le-demo").with_overrides(overrides), tmp_path / "ref",
               progress=False).run()
    assert_same_state(tmp_path / "ref", out)
    assert np.array_equal(_frames(tmp_path / "ref" / "run.h5"), _frames(out / "run.h5"))


@pytest.mark.slow
@pytest.mark.parametrize("when", ["folder-claimed", "kernels-ready"])
def test_early_sigterm_leaves_a_resumable_folder(tmp_path, when):
    """Before: a SIGTERM in the first second, while the kernels loaded and the initial state
    was built, took the default action: the process died leaving manifest.json and a lock but
    no case.toml or checkpoint, a folder neither resumable (``granflow resume``: "not a
    resumable run folder") nor reusable without --force."""
    out = tmp_path / "run"
    proc = _popen("run", "le-demo", "--out", out, *_small(1000, 20))
    if when == "folder-claimed":
        _wait_for(out / LOCK_NAME, proc)
    else:
        assert "kernels ready" in proc.stdout.readline()
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 143, (stdout, stderr)
    assert "Traceback" not in stderr, stderr
    assert not (out / LOCK_NAME).exists()
    check_checkpoint(out / "checkpoint.h5")
    done = _cli("resume", out, "--quiet", "--no-figures", timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "summary.json").read_text())["sim_time"] == 20.0


# --- 4. damaged checkpoints ---------------------------------------------------------------------
def _interrupted_run(folder: Path) -> None:
    case = load_case("le-demo").with_overrides(["particles.N=200", "run.equilibrate_time=0",
                                                "run.time=2"])
    assert Simulation(case, folder, progress=False).run(max_samples=3)["status"] == "interrupted"


def _truncate(p: Path) -> None:
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])


def _drop_dataset(p: Path) -> None:
    with h5py.File(p, "r+") as f:
        del f["particles/v"]


def _scramble(p: Path) -> None:
    data = bytearray(p.read_bytes())
    rng = np.random.default_rng(3)
    data[4096:] = rng.integers(0, 256, len(data) - 4096, dtype=np.uint8).tobytes()
    p.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", [_truncate, _drop_dataset, _scramble],
                         ids=["truncated", "dataset-deleted", "random-bytes"])
def test_damaged_checkpoint_is_reported(tmp_path, capsys, damage):
    """Before: resuming from a truncated checkpoint was an OSError traceback from h5py, a
    deleted dataset a KeyError traceback, random bytes a segfault in the kernels (a heap index
    out of range) or a silently wrong run."""
    out = tmp_path / "run"
    _interrupted_run(out)
    damage(out / "checkpoint.h5")
    before = (out / "run.h5").stat().st_size
    rc, _, err = _main(capsys, "resume", out, "--quiet", "--no-figures")
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "damaged" in lines[0] and "Traceback" not in err, err
    assert (out / "run.h5").stat().st_size == before
    assert not (out / LOCK_NAME).exists()


# --- 5. NaN and absurd inputs -------------------------------------------------------------------
@pytest.mark.parametrize("which", ["one", "all"])
def test_nan_velocities_in_initial_file(tmp_path, capsys, which):
    """Before: NaN velocities reached the kernels: every contact time NaN, no event ever fired
    and the run spun at a fixed simulated time, writing identical NaN frames into run.h5."""
    r, v = _initial_arrays()
    if which == "one":
        v[5, 0] = np.nan
    else:
        v[:] = np.nan
    np.savez(tmp_path / "state.npz", position=r, velocity=v)
    out = tmp_path / "run"
    rc, _, err = _main(capsys, "run", write_file_case(tmp_path, "state.npz"), "--out", out,
                       "--quiet", "--no-figures")
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "finite" in lines[0] and "velocity" in lines[0], err
    assert "Traceback" not in err
    assert not (out / "run.h5").exists() and not (out / "checkpoint.h5").exists()


@pytest.mark.slow
def test_enormous_temperature_does_not_spin(tmp_path):
    """Before: ``[initial] temperature = 1e308`` overflowed in the Maxwellian (inf and NaN
    velocities, RuntimeWarnings on stderr) and the run went on with a non-finite state; now it
    is refused in one line or finishes, within the subprocess timeout either way."""
    out = tmp_path / "run"
    try:
        proc = _cli("run", "le-demo", "--out", out, "--set", "initial.temperature=1e308",
                    *_small(200, 0.5), timeout=90)
    except subprocess.TimeoutExpired:
        pytest.fail("a run at T = 1e308 hung")
    assert "Traceback" not in proc.stderr, proc.stderr
    if proc.returncode != 0:  # refused: the message names the temperature, not a symptom
        _one_line_error(proc, match="temperature")


def test_sampling_below_clock_resolution_refused_at_once(tmp_path, capsys):
    """Before: ``sample_interval = 1e-12`` with a long run time built the state and then tried
    to take 10^18 samples (hours of nothing, then a full disk)."""
    t0 = time.perf_counter()
    rc, _, err = _main(capsys, "run", "le-demo", "--out", tmp_path / "run", "--set",
                       "run.sample_interval=1e-12", "--set", "run.time=1e6", "--set",
                       "particles.N=200", "--quiet", "--no-figures", deadline=20)
    assert rc == 2 and "sample_interval" in err and "Traceback" not in err, err
    assert time.perf_counter() - t0 < 20
    assert not (tmp_path / "run" / "run.h5").exists()


# --- 6. a full disk -----------------------------------------------------------------------------
def _enospc(path="run.h5"):
    return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)


def test_full_disk_while_writing_frames(tmp_path, capsys, monkeypatch):
    """Before: ENOSPC from h5py ended the run with an OSError traceback and left the lock; the
    folder could not be resumed once space was freed."""
    from granflow.io.h5md import H5MDWriter

    real = H5MDWriter.write_frame
    calls = {"n": 0}

    def failing(self, *a, **kw):
        calls["n"] += 1
        if calls["n"] > 1:
            raise _enospc(str(self.path))
        return real(self, *a, **kw)

    monkeypatch.setattr(H5MDWriter, "write_frame", failing)
    out = tmp_path / "run"
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small(200, 3))
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "No space left" in lines[0] and "Traceback" not in err, err
    check_checkpoint(out / "checkpoint.h5")
    assert not (out / LOCK_NAME).exists() and not (out / "summary.json").exists()
    monkeypatch.setattr(H5MDWriter, "write_frame", real)  # space freed
    rc, _, err = _main(capsys, "resume", out, "--quiet", "--no-figures")
    assert rc == 0, err
    assert json.loads((out / "summary.json").read_text())["sim_time"] == 3.0


def test_full_disk_while_writing_a_checkpoint(tmp_path, capsys, monkeypatch):
    """A checkpoint write that fails half way (ENOSPC) keeps the previous checkpoint, and the
    CLI names the failure in one line."""
    real = ckpt.save
    calls = {"n": 0}

    def failing(path, engine, meta, **kw):
        calls["n"] += 1
        if calls["n"] > 1:
            Path(path).with_suffix(".tmp").write_bytes(b"\x89HDF half written")
            raise _enospc(str(Path(path).with_suffix(".tmp")))
        return real(path, engine, meta, **kw)

    monkeypatch.setattr(ckpt, "save", failing)
    out = tmp_path / "run"
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small(200, 1))
    assert rc == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "No space left" in lines[0] and "Traceback" not in err, err
    tuples, meta = check_checkpoint(out / "checkpoint.h5")
    assert meta["status"] == "running"
    monkeypatch.setattr(ckpt, "save", real)
    rc, _, err = _main(capsys, "resume", out, "--quiet", "--no-figures")
    assert rc == 0, err


def test_full_disk_on_a_small_tmpfs(tmp_path, capsys):
    """A real full disk (a 1 MiB tmpfs, where ``mount`` works): the plan check refuses a run
    whose frames cannot fit, before writing anything."""
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    if shutil.which("mount") is None or os.geteuid() != 0:
        pytest.skip("needs root and mount")
    ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)],
                        capture_output=True)
    if ok.returncode != 0:
        pytest.skip(f"mount failed: {ok.stderr.decode(errors='replace').strip()}")
    try:
        rc, _, err = _main(capsys, "run", "le-demo", "--out", mnt / "run", *_small(1000, 60),
                           deadline=30)
        assert rc == 2 and "Traceback" not in err, err
        assert len([ln for ln in err.splitlines() if ln.strip()]) == 1, err
        assert not (mnt / "run" / "run.h5").exists()
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


# --- 7. a finished run without its summary ------------------------------------------------------
def test_resume_of_finished_run_rewrites_lost_summary(tmp_path, capsys):
    """Before: ``resume`` of a finished run whose summary.json was deleted said "finished" and
    wrote nothing; the summary was lost for good."""
    out = tmp_path / "run"
    rc, _, err = _main(capsys, "run", "le-demo", "--out", out, *_small())
    assert rc == 0, err
    summary = json.loads((out / "summary.json").read_text())
    (out / "summary.json").unlink()
    rc, _, err = _main(capsys, "resume", out, "--quiet", "--no-figures")
    assert rc == 0, err
    again = json.loads((out / "summary.json").read_text())
    for key in ("status", "collisions", "events", "sim_time", "T", "pxz_star"):
        assert again[key] == summary[key], key


# --- 9. a relative [initial] file -------------------------------------------------------------
def test_relative_initial_file_is_next_to_the_case(tmp_path, capsys, monkeypatch):
    """Before: a relative ``[initial] file`` was looked up in the working directory: a case
    file that worked from its own folder failed ("no such file") from anywhere else."""
    cases = tmp_path / "cases"
    cases.mkdir()
    r, v = _initial_arrays()
    np.savez(cases / "state.npz", position=r, velocity=v)
    case = write_file_case(cases, "state.npz")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    rc, _, err = _main(capsys, "run", case, "--out", "out", "--quiet", "--no-figures")
    assert rc == 0, err
    assert (elsewhere / "out" / "summary.json").exists()
    with h5py.File(elsewhere / "out" / "run.h5", "r") as f:
        first = np.array(f["particles/all/position/value"][0])
    assert np.allclose(first, np.mod(r, 1.0))
    assert str(cases / "state.npz") in (elsewhere / "out" / "case.toml").read_text()
