"""What the live Foxglove server serves and how (ROS-free).

``LiveConfig`` holds the server node's parameters. ``channel_schema`` gives the ros2msg schema a
Foxglove client decodes a channel's CDR bytes with (the same text rosbag2 writes into a bag).
``LatchedCache`` keeps the last message of the latched topics (``/tf_static``,
``/robot_description``) and says which to send again: a client that subscribes after they were
sent still gets them, as a transient-local subscriber would.
"""

import dataclasses

from trajectory_manager import mcap_schema
from trajectory_manager.recorder import log_time_ns
from trajectory_manager.recorder_errors import RecorderError
from trajectory_manager.scene import SceneParams

#: The walking topics worth watching live: what the scene needs and the layout plots. Left
#: out: the 1 kHz /clock, the big trajectory messages, and the 200 Hz /imu and 100 Hz
#: /walking/executed (every message the node takes costs the simulation's machine; add them
#: to ``topics`` to see them).
VIEW_TOPICS = (
    "/joint_states", "/odom", "/zmp/desired", "/zmp/measured", "/l_sole/wrench",
    "/r_sole/wrench", "/walking/footprints", "/walking/planned_footprints",
    "/walking/desired_zmp", "/walking/root_trajectory", "/walking/phase", "/cmd_vel",
    "/diagnostics",
)


@dataclasses.dataclass(frozen=True)
class LiveConfig:
    """Parameters of the Foxglove server node (config/foxglove_server.yaml).

    host: address the WebSocket server binds to (``0.0.0.0`` to serve other machines).
    port: its TCP port (8765, foxglove_bridge's).
    topics: DDS topics forwarded as they are (CDR bytes, ros2msg schemas).
    discovery_period: how often the graph is checked for new topics [s, wall].
    queue_depth: subscription history depth [messages]: a loaded machine delays the node's
        callbacks, and a shallow queue would then drop 200 Hz samples.
    max_rate: forward at most this many messages per second of message time per topic [Hz]
        (0: all); the derived topics have their own periods.
    latch_period: how often latched messages are sent again to new subscribers [s, wall].
    scene: also serve /tf, /tf_static, /robot_description and /walking/markers.
    scene_params: SceneParams (tf and marker periods, contact force).
    """

    host: str = "127.0.0.1"
    port: int = 8765
    topics: tuple = VIEW_TOPICS
    discovery_period: float = 0.25
    queue_depth: int = 200
    max_rate: float = 50.0
    latch_period: float = 0.2
    scene: bool = True
    scene_params: SceneParams = SceneParams()

    def __post_init__(self):
        if not 0 <= int(self.port) <= 65535:
            raise RecorderError(f"port {self.port!r} must be in 0..65535")
        if not self.max_rate >= 0:
            raise RecorderError(f"max_rate {self.max_rate!r} must be >= 0 Hz")
        if int(self.queue_depth) < 1:
            raise RecorderError(f"queue_depth {self.queue_depth!r} must be >= 1")
        for name in ("discovery_period", "latch_period"):
            if not getattr(self, name) > 0:
                raise RecorderError(f"{name} {getattr(self, name)!r} must be > 0 s")
        for t in self.topics:
            if not isinstance(t, str) or not t.startswith("/"):
                raise RecorderError(f"topic {t!r} must be an absolute name ('/...')")


class RateLimit:
    """At most ``rate`` messages per second of message time per topic (0: no limit).

    A message is taken if its time is at least one period after the last taken one's (less
    half a millisecond, so that a 200 Hz stream decimates to an exact 50 Hz), or earlier than
    it (a restarted clock).
    """

    def __init__(self, rate):
        self.period_ns = 1e9 / rate if rate > 0 else 0.0
        self._last = {}

    def take(self, topic, time_ns):
        last = self._last.get(topic)
        if (self.period_ns and last is not None and last <= time_ns
                < last + self.period_ns - 500_000):
            return False
        self._last[topic] = time_ns
        return True


class MessageClock:
    """Log times [ns] taken from the messages themselves: a message's ``header.stamp`` when its
    type starts with a Header and the stamp is set, else the latest such stamp received (0
    before any). Every forwarded message is then on the simulated timeline without a /clock
    subscription (1 kHz in lockstep: its callbacks cost the simulation about 8 % of its speed
    on a 2-core machine, bench/live_overhead.py)."""

    def __init__(self):
        self.latest_ns = 0

    def log_time(self, type_name, data):
        """The log time [ns] of one message's CDR bytes ``data`` of ``type_name``."""
        stamp = log_time_ns(type_name, data, 0)     # 0: no header, or its stamp unset
        if stamp:
            self.latest_ns = stamp
        return self.latest_ns


def channel_schema(type_name):
    """(schema name ``pkg/msg/Name``, ros2msg definition bytes) of a message type."""
    full = mcap_schema.full_type_name(type_name)
    return full, mcap_schema.message_definition(full).encode("utf-8")


class LatchedCache:
    """The last message of each latched topic, and the topics to send again."""

    def __init__(self, topics):
        self.topics = tuple(topics)
        self._last = {}      # topic -> (bytes, time ns)
        self._due = set()

    def store(self, topic, data, time_ns):
        if topic in self.topics:
            self._last[topic] = (bytes(data), int(time_ns))

    def subscribed(self, topic):
        """A client subscribed ``topic``: send its last message again at the next ``due()``."""
        if topic in self.topics:
            self._due.add(topic)

    def due(self):
        """[(topic, bytes, time ns)] to send now (each once per subscription)."""
        out = [(t, *self._last[t]) for t in sorted(self._due) if t in self._last]
        self._due -= {t for t, _, _ in out}
        return out
