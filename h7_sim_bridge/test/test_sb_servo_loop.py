"""ServoLoop without ROS, on the real PyBullet backend and wall times passed in: lockstep
gating, real-time pacing, the outputs due per tick, rejected inputs, fall/contact changes and
the status numbers."""

import dataclasses

import numpy as np
import pytest

import h7_description as hd
from h7_sim_bridge.config import BridgeSettings, ServoGains, SimConfig
from h7_sim_bridge.errors import InvalidPayload, InvalidReference, UnknownLink
from h7_sim_bridge.fall import FallStatus, FallThresholds
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from h7_sim_bridge.servo_loop import MAX_PACING_LAG_S, ServoLoop, Wait
from online_balancer import BalancerGains

DT = 1e-3      # [s] the default timestep
JOINT = "l_elbow_pitch"


@pytest.fixture
def make_loop():
    backends = []

    def make(config=None, **settings):
        backends.append(PyBulletBackend(config))
        return ServoLoop(backends[-1], BridgeSettings(**settings).validate(), now=0.0)

    yield make
    for b in backends:
        b.close()


def _chunk(first_tick, n, q0=0.0):
    """A reader of a chunk of JOINT from ``first_tick``, one point per tick, ``n`` points."""
    q = q0 - 0.01 * np.arange(n)[:, None]
    return lambda: (first_tick * DT, [JOINT], DT * np.arange(n), q, None)


def _run(loop, n):
    """``n`` ticks, counted at 2 ms each; their TickOutputs."""
    outs = []
    for _ in range(n):
        outs.append(loop.tick())
        loop.tick_done(0.002)
    return outs


@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_a_paused_start_holds_tick_0_until_unpaused(make_loop, mode):
    loop = make_loop(mode=mode, start_paused=True, wait_timeout=0.003)
    loop.insert_chunk(_chunk(1, 50))                 # references do not start it either
    assert loop.paused and not loop.can_step()
    # It waits, saying once where time stands (tick 0), and publishes no state meanwhile.
    assert loop.next_wait(now=5.0) == Wait(0.003, True, 0)
    assert loop.next_wait(now=5.1) == Wait(0.003, True, None)
    assert loop.backend.ticks == 0
    assert loop.unpause(now=6.0) and not loop.paused
    assert not loop.unpause(now=6.0)                  # a second call: already running
    # Pacing counts from the unpause, so a real-time start does not run to catch up.
    assert (loop.next_wait(now=6.0) is None) == (mode == "lockstep")
    _run(loop, 3)
    assert loop.backend.ticks == 3
    assert loop.real_time_factor(now=6.003) == pytest.approx(1.0)   # 3 ticks in 3 ms


def test_lockstep_waits_without_a_buffered_reference_and_steps_once_it_has_one(make_loop):
    loop = make_loop(mode="lockstep", clock_rate=200.0, wait_timeout=0.003)
    assert loop.can_step() and loop.paced()          # no chunk yet: free-running, paced
    loop.insert_chunk(_chunk(1, 12))
    assert not loop.paced()
    assert loop.next_wait(now=0.0) is None            # not paced: due at once
    _run(loop, 12)
    assert loop.backend.joint_references[0][hd.JOINT_NAMES.index(JOINT)] == \
        pytest.approx(-0.11)
    wait = loop.next_wait(now=1.0)
    assert not loop.can_step()
    # /clock was last due at tick 10 (every 5 ticks): the wait says where time stands, once.
    assert (wait.timeout, wait.for_reference, wait.clock_tick) == (0.003, True, 12)
    assert loop.next_wait(now=1.0).clock_tick is None
    loop.waited(wait, 1.0, 1.25)
    assert loop.stats["wait_time_s"] == pytest.approx(0.25)
    loop.insert_chunk(_chunk(13, 5))
    assert loop.can_step() and loop.next_wait(now=1.25) is None
    loop.tick()
    assert loop.backend.ticks == 13


def test_real_time_pacing_waits_until_the_next_tick_is_due(make_loop):
    loop = make_loop(mode="realtime", real_time_factor=0.5, wait_timeout=0.01)
    period = DT / 0.5                                 # [s, wall] per tick
    wait = loop.next_wait(now=0.0005)
    assert not wait.for_reference and wait.clock_tick is None
    assert wait.timeout == pytest.approx(period - 0.0005)
    assert make_loop(mode="realtime", wait_timeout=0.0002).next_wait(0.0).timeout == 0.0002
    assert loop.next_wait(now=period) is None
    loop.tick()
    # Behind by less than MAX_PACING_LAG_S: caught up, tick after tick.
    late = 0.5 * MAX_PACING_LAG_S
    for _ in range(3):
        assert loop.next_wait(now=late) is None
        loop.tick()
    # Behind by more: pacing restarts from now at tick 4, so tick 6 is due two periods later.
    assert loop.next_wait(now=1.0) is None
    loop.tick()
    assert loop.next_wait(now=1.0).timeout == pytest.approx(2 * period)
    # A parameter change restarts pacing too.
    s = BridgeSettings(mode="realtime", real_time_factor=0.25, wait_timeout=0.01)
    loop.apply_settings({"": s, "servo": ServoGains(), "fall": FallThresholds(),
                         "balancer": BalancerGains(enabled=False)}, now=5.0)
    assert loop.next_wait(now=5.0).timeout == pytest.approx(DT / 0.25)
    assert loop.rates.real_time_factor == 0.25


