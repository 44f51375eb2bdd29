"""Start the walking system's nodes as separate processes (what a ROS 2 launch file would do).

There is no ``ros2 launch`` on PyPI, so this module stands in for it: every node runs in its own
process with the venv's interpreter, on a private ROS_DOMAIN_ID with localhost-only discovery,
its package's YAML as parameters, output to a log file; ``stop()`` ends every process it started
(SIGINT, then SIGTERM, then SIGKILL), also when the caller fails.
"""

import os
import random
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field

from walking_common.config_files import package_config


def _config(package, name):
    """Path of ``<package>/config/<name>`` (walking_common.config_files.package_config);
    raises FileNotFoundError where it is not found."""
    path = package_config(package, name)
    if path is None:
        raise FileNotFoundError(f"config {name} of {package} not found (source tree, ament "
                                f"index, {sys.prefix}/share)")
    return path


@dataclass
class NodeSpec:
    """One node: its module (run with ``python -m``), config file and parameter overrides;
    ``prefix``: a command it runs under (e.g. ``ip netns exec <host>``, see hosts.py);
    ``env``: environment variables on top of the group's; ``args``: arguments before
    ``--ros-args``."""

    name: str
    module: str
    package: str
    config: str = None
    params: dict = field(default_factory=dict)
    prefix: tuple = ()
    env: dict = field(default_factory=dict)
    args: tuple = ()


#: The walking system (the recorder is added by the demo when it records).
WALKING_NODES = (
    NodeSpec("h7_sim_bridge", "h7_sim_bridge.node", "h7_sim_bridge", "h7_sim_bridge.yaml"),
    NodeSpec("trajectory_manager", "trajectory_manager.node", "trajectory_manager",
             "trajectory_manager.yaml"),
    NodeSpec("pattern_generator", "pattern_generator.node", "pattern_generator",
             "pattern_generator.yaml"),
    NodeSpec("footprint_planner", "footprint_planner.node", "footprint_planner",
             "footprint_planner.yaml"),
)


#: The recorder's DDS participant uses UDP only (Fast DDS's FASTDDS_BUILTIN_TRANSPORTS), so
#: that an observer that dies cannot stall the walking nodes. It subscribes to every topic;
#: once in ten runs of test_rel_garbage_commands_while_walking_and_killed_recorder, after the
#: recorder was killed with SIGKILL, the walking nodes' own traffic crawled (lockstep at RTF
#: 0.03 until the test gave up). The likely cause is the shared-memory transport: a reader
#: killed there leaves its port holding the writers' buffers (Fast DDS issue 5469 reports
#: other subscribers starving after a kill -9); over UDP a dead reader only stops
#: acknowledging. walking_demo's recorders and launch/walking.launch.py's run with it.
RECORDER_ENV = {"FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}


def private_domain_id(seed=None):
    """A ROS_DOMAIN_ID in 1..100 unlikely to be in use by another run on this machine."""
    rng = random.Random(seed if seed is not None else (os.getpid() ^ time.time_ns()))
    return rng.randint(1, 100)


def ros_environment(domain_id):
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env.pop("RMW_IMPLEMENTATION", None)
    return env


def _param_args(params):
    out = []
    for k, v in params.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        out += ["-p", f"{k}:={v}"]
    return out


class NodeGroup:
    """The processes of one run. Use as a context manager so they are always stopped."""

    def __init__(self, specs, domain_id, log_dir):
        self.specs = list(specs)
        self.domain_id = domain_id
        self.log_dir = log_dir
        self.env = ros_environment(domain_id)
        self.procs = {}
        self.logs = {}
        os.makedirs(log_dir, exist_ok=True)

    def start(self, spec):
        """Start one node process (replacing a dead one of the same name)."""
        cmd = [*spec.prefix, sys.executable, "-m", spec.module, *spec.args, "--ros-args"]
        if spec.config:
            cmd += ["--params-file", _config(spec.package, spec.config)]
        cmd += _param_args(spec.params)
        log = open(os.path.join(self.log_dir, f"{spec.name}.log"), "ab")
        self.logs[spec.name] = log
        env = dict(self.env, **spec.env)
        self.procs[spec.name] = subprocess.Popen(cmd, env=env, stdout=log,
                                                 stderr=subprocess.STDOUT,
                                                 start_new_session=True)
        return self.procs[spec.name]

    def start_all(self):
        for spec in self.specs:
            self.start(spec)
        return self

    def alive(self):
        return {n: p.poll() is None for n, p in self.procs.items()}

    def kill(self, name, sig=signal.SIGKILL):
        p = self.procs.get(name)
        if p is not None and p.poll() is None:
            os.killpg(p.pid, sig)
            p.wait(timeout=10)

    def stop(self, timeout=5.0):
        """SIGINT every process, then SIGTERM, then SIGKILL those still running."""
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 2.0),
                          (signal.SIGKILL, 2.0)):
            running = [p for p in self.procs.values() if p.poll() is None]
            if not running:
                break
            for p in running:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for p in running:
                try:
                    p.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for log in self.logs.values():
            log.close()
        return {n: p.returncode for n, p in self.procs.items()}

    def __enter__(self):
        return self.start_all()

    def __exit__(self, *exc):
        self.stop()
        return False
