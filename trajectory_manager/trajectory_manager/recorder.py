"""MCAP bag writer core of the recorder (ROS-free).

Writes ROS 2 bags in the MCAP ``ros2`` profile: messages are the serialized CDR bytes exactly as
they came off the wire (message encoding ``cdr``), each channel's schema is the full ``ros2msg``
definition text of its type (see :mod:`mcap_schema`), and each channel carries the
``offered_qos_profiles`` metadata rosbag2 needs to replay it. Chunks are compressed (zstd or lz4)
and closed at least every ``flush_period`` so a killed recorder loses at most that much data:
every closed chunk is complete on disk (in the page cache, which survives the process).

Times are nanoseconds on the recording clock (simulated time in a simulation run).
"""

import dataclasses
import datetime
import logging
import os
import time

import yaml

from mcap.writer import CompressionType, Writer

from . import mcap_schema
from .recorder_errors import BagClosed, RecorderError, UnknownTopic
from .scene import SceneParams

_log = logging.getLogger(__name__)

PROFILE = "ros2"
MESSAGE_ENCODING = "cdr"
LIBRARY = "h7 trajectory_manager.recorder"
# rmw's "infinite" duration, as rosbag2 writes it into offered_qos_profiles.
INFINITE_DURATION = (9223372036, 854775807)
_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}


@dataclasses.dataclass(frozen=True)
class WriterOptions:
    """How the bag is written.

    chunk_size: a chunk is closed when its uncompressed size exceeds this [bytes].
    compression: ``'zstd'``, ``'lz4'`` or ``'none'`` (falls back to what is installed).
    flush_period: the longest time an open chunk stays in memory before it is written [s].
    """

    chunk_size: int = 1 << 20
    compression: str = "zstd"
    flush_period: float = 0.5

    def __post_init__(self):
        if self.compression not in _COMPRESSION:
            raise RecorderError(
                f"compression {self.compression!r} is not one of {sorted(_COMPRESSION)}")
        if not self.chunk_size > 0:
            raise RecorderError(f"chunk_size {self.chunk_size!r} must be > 0 bytes")
        if not self.flush_period > 0:
            raise RecorderError(f"flush_period {self.flush_period!r} must be > 0 s")


# Every topic of docs/interfaces.md: what the recorder takes by default.
PROJECT_TOPICS = (
    "/cmd_vel", "/walking/step_cycle", "/walking/torso_posture", "/walking/arm_posture",
    "/walking/payload", "/walking/generation_request", "/walking/plan_request",
    "/walking/footprints", "/walking/joint_trajectory", "/walking/trajectory_info",
    "/walking/root_trajectory", "/walking/desired_zmp", "/walking/planned_footprints",
    "/walking/measured_soles", "/joint_commands", "/walking/executed", "/walking/phase",
    "/zmp/desired", "/clock",
    "/joint_states", "/imu", "/l_sole/wrench", "/r_sole/wrench", "/zmp/measured", "/odom",
    "/balancer/reference", "/balancer/correction", "/sim/external_wrench", "/diagnostics",
)


@dataclasses.dataclass(frozen=True)
class RecorderConfig:
    """What the recorder node records and where (the ``recorder`` node's parameters).

    topics: topic names to record (default: the project's, PROJECT_TOPICS).
    all_topics: record every topic seen in the graph instead (minus ``exclude``).
    exclude: topics never recorded in ``all_topics`` mode.
    output: file path; ``{date}`` is replaced by the start time ``YYYY-mm-dd_HH-MM-SS``.
    discovery_period: how often the graph is re-checked for new topics [s].
    queue_depth: subscription history depth [messages]; deep enough for 1 kHz bursts.
    writer: WriterOptions (chunk size, compression, flush period).
    scene: also write /tf, /tf_static, /robot_description and /walking/markers derived from
        the recorded topics (trajectory_manager.scene), so that a 3D view can draw the robot.
    scene_params: SceneParams (tf and marker periods, contact force).
    """

    topics: tuple = PROJECT_TOPICS
    all_topics: bool = False
    exclude: tuple = ("/parameter_events",)
    output: str = "out/bags/{date}.mcap"
    discovery_period: float = 0.25
    queue_depth: int = 1000
    writer: WriterOptions = WriterOptions()
    scene: bool = True
    scene_params: SceneParams = SceneParams()

    def __post_init__(self):
        if not self.discovery_period > 0:
            raise RecorderError(
                f"discovery_period {self.discovery_period!r} must be > 0 s")
        if int(self.queue_depth) < 1:
            raise RecorderError(f"queue_depth {self.queue_depth!r} must be >= 1")
        for t in tuple(self.topics) + tuple(self.exclude):
            if not isinstance(t, str) or not t.startswith("/"):
                raise RecorderError(f"topic {t!r} must be an absolute name ('/...')")


