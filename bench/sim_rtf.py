"""Real-time factor and per-tick cost of the H7 simulation (h7_sim_bridge).

    .venv/bin/python bench/sim_rtf.py [--seconds 3] [--out out/bench/sim_rtf.json]

Measures, on this machine: the PyBullet step alone, step + observe at 200 Hz and every tick,
and the bridge node's tick (reference lookup, step, /clock every tick, state messages at
200 Hz and at 1 kHz) in-process without subscribers, in lockstep as fast as possible, plus
the realtime mode's achieved RTF. Prints and writes JSON.
"""

import argparse
import json
import os
import sys
import time


def _bench_backend(seconds):
    from h7_sim_bridge.pybullet_backend import PyBulletBackend

    out = {}
    with PyBulletBackend() as b:
        n = int(seconds / b.timestep)
        for label, every in (("step_only", 0), ("step_observe_200hz", 5),
                             ("step_observe_1khz", 1)):
            b.reset()
            t0 = time.perf_counter()
            for k in range(1, n + 1):
                b.step()
                if every and k % every == 0:
                    b.observe()
            wall = time.perf_counter() - t0
            out[label] = {"tick_ms": 1e3 * wall / n, "rtf": n * b.timestep / wall}
        t0 = time.perf_counter()
        for _ in range(1000):
            b.observe()
        out["observe_ms"] = (time.perf_counter() - t0)
    return out


def _bench_node(seconds, mode, state_rate, preload=False):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from h7_sim_bridge.node import SimBridgeNode

    rclpy.init()
    try:
        node = SimBridgeNode(parameter_overrides=[
            Parameter("mode", value=mode), Parameter("state_rate", value=float(state_rate))])
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        target = int(seconds / node._dt)
        if preload:  # lockstep with every reference already buffered: as fast as it goes
            import h7_description as hd
            import numpy as np

            q = np.tile(hd.reset_pose_array(), (target + 1, 1))
            node._buffer.insert(node._dt, hd.JOINT_NAMES, node._dt * np.arange(target + 1), q,
                                now_tick=0)
        t0 = time.perf_counter()
        node.spin_loop(ex, until=lambda: node._backend.ticks >= target)
        wall = time.perf_counter() - t0
        res = {"rtf": node._backend.time / wall,
               "tick_ms": 1e3 * node.stats["step_time_s"] / max(node.stats["ticks"], 1),
               "loop_ms_per_tick": 1e3 * wall / max(node.stats["ticks"], 1)}
        node.destroy_node()
        return res
    finally:
        rclpy.try_shutdown()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated time per case [s]")
    ap.add_argument("--out", default="out/bench/sim_rtf.json")
    args = ap.parse_args(argv)
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    res = {"backend": _bench_backend(args.seconds), "cpu_count": os.cpu_count(),
           "load_average": os.getloadavg()}
    # Node before any reference chunk = paced at real time; realtime mode likewise.
    res["node_realtime_200hz"] = _bench_node(args.seconds, "realtime", 200.0)
    res["node_realtime_1khz"] = _bench_node(args.seconds, "realtime", 1000.0)
    res["node_lockstep_buffered_200hz"] = _bench_node(args.seconds, "lockstep", 200.0, True)
    print(json.dumps(res, indent=2))
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(res, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
