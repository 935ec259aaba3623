"""check_checkpoint accepts every checkpoint the real run writes (no false alarms on valid
states of every engine kind), and the resumed arrays are the ones ckpt.load gives."""
import numpy as np
import pytest

from granflow.io import checkpoint as ckpt
from granflow.io.validate import check_checkpoint
from granflow.simulation import Simulation
from tests.validation.test_resume import (
    _dense_lists_case,
    _loaded_wall_gravity_case,
    _sliding_case,
    _small_rough_case,
)

pytestmark = pytest.mark.slow


def _same(a, b) -> bool:
    """Equal nested metadata, arrays (the checkpoint keeps some as datasets) compared exactly."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True  # NaN (an energy not yet measured) read twice
    return a == b


@pytest.mark.parametrize("make_case", [_small_rough_case, _sliding_case, _dense_lists_case,
                                       _loaded_wall_gravity_case],
                         ids=["lees-edwards-rough-cells", "lees-edwards-sliding-slabs",
                              "periodic-neighbour-lists", "loaded-wall-gravity"])
def test_real_checkpoints_pass(tmp_path, make_case):
    out = tmp_path / "run"
    res = Simulation(make_case(), out, progress=False).run(max_samples=8)
    assert res["status"] == "interrupted"
    tuples, meta = check_checkpoint(out / "checkpoint.h5")
    ref, ref_meta = ckpt.load(out / "checkpoint.h5")
    assert _same(meta, ref_meta)
    for name in ("particles", "calendar", "control"):
        for a, b in zip(tuples[name], ref[name], strict=True):
            if isinstance(a, np.ndarray):
                assert np.array_equal(a, b)
