"""Each package imports only what its package.xml declares.

The imports of every module of a package (its tests aside) are parsed with ``ast``; every
top-level module that is not the standard library or the package itself must map, through
IMPORT_KEYS, to an ``exec_depend`` (or ``depend``) of the package's package.xml. An import
inside a ``try`` whose handler catches ImportError is optional (a fallback exists) and is not
required. Keys without a rosdep entry in ros/rosdistro are ``*-pip`` keys of this project's rosdep
source, ``rosdep/h7_walking.yaml`` (README "Packages"); a test checks that file lists every
one of them.
"""

import ast
import os
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml

from test_cores_without_ros import PACKAGES, ROOT

#: import name -> package.xml key (rosdep key, or a workspace package of the same name).
IMPORT_KEYS = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "scipy": "python3-scipy",
    "matplotlib": "python3-matplotlib",
    "PIL": "python3-pil",
    "websockets": "python3-websockets",
    "pinocchio": "pinocchio",
    "pybullet": "python3-pybullet-pip",
    "fcl": "python3-fcl-pip",
    "mcap": "python3-mcap-pip",
    "mcap_ros2": "python3-mcap-ros2-pip",
    "meshcat": "python3-meshcat-pip",
    "foxglove": "python3-foxglove-sdk-pip",
}
ROS_PACKAGES = {"rclpy", "builtin_interfaces", "rcl_interfaces", "ament_index_python",
                "rosgraph_msgs", "std_msgs", "geometry_msgs", "sensor_msgs", "nav_msgs",
                "trajectory_msgs", "diagnostic_msgs", "visualization_msgs", "tf2_msgs",
                "std_srvs"}
ROSDEP_FILE = os.path.join(ROOT, "rosdep", "h7_walking.yaml")
#: ``*-pip`` keys that ros/rosdistro's python.yaml has already.
UPSTREAM_PIP_KEYS = {"python3-pybullet-pip"}


def _catches_import_error(handler):
    names = {"ImportError", "ModuleNotFoundError", "Exception"}
    t = handler.type
    if t is None:
        return True
    elts = t.elts if isinstance(t, ast.Tuple) else [t]
    return any(isinstance(e, ast.Name) and e.id in names for e in elts)


def required_imports(source):
    """Top-level module names ``source`` imports outside optional (try/except ImportError)
    blocks."""
    tree = ast.parse(source)
    optional = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(_catches_import_error(h) for h in node.handlers):
            for stmt in node.body:
                optional.update(id(n) for n in ast.walk(stmt))
    found = set()
    for node in ast.walk(tree):
        if id(node) in optional:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def package_imports(package):
    """{module name: set of files} of the package's code (tests excluded)."""
    out = {}
    top = os.path.join(ROOT, package, package)
    for dirpath, _, files in os.walk(top):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    for name in required_imports(fh.read()):
                        out.setdefault(name, set()).add(os.path.relpath(path, ROOT))
    return out


def declared(package):
    root = ET.parse(os.path.join(ROOT, package, "package.xml")).getroot()
    return {e.text.strip() for e in root if e.tag in ("exec_depend", "depend") and e.text}


def key_of(module):
    if module in PACKAGES or module in ROS_PACKAGES:
        return module
    return IMPORT_KEYS.get(module)


@pytest.mark.parametrize("package", PACKAGES)
def test_package_imports_only_what_its_package_xml_declares(package):
    deps = declared(package)
    missing, unknown = [], []
    for module, files in sorted(package_imports(package).items()):
        if module in sys.stdlib_module_names or module == package:
            continue
        key = key_of(module)
        if key is None:
            unknown.append(f"{module} ({', '.join(sorted(files))})")
        elif key not in deps:
            missing.append(f"{key} for {module} ({', '.join(sorted(files))})")
    assert not unknown, f"{package}: imports with no known key: {unknown}"
    assert not missing, f"{package}/package.xml does not declare {missing}"


def test_the_parser_sees_required_and_optional_imports():
    src = ("import numpy as np\nfrom scipy.linalg import solve\nfrom . import x\n"
           "try:\n    import zstandard\nexcept ImportError:\n    zstandard = None\n"
           "def f():\n    import pybullet\n")
    assert required_imports(src) == {"numpy", "scipy", "pybullet"}


def test_every_pip_key_is_in_the_project_rosdep_source():
    with open(ROSDEP_FILE, encoding="utf-8") as f:
        rules = yaml.safe_load(f)
    pip_keys = {k for k in IMPORT_KEYS.values() if k.endswith("-pip")} - UPSTREAM_PIP_KEYS
    assert pip_keys <= set(rules), sorted(pip_keys - set(rules))
    for key in pip_keys:
        for platform in ("debian", "ubuntu"):
            assert rules[key][platform]["pip"]["packages"], (key, platform)
