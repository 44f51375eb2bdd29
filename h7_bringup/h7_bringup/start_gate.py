"""The paused start of a run: simulated time begins once every node of the run is up.

A launcher starts the nodes as separate processes at once, but DDS discovery among them takes
from tenths of a second to several seconds (a participant that misses the others' first
announcements waits for the next round). In lockstep the simulator would meanwhile run the
robot standing, and a fast machine simulates seconds of it before the monitor, the teleop or a
parameter client has found the other nodes: the first diagnostics, commands and parameter sets
of a run were lost to discovery, more often the faster the machine. So the demo and the soak
start h7_sim_bridge with ``start_paused`` (it holds tick 0, publishing /clock and the held
state) and release it here, as a Gazebo user unpauses physics once the system is up.
"""

import time

import rclpy
from std_srvs.srv import Trigger

#: Service of h7_sim_bridge that starts a paused simulation.
UNPAUSE_SERVICE = "/sim/unpause"
#: [s, wall] longest wait for the nodes before the simulation is started regardless.
DISCOVERY_TIMEOUT_S = 30.0
#: [s, wall] one wait for callbacks while waiting.
SPIN_S = 0.05


def nodes_up(node):
    """Names of the other nodes in ``node``'s graph whose publishers it has discovered (node
    names and endpoints are announced separately; both are needed to talk to a node)."""
    up = set()
    for name, ns in node.get_node_names_and_namespaces():
        if name == node.get_name() and ns == node.get_namespace():
            continue
        try:
            if node.get_publisher_names_and_types_by_node(name, ns):
                up.add(name)
        except rclpy.exceptions.NodeNameNonExistentError:
            pass                           # left the graph meanwhile
    return up


def start_simulation(node, expected, timeout=DISCOVERY_TIMEOUT_S, log=print):
    """Spin ``node`` until ``expected`` other nodes are up (``nodes_up``) and the unpause
    service is there, then start the simulation. After ``timeout`` [s, wall] it is started
    with whoever is up, with a warning naming how many were missing. Returns the wall time
    [s] the wait took, or None if the service never answered (the run then stays paused)."""
    client = node.create_client(Trigger, UNPAUSE_SERVICE)
    t0 = time.monotonic()
    deadline = t0 + timeout
    try:
        while time.monotonic() < deadline:
            if len(nodes_up(node)) >= expected and client.service_is_ready():
                break
            rclpy.spin_once(node, timeout_sec=SPIN_S)
        else:
            log(f"start: {len(nodes_up(node))} of {expected} nodes up after {timeout:.0f} s: "
                "starting the simulation anyway")
        future = client.call_async(Trigger.Request())
        while not future.done() and time.monotonic() < deadline + timeout:
            rclpy.spin_once(node, timeout_sec=SPIN_S)
        if not future.done() or future.result() is None:
            log(f"start: {UNPAUSE_SERVICE} did not answer: the simulation stays paused")
            return None
        return time.monotonic() - t0
    finally:
        node.destroy_client(client)
