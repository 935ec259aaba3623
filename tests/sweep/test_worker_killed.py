"""A worker process killed mid-sweep: Dask reschedules its task and the sweep still completes."""
from __future__ import annotations

import os
import signal
import threading
import time

from granflow.sweep import Grid, expand, run_sweep

from .conftest import write_grid

GRID = """
base = "elastic-demo"
[set]
"particles.N" = 2000
"run.collisions_per_particle" = 500
"run.equilibrate_collisions_per_particle" = 0
[grid]
"initial.seed" = [1, 2, 3, 4]
"""


def test_sweep_survives_a_killed_worker(tmp_path):
    """4 runs of a few seconds each on a 2-worker LocalCluster; once the first run has started
    writing, one worker process is SIGKILLed. The nanny restarts it, the scheduler reruns the lost
    task, the interrupted run folder is started afresh, and all 4 runs finish."""
    from dask.distributed import Client, LocalCluster

    grid_file = write_grid(tmp_path, GRID)
    out = tmp_path / "sweep"
    first = out / expand(Grid.load(grid_file))[0].run_id
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    killed = {}

    def killer():
        with Client(cluster.scheduler_address) as c:
            t_end = time.time() + 60
            while not (first / "run.h5").exists() and time.time() < t_end:
                time.sleep(0.05)
            time.sleep(0.5)
            busy = [w for w, tasks in c.processing().items() if tasks]
            pid = c.run(os.getpid, workers=busy[:1])[busy[0]]
            killed["pid"], killed["had_summary"] = pid, (first / "summary.json").exists()
            os.kill(pid, signal.SIGKILL)

    try:
        th = threading.Thread(target=killer, daemon=True)
        th.start()
        table = run_sweep(grid_file, out=out, scheduler=cluster.scheduler_address,
                          progress=False)
        th.join(10)
    finally:
        cluster.close()
    assert "pid" in killed and not killed["had_summary"]  # it was killed mid-sweep
    assert list(table["status"]) == ["finished"] * 4
    assert table["production_collisions"].min() >= 500 * 2000 // 2  # 2 particles a collision
