"""config/footprint_planner.yaml agrees with the dataclass defaults; groups build and validate."""

import pytest

from walking_common.parameters import build_group, declarations

from footprint_planner.config import PLANNER_GROUPS, config_path, load_node_parameters
from footprint_planner.errors import InvalidParameter
from footprint_planner.limits import StepLimits
from footprint_planner.teleop_joy import JoyLimits, JoyMapping
from footprint_planner.teleop_keys import KeyboardSettings


def test_fp_yaml_matches_code_defaults():
    values = load_node_parameters(config_path("footprint_planner.yaml"), "footprint_planner_node")
    assert values.pop("use_sim_time") is True
    assert values == pytest.approx(declarations(PLANNER_GROUPS))


@pytest.mark.parametrize("yaml_name,node_name,groups", [
    ("teleop_keyboard.yaml", "teleop_keyboard", {"": KeyboardSettings}),
    ("joy_teleop.yaml", "joy_teleop", {"mapping": JoyMapping, "limits": JoyLimits}),
])
def test_fp_teleop_yaml_matches_code_defaults(yaml_name, node_name, groups):
    values = load_node_parameters(config_path(yaml_name), node_name)
    assert values.pop("use_sim_time") is False
    assert values == pytest.approx(declarations(groups))


def test_fp_build_group():
    lim = build_group("step_limits", StepLimits, {"step_limits.reach_radius": 0.3, "other": 1})
    assert lim.reach_radius == 0.3 and lim.min_sole_gap == StepLimits().min_sole_gap
    with pytest.raises(InvalidParameter, match="reach_radius"):
        build_group("step_limits", StepLimits, {"step_limits.reach_radius": -1.0})
