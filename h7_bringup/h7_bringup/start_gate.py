"""The paused start of a run: simulated time begins once every node of the run is up.

A launcher starts the nodes as separate processes at once, but DDS discovery among them takes
from tenths of a second to several seconds (a participant that misses the others' first
announcements waits for the next round). In lockstep the simulator would meanwhile run the
robot standing, and a fast machine simulates seconds of it before the monitor, the teleop or a
parameter client has found the other nodes: the first diagnostics, commands and parameter sets
of a run were lost to discovery, more often the faster the machine. So the demo and the soak
start h7_sim_bridge with ``start_paused`` (it holds tick 0, publishing /clock at 0 once and
no state) and release it here, as a Gazebo user unpauses physics once the system is up.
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
#: [s, wall] an unpause request with no sign of a start is sent again after this long (a
#: request or response can be lost while the service's endpoints are still matching: Fast
#: DDS then logs "failed to send response (timeout)" and the call never completes).
RETRY_S = 1.0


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


def start_simulation(node, expected, started, timeout=DISCOVERY_TIMEOUT_S, log=print):
    """Spin ``node`` until ``expected`` other nodes are up (``nodes_up``) and the unpause
    service is there, then start the simulation: until ``started()`` (e.g. the node's /clock
    past 0) or the service answers, the request is repeated every RETRY_S. After ``timeout``
    [s, wall] of waiting for the nodes it is started with whoever is up, with a warning.
    Returns the wall time [s] it all took, or None if the simulation did not start (the run
    then stays paused)."""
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
        future, sent = None, -RETRY_S
        while time.monotonic() < deadline + timeout:
            if started() or (future is not None and future.done()
                             and future.result() is not None):
                return time.monotonic() - t0
            if time.monotonic() - sent >= RETRY_S:
                future, sent = client.call_async(Trigger.Request()), time.monotonic()
            rclpy.spin_once(node, timeout_sec=SPIN_S)
        log(f"start: {UNPAUSE_SERVICE} did not start the simulation: it stays paused")
        return None
    finally:
        node.destroy_client(client)
