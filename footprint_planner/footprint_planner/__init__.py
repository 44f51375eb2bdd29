"""Footprint planner (Nishiwaki et al. 2002, section 4.2): landing positions from the desired
torso motion, limited for reachability; keyboard and joystick teleop.

The core (this package minus ``*_node.py``) is plain Python + numpy, without ROS.
"""

from .command import Command, CommandLimits, Velocity
from .errors import FootprintPlannerError, InvalidParameter, InvalidStance
from .footprint import Footprint, FootPose, Plan, Stance
from .geometry import FootGeometry
from .limits import StepLimits
from .planner import FootprintPlanner
from .timing import GaitTiming, landing_times

__all__ = [
    "Command", "CommandLimits", "FootGeometry", "FootPose", "Footprint", "FootprintPlanner",
    "FootprintPlannerError", "GaitTiming", "InvalidParameter", "InvalidStance", "Plan",
    "Stance", "StepLimits", "Velocity", "landing_times",
]
