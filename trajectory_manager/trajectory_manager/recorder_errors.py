"""Exceptions of the recorder and the bag tool (ROS-free).

Every message carries the offending value (type name, topic, path) so a log line alone tells
what went wrong.
"""


class RecorderError(Exception):
    """Base class of the recorder's and bag tool's errors."""


class UnknownMessageType(RecorderError):
    """A type name is malformed or its .msg definition is not installed."""

    def __init__(self, type_name, reason):
        self.type_name = type_name
        self.reason = reason
        super().__init__(f"message type {type_name!r}: {reason}")


class UnknownTopic(RecorderError):
    """A topic was written (or asked for) that the bag has no channel for."""

    def __init__(self, topic, known=()):
        self.topic = topic
        self.known = tuple(known)
        super().__init__(f"topic {topic!r} is not in the bag (topics: {', '.join(self.known)})")


class BagClosed(RecorderError):
    """A write after close()."""

    def __init__(self, path):
        self.path = path
        super().__init__(f"bag {path!r} is already closed")


class BagReadError(RecorderError):
    """A file that is not an MCAP file (bad magic, no header) or cannot be opened."""

    def __init__(self, path, reason):
        self.path = path
        self.reason = reason
        super().__init__(f"cannot read bag {path!r}: {reason}")


class InvalidUrdf(RecorderError):
    """A URDF text cannot be read as a kinematic tree (the message says where)."""
