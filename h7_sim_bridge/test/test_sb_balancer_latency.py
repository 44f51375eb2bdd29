"""The Online Balancer on a simulated robot whose servos lag 10 ms: told the latency, its foot
damping holds the standing robot's soles still; not told, the same gain makes the ankles
oscillate (about 20 Hz, an integrator through a stiff contact and a delay)."""

import numpy as np

import h7_description as hd
from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.model_error import ModelError, servo_latency
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from online_balancer import BalancerGains

DELAY = 0.01   # [s] the realistic preset's servo delay
SETTLE = 500   # [ticks]
TICKS = 2000


def _foot_damping_std(latency):
    """[rad] std over the standing run of the soles' damping rotations about their y axes."""
    sim = PyBulletBackend(SimConfig(model_error=ModelError(seed=1, servo_delay=DELAY),
                                    balancer=BalancerGains(enabled=True,
                                                           servo_latency=latency)))
    try:
        sim.reset()
        q = hd.reset_pose_array()
        rows = []
        for k in range(TICKS):
            sim.set_joint_references(q, np.zeros(q.size))
            sim.set_zmp_reference(None)
            sim.step()
            if k >= SETTLE:
                rows.append(sim.balancer_output.foot_damping[:, 1])
        return np.array(rows).std(axis=0).max()
    finally:
        sim.close()


def test_realistic_preset_tells_the_balancer_its_servo_delay():
    assert servo_latency("realistic") == DELAY
    assert servo_latency("none") == 0.0


def test_latency_scaled_foot_damping_keeps_a_delayed_robot_still():
    told = _foot_damping_std(DELAY)
    untold = _foot_damping_std(0.0)
    assert untold > 2.5e-3          # oscillating: measured 4.8 mrad
    assert told < 1.5e-3            # measured 0.6 mrad
    gains = BalancerGains(servo_latency=DELAY)
    assert abs(gains.damping_gain_applied
               - gains.damping_gain / (1.0 + DELAY / gains.damping_latency)) < 1e-15
    assert BalancerGains().damping_gain_applied == BalancerGains().damping_gain
