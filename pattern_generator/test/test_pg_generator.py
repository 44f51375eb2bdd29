"""The generator follows the desired ZMP, connects seamlessly, ends standing still, uses the
payload and the torso posture, and reproduces the paper's reason for 3 steps (Table 1)."""

import subprocess
import sys

import numpy as np
import pytest

import h7_description as h7
from pattern_generator.kinematics import com_positions, forward_kinematics
from pattern_generator.bench import connected_case, jumps, table1
from pattern_generator.generator import (UPPER_BODY_JOINTS, PatternGenerator, PointMass,
                                         generate_from_standing, standing_state)
from pattern_generator.connection import connection_state
from pg_helpers import forward_steps, walk_pair

GEN = PatternGenerator()


@pytest.mark.parametrize("cycle", [0.7, 1.0, 2.0])
def test_connected_trajectory_follows_desired_zmp(cycle):
    first, conn, steps = connected_case(GEN, cycle)
    traj = GEN.generate(conn, steps)
    e = traj.zmp_error
    assert traj.iterations <= GEN.cfg.max_iterations
    assert e.mean() <= 0.5e-3 and e.max() <= 5e-3
    # Iterating helped: the first guess was far worse.
    assert traj.zmp_error_history[0] > 10 * traj.zmp_error_history[-1]
    assert traj.ik_ok.all()
    # The stop lasts 1.2 s, or longer after long steps: its single support is at least half
    # theirs, and its ZMP transfer is followed by at least the least rest (2.0 s cycle: 0.2 s
    # rest of double support + 0.8 + 0.3 s ZMP transfer + 0.3 s rest).
    cfg = GEN.cfg
    stop_ss = max(cfg.stopping_single_support, cfg.stopping_swing_share * 0.8 * cycle)
    stop = max(cfg.stopping_step_duration,
               0.1 * cycle + stop_ss + cfg.stopping_zmp_transfer + cfg.stopping_min_rest)
    assert traj.duration == pytest.approx(2 * cycle + stop, abs=1e-9)
    dq, dv = jumps(first, traj)
    assert dq <= 1e-9 and dv <= 1e-3


def test_first_trajectory_from_standing():
    st = standing_state()
    traj = generate_from_standing(GEN, st, forward_steps(st.feet, "r", 2, 0.2, 1.0, cfg=GEN.cfg))
    e = traj.zmp_error
    # Issue 18's bounds hold from rest too (the desired ZMP's start bump is solved with the
    # correction; a blend into the motion's own ZMP left 0.23 / 2.8 mm after 4 iterations).
    assert e.mean() <= 0.2e-3 and e.max() <= 1e-3
    assert traj.iterations <= 2
    # The desired ZMP starts at the standing robot's COM projection and first steps away
    # from the support foot (left: first swing right), by centimetres, inside the feet ...
    com = GEN.com_of(st)[:2]
    assert np.allclose(traj.zmp_desired[0], com, atol=1e-6)
    y = traj.zmp_desired[:int(round(0.8 / GEN.cfg.dt)), 1] - com[1]
    assert -0.06 < y.min() < -0.01 and y.argmin() < y.argmax()
    assert np.abs(y + com[1]).max() <= st.feet["l"].y + 1e-9
    # ... so the torso starts from rest smoothly, not with a jump.
    acc = np.diff(traj.root_pos[:, :2], 2, axis=0) / GEN.cfg.dt ** 2
    assert np.abs(acc[:int(round(0.2 / GEN.cfg.dt))]).max() < 1.0
    # The reset pose's angles are given to 7 digits, so its soles are flat to ~1e-5 rad;
    # the generator puts them exactly flat.
    assert np.abs(traj.q[0] - st.q).max() < 1e-4
    assert np.allclose(traj.root_pos[0], st.root_pos)
    assert np.abs(traj.qd[0]).max() < 1e-3


@pytest.mark.parametrize("kw", [dict(turn=0.25), dict(turn=-0.25), dict(lateral=0.04),
                                dict(lateral=-0.04), dict(length=-0.1)])
def test_turning_sidestepping_backward_converge(kw):
    length = kw.pop("length", 0.15)
    st = standing_state()
    first_swing = "l" if kw.get("turn", 0) > 0 or kw.get("lateral", 0) > 0 else "r"
    steps = forward_steps(st.feet, first_swing, 2, length, 1.0, cfg=GEN.cfg, **kw)
    traj = generate_from_standing(GEN, st, steps)
    assert traj.ik_ok.all()
    assert traj.zmp_error.mean() <= 0.5e-3 and traj.zmp_error.max() <= 5e-3


