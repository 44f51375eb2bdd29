"""A node run by walking_common.node_util.run_node, for test_wc_node_util: argv[1] picks how it
behaves (``timer``: publishes at 1 kHz until Ctrl-C; ``bad_start``: raises a start-up error;
``broken``: raises a real error while the context is valid; ``bad_param``: declares its
parameters with ParameterGroups and is started with ``gain:=.nan``). ``close`` prints a
line."""

import dataclasses
import sys

from rclpy.node import Node
from std_msgs.msg import String

from walking_common.node_util import ParameterGroups, run_node


class StartError(Exception):
    pass


@dataclasses.dataclass(frozen=True)
class Settings:
    gain: float = 1.0


class Probe(Node):
    def __init__(self, how):
        super().__init__("spin_probe")
        if how == "bad_start":
            raise StartError("the port is in use")
        if how == "bad_param":
            ParameterGroups(self, {"": Settings}, None).build()
        self.pub = self.create_publisher(String, "/spin_probe", 10)
        self.ticks = 0
        self.create_timer(0.001, self._tick if how == "timer" else self._break)
        print("ready", flush=True)

    def _tick(self):
        self.ticks += 1
        self.pub.publish(String(data=str(self.ticks)))

    def _break(self):
        raise ValueError("a real bug")

    def close(self):
        print(f"closed after {self.ticks} ticks", flush=True)


if __name__ == "__main__":
    how = sys.argv[1]
    args = sys.argv[:1] + (["--ros-args", "-p", "gain:=.nan"] if how == "bad_param" else [])
    sys.exit(run_node(lambda: Probe(how), args, name="spin_probe", close=Probe.close,
                      startup_errors=(StartError,)))
