"""Event records are written only for a reader, and leaving them out changes nothing else."""
from __future__ import annotations

import numpy as np

from granflow._core import codes
from tests.unit.test_walled_lists import _shear_cell


def _run(reader, gravity):
    eng = _shear_cell(0.4, gravity=gravity)
    seen = []
    on_events = (lambda buf, n: seen.append(buf.kind[:n].copy())) if reader else None
    eng.advance(np.inf, max_collisions=3000, on_events=on_events)
    kinds = np.concatenate(seen) if seen else np.zeros(0, np.int64)
    return eng, kinds


def test_a_run_without_a_reader_follows_the_same_trajectory_and_wall_tally():
    for gravity in (0.0, -9.81):
        recorded, kinds = _run(True, gravity)
        bare, none = _run(False, gravity)
        # every collision (pair, hemisphere, plate) was handed to the reader, and none without
        assert len(kinds) == recorded.collisions == 3000
        assert np.count_nonzero(kinds == codes.EVENT_PLATE) == int(
            recorded.ctl.ints[codes.C_PLATE_COLLISIONS]) > 0
        assert len(none) == 0 and int(bare.buf.n[0]) == 0
        # the wall impulse is tallied whether or not the collisions are recorded
        assert np.abs(recorded.box.wall_impulse).sum() > 0
        np.testing.assert_array_equal(bare.box.wall_impulse, recorded.box.wall_impulse)
        for name in ("r", "v", "omega"):
            np.testing.assert_array_equal(getattr(bare.p, name), getattr(recorded.p, name))
        assert bare.time == recorded.time
        np.testing.assert_array_equal(bare.ctl.ints, recorded.ctl.ints)
