"""Where the H7 description files live.

On a colcon/ament install the files are under ``share/h7_description`` (found through the ament
index when AMENT_PREFIX_PATH is set); in the source tree or an editable pip install they sit
beside this Python package; a plain pip install puts them under ``<prefix>/share``.
"""

import os
import sys

PACKAGE_NAME = "h7_description"
_MARKER = os.path.join("urdf", "h7.urdf")


def _candidates():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    yield here
    if os.environ.get("AMENT_PREFIX_PATH"):
        try:
            from ament_index_python.packages import get_package_share_directory

            yield get_package_share_directory(PACKAGE_NAME)
        except Exception:  # noqa: BLE001 - not in the index: try the next place
            pass
    yield os.path.join(sys.prefix, "share", PACKAGE_NAME)


def share_dir():
    """Directory holding ``urdf/``, ``config/`` and ``data/`` of this package."""
    for c in _candidates():
        if os.path.isfile(os.path.join(c, _MARKER)):
            return c
    raise FileNotFoundError(f"cannot find {_MARKER} of {PACKAGE_NAME}")


def urdf_path():
    """Absolute path of the H7 URDF."""
    return os.path.join(share_dir(), _MARKER)


def config_path(name):
    """Absolute path of ``config/<name>`` (for example ``joint_limits.yaml``)."""
    return os.path.join(share_dir(), "config", name)


def data_path(name):
    """Absolute path of ``data/<name>`` (the transcribed source model)."""
    return os.path.join(share_dir(), "data", name)
