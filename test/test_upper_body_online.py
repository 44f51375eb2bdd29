"""Torso posture and arm presets commanded online (Figures 7-9), across real node processes over
DDS: roll, pitch and yaw of +/-10 degrees and four arm preset switches while walking, no fall,
the measured ZMP inside the support foot, the measured torso at the commanded angles, the arms
at the presets, and continuous arm references."""

import math

import numpy as np
import pytest

from h7_bringup.walking_demo import UPPER_BODY_SHORT_SCENARIO, run
from walk_checks import assert_no_fall, assert_only_startup_misses

#: Measured torso roll/pitch/yaw offset within this of the command once the plan holds it
#: [deg] (the issue's "within ~2 deg").
POSTURE_TOLERANCE_DEG = 2.0
#: Measured arm joints within this of the preset while the executed ones hold it [rad].
ARM_TOLERANCE = 0.05
#: Largest executed arm-joint step between 10 ms samples [rad].
ARM_STEP = 0.05


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("upper_body_online")
    return run(UPPER_BODY_SHORT_SCENARIO, str(out), record=False, log=lambda *a: None)


def test_walks_through_the_posture_and_arm_changes(summary):
    assert_no_fall(summary)
    # 14.8 s of walking at 1 s per step: it kept walking through every change.
    assert summary["steps_walked"] >= 13
    assert_only_startup_misses(summary)
    assert all(summary["nodes_alive_at_end"].values()), summary["nodes_alive_at_end"]


def test_measured_zmp_inside_the_support_foot(summary):
    assert summary["single_support_samples"] > 100
    assert summary["zmp_inside_support_share"] >= 0.95


def test_measured_torso_reaches_the_commanded_posture(summary):
    tt = summary["torso_tracking"]
    assert not tt["unsettled_segments"], tt["unsettled_segments"]
    commanded = [s for s in tt["segments"] if any(abs(c) > 1 for c in s["commanded_deg"])]
    assert len(commanded) == 4
    for seg in commanded:
        # +/-10 degrees on roll, pitch and yaw, each at least once in each direction.
        assert max(abs(c) for c in seg["commanded_deg"]) == pytest.approx(10.0)
        # The plan holds it from the next trajectory on (<= one step + budget + one step)
        # for at least half a second of this segment.
        assert seg["plan_settled_after_s"] <= 2 * 1.0 + 0.25 + 0.2, seg
        assert seg["settled_samples"] >= 25, seg
        assert max(seg["error_max_deg"]) <= POSTURE_TOLERANCE_DEG, seg
    cmds = np.array([s["commanded_deg"] for s in commanded])
    for axis in range(3):
        assert cmds[:, axis].max() == pytest.approx(10.0)
        assert cmds[:, axis].min() == pytest.approx(-10.0)


def test_arms_reach_every_preset(summary):
    at = summary["arm_tracking"]
    assert not at["not_reached"], at["not_reached"]
    # The four preset switches: the segments after the plain walking lead-in, before the stop.
    by_arms = {s["arms"]: s for s in at["segments"][2:6]}
    assert set(by_arms) == {"arms_forward", "right_hand_raised", "carrying", "arms_down"}
    for seg in by_arms.values():
        # Executed upper body at the preset within 1 step + budget + the (stretched) move.
        assert seg["reached_after_s"] <= 3.0, seg
        assert seg["measured_error_max_rad"] <= ARM_TOLERANCE, seg


def test_arm_references_are_continuous(summary):
    at = summary["arm_tracking"]
    assert at["continuity_pairs"] > 500
    assert at["executed_arm_step_max_rad"] <= ARM_STEP
    assert summary["splice_position_jump_max_rad"] <= 1e-3


def _steps(feet, first, length=0.1, n=3, single=0.8, double=0.2):
    """n steps forward from ``feet``, the last one bringing the feet side by side."""
    from pattern_generator.footprints import Footprint, Step

    out, side = [], first
    x = {s: feet[s].x for s in "lr"}
    for k in range(n):
        other = "r" if side == "l" else "l"
        x[side] = x[other] if k == n - 1 else max(x.values()) + length
        out.append(Step(Footprint(side, x[side], feet[side].y, 0.0), single, double))
        side = other
    return out


def test_large_arm_switch_is_slowed_to_the_velocity_limits():
    """Core: right_hand_raised -> arms_down (2.6 rad on the shoulder) is generated slower than
    the nominal 1 s move, so its trajectory passes validation (it needed 4.9 rad/s before)."""
    import h7_description as h7
    from pattern_generator.connection import connection_state
    from pattern_generator.generator import PatternGenerator, generate_from_standing, \
        standing_state
    from pattern_generator.upper_body import preset_target
    from pattern_generator.validation import ValidationMargins, validate

    gen = PatternGenerator()
    st = standing_state()
    traj = generate_from_standing(gen, st, _steps(st.feet, "r"),
                                  upper_body_target=preset_target("right_hand_raised"))
    conn = connection_state(traj, traj.next_connection_time)
    raised = gen.generate(conn, _steps(conn.feet, conn.next_swing),
                          upper_body_target=preset_target("right_hand_raised"))
    conn = connection_state(raised, raised.next_connection_time)
    j = h7.JOINT_NAMES.index("r_shoulder_pitch")
    assert conn.q[j] < -2.4      # raised (the raise itself is slowed down)
    down = gen.generate(conn, _steps(conn.feet, conn.next_swing),
                        upper_body_target=preset_target("arms_down"))
    assert validate(down, ValidationMargins()).ok
    vmax = h7.joint_limit_arrays()[2][j]
    assert np.abs(down.qd[:, j]).max() <= 0.81 * vmax
    assert down.q[-1, j] == pytest.approx(0.0, abs=1e-3)
    assert math.isfinite(down.zmp_error.mean())
