"""upper_body_report.payload_generation: which accepted trajectories are a payload switch,
its settling (the re-plans inside the switch's first step), or ordinary walking."""

from h7_bringup.upper_body_report import payload_generation


def _g(tid, start, nxt, kg, connected_to, mean=0.1):
    return {"trajectory_id": tid, "start_time": start, "next_connection_time": nxt,
            "payload_kg": kg, "connected_to": connected_to, "validation": "ok", "steps": 3,
            "arm_posture": "carrying", "zmp_error_mean_mm": mean, "zmp_error_max_mm": 10 * mean}


def _ids(out, name):
    return [t["start_time"] for t in out[name]["trajectories"]]


def test_re_plans_inside_the_switch_step_are_its_settling_and_the_next_step_is_not():
    # Steps of 0.8 s with t2 at 1.0, 1.8, 2.6; re-plans every 0.26 s inside them. The load
    # comes on at the t2 1.8: the re-plans at 2.06 and 2.32 continue the switch's state.
    gens = [_g("1", 1.0, 1.8, 0.0, ""), _g("2", 1.26, 1.8, 0.0, "1"),
            _g("3", 1.8, 2.6, 1.0, "2", 2.4), _g("4", 2.06, 2.6, 1.0, "3", 1.1),
            _g("5", 2.32, 2.6, 1.0, "4", 0.5), _g("6", 2.6, 3.4, 1.0, "5"),
            _g("7", 2.86, 3.4, 1.0, "6")]
    out = payload_generation(list(reversed(gens)))   # the order of arrival does not matter
    assert _ids(out, "switch") == [1.8]
    assert _ids(out, "switch_settling") == [2.06, 2.32]
    assert _ids(out, "with_payload") == [2.6, 2.86]
    assert _ids(out, "without_payload") == [1.0, 1.26]
    assert out["switch_settling"]["zmp_error_mean_mm_max"] == 1.1


def test_a_switch_inside_a_step_settles_until_that_step_ends():
    gens = [_g("1", 1.0, 1.8, 0.0, ""), _g("2", 1.26, 1.8, 1.0, "1", 1.2),
            _g("3", 1.52, 1.8, 1.0, "2"), _g("4", 1.8, 2.6, 1.0, "3"),
            _g("5", 2.0, 2.6, 0.0, "4", 1.3), _g("6", 2.6, 3.4, 0.0, "5")]
    out = payload_generation(gens)
    assert _ids(out, "switch") == [1.26, 2.0]
    assert _ids(out, "switch_settling") == [1.52]
    assert _ids(out, "with_payload") == [1.8]
    assert _ids(out, "without_payload") == [1.0, 2.6]


def test_refused_trajectories_are_left_out():
    gens = [_g("1", 1.0, 1.8, 0.0, ""), dict(_g("2", 1.8, 2.6, 1.0, "1"), validation="joint")]
    out = payload_generation(gens)
    assert out["switch"]["count"] == 0 and out["without_payload"]["count"] == 1
