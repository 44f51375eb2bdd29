"""The desired ZMP the manager streams to the robot's balancer: in the planned base_link
frame, from the attached desired ZMP and root poses."""

import math

import numpy as np
import pytest

from trajectory_manager import TrajectoryManager
from trajectory_manager.synthetic import arm_bump_trajectory


def _accepted():
    mgr = TrajectoryManager()
    reqs = []
    now = 0.0
    while not reqs:
        mgr.feedback(now, now)
        reqs = mgr.update(now, now)
        now += 0.001
    traj = arm_bump_trajectory("g1", reqs[0].t2, duration=1.0,
                               next_connection_time=reqs[0].t2 + 0.5)
    assert mgr.offer(traj, arrival_time=0.0).accepted
    return mgr, traj


def test_zmp_in_base_is_the_desired_zmp_seen_from_the_planned_root():
    mgr, traj = _accepted()
    t = traj.times
    assert np.isnan(mgr.zmp_in_base_at(t[:3])).all()        # nothing attached yet
    zmp = np.stack([0.1 + 0.0 * t, 0.02 + 0.0 * t], axis=1)
    yaw = math.pi / 2
    pose = np.tile([0.05, 0.0, 0.6, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)],
                   (t.size, 1))
    assert mgr.attach_zmp(traj.start_time, t, zmp)
    assert np.isnan(mgr.zmp_in_base_at(t[:3])).all()        # root poses still missing
    assert mgr.attach_root(traj.start_time, t, pose)
    z = mgr.zmp_in_base_at(t[5:8])
    # World offset (0.05, 0.02, -0.6) seen from a base yawed 90 deg left: x = 0.02, y = -0.05.
    np.testing.assert_allclose(z, np.tile([0.02, -0.05, -0.6], (3, 1)), atol=1e-12)


def test_root_poses_of_another_start_are_not_attached():
    mgr, traj = _accepted()
    t = traj.times
    pose = np.tile([0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0], (t.size, 1))
    assert not mgr.attach_root(traj.start_time + 0.1, t, pose)


def test_malformed_root_poses_are_refused():
    from trajectory_manager import MalformedTrajectory
    mgr, traj = _accepted()
    t = traj.times
    with pytest.raises(MalformedTrajectory):
        mgr.attach_root(traj.start_time, t, np.zeros((t.size, 6)))
    with pytest.raises(MalformedTrajectory):
        mgr.attach_root(traj.start_time, t, np.zeros((t.size, 7)))   # zero quaternion
