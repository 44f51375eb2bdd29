"""Chunk planning keeps the simulator's buffer >= lookahead; rewind on splice; tick stats."""

import pytest

from trajectory_manager import ChunkStreamer, InvalidParameter, StreamParams, TickStats


def test_first_update_fills_the_lookahead_with_whole_chunks():
    s = ChunkStreamer(StreamParams(tick=0.001, lookahead=0.05, chunk_duration=0.02))
    w = s.due(0.0)
    assert [round(x.t_from, 6) for x in w] == [0.0, 0.02, 0.04]
    assert all(x.n_ticks == 20 for x in w)
    assert s.sent_until == pytest.approx(0.06)


def test_buffer_stays_at_least_lookahead_ahead_after_every_update():
    s = ChunkStreamer()
    sent = []
    for k in range(2000):
        now = k * 0.001
        sent += s.due(now)
        assert s.sent_until >= now + 0.05 - 1e-9
    starts = [round(w.t_from / 0.001) for w in sent]
    assert starts == list(range(0, starts[-1] + 1, 20))  # contiguous, no gaps or overlaps
    assert s.starved == 0


def test_a_stall_longer_than_the_buffer_restarts_at_now_and_counts_starvation():
    s = ChunkStreamer()
    s.due(0.0)
    w = s.due(0.2)
    assert s.starved == 1 and w[0].t_from == pytest.approx(0.2)


def test_rewind_resends_from_the_splice_but_never_before_now():
    s = ChunkStreamer()
    s.due(0.0)
    s.rewind(0.0305, now=0.01)
    assert s.sent_until == pytest.approx(0.031)
    s.rewind(0.0, now=0.02)
    assert s.sent_until == pytest.approx(0.02)
    assert s.due(0.02)[0].t_from == pytest.approx(0.02)


def test_chunk_longer_than_lookahead_is_rejected():
    with pytest.raises(InvalidParameter, match="lookahead"):
        StreamParams(lookahead=0.01, chunk_duration=0.02).validate()


def test_tick_stats_period_and_stall():
    st = TickStats()
    for t in (0.0, 0.02, 0.04, 0.10, 0.12):
        st.record(t, 1e-4)
    snap = st.snapshot()
    assert snap["chunks_total"] == 5
    assert snap["period_mean_s"] == pytest.approx(0.03)
    assert snap["period_max_s"] == pytest.approx(0.06) == snap["max_stall_s"]
    st.reset_window()
    st.record(0.14, 2e-4)
    assert st.snapshot()["period_max_s"] == pytest.approx(0.02)
    assert st.snapshot()["max_stall_s"] == pytest.approx(0.06)


def test_point_spacing_points_and_its_limits():
    p = StreamParams(tick=0.001, chunk_duration=0.02, point_spacing=0.01).validate()
    # Every 10 ms from the first tick, and the chunk's last tick, so chunks stay contiguous.
    assert p.point_ticks(20) == [0, 10, 19]
    assert p.point_ticks(7) == [0, 6]       # a chunk cut short at a hold
    assert p.point_ticks(1) == [0]
    assert StreamParams().validate().point_ticks(20) == list(range(20))
    for bad in (0.0015, 0.03, 0.0):
        with pytest.raises(InvalidParameter, match="point_spacing"):
            StreamParams(point_spacing=bad).validate()
    with pytest.raises(InvalidParameter, match="command_topic"):
        StreamParams(command_topic="joint_trajectory").validate()
