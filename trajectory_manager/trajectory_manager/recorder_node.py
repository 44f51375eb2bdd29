"""The recorder node: writes the chosen topics to an MCAP bag (thin rclpy layer over BagWriter).

Subscriptions are raw (``raw=True``): rclpy hands over the serialized CDR bytes, which go into
the bag unchanged, so nothing is deserialized. A topic is subscribed when it shows up in the
graph (re-checked every ``discovery_period``), with the QoS its publishers offer (reliable /
transient-local only if every publisher offers it, as rosbag2 does), and its publishers' offered
profiles are stored for playback.

Log time = the message's ``header.stamp`` where its type starts with a Header and the stamp is
set, else the receive time; publish time = receive time, both on the node's clock (simulated
time with ``use_sim_time``, the default; 0 until the first /clock arrives).

With ``scene`` (the default) the node also writes what a 3D view needs, derived from the
recorded topics by ``trajectory_manager.scene``: ``/tf`` (every link, from /joint_states and
/odom), ``/tf_static``, ``/robot_description`` (the H7 URDF; both latched) and
``/walking/markers``. Their types need no typesupport: they are CDR-encoded from their ros2msg
definitions (tf2_msgs/TFMessage is carried by ``mcap_schema``, it has no PyPI wheel). Chunks
are closed and flushed every ``flush_period`` on the steady clock (not sim time: a paused
simulation still gets its data to disk), so a killed recorder loses at most that much.
SIGINT / SIGTERM close the file with its summary and footer.

Run: ``ros2 run trajectory_manager recorder`` or
``python -m trajectory_manager.recorder_node --ros-args -p output:=out/bags/run.mcap``.
"""

import dataclasses
import datetime
import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rclpy.serialization import deserialize_message
from walking_common.messages import message_class
from walking_common.node_util import ParameterGroups, run_node

from . import mcap_schema
from . import scene as scene_mod
from .recorder import (
    BagWriter, QosProfile, RecorderConfig, WriterOptions, log_time_ns, offered_profile,
    requested_policies, resolve_output, scene_encoders, select_topics)
from .recorder_errors import RecorderError

NODE_NAME = "recorder"
# Log problems at most this often per kind [s].
LOG_THROTTLE_S = 5.0
# Parameters that only take effect when the bag is opened.
_START_ONLY = ("output", "chunk_size", "compression", "flush_period", "scene", "tf_period",
               "marker_period", "contact_force")
#: The parameters: RecorderConfig's own fields, its writer's and its scene's (all unprefixed).
PARAMETER_GROUPS = {"": RecorderConfig, "writer": ("", WriterOptions),
                    "scene_params": ("", scene_mod.SceneParams)}


def recorder_config(groups):
    """The RecorderConfig of the built PARAMETER_GROUPS."""
    return dataclasses.replace(groups[""], writer=groups["writer"],
                               scene_params=groups["scene_params"])


