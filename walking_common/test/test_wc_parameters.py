"""walking_common.parameters (no ROS) and ParameterGroups on a real rclpy node: names and
defaults come from the dataclasses, values are type-checked, groups validate, a refused
change leaves the node's parameters as they were."""

import dataclasses

import pytest

from walking_common.parameters import (InvalidParameter, build, build_group, checked_value,
                                       declarations, parameter_fields)


class OutOfRange(Exception):
    pass


@dataclasses.dataclass(frozen=True)
class Gains:
    gain: float = 0.5
    steps: int = 3
    enabled: bool = True
    frame: str = "odom"
    topics: tuple = ("/a", "/b")
    hidden: tuple = dataclasses.field(default=("x",), metadata={"parameter": False})
    nested: object = None

    def validate(self):
        if not 0.0 <= self.gain <= 1.0:
            raise OutOfRange(f"gain {self.gain} outside [0, 1]")
        return self


@dataclasses.dataclass(frozen=True)
class Flat:
    tick: float = 0.001
    period: float = 0.2


@dataclasses.dataclass(frozen=True)
class FlatToo:
    tick: float = 0.001
    name: str = "n"


def test_declarations_name_every_parameter_field_with_its_default():
    d = declarations({"gains": Gains, "": Flat})
    assert d == {"gains.gain": 0.5, "gains.steps": 3, "gains.enabled": True,
                 "gains.frame": "odom", "gains.topics": ["/a", "/b"], "tick": 0.001,
                 "period": 0.2}
    assert [n for n, _ in parameter_fields(Gains)] == ["gain", "steps", "enabled", "frame",
                                                       "topics"]


def test_flat_groups_share_a_field_of_one_default_and_refuse_two():
    d = declarations({"flat": ("", Flat), "too": ("", FlatToo)})
    assert d["tick"] == 0.001 and set(d) == {"tick", "period", "name"}

    @dataclasses.dataclass(frozen=True)
    class Other:
        tick: float = 0.002

    with pytest.raises(ValueError, match="tick"):
        declarations({"flat": ("", Flat), "other": ("", Other)})
    groups = build({"flat": ("", Flat), "too": ("", FlatToo)}, {"tick": 0.005})
    assert groups["flat"].tick == groups["too"].tick == 0.005


def test_build_converts_ints_and_lists_and_keeps_missing_defaults():
    g = build({"gains": Gains}, {"gains.gain": 1, "gains.topics": ["/c"], "other": 7})["gains"]
    assert g.gain == 1.0 and isinstance(g.gain, float)
    assert g.topics == ("/c",) and g.steps == 3 and g.hidden == ("x",)


@pytest.mark.parametrize("name,value", [
    ("gains.gain", "0.5"), ("gains.gain", True), ("gains.gain", float("nan")),
    ("gains.gain", float("inf")), ("gains.steps", 2.5), ("gains.steps", False),
    ("gains.enabled", 1), ("gains.frame", 3),
])
def test_a_value_of_the_wrong_type_is_refused_by_name(name, value):
    with pytest.raises(InvalidParameter, match=name.replace(".", r"\.")):
        build({"gains": Gains}, {name: value})


def test_the_group_validation_runs():
    with pytest.raises(OutOfRange, match="gain 2.0"):
        build_group("gains", Gains, {"gains.gain": 2.0})


def test_checked_value_of_an_empty_array():
    assert checked_value("t", None, ("a",)) == ()
    assert checked_value("t", [], ("a",)) == ()


def test_parameter_groups_on_a_node():
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from walking_common.node_util import ParameterGroups

    ctx = Context()
    rclpy.init(context=ctx)
    try:
        node = Node("parameter_groups_probe", context=ctx,
                    parameter_overrides=[Parameter("gains.gain", value=0.25)])
        applied = []

        def apply(groups):
            if groups[""].period > 1.0:
                raise ValueError("period above 1 s")
            applied.append(groups)

        params = ParameterGroups(node, {"gains": Gains, "": Flat}, apply,
                                 read_only=("tick",), errors=(OutOfRange,))
        assert params.build()["gains"].gain == 0.25      # the override, not the default
        assert node.get_parameter("gains.topics").value == ["/a", "/b"]

        ok = node.set_parameters([Parameter("gains.gain", value=0.75)])[0]
        assert ok.successful and applied[-1]["gains"].gain == 0.75
        for bad, why in [(Parameter("gains.gain", value=3.0), "gain 3.0"),
                         (Parameter("period", value=2.0), "period above"),
                         (Parameter("tick", value=0.002), "fixed at start")]:
            result = node.set_parameters([bad])[0]
            assert not result.successful and why in result.reason, result.reason
        assert node.get_parameter("gains.gain").value == 0.75
        assert node.get_parameter("tick").value == 0.001 and len(applied) == 1
        # unchanged read-only values pass
        assert node.set_parameters([Parameter("tick", value=0.001)])[0].successful
        # a float parameter takes an integer as that float; another type is refused by name
        assert node.set_parameters([Parameter("gains.gain", value=1)])[0].successful
        assert applied[-1]["gains"].gain == 1.0 and isinstance(applied[-1]["gains"].gain, float)
        result = node.set_parameters([Parameter("gains.gain", value="high")])[0]
        assert not result.successful and "gains.gain" in result.reason, result.reason
        node.destroy_node()
        node = Node("parameter_groups_int_override", context=ctx,
                    parameter_overrides=[Parameter("gains.gain", value=1)])
        params = ParameterGroups(node, {"gains": Gains, "": Flat}, apply)
        assert params.build()["gains"].gain == 1.0
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
