"""ReferenceBuffer: chunk replacement, name mapping, resampling, rejection."""

import numpy as np
import pytest

import h7_description as hd
from h7_sim_bridge import InvalidReference
from h7_sim_bridge.reference_buffer import ReferenceBuffer

DT = 1e-3
Q0 = hd.reset_pose_array()
J = {n: i for i, n in enumerate(hd.JOINT_NAMES)}


def _chunk(n, value, joint="l_shoulder_pitch"):
    return [joint], DT * np.arange(n), np.full((n, 1), value), np.zeros((n, 1))


def test_holds_initial_pose_before_any_chunk():
    b = ReferenceBuffer(DT)
    assert not b.ever_received and not b.covers(1)
    q, dq = b.reference(5)
    np.testing.assert_array_equal(q, Q0)
    np.testing.assert_array_equal(dq, 0.0)


def test_chunk_fills_from_now_and_subset_keeps_other_joints():
    b = ReferenceBuffer(DT)
    # Now = tick 100; the chunk starts 50 ms ahead: ticks 101..149 hold, 150..159 the chunk.
    r = b.insert(0.150, *_chunk(10, 0.3), now_tick=100)
    assert (r.first_tick, r.last_tick, r.gap_ticks, r.dropped_past) == (150, 159, 49, 0)
    assert b.covers(101) and b.covers(159) and not b.covers(160)
    np.testing.assert_array_equal(b.reference(120)[0], Q0)
    q = b.reference(155)[0]
    assert q[J["l_shoulder_pitch"]] == 0.3
    np.testing.assert_array_equal(np.delete(q, J["l_shoulder_pitch"]),
                                  np.delete(Q0, J["l_shoulder_pitch"]))
    # Beyond the end the last reference is held with zero velocity.
    assert b.reference(500)[0][J["l_shoulder_pitch"]] == 0.3


def test_later_chunk_replaces_from_its_first_point_on():
    b = ReferenceBuffer(DT)
    b.insert(0.001, *_chunk(100, 0.3), now_tick=0)
    b.insert(0.020, *_chunk(10, -0.2), now_tick=0)
    assert b.end_tick == 29  # the rest of the first chunk is gone
    assert b.reference(19)[0][J["l_shoulder_pitch"]] == 0.3
    assert b.reference(20)[0][J["l_shoulder_pitch"]] == -0.2
    # A chunk naming only the knee keeps the shoulder values buffered for those ticks.
    b.insert(0.025, *_chunk(3, 1.0, "l_knee_pitch"), now_tick=0)
    assert b.end_tick == 27
    q = b.reference(26)[0]
    assert q[J["l_knee_pitch"]] == 1.0 and q[J["l_shoulder_pitch"]] == -0.2


def test_reordered_names_and_unknown_names():
    b = ReferenceBuffer(DT)
    names = ["r_knee_pitch", "bogus_joint", "l_knee_pitch"]
    q = np.tile([0.5, 0.9, 0.7], (5, 1))
    r = b.insert(0.001, names, DT * np.arange(5), q, now_tick=0)
    assert r.unknown_joints == ("bogus_joint",)
    ref = b.reference(3)[0]
    assert ref[J["r_knee_pitch"]] == 0.5 and ref[J["l_knee_pitch"]] == 0.7


def test_resampling_of_coarser_points_and_velocity_from_positions():
    b = ReferenceBuffer(DT)
    # Two points 10 ms apart: ramp 0 -> 0.1 rad, no velocities given.
    b.insert(0.010, ["l_knee_pitch"], [0.0, 0.010], [[0.0], [0.1]], now_tick=0)
    assert (b.covers(10), b.covers(20), b.covers(21)) == (True, True, False)
    assert b.reference(15)[0][J["l_knee_pitch"]] == pytest.approx(0.05)
    assert b.reference(15)[1][J["l_knee_pitch"]] == pytest.approx(10.0)


def test_past_points_dropped_and_discard():
    b = ReferenceBuffer(DT)
    r = b.insert(0.0, *_chunk(20, 0.3), now_tick=9)
    assert r.dropped_past == 10 and r.first_tick == 10
    b.discard_before(15)
    assert not b.covers(14) and b.covers(15)
    with pytest.raises(InvalidReference, match="before now"):
        b.insert(0.0, *_chunk(5, 0.1), now_tick=15)


def test_all_zero_times_mean_one_point_per_tick():
    b = ReferenceBuffer(DT)
    b.insert(0.001, ["l_knee_pitch"], np.zeros(4), np.ones((4, 1)), now_tick=0)
    assert b.end_tick == 4


