"""The generator node's messages (ROS side, in-process): a generated trajectory's points, paths
and landings, and a plan request, carry the core's numbers in the documented layout."""

import math

import numpy as np
import pytest
from walking_common.messages import stamp_to_seconds, yaw_from_quaternion
from walking_common.parameters import build

import h7_description as h7
from pattern_generator.messages import (PATH_SAMPLE_PERIOD, footprints_message, path_message,
                                        plan_request_message, stamp_ns, status,
                                        trajectory_message)
from pattern_generator.online import parameter_groups
from pattern_generator.online_generator import OnlineGenerator, Publish

T2 = 1.0


@pytest.fixture(scope="module")
def generated():
    gen = OnlineGenerator(build(parameter_groups(), {}), lambda message, key: None)
    (ask,) = gen.request(T2, "", now=0.5, wall=10.0, planner_present=True)
    (s1, x1, y1, _), (s2, x2, y2, _) = ask.poses[:2]
    frame = {"l": "l_sole", "r": "r_sole"}
    landings = [(frame[s1], x1 + 0.1, y1, 0.0, T2 + 0.9), (frame[s2], x2 + 0.2, y2, 0.0, T2 + 1.9),
                (frame[s1], x1 + 0.2, y1, 0.0, T2 + 2.9)]
    out = gen.footprints(ask.key, landings, clock=lambda: 0.5, wall_start=10.1)
    (pub,) = [o for o in out if isinstance(o, Publish)]
    return ask, pub.traj, landings


def test_a_plan_request_carries_its_key_and_the_soles_to_plan_from(generated):
    ask, _, _ = generated
    msg = plan_request_message(ask)
    assert stamp_ns(msg.header.stamp) == ask.key and msg.header.frame_id == ask.frame
    for ps, (side, x, y, yaw) in zip(msg.poses, ask.poses):
        assert ps.header.frame_id == {"l": "l_sole", "r": "r_sole"}[side]
        assert (ps.pose.position.x, ps.pose.position.y) == pytest.approx((x, y))
        assert yaw_from_quaternion(ps.pose.orientation) == pytest.approx(yaw)


def test_the_trajectory_points_are_the_generated_samples_at_the_publish_period(generated):
    _, traj, _ = generated
    period = 0.02
    jt = trajectory_message(traj, period)
    assert list(jt.joint_names) == list(h7.JOINT_NAMES)
    assert stamp_to_seconds(jt.header.stamp) == pytest.approx(traj.start_time)
    tfs = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in jt.points])
    assert tfs[0] == 0.0 and tfs[-1] == pytest.approx(traj.t[-1] - traj.t[0])
    assert np.median(np.diff(tfs)) == pytest.approx(period)
    k = int(round(tfs[5] / traj.dt))
    assert np.array(jt.points[5].positions) == pytest.approx(traj.q[k])
    assert np.array(jt.points[5].velocities) == pytest.approx(traj.qd[k])


def test_paths_and_landings_in_odom(generated):
    _, traj, landings = generated
    zmp = path_message(traj, traj.zmp_desired)
    every = int(round(PATH_SAMPLE_PERIOD / traj.dt))
    assert len(zmp.poses) == math.ceil(traj.t.size / every)
    p = zmp.poses[3]
    assert stamp_to_seconds(p.header.stamp) == pytest.approx(traj.t[3 * every])
    assert (p.pose.position.x, p.pose.position.y) == pytest.approx(tuple(
        traj.zmp_desired[3 * every, :2]))
    root = path_message(traj, traj.root_pos, traj.root_rpy)
    assert root.poses[3].pose.position.z == pytest.approx(traj.root_pos[3 * every, 2])
    assert yaw_from_quaternion(root.poses[3].pose.orientation) == pytest.approx(
        traj.root_rpy[3 * every, 2])
    fp = footprints_message(traj)
    assert [ps.header.frame_id for ps in fp.poses] == [f for f, *_ in landings]
    ends = [ph.end for ph in traj.timeline.phases if ph.kind == "single"]
    for ps, (_, x, y, _, _), end in zip(fp.poses, landings, ends):
        assert (ps.pose.position.x, ps.pose.position.y) == pytest.approx((x, y), abs=1e-9)
        # the end of the step's single support in the trajectory's timeline: its touch-down
        assert stamp_to_seconds(ps.header.stamp) == pytest.approx(traj.start_time + end)


def test_status_levels_are_the_diagnostic_bytes():
    st = status(2, {"reason": "x"}, message="m")
    assert st.level == b"\x02" and st.values[0].key == "reason" and st.name
