"""Parameters of the nodes as dataclasses, and where the YAML files live (no ROS here).

A node declares one ROS parameter per dataclass field, named ``<group>.<field>`` (for example
``step_limits.reach_radius``), with the dataclass default, and builds the dataclasses back from
the values (which validate them): ``walking_common.parameters``.
"""

import dataclasses
from dataclasses import dataclass

import yaml
from walking_common.config_files import package_config

from .command import CommandLimits
from .command_track import TrackingParams
from .errors import InvalidParameter
from .limits import StepLimits
from .timing import GaitTiming

PACKAGE_NAME = "footprint_planner"


@dataclass(frozen=True)
class PlannerNodeSettings:
    """The planner node's own parameters.

    ``cmd_timeout`` [s, sim time]: dead-man; a /cmd_vel older than this counts as zero.
    ``log_throttle`` [s]: at most one log line per kind of warning in this period.
    """

    cmd_timeout: float = 1.0
    log_throttle: float = 2.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and v > 0.0 and v < float("inf")):
                raise InvalidParameter(f.name, v, "must be a finite number > 0")


#: Parameter groups of footprint_planner_node: prefix -> dataclass ('' = no prefix).
PLANNER_GROUPS = {"": PlannerNodeSettings, "step_limits": StepLimits, "timing": GaitTiming,
                  "command": CommandLimits, "tracking": TrackingParams}


def config_path(name):
    """Absolute path of ``config/<name>`` of this package, or None if it cannot be found
    (walking_common.config_files.package_config: source tree, ament index, sys.prefix)."""
    return package_config(PACKAGE_NAME, name)


def flatten(tree, prefix=""):
    """Nested dict -> dict of dotted names, as ROS flattens YAML parameters."""
    out = {}
    for key, value in tree.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out.update(flatten(value, name))
        else:
            out[name] = value
    return out


def load_node_parameters(path, node_name):
    """The flattened ``ros__parameters`` of ``node_name`` in the YAML file ``path``."""
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    return flatten(data.get(node_name, {}).get("ros__parameters", {}))