@pytest.mark.parametrize("names, times, q, dq, text", [
    (["l_knee_pitch"], [0.0, 0.001], [[np.nan], [0.0]], None, "nan"),
    (["l_knee_pitch"], [0.0, 0.001], [[np.inf], [0.0]], None, "inf"),
    (["l_knee_pitch"], [0.0, 0.001], [[0.0, 1.0], [0.0, 1.0]], None, r"\(2, 2\)"),
    (["l_knee_pitch"], [0.0, 0.001], [[0.0], [0.0]], [[0.0]], "velocities shape"),
    (["l_knee_pitch", "l_knee_pitch"], [0.0], [[0.0, 0.0]], None, "duplicate"),
    (["nope"], [0.0], [[0.0]], None, "no known joint"),
    ([], [0.0], [[]], None, "no joint names"),
    (["l_knee_pitch"], [0.002, 0.001], [[0.0], [0.0]], None, "increasing"),
    (["l_knee_pitch"], [0.0], [[100.0]], None, "exceeds"),
    (["l_knee_pitch"], [0.0, 0.001], [[0.0], [0.0, 1.0]], None, "ragged"),
])
def test_bad_chunks_rejected_buffer_unchanged(names, times, q, dq, text):
    b = ReferenceBuffer(DT)
    b.insert(0.001, *_chunk(5, 0.3), now_tick=0)
    with pytest.raises(InvalidReference, match=text):
        b.insert(0.002, names, times, q, dq, now_tick=0)
    assert b.end_tick == 5 and b.chunks_received == 1


def test_far_future_rejected():
    b = ReferenceBuffer(DT, max_lead=1.0)
    with pytest.raises(InvalidReference, match="more than"):
        b.insert(5.0, *_chunk(5, 0.3), now_tick=0)
    with pytest.raises(InvalidReference, match="not finite"):
        b.insert(float("nan"), *_chunk(5, 0.3), now_tick=0)


def test_gap_after_the_first_chunk_is_not_covered():
    import h7_description as hd
    from h7_sim_bridge.reference_buffer import ReferenceBuffer

    buf = ReferenceBuffer(0.001)
    names = list(hd.JOINT_NAMES)
    q = np.tile(hd.reset_pose_array(), (10, 1))
    t = 0.001 * np.arange(10)
    buf.insert(0.001, names, t, q, np.zeros_like(q), now_tick=0)
    assert buf.covers(10)
    # Ticks 11..19 are lost; the next chunk starts at tick 20.
    buf.insert(0.020, names, t, q, np.zeros_like(q), now_tick=5)
    assert not buf.covers(11) and not buf.covers(19)
    assert buf.covers(20) and buf.covers(29)
    # Re-sending from the lost ticks on makes them covered (and, as every later chunk,
    # replaces what was buffered from its first point on).
    buf.insert(0.011, names, t[:9], q[:9], np.zeros_like(q[:9]), now_tick=10)
    assert buf.covers(11) and buf.covers(19) and not buf.covers(20)


def test_coarse_points_with_velocities_are_a_cubic_hermite_spline():
    # q(t) = 2 t^3 - t^2 + 0.5 t + 0.1 sent every 10 ms with its exact velocity (as a
    # joint_trajectory_controller client would): every tick between lies on the cubic, and
    # the feed-forward velocity is its derivative. Linear interpolation would miss both.
    b = ReferenceBuffer(DT)
    t = 0.010 * np.arange(6)
    q = (2 * t ** 3 - t ** 2 + 0.5 * t + 0.1)[:, None]
    dq = (6 * t ** 2 - 2 * t + 0.5)[:, None]
    r = b.insert(0.101, ["l_knee_pitch"], t, q, dq, now_tick=100)
    assert (r.first_tick, r.last_tick) == (101, 151)
    ticks = np.arange(101, 152)
    tt = (ticks - 101) * DT
    got = np.array([b.reference(k)[0][J["l_knee_pitch"]] for k in ticks])
    vel = np.array([b.reference(k)[1][J["l_knee_pitch"]] for k in ticks])
    np.testing.assert_allclose(got, 2 * tt ** 3 - tt ** 2 + 0.5 * tt + 0.1, atol=1e-12)
    np.testing.assert_allclose(vel, 6 * tt ** 2 - 2 * tt + 0.5, atol=1e-9)
    linear = np.interp(tt, t, q[:, 0])
    assert np.max(np.abs(got - linear)) > 1e-5
