"""StoredTrajectory construction: reordering and one test per malformed check."""

import numpy as np
import pytest
from h7_description import JOINT_NAMES, reset_pose_array

from trajectory_manager import AcceptanceParams, MalformedTrajectory, make_trajectory
from trajectory_manager.synthetic import arm_bump_arrays

TFS, POS, VEL = arm_bump_arrays(1.0, 0.5, 1.0, 0.4)


def _make(**kw):
    args = dict(trajectory_id="t", start_time=1.0, time_from_start=TFS, positions=POS,
                velocities=VEL, next_connection_time=1.25, end_time=1.5)
    args.update(kw)
    return make_trajectory(**args)


def _check(excinfo):
    return excinfo.value.check


def test_valid_trajectory_is_frozen_and_in_canonical_order():
    traj = _make()
    assert traj.n_samples == 101 and traj.dt == pytest.approx(0.005)
    assert traj.grid_end == pytest.approx(1.5)
    with pytest.raises(ValueError):
        traj.positions[0, 0] = 1.0


def test_columns_in_any_order_are_reordered():
    perm = np.random.default_rng(0).permutation(36)
    names = [JOINT_NAMES[i] for i in perm]
    traj = _make(positions=POS[:, perm], velocities=VEL[:, perm], joint_names=names)
    np.testing.assert_array_equal(traj.positions, POS)
    np.testing.assert_array_equal(traj.velocities, VEL)


@pytest.mark.parametrize("kw, check", [
    (dict(positions=np.where(np.arange(36) == 3, np.nan, POS)), "non_finite"),
    (dict(velocities=np.where(np.arange(36) == 3, np.inf, VEL)), "non_finite"),
    (dict(positions=POS[:, :35], velocities=VEL[:, :35], joint_names=JOINT_NAMES[:35]),
     "joint_count"),
    (dict(joint_names=JOINT_NAMES[:35] + ("l_tail",)), "unknown_joint"),
    (dict(joint_names=JOINT_NAMES[:35] + (JOINT_NAMES[0],)), "duplicate_joint"),
    (dict(time_from_start=np.where(np.arange(101) == 50, TFS[48], TFS)), "non_monotonic"),
    (dict(time_from_start=TFS + 0.005), "first_time"),
    (dict(positions=POS[:50]), "shape"),
    (dict(time_from_start=TFS[:1], positions=POS[:1], velocities=VEL[:1]), "samples"),
    (dict(next_connection_time=2.0), "next_connection_time"),
    (dict(next_connection_time=1.0), "next_connection_time"),
    (dict(end_time=float("nan")), "end_time"),
    (dict(start_time="soon"), "start_time"),
    (dict(trajectory_id=""), "id"),
    (dict(zmp_desired=np.zeros((3, 2))), "zmp_shape"),
])
def test_each_malformed_check(kw, check):
    with pytest.raises(MalformedTrajectory) as exc:
        _make(**kw)
    assert _check(exc) == check
    assert check in str(exc.value)


def test_absurd_magnitudes_are_malformed_only_with_acceptance_params():
    pos = POS.copy()
    pos[10, JOINT_NAMES.index("l_knee_pitch")] = 50.0
    _make(positions=pos)  # no magnitude check without params
    with pytest.raises(MalformedTrajectory) as exc:
        _make(positions=pos, acceptance=AcceptanceParams())
    assert _check(exc) == "joint_range" and exc.value.value == 50.0
    vel = VEL.copy()
    vel[5, 0] = 1e3
    with pytest.raises(MalformedTrajectory) as exc:
        _make(velocities=vel, acceptance=AcceptanceParams())
    assert _check(exc) == "joint_velocity"


def test_reset_pose_itself_is_within_the_limits():
    n = TFS.shape[0]
    _make(positions=np.tile(reset_pose_array(), (n, 1)), velocities=np.zeros((n, 36)),
          acceptance=AcceptanceParams())
