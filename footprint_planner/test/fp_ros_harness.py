"""Test harness: start package nodes as real processes, talk to them over DDS on a private
domain, publish /clock ourselves (the nodes use sim time)."""

import os
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

#: Offset of this package's test domain from the session's (root conftest.py), so that process
#: tests of other packages running in the same session never share a domain with ours.
DOMAIN_OFFSET = 41
WAIT_S = 15.0


def private_domain():
    return (int(os.environ.get("ROS_DOMAIN_ID", "1")) + DOMAIN_OFFSET) % 100 + 1


def start_process(module, domain, *ros_args, stdin=subprocess.DEVNULL):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", module]
    if ros_args:
        cmd += ["--ros-args", *ros_args]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            stdin=stdin, start_new_session=True)


def stop_process(proc, sig=signal.SIGINT, timeout=10.0):
    """Stop ``proc`` with ``sig``; kill it if it does not exit. Returns (returncode, output)."""
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    out = proc.stdout.read().decode(errors="replace") if proc.stdout else ""
    return proc.returncode, out


class Harness:
    """A test node in its own rclpy context on ``domain``; sim time is ours to advance."""

    def __init__(self, domain, name="fp_test"):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.clock_pub = self.node.create_publisher(Clock, "/clock", 10)
        self.sim_time = 100.0

    def publish_clock(self):
        msg = Clock()
        msg.clock.sec = int(self.sim_time)
        msg.clock.nanosec = int(round((self.sim_time - int(self.sim_time)) * 1e9))
        self.clock_pub.publish(msg)

    def advance(self, seconds, step=0.01):
        """Advance sim time by ``seconds`` publishing /clock every ``step`` and spinning."""
        end = self.sim_time + seconds
        while self.sim_time < end - 1e-9:
            self.sim_time = min(self.sim_time + step, end)
            self.publish_clock()
            self.executor.spin_once(timeout_sec=0.002)

    def spin_until(self, predicate, timeout=WAIT_S, clock=True):
        """Spin (publishing /clock without advancing it, unless not ``clock``) until
        predicate() is true."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            if clock:
                self.publish_clock()
            self.executor.spin_once(timeout_sec=0.01)
        return predicate()

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
