"""A carried load (Figure 10): 1 kg in the right hand set and cleared online while walking,
across real node processes over DDS; and, on the generator core, that the load changes the
torso path of the same plan, and the 1 Hz bottle swing of the 'shake_bottle' preset."""

import numpy as np
import pytest

import h7_description as h7
from h7_bringup.walking_demo import PAYLOAD_LINK, PAYLOAD_OFFSET, PAYLOAD_SCENARIO, run
from walk_checks import assert_no_fall, assert_only_startup_misses

#: The generator's accuracy criteria for trajectories away from a payload switch [mm].
ZMP_MEAN_MM = 0.5
ZMP_MAX_MM = 5.0


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("payload_walk")
    return run(PAYLOAD_SCENARIO, str(out), record=False, log=lambda *a: None)


def test_walks_ten_steps_carrying_the_load(summary):
    assert_no_fall(summary)
    (carried,) = summary["payload_carried"]
    assert carried["payload_kg"] == pytest.approx(1.0)
    assert carried["steps"] >= 10, carried
    assert carried["foot_liftoffs_measured"] >= 10, carried
    assert_only_startup_misses(summary)


def test_measured_zmp_inside_the_support_foot(summary):
    assert summary["single_support_samples"] > 100
    assert summary["zmp_inside_support_share"] >= 0.95


def test_generator_zmp_error_with_the_load(summary):
    pg = summary["payload_generation"]
    # Set and cleared: the two trajectories that continue one planned for the other mass.
    assert pg["switch"]["count"] == 2, pg["switch"]
    assert pg["with_payload"]["count"] >= 6
    # Walking trajectories (3 steps) with and without the load meet the criteria; the final
    # stop (the stopping step alone, from walking) is the generator's least accurate case
    # with or without a load (about 3 mm mean, 13 mm max) and is not a payload effect.
    walking = [t for name in ("with_payload", "without_payload")
               for t in pg[name]["trajectories"] if t["steps"] == 3]
    assert len(walking) >= 10
    assert sum(t["payload_kg"] > 0 for t in walking) >= 6
    for t in walking:
        assert t["zmp_error_mean_mm"] <= ZMP_MEAN_MM, t
        assert t["zmp_error_max_mm"] <= ZMP_MAX_MM, t
    # The switch transients are reported; they stay bounded (the connection state was
    # planned for the other mass, its first samples are held fixed). The re-plans inside the
    # switch's first step (regeneration_period) start from its state and carry what is left
    # of its transient: less than the switch itself.
    for tr in pg["switch"]["trajectories"] + pg["switch_settling"]["trajectories"]:
        assert tr["zmp_error_max_mm"] < 50.0, tr
    if pg["switch_settling"]["count"]:
        assert (pg["switch_settling"]["zmp_error_mean_mm_max"]
                < pg["switch"]["zmp_error_mean_mm_max"]), pg


def _steps(feet, first, length=0.1, n=3, single=0.64, double=0.16):
    from pattern_generator.footprints import Footprint, Step

    out, side = [], first
    x = {s: feet[s].x for s in "lr"}
    for k in range(n):
        other = "r" if side == "l" else "l"
        x[side] = x[other] if k == n - 1 else max(x.values()) + length
        out.append(Step(Footprint(side, x[side], feet[side].y, 0.0), single, double))
        side = other
    return out


@pytest.fixture(scope="module")
def core():
    from pattern_generator.generator import PatternGenerator, standing_state
    from pattern_generator.upper_body import payload_point_mass

    gen = PatternGenerator()
    load = payload_point_mass(gen.model, PAYLOAD_LINK, 1.0, PAYLOAD_OFFSET, 3.0)
    return gen, standing_state(), load


def test_the_load_moves_the_torso_path_of_the_same_plan(core):
    from pattern_generator.generator import generate_from_standing
    from pattern_generator.upper_body import preset_target

    gen, st, load = core
    steps = _steps(st.feet, "r")
    arms = preset_target("carrying")
    empty = generate_from_standing(gen, st, steps, upper_body_target=arms)
    loaded = generate_from_standing(gen, st, steps, upper_body_target=arms, payload=(load,))
    shift = loaded.root_pos[:, :2] - empty.root_pos[:, :2]
    # 1 kg held in front of the right hip: the torso leans away, back and to the left, by
    # about 1 kg x lever / total mass (mm), while the multibody ZMP follows the same plan.
    after = empty.t - empty.t[0] > 1.5
    assert np.linalg.norm(shift, axis=1).max() > 2e-3
    assert shift[after, 1].mean() > 1e-3
    assert shift[after, 0].mean() < 0.0
    for traj in (empty, loaded):
        assert traj.zmp_error.mean() * 1e3 <= ZMP_MEAN_MM
        assert traj.zmp_error.max() * 1e3 <= ZMP_MAX_MM


def test_bottle_swing_is_periodic_continuous_and_stable(core):
    """The 'shake_bottle' preset: carrying plus r_shoulder_pitch 0.3 sin(2 pi t), continued
    exactly across connections, with the 1 kg bottle in the ZMP, valid trajectories."""
    from pattern_generator.connection import connection_state
    from pattern_generator.generator import generate_from_standing
    from pattern_generator.upper_body import preset_motion, preset_target
    from pattern_generator.validation import ValidationMargins, validate

    gen, st, load = core
    target, motion = preset_target("shake_bottle"), preset_motion("shake_bottle")
    assert motion is not None and preset_motion("carrying") is None
    traj = generate_from_standing(gen, st, _steps(st.feet, "r"),
                                  upper_body_target=preset_target("carrying"),
                                  payload=(load,))
    j = h7.JOINT_NAMES.index("r_shoulder_pitch")
    base = target[[n for n in h7.JOINT_NAMES if n not in h7.LEFT_LEG + h7.RIGHT_LEG]
                  .index("r_shoulder_pitch")]
    residual = []
    for k in range(4):
        conn = connection_state(traj, traj.next_connection_time)
        nxt = gen.generate(conn, _steps(conn.feet, conn.next_swing), upper_body_target=target,
                           upper_body_motion=motion, payload=(load,))
        assert validate(nxt, ValidationMargins()).ok
        # Continuous at the connection (positions and velocities).
        assert abs(nxt.q[0, j] - conn.q[j]) < 1e-9
        assert abs(nxt.qd[0, j] - conn.qd[j]) < 0.05
        # Carrying + the 1 Hz sine: each move into it ends after the next connection (as any
        # preset change), so what is left of the first one shrinks to a few mrad.
        ideal = base + 0.3 * np.sin(2 * np.pi * nxt.t)
        residual.append(np.abs(nxt.q[:, j] - ideal).max())
        if k >= 1:
            assert nxt.zmp_error.mean() * 1e3 <= ZMP_MEAN_MM
            assert nxt.zmp_error.max() * 1e3 <= ZMP_MAX_MM
        traj = nxt
    assert residual[1] < 0.05 * residual[0], residual
    assert max(residual[1:]) < 0.01 and residual[-1] < 0.005, residual
    swing = traj.q[:, j] - base
    assert swing.max() == pytest.approx(0.3, abs=0.01)
    assert swing.min() == pytest.approx(-0.3, abs=0.01)
