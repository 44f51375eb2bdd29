"""One way to declare, build and validate a node's parameters (ROS-free).

A node's parameters are the fields of its dataclass **groups**, ``{key: cls}``,
``{key: (prefix, cls)}`` or ``{key: (prefix, cls, field names)}`` (only those fields), where
``cls`` may also be an instance whose values are the defaults: field ``f`` of a group with
prefix ``p`` is the ROS parameter ``p.f`` (just ``f`` when ``p`` is ``""``), and its default
is the field's default, so the dataclass is the single place a default is written (each
package's ``config/*.yaml`` documents the same values, and ``test/test_config_keys.py`` holds
the two together). With a plain ``cls`` the prefix is the key. Several flat groups may name
the same field (the trajectory manager's ``tick``): they then share one parameter, which must
have one default.

Only fields whose default is a bool, int, float, str or a tuple/list of them are parameters;
a nested dataclass (e.g. ``LiveConfig.scene_params``) is not, nor a field whose metadata says
``{"parameter": False}`` (a setting only code may change).

``declarations(groups)`` gives every name with its default (tuples as lists: ROS parameters are
arrays); ``build(groups, values)`` checks every value's type against its default's, turns
ints into floats and lists into tuples, builds each group and calls its ``validate()`` where it
has one. A bad value raises :class:`InvalidParameter` (a ValueError) naming the parameter, or
the group's own error from its validation; the node's ``ParameterGroups``
(``walking_common.node_util``) refuses the change with that reason.
"""

import dataclasses
import math

SCALARS = (bool, int, float, str)


class InvalidParameter(ValueError):
    """A parameter value of the wrong type, or not finite."""

    def __init__(self, name, value, requirement):
        self.name, self.value = str(name), value
        super().__init__(f"parameter {name}={value!r}: must be {requirement}")


def parameter_name(prefix, field_name):
    return f"{prefix}.{field_name}" if prefix else field_name


def _group(key, spec):
    """(prefix, cls, field names or None) of one group spec."""
    if not isinstance(spec, tuple):
        return key, spec, None
    prefix, cls, *only = spec
    return prefix, cls, (tuple(only[0]) if only else None)


def is_parameter_default(value):
    """True for a default a ROS parameter can hold (a scalar, or a sequence of scalars)."""
    if isinstance(value, (tuple, list)):
        return all(isinstance(v, SCALARS) for v in value)
    return isinstance(value, SCALARS)


def _defaults(cls):
    return cls() if isinstance(cls, type) else cls


def parameter_fields(cls, only=None):
    """[(field name, default)] of the fields of dataclass ``cls`` (a class or an instance
    holding the defaults) that are parameters (of those named in ``only``, when given)."""
    defaults = _defaults(cls)
    out = []
    for f in dataclasses.fields(cls):
        value = getattr(defaults, f.name)
        if f.init and f.metadata.get("parameter", True) and is_parameter_default(value) and (
                only is None or f.name in only):
            out.append((f.name, value))
    if only is not None and len(out) != len(only):
        raise ValueError(f"{type(defaults).__name__} has no parameter field of the names "
                         f"{sorted(set(only) - {n for n, _ in out})}")
    return out


def declarations(groups):
    """Dict parameter name -> default (a list for a sequence) over every group."""
    out = {}
    for key, spec in groups.items():
        prefix, cls, only = _group(key, spec)
        for field_name, default in parameter_fields(cls, only):
            name = parameter_name(prefix, field_name)
            value = list(default) if isinstance(default, tuple) else default
            if name in out and out[name] != value:
                raise ValueError(f"parameter {name} has two defaults: {out[name]!r}, {value!r}")
            out[name] = value
    return out


def checked_value(name, value, default):
    """``value`` of parameter ``name`` in the type of ``default`` (raises InvalidParameter)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InvalidParameter(name, value, "true or false")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise InvalidParameter(name, value, "an integer")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InvalidParameter(name, value, "a number")
        if not math.isfinite(value):
            raise InvalidParameter(name, value, "finite")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise InvalidParameter(name, value, "a string")
        return value
    if isinstance(value, (tuple, list)):
        return tuple(value)
    if value is None:      # an empty array parameter reads back as None in some rclpy paths
        return ()
    raise InvalidParameter(name, value, "an array")


def build_group(key, spec, values):
    """The dataclass of one group from ``values`` (dict name -> value; missing names keep
    their defaults), validated."""
    prefix, cls, only = _group(key, spec)
    kwargs = {}
    for field_name, default in parameter_fields(cls, only):
        name = parameter_name(prefix, field_name)
        if name in values:
            kwargs[field_name] = checked_value(name, values[name], default)
    try:
        group = dataclasses.replace(_defaults(cls), **kwargs)
    except TypeError as exc:
        raise InvalidParameter(prefix or type(_defaults(cls)).__name__, kwargs,
                               str(exc)) from exc
    validate = getattr(group, "validate", None)
    if callable(validate):
        out = validate()
        group = group if out is None else out
    return group


def build(groups, values):
    """Dict key -> validated dataclass for every group (see the module docstring)."""
    return {key: build_group(key, spec, values) for key, spec in groups.items()}
