"""The Foxglove WebSocket server of the walking topics, fed by whoever already has the messages.

``LiveServer`` owns the foxglove-sdk server and its channels (ROS-free). Its caller hands it
CDR bytes with their log time [ns, simulated time]:

- ``message(topic, type_name, data, time_ns)`` for a DDS topic: forwarded when ``topic`` is one
  of ``LiveConfig.topics``, a client subscribes to it, and ``max_rate`` allows it;
- ``derived(topic, type_name, data, time_ns)`` for what ``trajectory_manager.scene`` derives
  (``/tf``, ``/tf_static``, ``/robot_description``, ``/walking/markers``); the latched ones are
  kept and sent again to each new subscriber (``send_latched``, called periodically).

Two hosts use it: ``foxglove_node`` (its own subscriptions; the server without a bag) and
``live_recorder_node`` (the recorder's process, which already takes every message and derives
the scene for the bag, so serving costs only the forwarding).
"""

import foxglove

from trajectory_manager import scene as scene_mod

from .live import LatchedCache, RateLimit, channel_schema


class _Listener(foxglove.websocket.ServerListener):
    """Called on the server's thread: only records which latched topics to send again."""

    def __init__(self, latched):
        self.latched = latched

    def on_subscribe(self, client, channel):
        self.latched.subscribed(channel.topic)


class LiveServer:
    """One Foxglove WebSocket server on ``config.host:config.port`` (LiveConfig); see the
    module docstring. Raises OSError / RuntimeError when the port cannot be bound."""

    def __init__(self, config, name="h7_viewer"):
        self.config = config
        self._wanted = frozenset(config.topics)
        self._latched = LatchedCache(scene_mod.LATCHED_TOPICS)
        self._throttle = RateLimit(config.max_rate)
        self._channels = {}      # topic -> foxglove.Channel
        self.forwarded = 0
        self.server = foxglove.start_server(name=name, host=config.host, port=config.port,
                                            server_listener=_Listener(self._latched))
        if config.scene:     # advertised from the start: a client sees them before the walk
            for topic, type_name in scene_mod.DERIVED_TOPICS.items():
                self.channel(topic, type_name)

    @property
    def port(self):
        return self.server.port

    def serves(self, topic):
        """True for a DDS topic this server forwards."""
        return topic in self._wanted

    def channel(self, topic, type_name):
        """The channel of ``topic`` (made on first use, with the ros2msg schema of
        ``type_name``; raises mcap_schema's UnknownMessageType if that is not installed)."""
        ch = self._channels.get(topic)
        if ch is None:
            name, definition = channel_schema(type_name)
            ch = foxglove.Channel(topic, message_encoding="cdr",
                                  schema=foxglove.Schema(name=name, encoding="ros2msg",
                                                         data=definition))
            self._channels[topic] = ch
        return ch

    def message(self, topic, type_name, data, time_ns):
        if topic not in self._wanted:
            return
        ch = self.channel(topic, type_name)
        if ch.has_sinks() and self._throttle.take(topic, time_ns):
            ch.log(bytes(data), log_time=int(time_ns))
            self.forwarded += 1

    def wants_derived(self, topic):
        """True when a derived message of ``topic`` would be used (latched, or subscribed):
        its encoding can be skipped otherwise."""
        ch = self._channels.get(topic)
        return topic in self._latched.topics or (ch is not None and ch.has_sinks())

    def derived(self, topic, type_name, data, time_ns):
        ch = self.channel(topic, type_name)
        self._latched.store(topic, data, time_ns)
        if ch.has_sinks():
            ch.log(bytes(data), log_time=int(time_ns))
            self.forwarded += 1

    def send_latched(self):
        for topic, data, time_ns in self._latched.due():
            self._channels[topic].log(data, log_time=time_ns)

    def close(self):
        self.server.stop()
