"""Reading MCAP bags, finished or not (ROS-free).

A bag whose recorder was killed has no summary section and no footer, and may end in a partly
written record. The readers here go through the file front to back (the data section holds the
schemas and channels before the messages that use them), decompress each chunk, and stop quietly
at the first record that is cut off: every chunk the recorder flushed is read back.

Messages come in file order, which is the recorder's receive order (log time order unless the
recording clock jumped). Times are nanoseconds on the recording clock.
"""

import dataclasses
import logging
import os
import struct

from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema, Statistics
from mcap.stream_reader import StreamReader, breakup_chunk

from .recorder_errors import BagReadError, UnknownTopic

_log = logging.getLogger(__name__)

MAGIC = bytes((137, 77, 67, 65, 80, 48, 13, 10))


@dataclasses.dataclass(frozen=True)
class RawMessage:
    """One message record: ``data`` is its CDR bytes."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    data: bytes
    channel: Channel
    schema: Schema


@dataclasses.dataclass(frozen=True)
class BagMessage:
    """One decoded message: ``message`` is mcap_ros2's dynamic object (attributes = fields)."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    message: object

    @property
    def log_time(self):
        """Log time [s]."""
        return self.log_time_ns * 1e-9


@dataclasses.dataclass(frozen=True)
class TopicSummary:
    """Per-topic statistics: times [ns], rate [Hz] = (count - 1) / (last - first)."""

    topic: str
    type_name: str
    count: int
    first_ns: int
    last_ns: int
    offered_qos_profiles: str = ""

    @property
    def rate_hz(self):
        span = (self.last_ns - self.first_ns) * 1e-9
        return (self.count - 1) / span if self.count > 1 and span > 0 else 0.0


@dataclasses.dataclass(frozen=True)
class BagSummary:
    """What ``bag info`` prints. ``complete`` is False for a bag without footer (killed).

    Times [ns] on the recording clock; ``chunk_compression`` lists the chunks' compressions.
    """

    path: str
    size_bytes: int
    profile: str
    library: str
    complete: bool
    topics: tuple  # of TopicSummary, sorted by topic
    message_count: int
    start_ns: int
    end_ns: int
    chunk_compression: tuple

    @property
    def duration_s(self):
        return (self.end_ns - self.start_ns) * 1e-9 if self.message_count else 0.0

    def topic(self, name):
        for t in self.topics:
            if t.topic == name:
                return t
        raise UnknownTopic(name, [t.topic for t in self.topics])

    def to_dict(self):
        return {
            "path": self.path,
            "size_bytes": self.size_bytes,
            "profile": self.profile,
            "library": self.library,
            "complete": self.complete,
            "message_count": self.message_count,
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "duration_s": self.duration_s,
            "topics": [
                {"topic": t.topic, "type": t.type_name, "count": t.count,
                 "rate_hz": t.rate_hz, "first_ns": t.first_ns, "last_ns": t.last_ns}
                for t in self.topics
            ],
        }


def is_complete(path):
    """True if the file ends with the MCAP magic (the recorder closed it cleanly)."""
    size = os.path.getsize(path)
    if size < 2 * len(MAGIC):
        return False
    with open(path, "rb") as f:
        f.seek(size - len(MAGIC))
        return f.read(len(MAGIC)) == MAGIC


class _Scan:
    """One front-to-back pass over the records of a bag, tolerant of a cut-off end."""

    _CUT_OFF = (McapError, struct.error, EOFError, ValueError, RuntimeError)

    def __init__(self, path):
        self.path = os.fspath(path)
        self.header = None
        self.footer = None
        self.statistics = None
        self.truncated = False
        self.schemas = {}
        self.channels = {}
        self.compressions = set()

    def records(self):
        try:
            f = open(self.path, "rb")
        except OSError as e:
            raise BagReadError(self.path, e.strerror or str(e)) from e
        with f:
            head = f.read(len(MAGIC))
            if head != MAGIC:
                raise BagReadError(self.path, "not an MCAP file (bad magic)")
            f.seek(0)
            it = StreamReader(f, emit_chunks=True).records
            while True:
                try:
                    record = next(it)
                except StopIteration:
                    return
                except self._CUT_OFF as e:
                    self.truncated = True
                    _log.info("%s ends in a cut-off record (%s): reading stops there",
                              self.path, type(e).__name__)
                    return
                if isinstance(record, Chunk):
                    # A chunk: decompress and yield what it holds (all or nothing).
                    try:
                        inner = breakup_chunk(record)
                    except self._CUT_OFF as e:
                        self.truncated = True
                        _log.info("%s: a chunk does not decode (%s): reading stops there",
                                  self.path, e)
                        return
                    self.compressions.add(record.compression or "none")
                    for r in inner:
                        yield from self._track(r)
                else:
                    yield from self._track(record)

    def _track(self, record):
        if isinstance(record, Header):
            self.header = record
        elif isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Statistics):
            self.statistics = record
        elif isinstance(record, Footer):
            self.footer = record
        elif isinstance(record, Message):
            yield record

    def messages(self, topics=None):
        """RawMessage for every message (of ``topics`` if given) in file order."""
        wanted = None if topics is None else {topics} if isinstance(topics, str) else set(topics)
        for m in self.records():
            channel = self.channels.get(m.channel_id)
            if channel is None:
                continue  # its channel record was lost: cannot be interpreted
            if wanted is not None and channel.topic not in wanted:
                continue
            schema = self.schemas.get(channel.schema_id)
            yield RawMessage(
                topic=channel.topic,
                type_name=schema.name if schema else "",
                log_time_ns=m.log_time,
                publish_time_ns=m.publish_time,
                sequence=m.sequence,
                data=m.data,
                channel=channel,
                schema=schema,
            )