def select_topics(graph, config, subscribed=()):
    """Topics to subscribe to now: [(topic, type_name)] from the graph's (name, [types]).

    A topic is taken when it is wanted (listed, or ``all_topics`` and not excluded), not yet
    subscribed, and has exactly one type (a topic with conflicting types is skipped: its
    messages could not be decoded with one schema).
    """
    wanted = None if config.all_topics else set(config.topics)
    excluded = set(config.exclude) if config.all_topics else set()
    out = []
    for name, types in graph:
        if name in subscribed or name in excluded:
            continue
        if wanted is not None and name not in wanted:
            continue
        if len(types) != 1:
            continue
        out.append((name, types[0]))
    return sorted(out)


def resolve_output(template, now=None, exists=os.path.exists):
    """The output path for a ``template`` with ``{date}``; never an existing file (adds _N)."""
    now = now or datetime.datetime.now()
    path = template.replace("{date}", now.strftime("%Y-%m-%d_%H-%M-%S"))
    if not exists(path):
        return path
    root, ext = os.path.splitext(path)
    n = 1
    while exists(f"{root}_{n}{ext}"):
        n += 1
    return f"{root}_{n}{ext}"


@dataclasses.dataclass(frozen=True)
class QosProfile:
    """An offered QoS profile in rosbag2's vocabulary (strings as rmw spells them).

    Durations are ``(sec, nsec)``; ``(0, 0)`` is "unspecified", INFINITE_DURATION "infinite".
    """

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: tuple = INFINITE_DURATION
    lifespan: tuple = INFINITE_DURATION
    liveliness: str = "automatic"
    liveliness_lease_duration: tuple = INFINITE_DURATION
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self):
        def dur(d):
            return {"sec": int(d[0]), "nsec": int(d[1])}

        return {
            "history": self.history,
            "depth": int(self.depth),
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": dur(self.deadline),
            "lifespan": dur(self.lifespan),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": dur(self.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(self.avoid_ros_namespace_conventions),
        }


def _policy_name(policy):
    return policy.name.lower() if hasattr(policy, "name") else "unknown"


def _duration(d):
    """A Duration with ``nanoseconds`` -> (sec, nsec) as rosbag2 writes it (infinite ->
    INFINITE_DURATION)."""
    ns = int(d.nanoseconds)
    if ns >= INFINITE_DURATION[0] * 10**9 + INFINITE_DURATION[1] or ns < 0:
        return INFINITE_DURATION
    return divmod(ns, 10**9)


def offered_profile(qos):
    """A publisher endpoint's QoS (an rclpy QoSProfile, read by its fields) -> QosProfile."""
    return QosProfile(
        history=_policy_name(qos.history),
        depth=int(qos.depth),
        reliability=_policy_name(qos.reliability),
        durability=_policy_name(qos.durability),
        deadline=_duration(qos.deadline),
        lifespan=_duration(qos.lifespan),
        liveliness=_policy_name(qos.liveliness),
        liveliness_lease_duration=_duration(qos.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )


def requested_policies(offered):
    """(reliable, transient_local) for a subscription to publishers offering ``offered``
    (QosProfiles): each only if every publisher offers it, as rosbag2 does, so that no
    publisher is left unmatched."""
    return (all(p.reliability == "reliable" for p in offered),
            all(p.durability == "transient_local" for p in offered))


def offered_qos_yaml(profiles):
    """The ``offered_qos_profiles`` channel metadata: a YAML list of QosProfile dicts."""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False,
                          default_flow_style=False)


