"""The H7 walking system on a full ROS 2 install: ``ros2 launch h7_bringup walking.launch.py``.

The four walking nodes and the recorder, each with its package's YAML (which puts them on the
simulator's /clock); the recorder's DDS participant talks UDP only (h7_bringup.launch.
RECORDER_ENV), so that it cannot stall the walk if it dies. Arguments:
  record:=true|false   record an MCAP bag (trajectory_manager's recorder), default true;
  bag:=PATH            where (the recorder's ``output`` parameter), default its YAML's;
  teleop:=none|keyboard|joy
                       a teleop node for /cmd_vel (keyboard needs a terminal: run it in its
                       own with ``ros2 run footprint_planner teleop_keyboard`` instead when
                       the launch has none), default none.

The same system without ``launch`` (not on PyPI) is h7_bringup.launch.NodeGroup with
WALKING_NODES, which ``make demo`` uses.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, LaunchConfigurationEquals
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from h7_bringup.launch import RECORDER_ENV

#: (package, executable, params file in its share/config) of the walking system.
WALKING = (
    ("h7_sim_bridge", "h7_sim_bridge_node", "h7_sim_bridge.yaml"),
    ("trajectory_manager", "trajectory_manager_node", "trajectory_manager.yaml"),
    ("pattern_generator", "pattern_generator_node", "pattern_generator.yaml"),
    ("footprint_planner", "footprint_planner_node", "footprint_planner.yaml"),
)


#: The recorder YAML's default output ({date}: the recorder's start time).
RECORDER_OUTPUT = "out/bags/{date}.mcap"


def _params(package, name):
    return os.path.join(get_package_share_directory(package), "config", name)


def generate_launch_description():
    nodes = [Node(package=p, executable=e, output="screen", parameters=[_params(p, f)])
             for p, e, f in WALKING]
    nodes.append(Node(
        package="trajectory_manager", executable="recorder", output="screen",
        additional_env=RECORDER_ENV,
        parameters=[_params("trajectory_manager", "recorder.yaml"),
                    {"output": LaunchConfiguration("bag")}],
        condition=IfCondition(LaunchConfiguration("record"))))
    for teleop, exe, f in (("keyboard", "teleop_keyboard", "teleop_keyboard.yaml"),
                           ("joy", "joy_teleop", "joy_teleop.yaml")):
        nodes.append(Node(
            package="footprint_planner", executable=exe, output="screen",
            parameters=[_params("footprint_planner", f)],
            condition=LaunchConfigurationEquals("teleop", teleop)))
    return LaunchDescription([
        DeclareLaunchArgument("record", default_value="true",
                              description="record an MCAP bag"),
        DeclareLaunchArgument("bag", default_value=RECORDER_OUTPUT,
                              description="the bag's path (the recorder's output)"),
        DeclareLaunchArgument("teleop", default_value="none",
                              description="none, keyboard or joy"),
        *nodes,
    ])
