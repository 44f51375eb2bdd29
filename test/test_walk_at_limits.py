"""Commands at the planner's limits walk: planner core -> steps -> generator -> validation
chained step after step (no simulator), as the nodes do. Long, fast, turning steps used to be
refused (a leg out of reach near the end of a long step after the first torso correction;
knee speed in the 0.5 s stopping swing after 1.6 s swings), and the robot stood instead."""

import numpy as np
import pytest

from footprint_planner.command import Command
from footprint_planner.footprint import Footprint as PlannedFootprint
from footprint_planner.footprint import FootPose, Stance
from footprint_planner.planner import FootprintPlanner
from pattern_generator.connection import connection_state
from pattern_generator.footprints import Footprint
from pattern_generator.generator import PatternGenerator, generate_from_standing, standing_state
from pattern_generator.node import NodeSettings, steps_from_plan
from pattern_generator.upper_body import payload_point_mass, preset_target
from pattern_generator.validation import ValidationMargins, validate

from h7_sim_bridge.walking_demo import PAYLOAD_LINK, PAYLOAD_OFFSET

#: Walking steps generated per command (the velocity ramps up over the first ones).
STEPS = 7


@pytest.fixture(scope="module")
def gen():
    return PatternGenerator()


def _walk(gen, command, arms="arms_down", payload_kg=0.0):
    """Generate STEPS connected trajectories for ``command``; the validation results."""
    planner, settings = FootprintPlanner(), NodeSettings()
    payload = ()
    if payload_kg:
        payload = (payload_point_mass(gen.model, PAYLOAD_LINK, payload_kg, PAYLOAD_OFFSET,
                                      settings.max_payload_mass),)
    kwargs = dict(upper_body_target=preset_target(arms), payload=payload)
    conn, traj, results = standing_state(1.0), None, []
    for _ in range(STEPS):
        if traj is not None:
            conn = connection_state(traj)
        f = conn.feet
        stance = Stance(conn.time, conn.next_swing, FootPose(f["l"].x, f["l"].y, f["l"].yaw),
                        FootPose(f["r"].x, f["r"].y, f["r"].yaw))
        p = conn.previous_next_landing
        previous = None if p is None else PlannedFootprint(p.side, p.x, p.y, p.yaw,
                                                           conn.time + 1.0)
        plan = planner.plan(stance, command, previous, standing=traj is None)
        fps = [(Footprint(x.side, x.x, x.y, x.yaw), x.landing_time) for x in plan.footprints]
        steps = steps_from_plan(fps, conn.time, gen.cfg, settings.double_support_share)
        if traj is None:
            traj = generate_from_standing(gen, conn, steps, **kwargs)
        else:
            traj = gen.generate(conn, steps, **kwargs)
        results.append((validate(traj, ValidationMargins()), traj))
    return results


@pytest.mark.parametrize("command, arms, payload_kg", [
    # Forward, sideward and turning at once with the longest cycle (soak seed 11, t2 = 30 s).
    (Command(0.25, -0.10, 0.29, 1.97), "arms_forward", 0.87),
    (Command(0.25, -0.08, 0.28, 1.61), "arms_down", 0.72),
    (Command(0.25, 0.0, 0.0, 2.0), "arms_down", 0.0),
    (Command(0.23, 0.03, -0.14, 1.78), "carrying", 0.0),
])
def test_commands_at_the_limits_are_walked(gen, command, arms, payload_kg):
    results = _walk(gen, command, arms, payload_kg)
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
