"""The generator plans a standing start from the end of the last trajectory it saw accepted
only while that end is the pose the manager executes: when an accepted event was lost (a cut
link), the manager dropped every answer from the wrong end as discontinuous (0.118 rad of hip
roll in a brain-cut run) and the robot never walked again."""

from types import SimpleNamespace

import numpy as np

import h7_description as hd
from pattern_generator.online import STANDING_POSE_TOLERANCE, standing_pose_agrees
from trajectory_manager.params import AcceptanceParams


def _traj(q_end):
    return SimpleNamespace(q=np.stack([hd.reset_pose_array(), q_end]))


def test_the_end_of_the_accepted_trajectory_stands_for_the_robot_when_it_is_executed():
    q = hd.reset_pose_array()
    assert standing_pose_agrees(_traj(q), q)
    assert standing_pose_agrees(_traj(q), None)          # nothing executed known yet
    near = q.copy()
    near[1] += 0.5 * STANDING_POSE_TOLERANCE
    assert standing_pose_agrees(_traj(q), near)


def test_another_executed_pose_is_noticed():
    q = hd.reset_pose_array()
    other = q.copy()
    other[1] += 0.118                                    # l_hip_roll, as measured
    assert not standing_pose_agrees(_traj(q), other)
    assert STANDING_POSE_TOLERANCE == AcceptanceParams().max_position_jump
