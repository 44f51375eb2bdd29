"""The attitude estimate: gyro-fused, it follows a rotation without lag and averages the IMU
attitude's noise away, so the DCM error the balancer differentiates from it stays small."""

import math

import numpy as np
import pinocchio as pin

import h7_description as hd
from online_balancer import BalancerGains, LegKinematics, Measurement, OnlineBalancer, Reference
from online_balancer.attitude_filter import AttitudeFilter

DT = 1e-3
NOISE = 2e-3        # [rad] the realistic IMU's roll/pitch noise (h7_sim_bridge model_error)


def _noisy(rotation, rng):
    return rotation @ pin.exp3(np.array([*rng.normal(0.0, NOISE, 2), 0.0]))


def test_exact_gyro_and_attitude_follow_a_rotation_without_lag():
    f = AttitudeFilter(0.2)
    w = np.array([0.3, -0.2, 0.1])                  # [rad/s] in base axes
    for k in range(1000):
        truth = pin.exp3(w * k * DT)
        est = f.update(truth, w, DT)
    assert math.degrees(np.linalg.norm(pin.log3(est.T @ truth))) < 1e-6


def test_attitude_noise_is_averaged_and_a_gyro_drift_is_pulled_back():
    rng = np.random.default_rng(3)
    f = AttitudeFilter(0.2)
    truth = pin.exp3(np.array([0.05, -0.03, 0.4]))
    errs = []
    for k in range(3000):
        # a gyro reading 0.01 rad/s too high about x: the pull holds the drift at tau x bias
        est = f.update(_noisy(truth, rng), np.array([0.01, 0.0, 0.0]), DT)
        if k > 1000:
            errs.append(pin.log3(truth.T @ est))
    errs = np.array(errs)
    assert np.abs(errs.mean(0)[0] - 0.2 * 0.01) < 5e-4
    assert errs.std(0)[:2].max() < NOISE / 5


def test_gyro_fusion_keeps_the_dcm_error_of_a_still_robot_within_its_deadband():
    """A robot standing exactly on its reference with a noisy IMU: unfiltered, the noise
    differentiated into the CoM velocity gives a DCM error of centimetres; fused with a still
    gyro it stays below the 5 mm deadband."""
    kin = LegKinematics()
    q = hd.reset_pose_array()
    ref = Reference(q, np.zeros(36))
    f = np.array([[0.0, 0.0, 240.0], [0.0, 0.0, 240.0]])
    out = {}
    for name, tau in (("raw", 0.0), ("fused", 0.2)):
        rng = np.random.default_rng(5)
        bal = OnlineBalancer(BalancerGains(attitude_filter_time=tau), kinematics=kin)
        cop = bal.step(ref, Measurement(q, np.array([0, 0, 0, 1.0]), f, np.zeros((2, 3))),
                       DT).cop_target
        tq = np.stack([cop[:, 1] * 240.0, -cop[:, 0] * 240.0, np.zeros(2)], axis=1)
        bal.reset()
        dcm = []
        for k in range(600):
            quat = pin.Quaternion(_noisy(np.eye(3), rng)).coeffs()
            o = bal.step(ref, Measurement(q, quat, f, tq, np.zeros(3)), DT)
            if k > 200:
                dcm.append(o.dcm_error)
        out[name] = np.abs(np.array(dcm)).max()
    assert out["raw"] > 0.02
    assert out["fused"] < 0.005
