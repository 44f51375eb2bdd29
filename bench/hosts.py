"""The walking demo on three hosts (network namespaces) over the lossy link, measured (root).

    python bench/hosts.py [--scenario short|full] [--loss 0.02] [--delay 0.010 0.020]
        [--localhost] [--out DIR]

Runs the scenario (walking_demo's SHORT_SCENARIO or FULL_SCENARIO) with every node on its
host (h7_bringup.hosts; the robot behind lossy_link), or with ``--localhost`` all on this
host's loopback as ``make demo`` does, and prints one JSON line: the delivery delay of
/walking/joint_trajectory (the generator's publish to the manager's receipt, wall, p50 p99
max), the request hop and request-to-answer times, the updates accepted and dropped (by
reason), steps, fall, real-time factor, the link's counts and the machine's load average
before and after.
"""

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import soak  # noqa: E402
from h7_bringup.hosts import Hosts  # noqa: E402
from h7_bringup.walking_demo import FULL_SCENARIO, SHORT_SCENARIO  # noqa: E402

SCENARIOS = {"short": SHORT_SCENARIO, "full": FULL_SCENARIO}


def measure(scenario, out_dir, hosts=None):
    with soak.System(scenario, out_dir, log=lambda *a: None, hosts=hosts) as system:
        finished = system.spin()
        s = system.summary()
    return {
        "finished": finished, "fell": s["fell"], "steps": s["steps"],
        "updates_accepted": s["updates_accepted"], "updates_dropped": s["updates_rejected"],
        "joint_trajectory_delivery_s": s["generation_answer_hop_s"],
        "request_delivery_s": s["generation_request_hop_s"],
        "request_to_answer_s": s["generation_request_to_answer_s"],
        "real_time_factor": s["real_time_factor"],
        "command_following_turn_capped": s.get("command_following", {}).get("turn_capped"),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=sorted(SCENARIOS), default="short")
    parser.add_argument("--loss", type=float, default=0.02)
    parser.add_argument("--delay", type=float, nargs=2, default=(0.010, 0.020))
    parser.add_argument("--localhost", action="store_true",
                        help="all nodes on this host's loopback (the baseline)")
    parser.add_argument("--out", default="out/bench_hosts")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    load0, wall0 = os.getloadavg(), time.monotonic()
    scenario = SCENARIOS[args.scenario]
    if args.localhost:
        result = measure(scenario, args.out)
    else:
        with Hosts(args.out, loss=args.loss, delay=args.delay) as hosts:
            result = measure(scenario, args.out, hosts)
            result["link"] = hosts.link_stats()
    result.update({"scenario": args.scenario, "layout": "localhost" if args.localhost
                   else "hosts", "wall_s": time.monotonic() - wall0,
                   "load_average_before": load0, "load_average_after": os.getloadavg()})
    print(json.dumps(result))
    return 0 if result["finished"] and not result["fell"] else 1


if __name__ == "__main__":
    sys.exit(main())
