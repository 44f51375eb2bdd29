"""save_state / restore_state: the same references after a restore replay the same run, sensor
noise included (the push bench restores one state for every trial)."""

import numpy as np

import h7_description as hd
from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.model_error import preset
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from online_balancer import BalancerGains


def _tick(sim, q):
    """One held-pose tick; what the robot measured and the balancer commanded."""
    sim.set_joint_references(q, np.zeros(q.size))
    sim.set_zmp_reference(None)
    sim.step()
    ob = sim.observe()
    return np.concatenate([ob.joint_positions, ob.sole_forces.ravel(), sim.balancer_output.q])


def _run(sim, ticks):
    q = hd.reset_pose_array()
    return np.array([_tick(sim, q) for _ in range(ticks)])


def test_a_restored_noisy_robot_replays_exactly():
    sim = PyBulletBackend(SimConfig(model_error=preset("realistic", seed=1),
                                    balancer=BalancerGains(enabled=True, servo_latency=0.01)))
    try:
        sim.reset()
        _run(sim, 50)
        token = sim.save_state()
        first = _run(sim, 100)
        _run(sim, 37)                  # draws the noise on, as a longer trial would
        sim.restore_state(token)
        again = _run(sim, 100)
        np.testing.assert_array_equal(again, first)
        # The noise is there: two stretches from the same state but other draws differ.
        sim.restore_state(token)
        sim._rng.random(7)
        other = _run(sim, 100)
        assert np.abs(other - first).max() > 1e-6
    finally:
        sim.close()
