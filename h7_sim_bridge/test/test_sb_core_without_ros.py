"""The core's exceptions. (That every core module imports without rclpy is checked for every
package, walking its modules, by test/test_cores_without_ros.py.)"""


def test_exception_hierarchy():
    from h7_sim_bridge import errors

    for name in ("InvalidReference", "InvalidPayload", "UnknownLink", "BackendClosed",
                 "InvalidConfig"):
        assert issubclass(getattr(errors, name), errors.SimBridgeError)
    assert str(errors.UnknownLink("link 'x' unknown")) == "link 'x' unknown"