def log_time_ns(type_name, data, receive_ns):
    """The log time of a received message: its ``header.stamp`` [ns] when the type starts with
    a Header and the stamp is set (non-zero), else ``receive_ns``."""
    if mcap_schema.starts_with_header(type_name):
        stamp = mcap_schema.header_stamp_ns(data)
        if stamp:
            return stamp
    return int(receive_ns)


def _available_compression(name):
    """Fall back zstd -> lz4 -> none when a compressor module is missing."""
    order = [name] + [c for c in ("zstd", "lz4", "none") if c != name]
    for c in order:
        try:
            if c == "zstd":
                import zstandard  # noqa: F401
            elif c == "lz4":
                import lz4.frame  # noqa: F401
        except ImportError:
            continue
        if c != name:
            _log.warning("compression %r is not installed; using %r", name, c)
        return c
    return "none"


def encoder_for(type_name):
    """A function message -> CDR bytes for ``type_name`` (dicts or attribute objects).

    Uses mcap_ros2's dynamic encoder built from the ``ros2msg`` definition, so synthetic bags
    need no ROS installation beyond the .msg files. Missing fields take their defaults.
    """
    from mcap_ros2._dynamic import serialize_dynamic

    pkg, name = mcap_schema.split_type_name(type_name)
    encoders = serialize_dynamic(f"{pkg}/msg/{name}",
                                 mcap_schema.message_definition(type_name))
    return encoders[f"{pkg}/msg/{name}"]


def scene_encoders():
    """{derived topic: function message -> CDR bytes} for ``scene.DERIVED_TOPICS``:
    ``scene.encode_tf`` for the tf2_msgs types (no PyPI typesupport), ``encoder_for`` else."""
    from . import scene

    return {topic: scene.encode_tf if type_name == scene.TF_TYPE else encoder_for(type_name)
            for topic, type_name in scene.DERIVED_TOPICS.items()}


