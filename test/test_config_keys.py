"""Every shipped node config (``<package>/config/*.yaml`` with ``ros__parameters``) is keyed by
the name of the node that reads it, names exactly the parameters that node declares, and gives
each the node's code default.

A file keyed by another name is silently ignored by ``--params-file`` (that is how
pattern_generator's former ``validation.yaml``, keyed ``pattern_generator_node``, documented
defaults nobody read); a misspelt parameter is ignored the same way; a default changed in the
code alone leaves the file documenting the old one. Each node is built in-process from its
class, without the file, and its declared parameters are compared with the file's.
"""

import glob
import importlib
import math
import os

import pytest
import rclpy
import yaml
from rclpy.context import Context

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: (package, file) -> (module, node class, constructor parameter overrides).
NODES = {
    ("footprint_planner", "footprint_planner.yaml"):
        ("footprint_planner.node", "FootprintPlannerNode", {}),
    ("footprint_planner", "joy_teleop.yaml"):
        ("footprint_planner.joy_teleop_node", "JoyTeleopNode", {}),
    ("footprint_planner", "teleop_keyboard.yaml"):
        ("footprint_planner.teleop_keyboard_node", "TeleopKeyboardNode", {}),
    ("pattern_generator", "pattern_generator.yaml"):
        ("pattern_generator.node", "PatternGeneratorNode", {}),
    ("trajectory_manager", "trajectory_manager.yaml"):
        ("trajectory_manager.node", "TrajectoryManagerNode", {}),
    ("trajectory_manager", "recorder.yaml"):
        ("trajectory_manager.recorder_node", "RecorderNode", None),
    ("h7_sim_bridge", "h7_sim_bridge.yaml"):
        ("h7_sim_bridge.node", "SimBridgeNode", {}),
    # The live server binds its port at start-up: any free one here.
    ("h7_viewer", "foxglove_server.yaml"):
        ("h7_viewer.foxglove_node", "FoxgloveServerNode", {"port": 0}),
    ("h7_viewer", "meshcat_view.yaml"):
        ("h7_viewer.meshcat_node", "MeshcatViewNode", {}),
    # The recorder with the live server: this file documents its live.* parameters, the rest
    # are the recorder's (trajectory_manager/config/recorder.yaml, checked above).
    ("h7_viewer", "live_recorder.yaml"):
        ("h7_viewer.live_recorder_node", "LiveRecorderNode", None, "live."),
}
#: Declared by rclpy itself on every node.
IMPLICIT = {"use_sim_time", "start_type_description_service"}


def node_configs():
    """(package, file name, path) of every YAML under <package>/config with ros__parameters."""
    out = []
    for path in sorted(glob.glob(os.path.join(ROOT, "*", "config", "*.yaml"))):
        with open(path) as f:
            data = yaml.safe_load(f) or {}
        if any(isinstance(v, dict) and "ros__parameters" in v for v in data.values()):
            out.append((path.split(os.sep)[-3], os.path.basename(path), path))
    return out


def flatten(tree, prefix=""):
    out = {}
    for k, v in tree.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, name + "."))
        else:
            out[name] = v
    return out


def test_every_node_config_has_a_node_here():
    found = {(pkg, name) for pkg, name, _ in node_configs()}
    assert found == set(NODES), f"configs without an entry in NODES: {found - set(NODES)}, " \
                                f"entries without a config: {set(NODES) - found}"


@pytest.fixture
def context():
    ctx = Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize("pkg,name,path", node_configs(), ids=lambda v: str(v))
def test_config_keys_and_defaults_match_the_node(pkg, name, path, context, tmp_path):
    module, cls_name, overrides, *only = NODES[(pkg, name)]
    prefix = only[0] if only else ""
    cls = getattr(importlib.import_module(module), cls_name)
    with open(path) as f:
        data = yaml.safe_load(f)
    (key,) = [k for k, v in data.items() if isinstance(v, dict) and "ros__parameters" in v]
    params = flatten(data[key]["ros__parameters"])
    from rclpy.parameter import Parameter
    kwargs = {"context": context}
    if overrides is None:   # the recorder opens its output file at start-up
        kwargs["parameter_overrides"] = [
            Parameter("output", value=str(tmp_path / "probe.mcap"))]
        if prefix == "live.":   # and the live recorder binds its port: any free one here
            kwargs["parameter_overrides"].append(Parameter("live.port", value=0))
    elif overrides:
        kwargs["parameter_overrides"] = [Parameter(k, value=v) for k, v in overrides.items()]
    node = cls(**kwargs)
    try:
        assert node.get_name() == key, f"{name} is keyed {key!r}, the node is {node.get_name()!r}"
        declared = {p for p in node._parameters if p.startswith(prefix)} - IMPLICIT
        in_file = set(params) - IMPLICIT
        assert in_file - declared == set(), f"{name}: not parameters of {key}"
        assert declared - in_file == set(), f"{name}: parameters of {key} not documented"
        skip = ({"output", "live.port"} if overrides is None else set(overrides))
        wrong = {p: (params[p], node.get_parameter(p).value) for p in in_file - skip
                 if not _same(params[p], node.get_parameter(p).value)}
        assert wrong == {}, f"{name}: file value != code default: {wrong}"
    finally:
        if hasattr(node, "close"):
            node.close()
        node.destroy_node()


def _same(a, b):
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return list(a) == list(b)
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        # (a file may round a derived default such as 20 deg in rad to 10 digits)
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    return a == b
