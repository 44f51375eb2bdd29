"""upper_body_report.arm_tracking on synthetic samples: the measured arms are judged where the
executed ones hold the preset, not while the servos catch up after a blend."""

import numpy as np
import pytest

from h7_bringup import upper_body_report as ubr
from h7_bringup.walking_demo import Segment

SCENARIO = (Segment(4.0, 0.1, arms="arms_forward"),)
WINDOWS = [(0, 0.0, 4.0)]


def _samples(dt):
    t = np.arange(0.0, 4.0, dt)
    ref = ubr.preset_reference("arms_forward")(t)
    q = np.nan_to_num(ref)
    return t, q


def _run(measured_error_at=None, excursion=None):
    ex_t, ex_q = _samples(0.01)           # the manager's 100 Hz
    me_t, me_q = _samples(0.005)          # the simulator's 200 Hz
    col = ubr.ARM_COLUMNS[0]
    if excursion is not None:             # the executed arm leaves the preset, then returns
        t0, t1, size = excursion
        ex_q[(ex_t >= t0) & (ex_t < t1), col] += size
        # the measured one follows 50 ms late
        me_q[(me_t >= t0 + 0.05) & (me_t < t1 + 0.05), col] += size
    if measured_error_at is not None:     # a real error of the measured arm while held
        t0, size = measured_error_at
        me_q[(me_t >= t0) & (me_t < t0 + 0.05), col] += size
    return ubr.arm_tracking(WINDOWS, SCENARIO, ex_t, ex_q, me_t, me_q)["segments"][0]


def test_a_held_preset_tracks_to_zero():
    seg = _run()
    assert seg["reached_after_s"] == pytest.approx(0.0)
    assert seg["measured_error_max_rad"] == pytest.approx(0.0, abs=1e-12)


def test_an_error_while_held_is_seen():
    seg = _run(measured_error_at=(2.0, 0.08))
    assert seg["measured_error_max_rad"] == pytest.approx(0.08, rel=1e-6)


def test_the_catch_up_after_a_blend_is_not_a_hold_error():
    seg = _run(excursion=(1.5, 1.7, 0.1))
    assert seg["measured_error_max_rad"] < 1e-9
    assert seg["held_s"] == pytest.approx(1.49)      # the first hold ends at the excursion
    # a slower catch-up (lasting past the settle time) is an error again
    slow = _run(excursion=(1.5, 1.7, 0.1), measured_error_at=(1.7 + ubr.ARM_HOLD_SETTLE, 0.05))
    assert slow["measured_error_max_rad"] == pytest.approx(0.05, rel=1e-6)