@pytest.mark.parametrize("cycle", [0.7, 1.0, 2.0])
def test_stop_ends_at_rest_with_the_com_above_the_final_desired_zmp(cycle):
    first, conn, steps = connected_case(GEN, cycle)
    traj = GEN.generate(conn, steps)
    assert np.abs(traj.qd[-3:]).max() < 6e-3
    assert np.abs(traj.root_vel[-3:]).max() < 3e-3
    # At rest: the torso no longer accelerates (it did at 0.2-0.7 m/s^2 before the held
    # pose was part of the correction), so holding the last pose keeps the ZMP in place.
    acc = np.diff(traj.root_pos[-4:, :2], 2, axis=0) / traj.dt ** 2
    assert np.abs(acc).max() < 0.02
    held = GEN.held_pose_zmp_error(traj)
    assert held.size == round(0.5 / traj.dt) and held.max() < 2e-3
    np.testing.assert_allclose(traj.zmp_error_held, held, atol=1e-9)
    # Independently of the generator's code: the whole-body COM of the last pose (forward
    # kinematics of every link) stands above the final desired ZMP.
    pos, rot = forward_kinematics(GEN.model, traj.root_pos[-1:], traj.root_rot[-1:],
                                  traj.q[-1:])
    com = (GEN.masses[:, None] * com_positions(GEN.model, pos, rot)[0]).sum(0) / GEN.masses.sum()
    assert np.linalg.norm(com[:2] - traj.zmp_desired[-1]) < 2e-3
    # The robot comes to rest where the plan stops it: the final desired ZMP, so the COM, is
    # the centre of the feet (a final shift left it 26-29 mm towards the last stance foot).
    last = traj.timeline.phases[-1]
    assert np.linalg.norm(traj.zmp_desired[-1] - last.zmp_to) < 1e-9
    # The bump that takes the walk's remaining momentum stays inside the double-support
    # polygon: between the soles' outer edges sideways, within their length along x.
    bump = traj.info["final_zmp_bump_m"]
    assert 0.02 < np.hypot(*bump) < 0.08, bump               # really used, centimetres
    rest = traj.t >= last.ramp_end + traj.t[0] - 1e-9
    feet = [st.footprint for st in traj.steps[-2:]]
    ys = [f.y for f in feet]
    leg = h7.leg_geometry()
    assert np.all(traj.zmp_desired[rest, 1] > min(ys) - leg.sole_width / 2)
    assert np.all(traj.zmp_desired[rest, 1] < max(ys) + leg.sole_width / 2)
    assert np.all(np.abs(traj.zmp_desired[rest, 0] - feet[-1].x) < 0.12)   # sole: 0.12275


def test_payload_changes_the_torso_path():
    hand = GEN.model.body_index(h7.HAND_LINKS["r"])
    load = (PointMass(hand, np.array([0.0, 0.0, -0.18]), 1.0),)
    st = standing_state()
    plain_first = generate_from_standing(GEN, st, forward_steps(st.feet, "r", 2, 0.2, 1.0,
                                                                cfg=GEN.cfg))
    first = generate_from_standing(GEN, st, forward_steps(st.feet, "r", 2, 0.2, 1.0,
                                                          cfg=GEN.cfg), payload=load)
    from pattern_generator.connection import connection_state
    conn = connection_state(first)
    steps = forward_steps(conn.feet, conn.next_swing, 2, 0.2, 1.0, cfg=GEN.cfg)
    plain = GEN.generate(connection_state(plain_first), steps)
    loaded = GEN.generate(conn, steps, payload=load)
    shift = np.abs(loaded.root_pos[:, :2] - plain.root_pos[:, :2]).max()
    assert shift > 2e-3  # a kilogram in the right hand moves the torso by millimetres
    assert loaded.zmp_error.mean() <= 0.5e-3 and loaded.zmp_error.max() <= 5e-3


