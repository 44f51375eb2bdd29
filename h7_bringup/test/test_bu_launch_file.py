"""launch/walking.launch.py, for full ROS 2 installs: ``launch`` and ``launch_ros`` are not on
PyPI, so the file is loaded under a minimal stand-in of the names it uses, and what it asks
for is checked against the packages: every node's executable is a console script of its
package, every params file exists and is keyed by the node it configures, and the recorder's
default output is the recorder YAML's."""

import ast
import importlib.util
import os
import sys
import types

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCH_FILE = os.path.join(ROOT, "h7_bringup", "launch", "walking.launch.py")


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def _stand_in(monkeypatch):
    names = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {"DeclareLaunchArgument": _Recorded},
        "launch.conditions": {"IfCondition": _Recorded, "LaunchConfigurationEquals": _Recorded},
        "launch.substitutions": {"LaunchConfiguration": _Recorded},
        "launch_ros": {},
        "launch_ros.actions": {"Node": _Recorded},
        "ament_index_python": {},
        "ament_index_python.packages": {
            "get_package_share_directory": lambda p: os.path.join(ROOT, p)},
    }
    for name, attrs in names.items():
        mod = types.ModuleType(name)
        for k, v in attrs.items():
            setattr(mod, k, v)
        monkeypatch.setitem(sys.modules, name, mod)


def _console_scripts(package):
    tree = ast.parse(open(os.path.join(ROOT, package, "setup.py")).read())
    scripts = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and " = " in node.value:
            scripts.add(node.value.split(" = ")[0].strip())
    return scripts


@pytest.fixture
def description(monkeypatch):
    _stand_in(monkeypatch)
    spec = importlib.util.spec_from_file_location("walking_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, module.generate_launch_description()


def test_every_node_runs_an_installed_executable_with_its_own_params(description):
    module, desc = description
    entities = desc.args[0]
    nodes = [e for e in entities if "executable" in e.kwargs]
    args = {e.args[0]: e.kwargs["default_value"] for e in entities if "executable" not in e.kwargs}
    assert set(args) == {"record", "bag", "teleop"}
    started = {(n.kwargs["package"], n.kwargs["executable"]) for n in nodes}
    assert {("h7_sim_bridge", "h7_sim_bridge_node"),
            ("trajectory_manager", "trajectory_manager_node"),
            ("pattern_generator", "pattern_generator_node"),
            ("footprint_planner", "footprint_planner_node"),
            ("trajectory_manager", "recorder")} <= started
    for n in nodes:
        package, exe = n.kwargs["package"], n.kwargs["executable"]
        assert exe in _console_scripts(package), f"{package} has no executable {exe}"
        files = [p for p in n.kwargs["parameters"] if isinstance(p, str)]
        assert len(files) == 1 and os.path.isfile(files[0]), files
        with open(files[0]) as f:
            keys = set(yaml.safe_load(f))
        assert len(keys) == 1, f"{files[0]} configures {keys}"
    with open(os.path.join(ROOT, "trajectory_manager", "config", "recorder.yaml")) as f:
        recorder = yaml.safe_load(f)
    (params,) = (v["ros__parameters"] for v in recorder.values())
    assert args["bag"] == params["output"] == module.RECORDER_OUTPUT


def test_the_recorder_runs_with_the_demos_udp_only_transport(description):
    from h7_bringup.launch import RECORDER_ENV
    from h7_bringup.walking_demo import recorder_spec
    _, desc = description
    (recorder,) = [e for e in desc.args[0] if e.kwargs.get("executable") == "recorder"]
    assert recorder.kwargs["additional_env"] == RECORDER_ENV
    assert RECORDER_ENV["FASTDDS_BUILTIN_TRANSPORTS"] == "UDPv4"
    for live_port in (None, 8765):
        assert recorder_spec("bag.mcap", live_port).env == RECORDER_ENV
    walking = [e for e in desc.args[0]
               if "executable" in e.kwargs and e.kwargs["executable"] != "recorder"]
    assert walking and all("additional_env" not in e.kwargs for e in walking)


def test_the_launch_file_is_installed_with_the_package():
    setup = open(os.path.join(ROOT, "h7_bringup", "setup.py")).read()
    assert '"launch/*.launch.py"' in setup
