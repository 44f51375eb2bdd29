"""The walking system on three hosts of one subnet, each a Linux network namespace (root only).

    operator (teleop, recorder)    brain (pattern_generator, footprint_planner)
             \\                       /
              +--- bridge (subnet) --+--- lossy link (lossy_link.py) --- robot
                                                     (h7_sim_bridge with its balancer,
                                                      trajectory_manager)

Every host is a namespace with one veth on a Linux bridge; the robot's veth reaches the bridge
through a second veth pair and the ``lossy_link`` relay between the two (loss and latency in
both directions), so whatever the robot exchanges with the operator or the brain crosses it.
The bridge has no address and no physical port: nothing reaches the machine's own network.
DDS discovers over the subnet (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, multicast) with the
UDPv4-only profile ``config/fastdds_hosts.xml`` (no shared memory past the link).

``Hosts`` is a context manager: on exit (also on failure) the relay is stopped and the
namespaces, bridge and links are deleted; on entry the leftovers of runs whose process is gone
(names carry the owner's pid) are deleted first. Nodes run in a host with the prefix command
``Hosts.prefix(host)`` (``ip netns exec <namespace>``, see launch.NodeSpec.prefix);
``Hosts.inside(host)`` moves the calling thread there (for an in-process rclpy context).
``Hosts(outside=True)`` also gives the robot a second link to another bridge with a fourth
host, ``intruder``, on it (the robot's profile binds its DDS to the subnet only).
"""

import contextlib
import ctypes
import os
import re
import signal
import subprocess
import sys

from .launch import _config

#: Host -> address on the subnet (a private range no machine here uses).
SUBNET_PREFIX = 24
ADDRESSES = {"operator": "10.77.0.1", "brain": "10.77.0.2", "robot": "10.77.0.3"}
#: The robot's second network (another link, not the hosts' subnet) and a stranger on it:
#: the robot's DDS is bound to its address on the subnet only (config/fastdds_robot.xml).
OUTSIDE_PREFIX = 24
OUTSIDE = {"robot": "10.78.0.3", "intruder": "10.78.0.9"}
#: Node -> host (the paper's layout: the joystick PC, the planning PC, the robot).
PLACEMENT = {"teleop": "operator", "recorder": "operator",
             "pattern_generator": "brain", "footprint_planner": "brain",
             "h7_sim_bridge": "robot", "trajectory_manager": "robot"}
#: Hosts whose link to the bridge is the lossy one.
LOSSY = ("robot",)
#: The link's defaults: loss probability per frame, added latency [s] (uniform, min max).
LINK_LOSS = 0.02
LINK_DELAY = (0.010, 0.020)
#: Every namespace and link of a run is named ``h7<owner pid, hex><tag>``.
NAME_PREFIX = "h7"
CLONE_NEWNET = 0x40000000
_TAGS = {"operator": "op", "brain": "br", "robot": "rb", "intruder": "in"}


def _ip(*args, check=True):
    return subprocess.run(["ip", *args], check=check, capture_output=True, text=True)


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _is_a_host(name):
    """Whether the named namespace is one of the hosts, not a name a run gave the namespace it
    was made from (``-root``: every process of this machine may be in that one)."""
    if name.endswith("-root"):
        return False
    try:
        ino = os.stat(f"/run/netns/{name}").st_ino
        ours = {os.stat(p).st_ino for p in ("/proc/thread-self/ns/net", "/proc/self/ns/net",
                                             "/proc/1/ns/net") if os.path.exists(p)}
    except OSError:
        return False
    return ino not in ours


def remove_stale(log=None):
    """Delete the namespaces and links of earlier runs whose owning process is gone, and the
    processes still running in those namespaces."""
    pat = re.compile(rf"^{NAME_PREFIX}([0-9a-f]+)-")
    removed = []
    names = _ip("netns", "list", check=False).stdout.split()
    links = [ln.split(":")[1].strip().split("@")[0]
             for ln in _ip("-o", "link", "show", check=False).stdout.splitlines()
             if ln.count(":") >= 2]
    for name in set(names + links):
        m = pat.match(name)
        if not m or _pid_alive(int(m.group(1), 16)):
            continue
        if name in names:
            if _is_a_host(name):
                # Nodes of a run whose harness was killed outlive it in its namespaces.
                for pid in _ip("netns", "pids", name, check=False).stdout.split():
                    try:
                        os.kill(int(pid), signal.SIGKILL)
                    except (ProcessLookupError, ValueError):
                        pass
            _ip("netns", "del", name, check=False)
        else:
            _ip("link", "del", name, check=False)
        removed.append(name)
    if removed and log:
        log(f"hosts: removed stale {sorted(removed)}")
    return removed