class RecorderNode(Node):
    """Records topics into one MCAP file until shut down; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        # The project runs on simulated time: default use_sim_time to true unless it was given.
        if "use_sim_time" not in self._parameter_overrides:
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.params = ParameterGroups(self, PARAMETER_GROUPS, self._apply_parameters,
                                      read_only=_START_ONLY, errors=(RecorderError,))
        self.config = recorder_config(self.params.build())

        self.path = resolve_output(self.config.output)
        self.writer = BagWriter(self.path, self.config.writer, metadata={
            "node": self.get_fully_qualified_name(),
            "started_wall": datetime.datetime.now().isoformat(),
            "use_sim_time": str(self.get_parameter("use_sim_time").value).lower(),
            "ROS_DISTRO": "jazzy",
        })
        self._subscriptions_by_topic = {}
        self._skipped = set()
        self._write_errors = 0
        self._classes = {}  # topic -> message class (the scene's inputs are deserialized)
        self._types = {}    # topic -> full type name (the writer's, looked up per message)
        self.taps = []      # see add_tap
        self.scene = None
        self._scene_encoders = {}
        if self.config.scene:
            self.scene = scene_mod.h7_scene(self.config.scene_params)
            latched = QosProfile(depth=1, durability="transient_local")
            for topic, type_name in scene_mod.DERIVED_TOPICS.items():
                self.writer.add_topic(topic, type_name, [
                    latched if topic in scene_mod.LATCHED_TOPICS else QosProfile()])
            self._scene_encoders = scene_encoders()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._flush_timer = self.create_timer(
            self.config.writer.flush_period, self._on_flush_timer, clock=steady)
        self._discovery_timer = self.create_timer(
            self.config.discovery_period, self._discover, clock=steady)
        self.get_logger().info(
            f"recording to {self.path} "
            f"({'all topics' if self.config.all_topics else f'{len(self.config.topics)} topics'},"
            f" {self.writer.compression}, flush every {self.config.writer.flush_period} s)")
        self._discover()

    # -- parameters ---------------------------------------------------------------------------

    def _apply_parameters(self, groups):
        # (the start-only ones are refused before: what changes here is the topic selection)
        self.config = recorder_config(groups)

    # -- graph --------------------------------------------------------------------------------

    def _discover(self):
        if self.writer.closed:
            return
        try:
            graph = self.get_topic_names_and_types()
        except Exception as e:  # the context is going down
            self.get_logger().debug(f"graph query failed: {e}")
            return
        for topic, type_name in select_topics(
                graph, self.config, set(self._subscriptions_by_topic) | self._skipped):
            self._subscribe(topic, type_name)

    def _subscribe(self, topic, type_name):
        infos = self.get_publishers_info_by_topic(topic)
        if not infos:
            # Only subscribers so far (e.g. our own /clock time source): the QoS to request
            # depends on the publishers' offers, so wait for one (next discovery).
            return
        offered = [offered_profile(i.qos_profile) for i in infos]
        try:
            cls = message_class(type_name)
            self.writer.add_topic(topic, type_name, offered,
                                  type_hash=str(infos[0].topic_type_hash))
        except (RecorderError, ImportError, AttributeError, ValueError) as e:
            self._skipped.add(topic)
            self.get_logger().warning(f"not recording {topic} [{type_name}]: {e}")
            return
        reliable, latched = requested_policies(offered)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.config.queue_depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )
        if topic in scene_mod.INPUT_TOPICS:
            self._classes[topic] = cls
        self._types[topic] = self.writer.topics[topic]
        self._subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic: self._on_message(t, data), qos, raw=True)
        self.get_logger().info(
            f"subscribed {topic} [{type_name}] {qos.reliability.name.lower()}/"
            f"{qos.durability.name.lower()}")

    # -- data ---------------------------------------------------------------------------------

    def add_tap(self, tap):
        """Also hand every recorded message to ``tap`` (a live server in the same process):
        ``tap.message(topic, type_name, cdr_bytes, log_time_ns)`` for each subscribed topic
        and ``tap.derived(...)`` for each scene message, with the bag's log times. A tap that
        raises is logged and the recording goes on."""
        self.taps.append(tap)

    def _on_message(self, topic, data):
        if self.writer.closed:
            return
        receive = self.get_clock().now().nanoseconds
        type_name = self._types[topic]
        try:
            log_time = log_time_ns(type_name, data, receive)
            self.writer.write(topic, data, log_time, receive)
            if self.scene is not None and topic in self._classes:
                self._write_scene(topic, data, receive)
        except (OSError, RecorderError) as e:
            self._write_errors += 1
            self.get_logger().error(
                f"cannot write {topic} to {self.path}: {e} ({self._write_errors} lost)",
                throttle_duration_sec=LOG_THROTTLE_S)
            return
        if self.taps:
            self._to_taps("message", topic, type_name, data, log_time)

    def _to_taps(self, kind, topic, type_name, data, time_ns):
        for tap in self.taps:
            try:
                getattr(tap, kind)(topic, type_name, data, time_ns)
            except Exception as e:  # noqa: BLE001 - a viewer must not stop the recording
                self.get_logger().error(f"tap {type(tap).__name__}: {topic}: {e}",
                                        throttle_duration_sec=LOG_THROTTLE_S)

    def _write_scene(self, topic, data, receive):
        if not self.scene.wants(topic, mcap_schema.header_stamp_ns(data)):
            return
        try:
            derived = self.scene.feed(topic, deserialize_message(data, self._classes[topic]))
        except Exception as e:  # noqa: BLE001 - a bad message must not stop the recording
            self.get_logger().error(f"scene: cannot use a {topic} message: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        for d in derived:
            encoded = self._scene_encoders[d.topic](d.message)
            self.writer.write(d.topic, encoded, d.time_ns, receive)
            if self.taps:
                self._to_taps("derived", d.topic, scene_mod.DERIVED_TOPICS[d.topic], encoded,
                              d.time_ns)

    def _on_flush_timer(self):
        if self.writer.closed:
            return
        try:
            # Unconditional (not flush_if_due): timer jitter must not push a flush to 2 periods.
            if self.writer.pending:
                self.writer.flush()
        except OSError as e:
            self.get_logger().error(f"flush of {self.path} failed: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)

    def close(self):
        """Finish the bag (summary + footer). Safe to call twice."""
        if self.writer.closed:
            return
        self.writer.close()
        counts = ", ".join(f"{t}: {n}" for t, n in sorted(self.writer.counts.items()))
        line = (f"closed {self.path}: {self.writer.message_count} messages ({counts}); "
                f"longest flush {self.writer.max_flush_duration * 1e3:.2f} ms")
        if self.context.ok():
            self.get_logger().info(line)
        else:  # after a signal the context is gone and /rosout with it
            print(f"[{NODE_NAME}] {line}", file=sys.stderr, flush=True)


def main(args=None):
    """Record until Ctrl-C / SIGTERM; the MCAP footer is written however the node ends."""
    return run_node(RecorderNode, args, name="recorder", close=RecorderNode.close)

if __name__ == "__main__":
    sys.exit(main())
