"""Pairing the halves of a generator's answer (pairing.py), without ROS."""

from dataclasses import dataclass

from trajectory_manager.pairing import AnswerPairing, answer_key

GRACE = 0.5


@dataclass(frozen=True)
class _Info:
    start_time: float
    trajectory_id: str = "t1"


def test_either_half_first_pairs_once_with_the_later_arrival():
    p = AnswerPairing(GRACE, time_reset=1.0)
    assert p.trajectory(2.0, "arrays", now=1.80, wall=10.0) is None
    paired = p.info(_Info(2.0), now=1.82, wall=10.3)
    assert (paired.start, paired.data, paired.info.trajectory_id) == (2.0, "arrays", "t1")
    assert paired.arrival == 1.82
    assert p.arrival_wall(2.0) == 10.3 and p.arrival_wall(2.0) is None
    p2 = AnswerPairing(GRACE, 1.0)
    assert p2.info(_Info(3.0, "t2"), now=2.7, wall=0.0) is None
    assert p2.trajectory(3.0 + 4e-7, "a", now=2.75, wall=0.1).arrival == 2.75  # same key
    assert p2.purge(now=10.0) == []


def test_a_half_alone_is_late_after_the_grace_past_its_start_or_arrival():
    p = AnswerPairing(GRACE, 1.0)
    p.trajectory(2.0, "a", now=1.8, wall=0.0)
    p.info(_Info(2.5, "t9"), now=2.9, wall=0.0)          # arrived after its start
    assert p.purge(now=2.0 + GRACE) == []
    late = p.purge(now=2.0 + GRACE + 0.01)
    assert [(x.start, x.trajectory_id) for x in late] == [(2.0, "")]
    assert "no trajectory_info" in late[0].detail
    assert p.purge(now=2.9 + GRACE - 0.01) == []
    late = p.purge(now=2.9 + GRACE + 0.01)
    assert [(x.start, x.trajectory_id, x.arrival) for x in late] == [(2.5, "t9", 2.9)]
    # A late half is gone: its other half arriving now pairs with nothing.
    assert p.trajectory(2.5, "a", now=3.5, wall=0.0) is None


def test_dropped_answers_are_ignored_for_the_grace_and_forgotten_after_or_on_a_clock_reset():
    p = AnswerPairing(GRACE, time_reset=1.0)
    p.trajectory(2.0, "a", now=1.8, wall=0.0)
    p.drop(2.0, now=1.9)
    assert p.is_dropped(2.0) and p.info(_Info(2.0), now=1.95, wall=0.0) is None
    p.purge(now=1.9 + GRACE - 0.01)
    assert p.is_dropped(2.0)
    p.purge(now=1.9 + GRACE + 0.01)
    assert not p.is_dropped(2.0)
    p.drop(5.0, now=5.0)
    p.purge(now=3.5)                                    # the clock went back 1.5 s
    assert not p.is_dropped(5.0)


def test_optional_halves_wait_for_the_accepted_trajectory_within_the_grace():
    p = AnswerPairing(GRACE, 1.0)
    p.hold("zmp", 2.0, ("zmp payload",))
    p.hold("root", 2.0, ("root payload",))
    assert p.take("zmp", 2.0) == ("zmp payload",) and p.take("zmp", 2.0) is None
    p.purge(now=2.0 + GRACE + 0.01)
    assert p.take("root", 2.0) is None
    assert answer_key(1.0000004) == answer_key(1.0)
