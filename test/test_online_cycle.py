"""The online cycle across real node processes over DDS (lockstep): teleop Twist -> footprints
-> validated 3-step trajectories -> a walking PyBullet H7, without a fall."""

import math

import pytest

from h7_bringup.walking_demo import SHORT_SCENARIO, run
from walk_checks import assert_no_fall, assert_only_startup_misses


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("online_cycle")
    return run(SHORT_SCENARIO, str(out), record=True, log=lambda *a: None)


def test_walks_without_falling(summary):
    assert_no_fall(summary)
    assert summary["steps_walked"] >= 8
    assert all(summary["nodes_alive_at_end"].values()), summary["nodes_alive_at_end"]
    # The whole scenario ran (not cut by the wall-time deadline).
    assert summary["scenario_completed"]


def test_updates_every_step_and_splices_seamlessly(summary):
    # One update per step of the 8 s walking part (about 1 s cycle), none refused.
    assert summary["updates_accepted"] >= 6
    assert_only_startup_misses(summary)
    assert summary["splice_position_jump_max_rad"] <= 1e-3
    assert summary["splice_velocity_jump_max_rad_s"] <= 0.05


def test_follows_the_plan_and_the_command(summary):
    # The robot ends where the accepted trajectories said, within 10 % and 10 degrees.
    assert summary["planned_distance_m"] > 0.5
    assert summary["displacement_error_ratio"] <= 0.10
    assert summary["yaw_error_deg"] <= 10.0
    # It turned left during the turn segment.
    assert summary["yaw_rad"] > math.radians(20)
    # A command change reaches the footprints within one step cycle plus the budget.
    assert summary["command_to_footprint_latency_s_max"] <= 1.0 + 0.25


def test_plans_start_from_the_measured_soles(summary):
    # Every accepted plan but a start-up one started from the leg odometry's soles (issue 17),
    # and that estimate, made from joints, IMU and sole forces only, ends within 2 % of the
    # distance of /odom.
    used = summary["plans_from_measured_soles"]
    # At most the first plan may come before the generator's first estimate (discovery).
    assert used["none_before_first_use"] <= 1, used
    assert (used["used"] + used["inside_step"] + used["none_before_first_use"]
            >= summary["updates_accepted"]), used
    odo = summary["odometry_vs_odom"]
    assert odo["position_error_end_ratio"] <= 0.02, odo
    assert abs(odo["yaw_error_end_deg"]) <= 0.5, odo
    # The plans stay on the real robot (0.005 m on this machine; 0.066 m over make demo's
    # 56 s walk before the plans started from the measured soles, 0.023 m after).
    assert summary["plan_drift_max_m"] <= 0.02


def test_measured_zmp_inside_the_support_foot(summary):
    assert summary["single_support_samples"] > 100
    assert summary["zmp_inside_support_share"] >= 0.95
    assert summary["zmp_desired_vs_measured_rms_mm"] < 60.0


def test_bag_and_plots_written(summary):
    assert summary["bag"].endswith("walk.mcap")
    assert {"top_view.png", "zmp.png"} <= set(summary["plots"])