def test_clock_state_and_correction_are_due_at_their_ticks(make_loop):
    loop = make_loop(SimConfig(balancer=BalancerGains(enabled=True)), clock_rate=200.0,
                     state_rate=100.0, balancer_rate=250.0)
    outs = _run(loop, 20)
    assert [o.tick for o in outs] == list(range(1, 21))
    assert [o.tick for o in outs if o.clock] == [5, 10, 15, 20]
    assert [o.tick for o in outs if o.observation is not None] == [10, 20]
    assert [o.tick for o in outs if o.balancer is not None] == [4, 8, 12, 16, 20]
    assert outs[-1].observation.time == pytest.approx(20 * DT)
    assert loop.rates.spin_every == 5 and loop.spin_due()   # callbacks at ticks 0, 5, ...
    loop.tick()
    assert not loop.spin_due()
    # Balancer off: no correction is ever due.
    off = make_loop(balancer_rate=1000.0)
    assert all(o.balancer is None for o in _run(off, 5))


def test_rejected_inputs_are_counted_and_change_nothing(make_loop):
    loop = make_loop()

    def ragged():
        raise InvalidReference("ragged chunk")

    for read in (ragged, lambda: (DT, [JOINT], [0.0], [[np.nan]], None)):
        with pytest.raises(InvalidReference):
            loop.insert_chunk(read)
    assert loop.stats["chunks_rejected"] == 2 and loop.stats["chunks_accepted"] == 0
    assert not loop.buffer.ever_received and loop.paced()
    _run(loop, 3)
    r = loop.insert_chunk(lambda: (0.0, [JOINT], [0.0, DT], [[0.1], [0.2]], None))
    assert r.first_tick == 4                          # a zero stamp starts at the next tick
    assert loop.stats["chunks_accepted"] == 1
    for mass, link in ((float("nan"), "r_hand_link"), (1.0, "no_link")):
        with pytest.raises((InvalidPayload, UnknownLink)):
            loop.attach_payload(mass, link, (0.0, 0.0, 0.0))
    assert loop.stats["payload_rejected"] == 2 and loop.backend.payload is None
    with pytest.raises(UnknownLink):
        loop.apply_push("no_link", (10.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    push = loop.apply_push(hd.BASE_LINK, (10.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.5)
    assert push.start == pytest.approx(0.5)
    assert (loop.stats["pushes"], loop.stats["pushes_rejected"]) == (1, 1)
    with pytest.raises(InvalidReference):
        loop.insert_balancer_reference([0.1, 0.1], np.zeros((2, 3)))


def test_fall_and_contacts_are_reported_once_per_change(make_loop):
    loop = make_loop(state_rate=1000.0)
    real = loop.backend.observe
    fallen = FallStatus(fallen=True, root_drop=0.3, tilt=1.2, reasons=("tilt",))
    script = []

    def observe():
        obs = real()
        return dataclasses.replace(obs, **script.pop(0)) if script else obs

    loop.backend.observe = observe
    standing = _run(loop, 1)[0]
    assert standing.fall is None and standing.contacts is None   # the feet: expected
    feet = tuple(sorted(loop._allowed_ground))
    on_base = {"fall": fallen, "ground_links": feet + ("base_link",)}
    legs = (("l_foot_link", "r_foot_link"),)
    script += [on_base, on_base, {"fall": fallen}, {}, {"leg_self_collisions": legs}]
    outs = _run(loop, 5)
    assert [o.fall is not None for o in outs] == [True, False, False, True, False]
    assert outs[0].fall.fallen and not outs[3].fall.fallen and not loop.fallen
    assert [o.contacts for o in outs] == [(("base_link",), ()), None, ((), ()), None,
                                          ((), legs)]


def test_status_numbers_and_real_time_factor(make_loop):
    loop = make_loop(diagnostics_rate=2.0)
    assert loop.status(now=0.2) is None               # due every 0.5 s of wall time
    loop.insert_chunk(_chunk(1, 150))
    _run(loop, 100)
    st = loop.status(now=0.5)
    assert st.tick == 100 and st.sim_time == pytest.approx(0.1)
    assert st.real_time_factor == pytest.approx(0.1 / 0.5)
    assert st.tick_cost == pytest.approx(0.002)
    assert st.references_until == pytest.approx(0.15)
    assert (st.chunks_accepted, st.chunks_rejected, st.pushes) == (1, 0, 0)
    assert not st.waiting and st.mode == "lockstep" and not st.fallen
    assert st.balancer is None and not st.model_error and st.payload is None
    assert st.sole_feedback_offsets.shape == (2, 2)
    assert loop.status(now=0.7) is None
    _run(loop, 50)
    st = loop.status(now=1.0)
    assert st.real_time_factor == pytest.approx(0.05 / 0.5)   # since the last status
    assert st.waiting and st.references_until is None          # all executed
    assert loop.status(now=1.5).real_time_factor == 0.0        # no tick since then
    assert loop.real_time_factor(now=0.6) == pytest.approx(0.15 / 0.6)
    assert loop.real_time_factor(now=0.0) == 0.0
