"""Pushes: validated, applied for their duration at the link's centre of mass."""

import numpy as np
import pytest

from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.disturbance import InvalidDisturbance, PushSchedule, make_push
from h7_sim_bridge.errors import UnknownLink
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from online_balancer import BalancerGains


@pytest.mark.parametrize("force,torque,duration", [
    ((np.nan, 0, 0), (0, 0, 0), 0.1), ((2001.0, 0, 0), (0, 0, 0), 0.1),
    ((0, 0, 0), (0, 0, 2500.0), 0.1), ((10.0, 0, 0), (0, 0, 0), 0.0),
    ((1.0, 2.0), (0, 0, 0), 0.1)])
def test_bad_push_is_refused(force, torque, duration):
    with pytest.raises(InvalidDisturbance):
        make_push("base_link", force, torque, 0.0, duration)


def test_schedule_acts_for_the_duration_only():
    s = PushSchedule()
    s.add(make_push("base_link", (100.0, 0, 0), (0, 0, 0), 1.0, 0.1))
    assert not s.active(0.999) and s.active(1.0) and s.active(1.099)
    assert not s.active(1.1) and not s


def test_a_push_moves_the_robot_and_an_unknown_link_is_refused():
    b = PyBulletBackend(SimConfig(balancer=BalancerGains(enabled=False)))
    try:
        b.reset()
        b.step(200)
        with pytest.raises(UnknownLink):
            b.apply_push("no_such_link", (10.0, 0.0, 0.0))
        still = abs(b.observe().base_linear_velocity[1])
        push = b.apply_push("base_link", (0.0, 80.0, 0.0), duration=0.1)
        assert push.impulse == pytest.approx(8.0)
        vy = []
        for _ in range(30):
            b.step(5)
            vy.append(b.observe().base_linear_velocity[1])
        # 8 N s on a 48.8 kg robot (0.16 m/s if it were free; both feet hold it and it rocks
        # on them): the base moves sideways, ten times faster than standing still.
        assert still < 1e-3 and max(vy) > 0.01
        b.step(3000)
        assert not b._pushes
    finally:
        b.close()


def test_a_push_scheduled_ahead_starts_at_its_sim_time_and_a_past_one_starts_now():
    b = PyBulletBackend(SimConfig(balancer=BalancerGains(enabled=False)))
    try:
        b.reset()
        b.step(200)
        now = b.time
        ahead = b.apply_push("base_link", (0.0, 80.0, 0.0), duration=0.1, start=now + 0.3)
        assert ahead.start == pytest.approx(now + 0.3)
        vy = []
        for _ in range(120):     # 0.6 s
            b.step(5)
            vy.append((b.time, b.observe().base_linear_velocity[1]))
        before = max(abs(v) for t, v in vy if t < now + 0.3 - 1e-9)
        after = max(abs(v) for t, v in vy if t > now + 0.3)
        # Before the scheduled start the robot only settles on its feet (about 1 mm/s); the
        # push moves it ten times faster after it.
        assert after > 0.01 and before < 0.1 * after, (before, after)
        late = b.apply_push("base_link", (0.0, 10.0, 0.0), duration=0.1, start=now)
        assert late.start == pytest.approx(b.time)
    finally:
        b.close()