def test_torso_posture_and_arm_target_are_reached():
    first, conn, steps = connected_case(GEN, 1.0)
    target = np.zeros(len(UPPER_BODY_JOINTS))
    target[UPPER_BODY_JOINTS.index("r_shoulder_pitch")] = -1.0
    traj = GEN.generate(conn, steps, torso_posture=(0.0, np.radians(10), 0.0),
                        upper_body_target=target)
    assert traj.root_rpy[-1, 1] == pytest.approx(np.radians(10), abs=1e-9)
    j = h7.JOINT_NAMES.index("r_shoulder_pitch")
    assert traj.q[-1, j] == pytest.approx(-1.0, abs=1e-9)
    assert traj.zmp_error.mean() <= 0.5e-3 and traj.zmp_error.max() <= 5e-3
    # Smooth transitions: no joint jumps between samples.
    assert np.abs(np.diff(traj.q, axis=0)).max() < 0.05


@pytest.mark.parametrize("tail", [1, 2, 3, 100])
def test_a_continued_arm_plan_that_ends_just_before_the_new_trajectory_is_extended(tail):
    """A stop connected to a stop (two closing steps in a row) can outlast the executing arm
    plan by a single sample: the plan is kept and its end blended into the goal, smoothly,
    whatever the length of that tail (one sample raised IndexError in the generator node)."""
    from types import SimpleNamespace
    dt = GEN.cfg.dt
    k = 30
    ramp = np.linspace(0.0, 1.0, k)[:, None] ** 2                      # still moving at its end
    goal = np.full(len(UPPER_BODY_JOINTS), 0.3)
    plan = 0.1 + 0.1 * ramp * np.ones(len(UPPER_BODY_JOINTS))
    planned_q = np.zeros((k, len(h7.JOINT_NAMES)))
    planned_q[:, [h7.JOINT_NAMES.index(n) for n in UPPER_BODY_JOINTS]] = plan
    conn = SimpleNamespace(planned_q=planned_q, upper_body_wave=np.zeros_like(plan),
                           upper_body_goal=goal.copy())
    t = dt * np.arange(k + tail)
    path = GEN._continued_upper_body(t, conn, goal)
    assert path.shape == (k + tail, len(UPPER_BODY_JOINTS)) and np.isfinite(path).all()
    np.testing.assert_array_equal(path[:k], plan)
    # The first extended sample continues the plan to second order (its velocity and
    # acceleration), and the blend ends at the goal.
    extrapolated = 3 * plan[-1] - 3 * plan[-2] + plan[-3]
    assert np.abs(path[k] - extrapolated).max() < 1e-5    # (a held sample: 7e-3 here)
    if tail * GEN.cfg.dt > GEN.cfg.transition_duration:
        np.testing.assert_allclose(path[-1], goal, atol=1e-12)


def test_arm_preset_switch_while_walking_keeps_the_zmp_error_small():
    """An arm preset arriving while walking (arms_down -> carrying), then kept: the switching
    trajectory starts the move late enough, and the next one continues the executing plan's
    arm motion instead of restarting it (restarting left 0.5-0.7 mm mean error that no
    iteration removes: the torso's state at t2 was planned for the other arm motion)."""
    from pattern_generator.connection import connection_state
    from pattern_generator.upper_body import preset_target

    st = standing_state()
    traj = generate_from_standing(GEN, st, forward_steps(st.feet, "r", 2, 0.1, 0.8,
                                                         cfg=GEN.cfg),
                                  upper_body_target=preset_target("arms_down"))
    upper = [h7.JOINT_NAMES.index(n) for n in UPPER_BODY_JOINTS]
    errors = []
    for _ in range(3):
        conn = connection_state(traj)
        nxt = GEN.generate(conn, forward_steps(conn.feet, conn.next_swing, 2, 0.1, 0.8,
                                               cfg=GEN.cfg),
                           upper_body_target=preset_target("carrying"))
        errors.append((nxt.zmp_error.mean(), nxt.zmp_error.max()))
        if len(errors) > 1:
            # The same goal: the arms follow the executing plan exactly where both exist.
            k = traj.index_at(nxt.start_time)
            m = min(traj.t.size - k, nxt.t.size)
            assert np.abs(nxt.q[:m, upper] - traj.q[k:k + m, upper]).max() < 1e-9
        traj = nxt
    assert traj.q[-1, upper] == pytest.approx(preset_target("carrying"), abs=1e-9)
    mean, peak = np.array(errors).T * 1e3
    assert mean.max() <= 0.5, mean
    assert peak.max() <= 5.0, peak
    assert mean[1:].max() <= 0.35, mean        # a continuation is as accurate as plain walking


