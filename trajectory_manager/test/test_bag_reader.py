"""bag_reader: finished and cut-off bags, summaries, dict conversion."""

import pytest

from trajectory_manager.bag_reader import (
    is_complete, iter_raw, message_to_dict, read_messages, summarize)
from trajectory_manager.recorder import BagWriter, WriterOptions
from trajectory_manager.recorder_errors import BagReadError, UnknownTopic


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _bag(path, n=1000, rate=100.0, flush_period=0.5, close=True, sizes=None):
    clock = FakeClock()
    w = BagWriter(path, WriterOptions(flush_period=flush_period), monotonic=clock)
    for i in range(n):
        clock.t = i / rate
        w.write_message("/zmp/desired", "geometry_msgs/msg/PointStamped",
                        {"header": {"frame_id": "odom"}, "point": {"x": 0.001 * i, "y": 0.05}},
                        int(i / rate * 1e9))
        if i % 2 == 0:
            w.write_message("/walking/phase", "std_msgs/msg/String", {"data": "walking"},
                            int(i / rate * 1e9) + 1)
        if sizes is not None:
            w._file.flush()  # what a SIGKILL at this instant would leave on disk
            with open(path, "rb") as f:
                sizes.append(len(f.read()))
    if close:
        w.close()
    return w


def test_summary_counts_rates_and_times(tmp_path):
    path = str(tmp_path / "a.mcap")
    _bag(path)
    s = summarize(path)
    assert s.complete and s.profile == "ros2"
    assert s.message_count == 1500
    zmp = s.topic("/zmp/desired")
    assert zmp.count == 1000 and zmp.type_name == "geometry_msgs/msg/PointStamped"
    assert zmp.rate_hz == pytest.approx(100.0, rel=1e-9)
    assert s.topic("/walking/phase").rate_hz == pytest.approx(50.0, rel=1e-3)
    assert s.start_ns == 0 and s.end_ns == 9_990_000_000
    assert s.duration_s == pytest.approx(9.99)
    assert s.chunk_compression == ("zstd",)
    with pytest.raises(UnknownTopic):
        s.topic("/nothing")


def test_every_cut_of_a_bag_reads_without_error(tmp_path):
    path = str(tmp_path / "b.mcap")
    _bag(path, n=300)
    data = open(path, "rb").read()
    cut = str(tmp_path / "cut.mcap")
    previous = -1
    for n in list(range(8, len(data), 53)) + [len(data)]:
        with open(cut, "wb") as f:
            f.write(data[:n])
        count = sum(1 for _ in iter_raw(cut))
        assert count >= previous  # more bytes never lose messages
        previous = count
    assert previous == 450


def test_killed_bag_keeps_all_but_the_last_flush_period(tmp_path):
    """The file as it stood at message k (a SIGKILL then) holds every message older than
    one flush period."""
    path = str(tmp_path / "c.mcap")
    sizes = []
    _bag(path, n=600, sizes=sizes)
    data = open(path, "rb").read()
    cut = str(tmp_path / "killed.mcap")
    for k in (57, 311, 599):
        with open(cut, "wb") as f:
            f.write(data[:sizes[k]])
        assert not is_complete(cut)
        zmp = [m for m in read_messages(cut, "/zmp/desired")]
        kill_time = k / 100.0
        assert len(zmp) >= int((kill_time - 0.5) * 100)
        assert [m.message.point.x for m in zmp] == pytest.approx(
            [0.001 * i for i in range(len(zmp))])
        s = summarize(cut)
        assert s.topic("/zmp/desired").count == len(zmp)
        assert not s.complete


def test_topic_filter_and_decoding(tmp_path):
    path = str(tmp_path / "d.mcap")
    _bag(path, n=10)
    msgs = list(read_messages(path, ["/walking/phase"]))
    assert len(msgs) == 5 and {m.message.data for m in msgs} == {"walking"}
    assert msgs[1].log_time == pytest.approx(0.02 + 1e-9)
    d = message_to_dict(next(read_messages(path, "/zmp/desired")).message)
    assert d == {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "odom"},
                 "point": {"x": 0.0, "y": 0.05, "z": 0.0}}


def test_not_mcap_raises(tmp_path):
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"hello world, not a bag")
    with pytest.raises(BagReadError) as e:
        list(iter_raw(str(bad)))
    assert "x.mcap" in str(e.value)
    with pytest.raises(BagReadError):
        summarize(str(tmp_path / "missing.mcap"))
