"""The recorder with the live Foxglove server in its process: one node takes every message
once, writes the bag and serves the walking topics, ``/tf``, the URDF and the markers.

``trajectory_manager.recorder_node.RecorderNode`` already subscribes to the walking topics and
derives the scene (``/tf``, ``/tf_static``, ``/robot_description``, ``/walking/markers``) for
the bag. A separate server node (``foxglove_node``) takes the same 200 Hz state topics again,
in Python, and derives the scene a second time: on a 2-core machine in lockstep that slowed
the simulation by about a fifth (``bench/live_overhead.py``). Here the server is a tap of the
recorder (``RecorderNode.add_tap``): it forwards the bytes the recorder received, with the
bag's log times, and the scene messages the recorder encoded; its own work is the forwarding
(at most ``live.max_rate`` per topic, only to subscribed clients).

Parameters: the recorder's (``trajectory_manager/config/recorder.yaml``) and ``live.*``
(``config/live_recorder.yaml``, defaults ``live.LiveConfig``): ``live.host``, ``live.port``,
``live.topics`` (a subset of what is recorded), ``live.max_rate``, ``live.latch_period``.
The demo runs it as its recorder with ``--live``.

Run: ``python -m h7_viewer.live_recorder_node --ros-args --params-file
trajectory_manager/config/recorder.yaml --params-file h7_viewer/config/live_recorder.yaml``
"""

import dataclasses
import sys

from rclpy.clock import Clock, ClockType
from walking_common.node_util import ParameterGroups, run_node

from trajectory_manager.recorder_errors import RecorderError
from trajectory_manager.recorder_node import RecorderNode

from .live import LiveConfig
from .live_server import LiveServer

NODE_NAME = "recorder"
#: The live.* parameters (fixed at start), read into LiveConfig's fields of the same names.
LIVE_GROUPS = {"live": ("live", LiveConfig, ("host", "port", "topics", "max_rate",
                                             "latch_period"))}


class LiveRecorderNode(RecorderNode):
    """RecorderNode plus a LiveServer fed by it; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        live = ParameterGroups(self, LIVE_GROUPS, None).build()["live"]
        # The recorder derives the scene; the server only forwards what it encoded.
        self.live_config = dataclasses.replace(live, scene=self.scene is not None)
        unrecorded = [t for t in self.live_config.topics if t not in self.config.topics
                      and not self.config.all_topics]
        if unrecorded:
            self.get_logger().warning(f"live.topics not recorded, so not served: {unrecorded}")
        try:
            self.live = LiveServer(self.live_config)
        except Exception:
            self.close()     # the bag is already open: finish it before failing
            raise
        self.add_tap(self.live)
        self.create_timer(self.live_config.latch_period, self.live.send_latched,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"Foxglove WebSocket server on ws://{self.live_config.host}:{self.live.port} "
            f"({len(self.live_config.topics)} topics"
            f"{' + /tf, /tf_static, /robot_description, /walking/markers' if self.scene else ''})")

    def close(self):
        live = getattr(self, "live", None)
        if live is not None:
            live.close()
            self.live = None
        super().close()


def main(args=None):
    return run_node(LiveRecorderNode, args, name=NODE_NAME, close=LiveRecorderNode.close,
                    params=("h7_viewer", "live_recorder.yaml"),
                    startup_errors=(RecorderError, OSError, RuntimeError))


if __name__ == "__main__":
    sys.exit(main())
