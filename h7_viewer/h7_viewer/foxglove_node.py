"""The live Foxglove server: the walking topics, /tf, the URDF and markers over WebSocket.

What foxglove_bridge does for a C++ ROS system, in Python with ``foxglove-sdk``: a Foxglove
app connected to ``ws://<host>:8765`` sees

- the walking topics (``LiveConfig.topics``), forwarded as the CDR bytes that arrive (raw
  subscriptions, nothing re-encoded), each channel with its ros2msg schema, at most
  ``max_rate`` per topic in message time (50 Hz: a screen shows no more, and every forwarded
  message costs the machine that runs the simulation);
- ``/tf``, ``/tf_static``, ``/robot_description`` and ``/walking/markers``, derived by
  ``trajectory_manager.scene`` exactly as the recorder writes them into the bag.

Message times are simulated time: ``header.stamp`` where there is one, else the latest stamp
received (live.MessageClock; the node subscribes to no /clock). Work is only done for
channels a client subscribes to: with nobody connected the node only deserializes the scene's
inputs. Latched topics are sent again to every new subscriber.

Run: ``python -m h7_viewer.foxglove_node --ros-args --params-file h7_viewer/config/foxglove_server.yaml``
"""

import dataclasses
import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from walking_common.node_util import ParameterGroups, run_node

from trajectory_manager import mcap_schema
from trajectory_manager import scene as scene_mod
from trajectory_manager.recorder import RecorderConfig, scene_encoders, select_topics
from trajectory_manager.recorder_errors import RecorderError
from walking_common.messages import message_class

from .live import LiveConfig, MessageClock
from .live_server import LiveServer

NODE_NAME = "foxglove_server"
LOG_THROTTLE_S = 5.0
#: The parameters (fixed at start): LiveConfig's fields and its scene's, unprefixed.
PARAMETER_GROUPS = {"": LiveConfig, "scene_params": ("", scene_mod.SceneParams)}


class FoxgloveServerNode(Node):
    """Serves the live topics over the Foxglove WebSocket protocol; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        groups = ParameterGroups(self, PARAMETER_GROUPS, None).build()
        self.config = dataclasses.replace(groups[""], scene_params=groups["scene_params"])
        self.live = LiveServer(self.config)
        self._types = {}         # topic -> type name
        self._classes = {}       # scene input topic -> message class
        self._subscriptions_by_topic = {}
        self._skipped = set()
        self._encoders = {}
        self._message_clock = MessageClock()
        self.scene = None
        if self.config.scene:
            self.scene = scene_mod.h7_scene(self.config.scene_params)
            self._encoders = scene_encoders()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.config.discovery_period, self._discover, clock=steady)
        self.create_timer(self.config.latch_period, self.live.send_latched, clock=steady)
        self.get_logger().info(
            f"Foxglove WebSocket server on ws://{self.config.host}:{self.live.port} "
            f"({len(self.config.topics)} topics"
            f"{' + /tf, /tf_static, /robot_description, /walking/markers' if self.scene else ''})")
        self._discover()

    def _discover(self):
        try:
            graph = self.get_topic_names_and_types()
        except Exception as e:  # noqa: BLE001 - the context is going down
            self.get_logger().debug(f"graph query failed: {e}")
            return
        wanted = RecorderConfig(topics=self.config.topics)
        for topic, type_name in select_topics(
                graph, wanted, set(self._subscriptions_by_topic) | self._skipped):
            self._subscribe(topic, type_name)

    def _subscribe(self, topic, type_name):
        infos = self.get_publishers_info_by_topic(topic)
        if not infos:
            return
        try:
            cls = message_class(type_name)
            self.live.channel(topic, type_name)
            self._types[topic] = mcap_schema.full_type_name(type_name)
        except (RecorderError, ImportError, AttributeError, ValueError) as e:
            self._skipped.add(topic)
            self.get_logger().warning(f"not serving {topic} [{type_name}]: {e}")
            return
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                      for i in infos)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=self.config.queue_depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
        if topic in scene_mod.INPUT_TOPICS:
            self._classes[topic] = cls
        self._subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic: self._on_message(t, data), qos, raw=True)
        self.get_logger().info(f"serving {topic} [{type_name}]")

    def _on_message(self, topic, data):
        type_name = self._types[topic]
        stamp = self._message_clock.log_time(type_name, data)
        self.live.message(topic, type_name, data, stamp)
        if self.scene is None or topic not in self._classes:
            return
        if not self.scene.wants(topic, mcap_schema.header_stamp_ns(data)):
            return
        try:
            derived = self.scene.feed(topic, deserialize_message(data, self._classes[topic]))
        except Exception as e:  # noqa: BLE001 - a bad message must not stop the server
            self.get_logger().error(f"scene: cannot use a {topic} message: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        for d in derived:
            if self.live.wants_derived(d.topic):
                self.live.derived(d.topic, scene_mod.DERIVED_TOPICS[d.topic],
                                  self._encoders[d.topic](d.message), d.time_ns)

    def close(self):
        self.live.close()


def main(args=None):
    return run_node(FoxgloveServerNode, args, name=NODE_NAME, close=FoxgloveServerNode.close,
                    startup_errors=(RecorderError, OSError, RuntimeError))


if __name__ == "__main__":
    sys.exit(main())