class BagWriter:
    """Writes one MCAP file; register topics with add_topic, then write() serialized messages.

    Not thread-safe: call it from one thread (the node's single-threaded executor).

    Args:
        path: output file; its directory is created.
        options: WriterOptions.
        monotonic: clock for the flush deadline [s] (wall monotonic; injectable for tests).
        metadata: optional dict of strings written as an MCAP metadata record ``recorder``.
    """

    def __init__(self, path, options=WriterOptions(), monotonic=time.monotonic, metadata=None):
        self.path = os.fspath(path)
        self.options = options
        self._monotonic = monotonic
        directory = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(directory, exist_ok=True)
        self._file = open(self.path, "wb")
        self.compression = _available_compression(options.compression)
        self._writer = Writer(
            self._file,
            chunk_size=options.chunk_size,
            compression=_COMPRESSION[self.compression],
        )
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._schemas = {}  # full type name -> schema id
        self._channels = {}  # topic -> channel id
        self._types = {}  # topic -> full type name
        self._encoders = {}  # topic -> encoder (write_message only)
        self.counts = {}  # topic -> messages written
        self.message_count = 0
        self.bytes_written = 0  # payload bytes
        self.flush_count = 0
        self.max_flush_duration = 0.0  # [s] longest flush() seen (wall time)
        self._last_flush = self._monotonic()
        self._pending = 0  # messages since the last flush
        self.closed = False
        if metadata:
            self._writer.add_metadata("recorder", {str(k): str(v) for k, v in metadata.items()})
        # The header (and metadata) are on disk from the start: a bag killed before its first
        # message still opens.
        self._file.flush()

    @property
    def pending(self):
        """Messages written since the last flush (still in memory)."""
        return self._pending

    # -- topics -------------------------------------------------------------------------------

    def has_topic(self, topic):
        return topic in self._channels

    @property
    def topics(self):
        """{topic: full type name} of the registered channels."""
        return dict(self._types)

    def add_topic(self, topic, type_name, qos_profiles=None, type_hash=None, definition=None,
                  metadata=None):
        """Register a channel; returns its id (the same id again for a known topic).

        Args:
            topic: ROS topic name.
            type_name: ``'pkg/msg/Name'`` (or ``'pkg/Name'``).
            qos_profiles: list of QosProfile the publishers offered (default: one reliable,
                volatile profile, what rclpy's default publisher offers).
            type_hash: optional ``RIHS01_...`` type hash, stored as rosbag2 (jazzy) does.
            definition: the ros2msg schema text to store (default: built from the installed
                .msg files; given when copying a bag).
            metadata: channel metadata to store as is (default: built from the arguments).
        Raises:
            UnknownMessageType: the type's .msg definition is not installed.
        """
        self._check_open()
        if topic in self._channels:
            return self._channels[topic]
        full = mcap_schema.full_type_name(type_name)
        schema_id = self._schemas.get(full)
        if schema_id is None:
            text = definition if definition is not None else mcap_schema.message_definition(full)
            schema_id = self._writer.register_schema(
                name=full, encoding=mcap_schema.SCHEMA_ENCODING, data=text.encode("utf-8"))
            self._schemas[full] = schema_id
        if metadata is not None:
            meta = {str(k): str(v) for k, v in metadata.items()}
        else:
            meta = {"offered_qos_profiles": offered_qos_yaml(qos_profiles or [QosProfile()])}
            if type_hash:
                meta["topic_type_hash"] = str(type_hash)
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=schema_id, metadata=meta)
        self._channels[topic] = channel_id
        self._types[topic] = full
        self.counts[topic] = 0
        _log.info("recording %s [%s]", topic, full)
        return channel_id

    # -- messages -----------------------------------------------------------------------------

    def write(self, topic, data, log_time_ns, publish_time_ns=None, sequence=0):
        """Append one serialized (CDR) message; closes the chunk if the flush period is over.

        Args:
            topic: a registered topic (UnknownTopic otherwise).
            data: the CDR bytes.
            log_time_ns: receive time [ns] on the recording clock.
            publish_time_ns: defaults to log_time_ns.
        """
        self._check_open()
        channel_id = self._channels.get(topic)
        if channel_id is None:
            raise UnknownTopic(topic, self._channels)
        log_time_ns = max(int(log_time_ns), 0)
        publish_time_ns = log_time_ns if publish_time_ns is None else max(int(publish_time_ns), 0)
        self._writer.add_message(channel_id=channel_id, log_time=log_time_ns, data=bytes(data),
                                 publish_time=publish_time_ns, sequence=int(sequence))
        self.counts[topic] += 1
        self.message_count += 1
        self.bytes_written += len(data)
        self._pending += 1
        self.flush_if_due()

    def write_message(self, topic, type_name, message, log_time_ns, publish_time_ns=None):
        """Serialize ``message`` (a dict or attribute object of ``type_name``) and write it.

        For synthetic bags and tools; the recorder node writes the raw bytes it receives.
        """
        if not self.has_topic(topic):
            self.add_topic(topic, type_name)
        encoder = self._encoders.get(topic)
        if encoder is None:
            encoder = self._encoders[topic] = encoder_for(self._types[topic])
        self.write(topic, encoder(message), log_time_ns, publish_time_ns)

    # -- durability ---------------------------------------------------------------------------

    def flush_if_due(self):
        """Flush if the last flush is at least ``flush_period`` ago; returns True if it did."""
        if self.closed:
            return False
        if self._monotonic() - self._last_flush >= self.options.flush_period:
            self.flush()
            return True
        return False

    def flush(self):
        """Close the open chunk (if it holds messages) and push everything to the OS."""
        self._check_open()
        start = time.perf_counter()
        self._writer.flush()
        self._file.flush()
        self.max_flush_duration = max(self.max_flush_duration, time.perf_counter() - start)
        self.flush_count += 1
        self._pending = 0
        self._last_flush = self._monotonic()

    def close(self):
        """Write the last chunk, the summary (statistics, indexes) and the footer. Idempotent."""
        if self.closed:
            return
        self.closed = True
        try:
            self._writer.finish()
        finally:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
        _log.info("closed %s: %d messages on %d topics", self.path, self.message_count,
                  len(self._channels))

    def _check_open(self):
        if self.closed:
            raise BagClosed(self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
