"""The balancer switched at run time on the simulated robot: its corrections ramp out and in
over switch_time without a jump of the motor references, the sole feedback takes the ankles
back as the balancer's weight falls, and a robot started without it can switch it on."""

import numpy as np

import h7_description as hd
from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.messages import balancer_values
from h7_sim_bridge.model_error import preset
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from h7_sim_bridge.sole_feedback import SoleFeedbackGains
from online_balancer import BalancerGains, BalancerOutput

SWITCH = 0.2        # [s]
Q = hd.reset_pose_array()


def _sim(enabled, sole_feedback=SoleFeedbackGains()):
    # The realistic robot stands off its model, so the balancer has something to correct.
    return PyBulletBackend(SimConfig(model_error=preset("realistic", seed=3),
                                     sole_feedback=sole_feedback,
                                     balancer=BalancerGains(enabled=enabled,
                                                            servo_latency=0.01,
                                                            switch_time=SWITCH)))


def _run(sim, ticks):
    """(ticks, 36) balancer corrections and (ticks,) weights of a held pose."""
    corr, weight = [], []
    for _ in range(ticks):
        sim.set_joint_references(Q, np.zeros(Q.size))
        sim.set_zmp_reference(None)
        sim.step()
        out = sim.balancer_output
        corr.append(out.correction.copy())
        weight.append(out.weight)
    return np.array(corr), np.array(weight)


def test_switched_off_while_standing_the_corrections_ramp_out_then_none():
    sim = _sim(True)
    try:
        sim.reset()
        held, _ = _run(sim, 1500)
        assert np.abs(held[-1]).max() > 1e-3          # it does correct the realistic robot
        sim.set_balancer_enabled(False)
        corr, weight = _run(sim, 400)
        n = int(round(SWITCH / sim.timestep))
        np.testing.assert_allclose(weight[:n], 1.0 - np.arange(1, n + 1) / n, atol=1e-9)
        assert np.all(weight[n:] == 0.0)
        np.testing.assert_array_equal(corr[n:], 0.0)
        # No tick's change of a correction is more than a small part of the correction held.
        steps = np.abs(np.diff(np.vstack([held[-1:], corr]), axis=0)).max()
        assert steps < 0.05 * np.abs(held[-1]).max()
        assert not sim.balancer.engaged
        assert sim.observe().fall.fallen is False
    finally:
        sim.close()


def test_a_robot_started_without_the_balancer_switches_it_on_gradually():
    sim = _sim(False)
    try:
        sim.reset()
        sim.step(200)
        assert sim.balancer is None
        sim.set_balancer_enabled(True)
        corr, weight = _run(sim, 1500)
        n = int(round(SWITCH / sim.timestep))
        np.testing.assert_allclose(weight[:n], np.arange(1, n + 1) / n, atol=1e-9)
        assert np.all(weight[n:] == 1.0)
        assert np.abs(corr[0]).max() < 1e-4                # starts from nothing
        assert np.abs(corr[-1]).max() > 1e-3
        assert sim.config.balancer.enabled
    finally:
        sim.close()


def test_the_sole_feedback_hands_over_by_the_balancers_weight():
    # No deadband: the sole feedback answers the standing soles' least tilt.
    sim = _sim(True, SoleFeedbackGains(deadband=0.0))
    try:
        sim.reset()
        _run(sim, 500)
        # Fully on, the sole feedback is held at nothing.
        np.testing.assert_array_equal(sim.sole_feedback_offsets, 0.0)
        sim.set_balancer_enabled(False)
        _run(sim, 600)
        # Off: the sole feedback runs again (its offsets follow the soles' tilt).
        assert np.abs(sim.sole_feedback_offsets).max() > 0.0
    finally:
        sim.close()


def test_the_status_says_off_switching_or_on():
    z2 = np.zeros(2)

    def state(weight):
        out = BalancerOutput(Q, np.zeros(36), np.zeros(36), z2, z2, np.zeros((2, 2)),
                             np.zeros((2, 2)), 0.0, z2, True, weight)
        return {v.key: v.value for v in balancer_values(out, "none", 0)}["balancer"]

    assert state(0.0) == "off"
    assert state(0.25) == "on (switching, weight 0.25)"
    assert state(1.0) == "on"
    assert {v.key: v.value for v in balancer_values(None, "none", 0)}["balancer"] == "off"
