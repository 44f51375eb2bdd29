"""Switching the balancer on and off at run time: the corrections ramp over switch_time, never
jump, and once off the reference passes unchanged and the integrators start again from zero."""

import math

import numpy as np

import h7_description as hd
from online_balancer import BalancerGains, LegKinematics, Measurement, OnlineBalancer, Reference

DT = 1e-3
KIN = LegKinematics()
Q = hd.reset_pose_array()
REF = Reference(Q, np.zeros(36))
LEANING = np.array([0.0, math.sin(math.radians(1.5)), 0.0, math.cos(math.radians(1.5))])
LOADED = np.array([[0.0, 0.0, 240.0], [0.0, 0.0, 240.0]])


def _leaning():
    """Both soles loaded, the body 1.5 deg forward of its reference: the torso loop, the DCM
    feedback and the foot damping all correct."""
    return Measurement(Q, LEANING, LOADED, np.zeros((2, 3)))


def _run(bal, ticks, m=None):
    m = _leaning() if m is None else m
    return [bal.step(REF, m, DT) for _ in range(ticks)]


def test_switching_off_ramps_the_correction_to_zero_then_plays_the_reference():
    bal = OnlineBalancer(BalancerGains(switch_time=0.2), kinematics=KIN)
    held = _run(bal, 300)[-1]
    assert np.abs(held.correction).max() > 0.005           # it corrects the lean
    bal.switch(False)
    assert not bal.on and bal.engaged
    outs = _run(bal, 250)
    weights = np.array([o.weight for o in outs])
    # Linear from 1 to 0 over switch_time (200 ticks), then off.
    np.testing.assert_allclose(weights[:200], 1.0 - DT / 0.2 * np.arange(1, 201), atol=1e-9)
    assert np.all(weights[200:] == 0.0)
    assert not bal.engaged
    # No tick moves a joint by more than what the ramp and the loops' own rates give.
    corr = np.array([held.correction] + [o.correction for o in outs])
    assert np.abs(np.diff(corr, axis=0)).max() < 0.2 * np.abs(held.correction).max()
    np.testing.assert_array_equal(outs[-1].q, Q)
    np.testing.assert_array_equal(outs[-1].correction, 0.0)


def test_switched_off_it_forgets_and_switched_on_it_starts_from_zero():
    bal = OnlineBalancer(BalancerGains(switch_time=0.1), kinematics=KIN)
    _run(bal, 300)
    assert np.abs(bal.posture).max() > 0.001
    bal.switch(False)
    _run(bal, 150)
    np.testing.assert_array_equal(bal.posture, 0.0)
    np.testing.assert_array_equal(bal.damping, 0.0)
    bal.switch(True)
    first = _run(bal, 1)[0]
    assert first.weight == DT / 0.1
    # The first tick back: a tenth of a millisecond's integration, scaled by the ramp.
    assert np.abs(first.correction).max() < 1e-4
    outs = _run(bal, 300)
    assert outs[-1].weight == 1.0
    assert np.abs(outs[-1].correction).max() > 0.005


def test_started_disabled_is_off_until_switched_on():
    bal = OnlineBalancer(BalancerGains(enabled=False, switch_time=0.05), kinematics=KIN)
    assert not bal.engaged
    out = _run(bal, 100)[-1]
    np.testing.assert_array_equal(out.q, Q)
    assert out.weight == 0.0
    bal.switch(True)
    outs = _run(bal, 400)
    assert [o.weight for o in outs[:50]][-1] == 1.0
    assert np.abs(outs[-1].correction).max() > 0.005


def test_switch_time_zero_switches_at_once():
    bal = OnlineBalancer(BalancerGains(switch_time=0.0), kinematics=KIN)
    _run(bal, 200)
    bal.switch(False)
    out = _run(bal, 1)[0]
    assert out.weight == 0.0
    np.testing.assert_array_equal(out.q, Q)


def test_state_and_restore_keep_the_switch():
    bal = OnlineBalancer(BalancerGains(switch_time=0.2), kinematics=KIN)
    _run(bal, 100)
    bal.switch(False)
    _run(bal, 50)
    token = bal.state()
    a = _run(bal, 20)[-1]
    bal.switch(True)
    bal.restore(token)
    assert not bal.on
    b = _run(bal, 20)[-1]
    assert a.weight == b.weight
    np.testing.assert_array_equal(a.correction, b.correction)
