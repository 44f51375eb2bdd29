"""Regeneration inside a step over DDS, every node a process (issue 17, item 3): with the
trajectory manager's ``regeneration_period`` at 0.2 s, a 20 s walk of changing commands is
re-planned inside its steps several times per step, and every splice, inside a step or at a
step's t2, stays continuous in what the robot executes. Harness: bench/soak.py (System)."""

import os
import sys

from h7_bringup.walking_demo import Segment, sim_params

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")
sys.path.insert(0, BENCH)

import soak  # noqa: E402

SCENARIO = (Segment(2.0, label="stand"), Segment(5.0, 0.12, label="forward"),
            Segment(5.0, 0.08, 0.04, 0.2, label="turn and side-step"),
            Segment(5.0, 0.15, 0.0, -0.25, 0.9, label="faster, turning back"),
            Segment(3.0, label="stop"))


def _walk(tmp_path, manager_params):
    """The scenario's soak summary with these trajectory_manager parameters (no fall, no
    crash)."""
    params = sim_params("sole")
    params["trajectory_manager"] = manager_params
    with soak.System(SCENARIO, str(tmp_path), params, log=lambda *a: None,
                     domain_id=int(os.environ["ROS_DOMAIN_ID"])) as system:
        assert system.spin(wall_timeout=1200.0)
        summary = system.summary()
    assert not summary["fell"], summary.get("fall_reasons")
    assert summary["node_crashes"] == 0
    return summary


def test_regeneration_every_0_2_s_keeps_every_splice_continuous(tmp_path):
    summary = _walk(tmp_path, {"regeneration_period": 0.2})
    steps, accepted = summary["steps"], summary["updates_accepted"]
    # Per step the walk takes one update a step (16 here); inside the steps it takes about
    # three (51 measured): at least twice as many as steps means the steps were re-planned.
    assert steps >= 14 and accepted >= 2 * steps, (steps, accepted)
    assert summary["splice_position_jump_max_rad"] < 1e-6
    assert summary["splice_velocity_jump_max_rad_s"] < 0.01
    dropped = {k: v for k, v in summary["updates_rejected"].items()
               if not k.startswith("refused_by_generator")}
    # A refusal by validation is safe (the executing trajectory runs on); a late or missing
    # answer on a loaded machine is allowed once.
    assert sum(dropped.values()) <= 1, summary["updates_rejected"]
    assert sum(summary["updates_rejected"].values()) <= 3, summary["updates_rejected"]


def test_a_changed_command_is_re_planned_at_once_inside_the_step(tmp_path):
    """Once per step (``regeneration_period`` 0) with ``regenerate_on_command``: each command
    change is asked for at once, inside the executing step, so its footprints come within a
    plan's round trip (per step they waited for the step's own request, a median 0.55 s in
    bench/latency.py), and the extra re-plans are one or so per change, not every period."""
    summary = _walk(tmp_path, {"regeneration_period": 0.0, "regenerate_on_command": True})
    assert summary["command_to_footprint_latency_s_median"] <= 0.1, summary
    steps, accepted = summary["steps"], summary["updates_accepted"]
    changes = len(SCENARIO) - 1
    assert steps + 1 <= accepted <= steps + 2 * changes, (steps, accepted)
    assert summary["splice_position_jump_max_rad"] < 1e-6
    assert summary["splice_velocity_jump_max_rad_s"] < 0.01
    assert sum(summary["updates_rejected"].values()) <= 1, summary["updates_rejected"]