def test_table1_three_steps_are_enough():
    rows = {r["steps"]: r for r in table1()}
    for key, tol in (("x_mm", 0.5), ("y_mm", 0.5), ("vx_mm_s", 2.0), ("vy_mm_s", 2.0)):
        assert abs(rows[3][key] - rows[6][key]) < tol
    assert (abs(rows[2]["x_mm"] - rows[6]["x_mm"]) > 1.0
            or abs(rows[2]["vx_mm_s"] - rows[6]["vx_mm_s"]) > 5.0)


def test_bad_inputs_raise_clear_errors():
    first, conn, steps = connected_case(GEN, 1.0)
    with pytest.raises(ValueError, match="torso_posture"):
        GEN.generate(conn, steps, torso_posture=(np.nan, 0, 0))
    with pytest.raises(ValueError, match="upper_body_target"):
        GEN.generate(conn, steps, upper_body_target=np.zeros(3))


def test_core_modules_do_not_import_rclpy():
    code = ("import sys, pattern_generator.generator, pattern_generator.bench, "
            "pattern_generator.connection, pattern_generator.tridiagonal; "
            "assert 'rclpy' not in sys.modules, 'rclpy imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


@pytest.mark.parametrize("length, cycle", [(0.1, 1.0), (0.2, 1.0), (0.2, 0.8)])
def test_a_stop_connected_to_a_walk_follows_its_desired_zmp(length, cycle):
    """A one-step stop from walking (a zero command arriving mid-walk): the torso at t2
    carries the walk's divergent component, which the stopping plan's ZMP alone cannot take
    (1.5-5.7 mm mean with these steps before the connection's bump). The bump absorbs it
    from t2 to the stopping landing, inside the stance sole."""
    g, first, second = walk_pair(cycle=cycle, length=length)
    c = connection_state(second)
    stop = g.generate(c, forward_steps(c.feet, c.next_swing, 0, length, cycle, cfg=g.cfg))
    assert len(stop.steps) == 1
    assert stop.zmp_error.mean() < 0.2e-3, stop.zmp_error.mean()
    assert stop.zmp_error.max() < 1e-3, stop.zmp_error.max()
    assert stop.zmp_error_held.max() < 0.1e-3
    shift = stop.info["start_zmp_shift_m"]
    assert 2e-3 < np.hypot(*shift) < 0.05, shift          # really used, and centimetres
    # The desired ZMP starts where the executing trajectory's is at t2 (the bump is 0 there).
    k = second.index_at(stop.t[0])
    assert np.allclose(stop.zmp_desired[0], second.zmp_desired[k], atol=1e-6)
    # A plan that walks on gets none (its error at the connection is tenths of a mm).
    assert not np.any(second.info["start_zmp_shift_m"])


@pytest.mark.parametrize("closing", [0.05, 0.1])
def test_a_two_step_stop_connected_to_a_walk_follows_its_desired_zmp(closing):
    """The planner's closing step (shorter than the walk's, towards where the path comes to
    rest) and then the stopping step: the torso stops a step earlier than the executing plan
    had it (0.56-0.98 mm mean, 4-7 mm max without the connection's bump). With it, the error
    is what any connected plan has, and the desired ZMP still starts where the executing
    one is."""
    g, first, second = walk_pair(cycle=1.0, length=0.15)
    c = connection_state(second)
    stop = g.generate(c, forward_steps(c.feet, c.next_swing, 1, closing, 1.0, cfg=g.cfg))
    assert len(stop.steps) == 2
    assert stop.zmp_error.mean() < 0.2e-3, stop.zmp_error.mean()
    assert stop.zmp_error.max() < 1e-3, stop.zmp_error.max()
    shift = stop.info["start_zmp_shift_m"]
    assert 1e-3 < np.hypot(*shift) < 0.02, shift
    k = second.index_at(stop.t[0])
    assert np.allclose(stop.zmp_desired[0], second.zmp_desired[k], atol=1e-6)


def test_the_stops_zmp_shift_is_bounded():
    import dataclasses

    from pattern_generator.config import GeneratorConfig

    g = PatternGenerator(dataclasses.replace(GeneratorConfig(), stop_zmp_shift_max=0.005))
    _, _, second = walk_pair(cycle=1.0, length=0.2, generator=g)
    c = connection_state(second)
    stop = g.generate(c, forward_steps(c.feet, c.next_swing, 0, 0.2, 1.0, cfg=g.cfg))
    # 16 mm wanted (above), 5 mm given: the rest stays as error, as without the shift.
    assert np.hypot(*stop.info["start_zmp_shift_m"]) == pytest.approx(0.005, abs=1e-9)
    assert stop.zmp_error.mean() > 0.5e-3
