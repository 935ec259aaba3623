"""Shared pieces of the sweep tests: tiny GRID.toml files and one 2-worker cluster."""
from __future__ import annotations

import textwrap

import pytest

TINY_SET = """\
[set]
"particles.N" = 200
"run.collisions_per_particle" = 20
"run.equilibrate_collisions_per_particle" = 0
"""


def write_grid(tmp_path, body: str, name: str = "grid.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return path


@pytest.fixture(scope="session")
def scheduler():
    """Address of a 2-worker, 1-thread-each LocalCluster shared by the tests that pass
    ``scheduler=`` (which is also the ``--scheduler tcp://HOST:PORT`` path)."""
    from dask.distributed import LocalCluster

    from granflow.simulation import compile_kernels

    compile_kernels()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    yield cluster.scheduler_address
    cluster.close()