def iter_raw(path, topics=None):
    """Every message of the bag as a RawMessage (CDR bytes), file order; works on cut-off bags.

    Args:
        path: the .mcap file.
        topics: a topic name or an iterable of them (None: all).
    Raises:
        BagReadError: the file cannot be opened or is not MCAP.
    """
    yield from _Scan(path).messages(topics)


def read_messages(path, topics=None):
    """Every message of the bag decoded (mcap_ros2 dynamic objects), file order.

    Works on finished and on cut-off (killed-recorder) bags alike. Messages whose schema is not
    ``ros2msg`` are skipped with one log line per channel.
    """
    from mcap_ros2.decoder import DecoderFactory

    factory = DecoderFactory()
    decoders = {}
    for raw in iter_raw(path, topics):
        decoder = decoders.get(raw.channel.id, 0)
        if decoder == 0:
            decoder = decoders[raw.channel.id] = factory.decoder_for(
                raw.channel.message_encoding, raw.schema)
            if decoder is None:
                _log.warning("%s: no decoder for topic %s (%s, schema %s): skipped",
                             path, raw.topic, raw.channel.message_encoding,
                             raw.schema.encoding if raw.schema else None)
        if decoder is None:
            continue
        yield BagMessage(raw.topic, raw.type_name, raw.log_time_ns, raw.publish_time_ns,
                         decoder(raw.data))


def summarize(path):
    """Topics, types, counts, rates, start/end times of a bag (one pass; cut-off bags too)."""
    scan = _Scan(path)
    counts, first, last = {}, {}, {}
    for raw in scan.messages():
        t = raw.topic
        if t in counts:
            counts[t] += 1
            first[t] = min(first[t], raw.log_time_ns)
            last[t] = max(last[t], raw.log_time_ns)
        else:
            counts[t], first[t], last[t] = 1, raw.log_time_ns, raw.log_time_ns
    topics = []
    seen = set()
    for channel in scan.channels.values():
        if channel.topic in seen:
            continue
        seen.add(channel.topic)
        schema = scan.schemas.get(channel.schema_id)
        topics.append(TopicSummary(
            topic=channel.topic,
            type_name=schema.name if schema else "",
            count=counts.get(channel.topic, 0),
            first_ns=first.get(channel.topic, 0),
            last_ns=last.get(channel.topic, 0),
            offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
        ))
    topics.sort(key=lambda t: t.topic)
    total = sum(counts.values())
    return BagSummary(
        path=scan.path,
        size_bytes=os.path.getsize(scan.path),
        profile=scan.header.profile if scan.header else "",
        library=scan.header.library if scan.header else "",
        complete=scan.footer is not None,
        topics=tuple(topics),
        message_count=total,
        start_ns=min(first.values()) if first else 0,
        end_ns=max(last.values()) if last else 0,
        chunk_compression=tuple(sorted(scan.compressions)),
    )


def message_to_dict(value):
    """Recursively turn a decoded message (or field value) into plain dicts/lists/scalars."""
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, dict):
        return {k: message_to_dict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [message_to_dict(v) for v in value]
    if hasattr(value, "tolist"):  # numpy arrays / scalars
        return message_to_dict(value.tolist())
    slots = getattr(type(value), "__slots__", None)
    if slots:
        return {name: message_to_dict(getattr(value, name)) for name in slots}
    if hasattr(value, "__dict__"):
        return {k: message_to_dict(v) for k, v in vars(value).items() if not k.startswith("_")}
    return str(value)
