"""Where a package's ``config/*.yaml`` is, and the argv that makes it the node's defaults.

A package's config is looked up next to its source (a source checkout or an editable install),
then in its installed share directory (``colcon build``: ``share/<package>/config``, through
the ament index), then under ``sys.prefix/share/<package>`` (a plain pip install's data files).
No rclpy: the cores use it too.
"""

import importlib.util
import os
import sys


def package_config(package, name):
    """Path [str] of ``config/<name>`` of ``package``, or None where neither a source tree nor
    an installed share directory has it."""
    spec = importlib.util.find_spec(package)
    if spec is not None and spec.origin:
        path = os.path.join(os.path.dirname(os.path.dirname(spec.origin)), "config", name)
        if os.path.isfile(path):
            return path
    try:
        from ament_index_python.packages import get_package_share_directory

        path = os.path.join(get_package_share_directory(package), "config", name)
        if os.path.isfile(path):
            return path
    except Exception:  # noqa: BLE001 - PackageNotFoundError, or no ament index at all
        pass
    path = os.path.join(sys.prefix, "share", package, "config", name)
    return path if os.path.isfile(path) else None


def with_params_file(argv, package, name):
    """``argv`` (default ``sys.argv``) with ``--ros-args --params-file <config/name>`` in front
    of the user's ROS arguments, so the package YAML gives the defaults and the command line
    overrides them. Unchanged where the file is not found."""
    argv = list(sys.argv if argv is None else argv)
    path = package_config(package, name)
    if path is None:
        return argv
    return argv[:1] + ["--ros-args", "--params-file", path, "--"] + argv[1:]
