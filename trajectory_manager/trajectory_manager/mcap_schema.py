"""ROS 2 message definitions as MCAP ``ros2msg`` schemas (ROS-free).

The ``ros2msg`` schema encoding (the one rosbag2 writes) is the type's own ``.msg`` text followed,
for each type it depends on (recursively, each once), by a line of 80 ``=``, a line
``MSG: pkg/Name`` and that type's ``.msg`` text. The texts come from the installed message
packages' ``share/<pkg>/msg/<Name>.msg`` files, found under the prefixes in
``AMENT_PREFIX_PATH`` and the venv's ``sys.prefix``.
"""

import functools
import os
import re
import struct
import sys

from .recorder_errors import UnknownMessageType

SCHEMA_ENCODING = "ros2msg"
DELIMITER = "=" * 80

# Built-in field types of the .msg language (no definition file of their own).
PRIMITIVE_TYPES = frozenset(
    (
        "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
        "int32", "uint32", "int64", "uint64", "string", "wstring",
    )
)
_NAME = r"[A-Za-z][A-Za-z0-9_]*"

#: Definitions carried here for message packages that have no PyPI wheel (used only when no
#: installed ``.msg`` file is found). tf2_msgs/TFMessage is upstream's text (ros2/geometry2).
BUNDLED_MSG_TEXTS = {
    ("tf2_msgs", "TFMessage"): "geometry_msgs/TransformStamped[] transforms\n",
}
_TYPE_RE = re.compile(rf"^({_NAME})/(?:({_NAME})/)?({_NAME})$")


def split_type_name(type_name):
    """``'pkg/msg/Name'`` or ``'pkg/Name'`` -> ``('pkg', 'Name')``.

    Raises UnknownMessageType for anything else (services, actions, malformed names).
    """
    match = _TYPE_RE.match(str(type_name).strip())
    if match is None:
        raise UnknownMessageType(type_name, "expected 'pkg/msg/Name' or 'pkg/Name'")
    pkg, interface, name = match.groups()
    if interface not in (None, "msg"):
        raise UnknownMessageType(type_name, f"only messages are supported, not {interface!r}")
    return pkg, name


def full_type_name(type_name):
    """The rosbag2 spelling of a message type: ``'pkg/msg/Name'``."""
    pkg, name = split_type_name(type_name)
    return f"{pkg}/msg/{name}"


def share_prefixes():
    """Install prefixes searched for ``share/<pkg>/msg`` (AMENT_PREFIX_PATH first, then venv)."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for p in (sys.prefix, sys.base_prefix):
        if p not in prefixes:
            prefixes.append(p)
    return prefixes


@functools.lru_cache(maxsize=None)
def msg_file(pkg, name):
    """Path of the installed ``<pkg>/msg/<name>.msg``; UnknownMessageType if none is found."""
    tried = []
    for prefix in share_prefixes():
        path = os.path.join(prefix, "share", pkg, "msg", name + ".msg")
        tried.append(path)
        if os.path.isfile(path):
            return path
    # Last resort: the Python package's own location (some wheels install share/ beside it).
    try:
        module = __import__(pkg)
        here = os.path.dirname(os.path.abspath(module.__file__))
        for up in (here, os.path.dirname(here)):
            path = os.path.join(up, "share", pkg, "msg", name + ".msg")
            tried.append(path)
            if os.path.isfile(path):
                return path
    except ImportError:
        pass
    raise UnknownMessageType(f"{pkg}/msg/{name}", f"no .msg file (looked at {tried[:3]}...)")


@functools.lru_cache(maxsize=None)
def msg_text(pkg, name):
    """The raw text of ``<pkg>/msg/<name>.msg`` (installed, else BUNDLED_MSG_TEXTS)."""
    try:
        path = msg_file(pkg, name)
    except UnknownMessageType:
        if (pkg, name) in BUNDLED_MSG_TEXTS:
            return BUNDLED_MSG_TEXTS[(pkg, name)]
        raise
    with open(path, encoding="utf-8") as f:
        return f.read()


@functools.lru_cache(maxsize=None)
def starts_with_header(type_name):
    """True if the type's first field is a ``std_msgs/Header`` (its CDR starts with the stamp).

    False for types whose definition is not found.
    """
    try:
        pkg, name = split_type_name(type_name)
        text = msg_text(pkg, name)
    except UnknownMessageType:
        return False
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) >= 2 and "=" in line:
            continue  # a constant comes before any field and takes no space in the message
        return parts[0] in ("std_msgs/Header", "Header")
    return False


def header_stamp_ns(data):
    """``header.stamp`` [ns] of a CDR message that starts with a Header; None if unreadable.

    The CDR stream is a 4-byte encapsulation header (byte 1: 0/2 big-, 1/3 little-endian) and
    then ``int32 sec``, ``uint32 nanosec``.
    """
    if len(data) < 12:
        return None
    order = "<" if data[1] in (1, 3) else ">"
    sec, nanosec = struct.unpack_from(order + "iI", data, 4)
    if sec < 0 or nanosec >= 1_000_000_000:
        return None
    return sec * 1_000_000_000 + nanosec


def _base_field_type(token):
    """Field type token without array / bound suffixes: ``'Point[<=3]'`` -> ``'Point'``."""
    token = token.split("[", 1)[0]
    return token.split("<=", 1)[0]


def field_dependencies(text, pkg):
    """Message types a ``.msg`` text uses, as sorted ``'pkg/Name'`` strings.

    Comments and constants (``TYPE NAME=value``) are skipped; a type without a package refers to
    ``pkg`` (the file's own package), ``Header`` alone to ``std_msgs/Header`` (ROS 1 habit that
    rosidl still accepts).
    """
    deps = set()
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split(None, 1)
        if len(parts) < 2:
            continue
        type_token, rest = parts
        if "=" in rest.split(None, 1)[0] or re.match(rf"^{_NAME}\s*=", rest):
            continue  # a constant: its type is always primitive
        base = _base_field_type(type_token)
        if base in PRIMITIVE_TYPES:
            continue
        if "/" in base:
            dep_pkg, dep_name = split_type_name(base)
        elif base == "Header":
            dep_pkg, dep_name = "std_msgs", "Header"
        else:
            dep_pkg, dep_name = pkg, base
        deps.add(f"{dep_pkg}/{dep_name}")
    return sorted(deps)


@functools.lru_cache(maxsize=None)
def message_definition(type_name):
    """The full ``ros2msg`` schema text of a message type (its .msg plus every dependency).

    Dependencies are appended depth-first in sorted order, each once, as rosbag2 does.
    """
    pkg, name = split_type_name(type_name)
    seen = set()

    def append(dep_pkg, dep_name, depth):
        if depth > 32:
            raise UnknownMessageType(type_name, "definition nests deeper than 32 levels")
        text = msg_text(dep_pkg, dep_name)
        out = text
        for dep in field_dependencies(text, dep_pkg):
            if dep in seen:
                continue
            seen.add(dep)
            sub_pkg, sub_name = dep.split("/")
            out += f"\n{DELIMITER}\nMSG: {dep}\n" + append(sub_pkg, sub_name, depth + 1)
        return out

    return append(pkg, name, 0)
