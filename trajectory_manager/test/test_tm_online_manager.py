"""OnlineManager, the manager node's cycle without ROS: a /clock sends the generation request
once a generator is present, an accepted answer streams with its balancer reference, the
periodic outputs come at their periods, time going back restarts the cycle, stalled sim time
resends the references, and a tilted IMU latches one fall."""

import math

import numpy as np
import pytest
from h7_description import JOINT_NAMES, reset_pose_array, urdf_path

from trajectory_manager.leg_odometry import SoleKinematics
from trajectory_manager.online_manager import OnlineManager
from trajectory_manager.params import parameter_groups
from trajectory_manager.synthetic import arm_bump_arrays
from walking_common.parameters import build

TICK = 0.001
WALL0 = 100.0


@pytest.fixture(scope="module")
def kinematics():
    with open(urdf_path()) as f:
        return SoleKinematics(f.read(), JOINT_NAMES)


def _core(kinematics, **values):
    logged = []
    core = OnlineManager(build(parameter_groups(), values), kinematics, logged.append,
                         lambda: 0.0, WALL0)
    return core, logged


def _run(core, t_from, t_to, present=True):
    """/clock and /joint_states every tick from ``t_from`` to ``t_to`` [s]; the Outputs."""
    outs = []
    q = reset_pose_array()
    for k in range(int(round(t_from / TICK)), int(round(t_to / TICK)) + 1):
        t = k * TICK
        core.joint_states(t, list(JOINT_NAMES), q, WALL0 + t)
        outs.append(core.clock(t, WALL0 + t, present))
    return outs


def _answer(core, t2, wall):
    tfs, pos, vel = arm_bump_arrays(t2, 1.0, t2, 0.6)
    values = {"trajectory_id": "000001", "start_time": f"{t2:.9f}",
              "next_connection_time": f"{t2 + 0.5:.9f}", "end_time": f"{t2 + 1.0:.9f}",
              "validation": "ok", "connected_to": "", "compute_wall_s": "0.05"}
    core.intake.info(b"\x00", values, core.now(), wall)
    return core.intake.trajectory(t2, (t2, list(JOINT_NAMES), tfs, pos, vel), core.now(),
                                  wall)


def test_no_request_goes_out_until_a_generator_is_present(kinematics):
    core, _ = _core(kinematics)
    assert not [r for o in _run(core, 0.0, 0.5, present=False) for r in o.requests]
    requests = [r for o in _run(core, 0.501, 0.7) for r in o.requests]
    assert len(requests) == 1 and requests[0].connected_to == ""      # from standing
    assert requests[0].issued_at == pytest.approx(0.501)


def test_an_accepted_answer_streams_with_the_desired_zmp_in_the_base_frame(kinematics):
    core, _ = _core(kinematics)
    outs = _run(core, 0.0, 0.05)
    (req,) = [r for o in outs for r in o.requests]
    report = _answer(core, req.t2, WALL0 + 0.06)
    assert report["reason"] == "accepted"
    t2 = req.t2
    zmp_times = t2 + np.linspace(0.0, 1.0, 101)
    core.intake.zmp(t2, zmp_times, np.column_stack([np.full(101, 0.02), np.zeros(101)]))
    root = np.tile([0.005, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0], (101, 1))  # base 5 mm ahead, level
    core.intake.root(t2, zmp_times, root)
    outs = _run(core, 0.051, t2 + 0.2)
    chunks = [c for o in outs for c in o.chunks]
    stream = core.manager_params.stream
    after = [c for c in chunks if c.chunk.times[0] >= t2]
    assert after, "no chunk streamed after the connection"
    for c in after:
        assert c.chunk.positions.shape[1] == len(JOINT_NAMES)
        assert c.balancer_times[0] == pytest.approx(c.chunk.times[0])
        assert np.diff(c.balancer_times) == pytest.approx(stream.balancer_reference_period)
        # the ZMP 2 cm ahead in odom is 15 mm ahead of the base, 0.6 m below it
        assert c.balancer_zmp == pytest.approx(np.tile([0.015, 0.0, -0.6], (len(
            c.balancer_times), 1)), abs=1e-9)
    # the accepted bump moves r_shoulder_pitch away from the reset pose after t2
    j = JOINT_NAMES.index("r_shoulder_pitch")
    moved = max(np.max(np.abs(c.chunk.positions[:, j] - reset_pose_array()[j])) for c in after)
    assert moved > 1e-3


def test_executed_and_desired_zmp_come_at_their_sim_periods(kinematics):
    core, _ = _core(kinematics)
    outs = _run(core, 0.0, 0.2)
    executed = [o.executed[0] for o in outs if o.executed is not None]
    period = core.pub_params.executed_period
    assert np.diff(executed) == pytest.approx(period, abs=TICK / 2)
    last = [o.executed for o in outs if o.executed is not None][-1]
    assert last[1] == pytest.approx(reset_pose_array(), abs=1e-9)    # standing: held pose
    assert not np.any(last[2])
    assert core.referenced_attitude is not None
    assert np.allclose(core.referenced_attitude @ core.referenced_attitude.T, np.eye(3))


def test_phase_and_statistics_are_due_on_wall_time(kinematics):
    core, _ = _core(kinematics)
    _run(core, 0.0, 0.01)
    first = core.timer(WALL0 + 0.02, True)
    assert first.phase == core.manager.phase.value and first.stats is None
    assert core.timer(WALL0 + 0.5, True).phase is None
    later = core.timer(WALL0 + core.pub_params.stats_period + 0.03, True)
    assert later.phase is not None and later.stats is not None
    assert later.stats["resends"] == str(core.resends)


def test_time_going_back_restarts_the_cycle(kinematics):
    core, _ = _core(kinematics)
    _run(core, 0.0, 0.3)
    old = core.manager
    assert core.clock(0.28, WALL0 + 0.31, True).restarted is None    # jitter, not a restart
    out = core.clock(-2.0 + 0.3, WALL0 + 0.32, True)
    assert out.restarted == (pytest.approx(0.28), pytest.approx(-1.7))
    assert core.manager is not old and core.intake.manager is core.manager


def test_stalled_sim_time_resends_the_buffered_references(kinematics):
    core, _ = _core(kinematics)
    outs = _run(core, 0.0, 0.1)
    assert sum(len(o.chunks) for o in outs) > 0
    period = core.pub_params.stall_resend_period
    assert not core.timer(WALL0 + 0.2, True).chunks        # time stands still from here
    assert not core.timer(WALL0 + 0.2 + period / 2, True).chunks
    resent = core.timer(WALL0 + 0.2 + period + 1e-6, True)
    assert core.resends == 1 and resent.chunks
    assert resent.chunks[0].chunk.times[0] == pytest.approx(0.1)      # from where time stands


def test_a_tilted_imu_latches_one_fall_and_a_warning_counts_as_dropped(kinematics):
    core, logged = _core(kinematics)
    _run(core, 0.0, 0.05)
    tilt = core.manager_params.fall.fall_tilt + 0.1
    quat = (math.sin(tilt / 2), 0.0, 0.0, math.cos(tilt / 2))
    upright = (0.0, 0.0, 0.0, 1.0)
    assert core.imu(0.05, upright)[1] is None and core.manager.fallen is None
    _, reason = core.imu(0.06, quat)
    assert reason and core.manager.fallen is not None
    assert core.imu(0.07, quat)[1] is None            # latched: reported once
    core.warn("bad input")
    assert core.dropped_inputs == 1 and logged == ["bad input"]
