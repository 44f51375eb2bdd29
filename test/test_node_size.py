"""Node modules stay thin (issue 13): every node module of every package, found by the naming
rule of test_cores_without_ros (``node``, ``*_node``), is at most NODE_LINES lines; the logic
belongs in the ROS-free cores, where unit tests reach it without DDS."""

import os

import pytest

from test_cores_without_ros import PACKAGES, ROOT

NODE_LINES = 250


def node_modules():
    for package in PACKAGES:
        folder = os.path.join(ROOT, package, package)
        for name in sorted(os.listdir(folder)):
            stem, ext = os.path.splitext(name)
            if ext == ".py" and (stem == "node" or stem.endswith("_node")):
                yield os.path.join(package, package, name)


def test_there_are_node_modules_to_check():
    assert len(list(node_modules())) >= 9


@pytest.mark.parametrize("path", list(node_modules()))
def test_a_node_module_is_thin(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        lines = sum(1 for _ in f)
    assert lines <= NODE_LINES, f"{path}: {lines} lines; move its logic into a core module"
