"""Commands at the planner's limits walk: planner core -> steps -> generator -> validation
chained step after step (no simulator), as the nodes do (bench/refusals.py's Chain). Long,
fast, turning steps used to be refused (a leg out of reach near the end of a long step after
the first torso correction; knee speed in the 0.5 s stopping swing after 1.6 s swings), and
the robot stood instead."""

import os
import sys

import numpy as np
import pytest

from h7_bringup.walking_demo import Segment
from pattern_generator.connection import connection_state
from pattern_generator.generator import standing_state

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)
from refusals import Chain  # noqa: E402

#: Walking steps generated per command (the velocity ramps up over the first ones).
STEPS = 7


@pytest.fixture(scope="module")
def chain():
    # Without degradation: these commands must be walkable as commanded.
    return Chain(degrade=False)


def _walk(chain, seg):
    """STEPS connected trajectories for the Segment's command: [(ValidationResult, traj)]."""
    conn, traj, results = standing_state(1.0), None, []
    for _ in range(STEPS):
        if traj is not None:
            conn = connection_state(traj)
        first = chain.generate(conn, not results, seg, traj).attempts[0]
        traj, result = first.trajectory, first.result
        results.append((result, traj))
    return results


@pytest.mark.parametrize("seg", [
    # Forward, sideward and turning at once with the longest cycle (soak seed 11, t2 = 30 s).
    Segment(1.0, 0.25, -0.10, 0.29, 1.97, arms="arms_forward", payload_kg=0.87),
    Segment(1.0, 0.25, -0.08, 0.28, 1.61, arms="arms_down", payload_kg=0.72),
    Segment(1.0, 0.25, 0.0, 0.0, 2.0, arms="arms_down"),
    Segment(1.0, 0.23, 0.03, -0.14, 1.78, arms="carrying"),
], ids=["fwd-side-turn-1.97s-0.87kg", "fwd-side-turn-1.61s-0.72kg", "fwd-2.0s",
        "fwd-turn-1.78s-carrying"])
def test_commands_at_the_limits_are_walked(chain, seg):
    results = _walk(chain, seg)
    for result, traj in results:
        assert traj.ik_ok.all()
        assert result.ok, result.failures[:3]
    # And they really are long steps: the swing foot of the last trajectory's first step
    # travels over 0.3 m in over 1.2 s of single support.
    last = results[-1][1]
    fp = last.steps[0].footprint
    stride = np.hypot(fp.x - last.soles[fp.side][0, 0], fp.y - last.soles[fp.side][0, 1])
    assert stride > 0.3, stride
    assert last.steps[0].single_support > 1.2
