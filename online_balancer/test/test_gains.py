"""BalancerGains: the shipped YAML is the code's defaults; bad values are refused."""

import dataclasses
import os

import pytest
import yaml

from online_balancer import BalancerGains, InvalidGains

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config", "online_balancer.yaml")


def test_yaml_documents_exactly_the_code_defaults():
    with open(CONFIG) as f:
        params = yaml.safe_load(f)["gains"]
    defaults = {f.name: f.default for f in dataclasses.fields(BalancerGains)}
    assert params == defaults


def test_sim_bridge_yaml_declares_the_same_balancer_defaults():
    path = os.path.join(os.path.dirname(__file__), "..", "..", "h7_sim_bridge", "config",
                        "h7_sim_bridge.yaml")
    with open(path) as f:
        params = yaml.safe_load(f)["h7_sim_bridge"]["ros__parameters"]["balancer"]
    # The simulated robot switches it on or off itself; every gain is the core's.
    params.pop("enabled")
    assert params == {f.name: f.default for f in dataclasses.fields(BalancerGains)
                      if f.name != "enabled"}


@pytest.mark.parametrize("field,value", [("dcm_gain", -1.0), ("damping_gain", float("nan")),
                                         ("com_height", 0.0), ("posture_limit", "a"),
                                         ("enabled", 1), ("force_leak_time", 0.0),
                                         ("push_ramp", 0.0)])
def test_bad_gain_is_refused_with_its_value(field, value):
    with pytest.raises(InvalidGains, match=field):
        BalancerGains(**{field: value})


def test_a_push_lifts_the_latency_scaling_of_the_foot_damping():
    """Near the plan a delayed robot's foot damping keeps the latency-scaled gain; from
    push_dcm_error on either axis the scaling goes, linearly over push_ramp, to the whole
    gain. A robot without servo latency has the whole gain throughout."""
    g = BalancerGains(servo_latency=0.01)
    scaled = g.damping_gain / (1.0 + 0.01 / g.damping_latency)
    assert g.damping_gain_at([0.0, 0.0]) == pytest.approx(scaled)
    assert g.damping_gain_at([0.0, -g.push_dcm_error]) == pytest.approx(scaled)
    half = g.damping_gain / (1.0 + 0.5 * 0.01 / g.damping_latency)
    assert g.damping_gain_at([g.push_dcm_error + g.push_ramp / 2, 0.0]) == pytest.approx(half)
    for far in ([0.0, g.push_dcm_error + g.push_ramp], [-1.0, 0.3]):
        assert g.damping_gain_at(far) == pytest.approx(g.damping_gain)
    exact = BalancerGains()
    for e in ([0.0, 0.0], [0.05, 0.0], [0.0, 1.0]):
        assert exact.damping_gain_at(e) == pytest.approx(exact.damping_gain)
