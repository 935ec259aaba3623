"""A run needs none of the sweep extra (dask, pandas, pyarrow); the numba cache location."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.unit.test_cli_output import TINY

SRC = Path(__file__).resolve().parents[2] / "src"

#: the sweep extra made unimportable (a None entry in sys.modules stops an import)
WITHOUT_SWEEP_EXTRA = """
import sys
for name in ("dask", "distributed", "pandas", "pyarrow"):
    sys.modules[name] = None
from granflow.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _python(*argv: str, env: dict | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ if env is None else env,
               PYTHONPATH=str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True, env=env,
                          timeout=300)


def test_run_without_the_sweep_extra_and_a_clear_sweep_error(tmp_path):
    case = tmp_path / "tiny.toml"
    case.write_text(TINY.replace("time = 0.5", "time = 0.05"))
    res = _python("-c", WITHOUT_SWEEP_EXTRA, "run", str(case), "--out", str(tmp_path / "run"),
                  "--no-report", "-q")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "run" / "summary.json").exists()

    grid = tmp_path / "grid.toml"
    grid.write_text('base = "elastic-demo"\n[grid]\n"run.time" = [0.1]\n')
    res = _python("-c", WITHOUT_SWEEP_EXTRA, "sweep", str(grid), "--out", str(tmp_path / "sweep"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'granflow[sweep]'" in lines[0], res.stderr
    assert "Traceback" not in res.stderr


def test_stale_kernel_cache_is_cleared_under_numba_cache_dir(tmp_path):
    """The stamp of the kernel sources lives where numba keeps the kernels (here the user's
    NUMBA_CACHE_DIR), so a changed callee cannot leave stale machine code there."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    code = "import granflow._core as c; print(c.cache_dir())"
    res = _python("-c", code, env=env)
    assert res.returncode == 0, res.stderr
    where = Path(res.stdout.strip())
    assert where.is_relative_to(tmp_path / "numba")
    stamp = where / "granflow-kernels.sha256"
    good = stamp.read_text()
    stale = where / "loop.run-1.py311.nbi"
    stale.write_text("machine code of older kernel sources")
    stamp.write_text("a hash of older kernel sources")
    res = _python("-c", code, env=env)
    assert res.returncode == 0, res.stderr
    assert not stale.exists() and stamp.read_text() == good


def _without_numba_cache_dir(tmp_path: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "xdg")
    return env


def test_kernels_are_cached_in_the_user_cache_folder_not_beside_the_sources(tmp_path):
    """Without NUMBA_CACHE_DIR, numba keeps granflow's kernels in the user's cache folder
    ($XDG_CACHE_HOME/granflow/numba), so an installed wheel never writes into site-packages."""
    code = ("import os, granflow._core as c, numba.core.config as nc; "
            "print(os.environ['NUMBA_CACHE_DIR']); print(nc.CACHE_DIR); print(c.cache_dir())")
    res = _python("-c", code, env=_without_numba_cache_dir(tmp_path))
    assert res.returncode == 0, res.stderr
    env_dir, numba_dir, where = (Path(line) for line in res.stdout.split())
    want = tmp_path / "xdg" / "granflow" / "numba"
    assert env_dir == numba_dir == want
    assert where.is_relative_to(want) and not where.is_relative_to(SRC)
    assert (where / "granflow-kernels.sha256").exists()


def test_user_cache_folder_is_set_when_numba_was_imported_first(tmp_path):
    code = ("import numba, numba.core.config as nc, granflow; print(nc.CACHE_DIR)")
    res = _python("-c", code, env=_without_numba_cache_dir(tmp_path))
    assert res.returncode == 0, res.stderr
    assert Path(res.stdout.strip()) == tmp_path / "xdg" / "granflow" / "numba"


def test_a_numba_cache_dir_the_user_set_is_kept(tmp_path):
    env = dict(_without_numba_cache_dir(tmp_path), NUMBA_CACHE_DIR=str(tmp_path / "mine"))
    res = _python("-c", "import granflow, os; print(os.environ['NUMBA_CACHE_DIR'])", env=env)
    assert res.returncode == 0, res.stderr
    assert Path(res.stdout.strip()) == tmp_path / "mine"
