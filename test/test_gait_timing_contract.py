"""The timing and leg-length contract between the footprint planner and the pattern generator.

The planner times a step of cycle T from mid double support to mid double support and sends
only the landing times; the generator node recovers the cycles from them (``step_cycles``)
with its own double-support share. The planner limits steps with the generator's hip height
and leg length ratio. Each side keeps its own copy of these numbers (their packages do not
depend on each other), so this test fails when the copies disagree, in the code defaults or in
the shipped YAML files, and when the generator's inversion is not the planner's timing.
"""

import os

import numpy as np
import pytest
import yaml

from footprint_planner.limits import StepLimits
from footprint_planner.timing import GaitTiming, landing_times
from pattern_generator.config import GeneratorConfig
from pattern_generator.online import NodeSettings, step_cycles

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _params(package):
    with open(os.path.join(ROOT, package, "config", f"{package}.yaml"), encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    (node,) = doc.values()
    return node["ros__parameters"]


def test_double_support_share_is_the_planners_ratio():
    assert NodeSettings().double_support_share == GaitTiming().double_support_ratio
    planner, generator = _params("footprint_planner"), _params("pattern_generator")
    assert generator["double_support_share"] == planner["timing"]["double_support_ratio"]


def test_hip_height_and_leg_length_ratio_agree():
    limits, cfg = StepLimits(), GeneratorConfig()
    assert limits.nominal_hip_height == cfg.hip_height
    assert limits.leg_length_ratio == cfg.leg_length_ratio
    planner, generator = _params("footprint_planner"), _params("pattern_generator")
    gen = generator["generator"]
    assert planner["step_limits"]["nominal_hip_height"] == gen["hip_height"]
    assert planner["step_limits"]["leg_length_ratio"] == gen["leg_length_ratio"]


@pytest.mark.parametrize("durations", [[1.0, 1.0, 1.2], [0.7, 1.9, 1.2], [2.0, 0.8, 1.3]])
def test_generator_recovers_the_planners_step_cycles(durations):
    d = GaitTiming().double_support_ratio
    t2 = 12.34
    landings = landing_times(t2, np.array(durations), d)
    cycles = step_cycles([(None, t) for t in landings], t2, NodeSettings().double_support_share)
    assert cycles == pytest.approx(durations, abs=1e-9)
