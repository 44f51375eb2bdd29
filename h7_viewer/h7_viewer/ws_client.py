"""A minimal Foxglove WebSocket protocol client (what the Foxglove app speaks).

    python -m h7_viewer.ws_client ws://127.0.0.1:8765 /tf /joint_states [--seconds 5]

prints, per topic, how many messages arrived and their rate in message time (simulated time),
and the last one: a check of a live server without the app. The tests use it as their
independent client.

Connects with the Foxglove subprotocols (``foxglove.sdk.v1``, which foxglove-sdk's server
requires, or the older ``foxglove.websocket.v1`` of foxglove_bridge), reads the server's ``advertise``
messages, subscribes to topics and decodes the binary ``messageData`` frames
(opcode 1, uint32 subscription id, uint64 log time [ns], payload) with the channel's own
ros2msg schema and mcap_ros2's CDR decoder: nothing of the server's code is used.
"""

import argparse
import json
import struct
import sys
import time

from mcap_ros2._dynamic import generate_dynamic
from websockets.sync.client import connect

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01


class FoxgloveClient:
    """Connect to ``url``; ``channels`` fills in from the server's advertisements."""

    def __init__(self, url, open_timeout=10.0):
        self._connection = connect(url, subprotocols=SUBPROTOCOLS, max_size=None,
                                   open_timeout=open_timeout)
        self.ws = self._connection.__enter__()
        self.server_info = None
        self.channels = {}        # topic -> advertised channel dict
        self.status = []          # the server's status messages (errors, warnings)
        self._decoders = {}       # subscription id -> (topic, decode)
        self._next_id = 1

    def close(self):
        self._connection.__exit__(None, None, None)

    def _handle_text(self, text):
        msg = json.loads(text)
        if msg.get("op") == "serverInfo":
            self.server_info = msg
        elif msg.get("op") == "advertise":
            for ch in msg["channels"]:
                self.channels[ch["topic"]] = ch
        elif msg.get("op") == "unadvertise":
            gone = set(msg["channelIds"])
            self.channels = {t: ch for t, ch in self.channels.items() if ch["id"] not in gone}
        elif msg.get("op") == "status":
            self.status.append(msg)

    def wait_for_channels(self, topics, timeout):
        """Read until every topic in ``topics`` is advertised (TimeoutError otherwise)."""
        deadline = time.monotonic() + timeout
        while not set(topics) <= set(self.channels):
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"not advertised: {sorted(set(topics) - set(self.channels))}"
                                   f" (have {sorted(self.channels)})")
            try:
                frame = self.ws.recv(timeout=left)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                self._handle_text(frame)

    def subscribe(self, topics):
        subs = []
        for topic in topics:
            ch = self.channels[topic]
            assert ch["encoding"] == "cdr" and ch["schemaEncoding"] == "ros2msg", ch
            decoders = generate_dynamic(ch["schemaName"], ch["schema"])
            sub_id = self._next_id
            self._next_id += 1
            self._decoders[sub_id] = (topic, decoders[ch["schemaName"]])
            subs.append({"id": sub_id, "channelId": ch["id"]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def receive(self, seconds, decode=True):
        """[(topic, log time ns, decoded message)] received during ``seconds`` of wall time
        (the payload bytes instead of the message if not ``decode``)."""
        out = []
        deadline = time.monotonic() + seconds
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return out
            try:
                frame = self.ws.recv(timeout=left)
            except TimeoutError:
                return out
            if isinstance(frame, str):
                self._handle_text(frame)
                continue
            if frame[0] != MESSAGE_DATA:
                continue
            sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
            if sub_id in self._decoders:
                topic, decoder = self._decoders[sub_id]
                payload = frame[13:]
                out.append((topic, log_time, decoder(payload) if decode else payload))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("topics", nargs="+")
    parser.add_argument("--seconds", type=float, default=5.0, help="how long to listen [s]")
    args = parser.parse_args(argv)
    try:
        client = FoxgloveClient(args.url)
    except OSError as e:
        print(f"ws_client: cannot connect to {args.url}: {e}", file=sys.stderr)
        return 1
    try:
        client.wait_for_channels(args.topics, timeout=args.seconds)
        client.subscribe(args.topics)
        got = client.receive(args.seconds)
    except TimeoutError as e:
        print(f"ws_client: {e}", file=sys.stderr)
        return 1
    finally:
        client.close()
    for topic in args.topics:
        times = [t for top, t, _ in got if top == topic]
        span = (times[-1] - times[0]) * 1e-9 if len(times) > 1 else 0.0
        rate = f"{(len(times) - 1) / span:.1f} Hz" if span > 0 else "-"
        last = next((m for top, _, m in reversed(got) if top == topic), None)
        print(f"{topic}: {len(times)} messages, {rate} in message time; last: "
              f"{str(last)[:200]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
