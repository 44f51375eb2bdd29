"""bench/push.py and bench/walk_reference.py, the in-process push bench: the walk it pushes is
the cores chained (generated, connected, sampled at the servo rate), and the impulse search
finds the limit the module docstring defines."""

import os
import sys

import numpy as np
import pytest

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import push  # noqa: E402
from walk_reference import walk_reference  # noqa: E402


def test_walk_reference_is_a_connected_walk_with_its_zmp():
    ref = walk_reference(walk_time=3.0, tail=0.5)
    assert ref.q.shape == ref.dq.shape == (ref.n_ticks, 36)
    assert np.isfinite(ref.q).all() and np.isfinite(ref.dq).all()
    # Three steps or more, each single support preceded by a double support.
    assert len(ref.single_support_starts()) >= 3
    # Sampled continuously across the splices: no jump larger than the fastest joint allows.
    assert np.abs(np.diff(ref.q, axis=0)).max() < 5.0 * ref.dt
    walking = ~np.isnan(ref.zmp_in_base[:, 0])
    assert walking.any() and not walking[0]
    # The desired ZMP lies on the ground under the referenced base (about the leg length).
    assert np.all((ref.zmp_in_base[walking, 2] < -0.5) & (ref.zmp_in_base[walking, 2] > -1.0))
    for a, b in zip(ref.trajectories, ref.trajectories[1:]):
        assert b.start_time == pytest.approx(a.next_connection_time)


@pytest.mark.parametrize("limit", [0.0, 3.0, 7.0, 16.0, 23.0])
def test_limit_search_finds_the_largest_survived_impulse(limit):
    tried = []

    def survives(j):
        tried.append(j)
        return j <= limit + 1e-9
    assert push._limit(survives, 1.0) == limit
    # Coarse-then-fine: far fewer trials than the fine grid up to the limit.
    assert len(tried) <= limit / push.COARSE + push.COARSE + 1


def test_limit_search_stops_at_the_cap():
    assert push._limit(lambda j: True, 1.0) == pytest.approx(push.MAX_IMPULSE)


def test_a_push_mid_single_support_moves_the_landing_toward_it():
    """bench/step_recovery.py on the push bench's walk: a push to the right while the right
    foot swings moves that foot's landing to the right, from a connection inside the step;
    the reference before the connection is the unpushed walk's."""
    ref = walk_reference(walk_time=8.0)
    t0 = ref.single_support_starts()[push.STEP_INDEX]
    assert ref.support[t0] == 1                     # the left foot supports, the right swings
    tick = int(t0 + 0.4 / ref.dt)
    player = push.Player("step_adjustment", ref, {tick})
    rec = player.recovery
    player.survives(tick, "right", 20.0)          # (whether it does is bench/push.py's table)
    assert rec.adjusted_landings, "no landing was moved"
    landing_time, shift = rec.adjusted_landings[0]
    assert shift[1] < -0.005 and abs(shift[0]) < abs(shift[1])
    # The first adjustment connected inside the right foot's swing, before its landing.
    adjusted = next(tr for tr in rec.trajs if tr.start_time > t0 * ref.dt)
    assert t0 * ref.dt < adjusted.start_time < landing_time
    k = int(round(adjusted.start_time / ref.dt))
    np.testing.assert_array_equal(rec.q[:k], ref.q[:k])
    assert np.abs(rec.q[k:] - ref.q[k:]).max() > 1e-3
    # It lands the right foot where the planned landing was, moved by the shift.
    planned = ref.trajectories[[tr.start_time for tr in ref.trajectories].index(
        max(tr.start_time for tr in ref.trajectories if tr.start_time <= adjusted.start_time))]
    assert adjusted.steps[0].footprint.side == "r"
    old = planned.steps[0].footprint
    new = next(tr for tr in reversed(rec.trajs) if tr.start_time < landing_time).steps[0]
    assert new.footprint.side == "r"
    assert (new.footprint.x - old.x, new.footprint.y - old.y) == pytest.approx(tuple(shift),
                                                                               abs=1e-9)
    # The desired ZMP on the moved foot stays the plan's where the moved sole allows.
    assert new.zmp is not None