class Hosts:
    """The three hosts and their links (see the module docstring). ``loss`` per frame and
    ``delay`` (min, max) [s] are those of the robot's link; ``work_dir`` gets the relay's
    stats (``link_stats.json``) and log."""

    def __init__(self, work_dir, loss=LINK_LOSS, delay=LINK_DELAY, seed=0, log=None,
                 outside=False, robot_whitelist=True):
        self.work_dir = work_dir
        self.loss, self.delay, self.seed = loss, tuple(delay), seed
        self.log = log or (lambda *a: None)
        self.tag = f"{NAME_PREFIX}{os.getpid():x}"
        self.bridge = f"{self.tag}-sw"
        self.stats_file = os.path.join(work_dir, "link_stats.json")
        self.profile = _config("h7_bringup", "fastdds_hosts.xml")
        self.robot_profile = _config("h7_bringup", "fastdds_robot.xml") \
            if robot_whitelist else self.profile
        self.outside = outside
        self.outside_bridge = f"{self.tag}-ow"
        self.root = f"{self.tag}-root"
        self.relay = None
        self._made_ns, self._made_links = [], []

    # -- names ----------------------------------------------------------------------------
    def namespace(self, host):
        return f"{self.tag}-{host}"

    def bridge_port(self, host):
        """The root-side link whose state is the host's connection (down: cut off)."""
        return f"{self.tag}-{_TAGS[host]}"

    def prefix(self, host):
        """Command prefix that runs a program on ``host``."""
        return ("ip", "netns", "exec", self.namespace(host))

    def env(self, host=None):
        """Environment for DDS across the hosts (on top of launch.ros_environment)."""
        return {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
                "FASTRTPS_DEFAULT_PROFILES_FILE": (self.robot_profile if host == "robot"
                                                   else self.profile)}

    # -- set-up ---------------------------------------------------------------------------
    def __enter__(self):
        remove_stale(self.log)
        os.makedirs(self.work_dir, exist_ok=True)
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def _link(self, *args):
        """``ip link`` in the namespace the hosts were made from (the caller may be inside a
        host meanwhile, see inside())."""
        _ip("-n", self.root, "link", *args)

    def _create(self):
        # A name for the namespace we are in, so that later calls reach its links from any.
        _ip("netns", "attach", self.root, str(os.getpid()))
        self._made_ns.append(self.root)
        # Multicast flooded to every port: DDS discovery must not depend on IGMP snooping.
        self._link("add", self.bridge, "type", "bridge", "mcast_snooping", "0")
        self._made_links.append(self.bridge)
        self._link("set", self.bridge, "up")
        for host, addr in ADDRESSES.items():
            ns = self.namespace(host)
            _ip("netns", "add", ns)
            self._made_ns.append(ns)
            port = self.bridge_port(host)
            inner = f"{port}i"
            self._link("add", inner, "type", "veth", "peer", "name", port)
            self._made_links.append(port)
            self._link("set", inner, "netns", ns)
            _ip("-n", ns, "link", "set", inner, "name", "eth0")
            _ip("-n", ns, "addr", "add", f"{addr}/{SUBNET_PREFIX}", "dev", "eth0")
            _ip("-n", ns, "link", "set", "lo", "up")
            _ip("-n", ns, "link", "set", "eth0", "up")
            _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0")
            if host in LOSSY:
                # port <-> relay <-> far: the relay is the cable between the host and the
                # bridge.
                far, near = f"{port}b", f"{port}c"
                self._link("add", far, "type", "veth", "peer", "name", near)
                self._made_links.append(far)
                self._link("set", near, "master", self.bridge)
                for name in (port, far, near):
                    self._link("set", name, "up")
                    self._link("set", name, "promisc", "on")
                self._start_relay(port, far)
            else:
                self._link("set", port, "master", self.bridge)
                self._link("set", port, "up")
        if self.outside:
            self._create_outside()

    def _create_outside(self):
        """The robot's second link: another bridge with the intruder's host on it."""
        self._link("add", self.outside_bridge, "type", "bridge", "mcast_snooping", "0")
        self._made_links.append(self.outside_bridge)
        self._link("set", self.outside_bridge, "up")
        ns = self.namespace("intruder")
        _ip("netns", "add", ns)
        self._made_ns.append(ns)
        for host, addr in OUTSIDE.items():
            ns = self.namespace(host)
            port = f"{self.tag}-o{_TAGS[host][0]}"
            inner = f"{port}i"
            dev = "eth1" if host == "robot" else "eth0"
            self._link("add", inner, "type", "veth", "peer", "name", port)
            self._made_links.append(port)
            self._link("set", inner, "netns", ns)
            _ip("-n", ns, "link", "set", inner, "name", dev)
            _ip("-n", ns, "addr", "add", f"{addr}/{OUTSIDE_PREFIX}", "dev", dev)
            _ip("-n", ns, "link", "set", "lo", "up")
            _ip("-n", ns, "link", "set", dev, "up")
            if host == "intruder":
                _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)
            self._link("set", port, "master", self.outside_bridge)
            self._link("set", port, "up")

    def _start_relay(self, a, b):
        log = open(os.path.join(self.work_dir, "lossy_link.log"), "ab")
        self.relay = subprocess.Popen(
            [sys.executable, "-m", "h7_bringup.lossy_link", a, b, "--loss", str(self.loss),
             "--delay", str(self.delay[0]), str(self.delay[1]), "--seed", str(self.seed),
             "--stats", self.stats_file], stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True)
        log.close()

    def close(self):
        """Stop the relay, delete the namespaces (their processes must be stopped) and links."""
        if self.relay is not None and self.relay.poll() is None:
            self.relay.send_signal(signal.SIGTERM)
            try:
                self.relay.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.relay.kill()
                self.relay.wait(timeout=5)
        for link in self._made_links:
            _ip("-n", self.root, "link", "del", link, check=False)
        for ns in self._made_ns:
            # The root's name goes last (the links are deleted through it); deleting a name
            # of the namespace we came from only removes the name.
            if ns != self.root:
                _ip("netns", "del", ns, check=False)
        if self.root in self._made_ns:
            _ip("netns", "del", self.root, check=False)
        self._made_ns, self._made_links = [], []

    # -- faults ---------------------------------------------------------------------------
    def cut(self, host):
        """Cut ``host`` off the subnet (its bridge-side link down)."""
        self._link("set", self.bridge_port(host), "down")
        self.log(f"hosts: {host} cut off")

    def restore(self, host):
        self._link("set", self.bridge_port(host), "up")
        self.log(f"hosts: {host} connected again")

    def link_stats(self):
        """The relay's last counts (lossy_link.LossyLink.stats), {} before the first."""
        import json

        try:
            with open(self.stats_file) as f:
                return json.load(f)
        except (OSError, ValueError):
            return {}

    # -- in-process ------------------------------------------------------------------------
    @contextlib.contextmanager
    def inside(self, host):
        """Run the calling thread's network calls on ``host`` (sockets made meanwhile stay
        there); threads started meanwhile inherit it."""
        libc = ctypes.CDLL(None, use_errno=True)
        here = os.open("/proc/thread-self/ns/net", os.O_RDONLY)
        there = os.open(f"/run/netns/{self.namespace(host)}", os.O_RDONLY)
        try:
            if libc.setns(there, CLONE_NEWNET) != 0:
                raise OSError(ctypes.get_errno(), f"setns into {self.namespace(host)}")
            try:
                yield
            finally:
                if libc.setns(here, CLONE_NEWNET) != 0:
                    raise OSError(ctypes.get_errno(), "setns back")
        finally:
            os.close(here)
            os.close(there)

