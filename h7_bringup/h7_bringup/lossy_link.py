"""An imperfect Ethernet cable between two network interfaces: packet loss and added latency.

    python -m h7_bringup.lossy_link IF_A IF_B [--loss 0.02] [--delay 0.010 0.020]
        [--seed S] [--stats FILE]

Every Ethernet frame that arrives on ``IF_A`` is sent out of ``IF_B`` and the other way round,
``--delay`` later (uniform in [min, max] seconds, in order: a frame never overtakes the one
before it in its direction) unless it is dropped (probability ``--loss`` per frame, seeded).
This stands in for the ``netem`` qdisc, which this kernel does not have: it needs only packet
sockets (AF_PACKET, root) and the standard library. ``iptables -m statistic`` could drop
packets, but nothing in the kernel here can delay them.

IPv4 UDP frames are sent with their UDP checksum set to 0 ("not computed", valid for IPv4):
the sending veth leaves it to a checksum offload that a frame read from a packet socket has not
had yet, and a receiver would drop the frame as corrupt.

The counts (frames forwarded and dropped per direction, the delays applied) are written as
JSON to ``--stats`` every second and at the end (SIGTERM or SIGINT).
"""

import argparse
import heapq
import json
import os
import random
import select
import signal
import socket
import sys
import time

ETH_P_ALL = 0x0003
#: Linux packet socket option: do not deliver the frames this socket sends back to it.
PACKET_IGNORE_OUTGOING = 23
PACKET_OUTGOING = 4
SOL_PACKET = 263
#: Largest frame read [bytes]: an MTU of 1500 plus the Ethernet header and a VLAN tag.
FRAME_MAX = 1518
#: How often the counts are written [s].
STATS_PERIOD = 1.0


def open_interface(name):
    """A raw packet socket bound to interface ``name`` that sees every frame it receives."""
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    try:
        s.setsockopt(SOL_PACKET, PACKET_IGNORE_OUTGOING, 1)
    except OSError:  # kernel < 4.20: the outgoing frames are skipped by their packet type
        pass
    s.bind((name, 0))
    s.setblocking(False)
    return s


def without_udp_checksum(frame):
    """``frame`` (bytes) with the UDP checksum of an IPv4 UDP frame (first fragment) set to 0."""
    if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
        return frame
    if (frame[20] & 0x1F) or frame[21]:  # a later fragment: no UDP header in it
        return frame
    ihl = (frame[14] & 0x0F) * 4
    at = 14 + ihl + 6
    if at + 2 > len(frame):
        return frame
    return frame[:at] + b"\x00\x00" + frame[at + 2:]


class Direction:
    """Frames of one direction waiting for their release time."""

    def __init__(self, name, out_socket):
        self.name = name
        self.out = out_socket
        self.queue = []           # (release time [s, monotonic], sequence, frame)
        self.last_release = 0.0
        self.forwarded = 0
        self.dropped = 0
        self.send_errors = 0
        self.delays = []          # applied delays [s] of the last frames (for the stats)


class LossyLink:
    """The cable: ``loss`` probability per frame, delay uniform in ``delay`` = (min, max) [s]."""

    def __init__(self, if_a, if_b, loss=0.02, delay=(0.010, 0.020), seed=0):
        self.loss = float(loss)
        self.delay = (float(delay[0]), float(delay[1]))
        self.rng = random.Random(seed)
        self.sock = {if_a: open_interface(if_a), if_b: open_interface(if_b)}
        self.dirs = {if_a: Direction(f"{if_a}->{if_b}", self.sock[if_b]),
                     if_b: Direction(f"{if_b}->{if_a}", self.sock[if_a])}
        self.by_fd = {s.fileno(): name for name, s in self.sock.items()}
        self.seq = 0
        self.cut = False

    def _receive(self, name, now):
        s = self.sock[name]
        d = self.dirs[name]
        while True:
            try:
                frame, addr = s.recvfrom(FRAME_MAX)
            except BlockingIOError:
                return
            if addr[2] == PACKET_OUTGOING:
                continue
            if self.rng.random() < self.loss:
                d.dropped += 1
                continue
            release = max(d.last_release, now + self.rng.uniform(*self.delay))
            d.last_release = release
            self.seq += 1
            heapq.heappush(d.queue, (release, self.seq, without_udp_checksum(frame)))
            d.delays.append(release - now)
            if len(d.delays) > 10000:
                del d.delays[:5000]

    def _release(self, now):
        for d in self.dirs.values():
            while d.queue and d.queue[0][0] <= now:
                _, _, frame = heapq.heappop(d.queue)
                try:
                    d.out.send(frame)
                    d.forwarded += 1
                except OSError:   # the far end is down (a cut host): the frame is lost
                    d.send_errors += 1

    def next_release(self):
        times = [d.queue[0][0] for d in self.dirs.values() if d.queue]
        return min(times) if times else None

    def stats(self):
        out = {"loss": self.loss, "delay_s": list(self.delay)}
        for d in self.dirs.values():
            dl = sorted(d.delays)
            out[d.name] = {"forwarded": d.forwarded, "dropped": d.dropped,
                           "send_errors": d.send_errors,
                           "delay_p50_s": dl[len(dl) // 2] if dl else None,
                           "delay_max_s": dl[-1] if dl else None}
        return out

    def run(self, stop, stats_file=None):
        """Forward until ``stop()`` is true; write the stats to ``stats_file`` every second."""
        next_stats = time.monotonic()
        fds = list(self.by_fd)
        while not stop():
            now = time.monotonic()
            nr = self.next_release()
            timeout = STATS_PERIOD if nr is None else max(0.0, min(STATS_PERIOD, nr - now))
            ready, _, _ = select.select(fds, [], [], timeout)
            now = time.monotonic()
            try:
                for fd in ready:
                    self._receive(self.by_fd[fd], now)
            except OSError as exc:   # an interface is gone (its namespace deleted): the end
                print(f"lossy_link: {exc}; stopping", file=sys.stderr)
                break
            self._release(now)
            if stats_file and now >= next_stats:
                write_stats(stats_file, self.stats())
                next_stats = now + STATS_PERIOD
        if stats_file:
            write_stats(stats_file, self.stats())


def write_stats(path, stats):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(stats, f)
    os.replace(tmp, path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("if_a")
    parser.add_argument("if_b")
    parser.add_argument("--loss", type=float, default=0.02, help="drop probability per frame")
    parser.add_argument("--delay", type=float, nargs=2, default=(0.010, 0.020),
                        metavar=("MIN", "MAX"), help="added latency [s], uniform")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--stats", default=None, help="JSON file for the counts")
    args = parser.parse_args(argv)
    stopping = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stopping.append(True))
    link = LossyLink(args.if_a, args.if_b, args.loss, args.delay, args.seed)
    link.run(lambda: bool(stopping), args.stats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
