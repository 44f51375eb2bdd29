"""The walking demo's teleop script as a node of its own (the operator's host in hosts.py).

    python -m h7_bringup.scripted_teleop_node SCENARIO.json [--ros-args ...]

Plays the Segments of ``SCENARIO.json`` (a list of walking_demo.Segment fields) on /cmd_vel,
/walking/step_cycle, /walking/torso_posture, /walking/arm_posture and /walking/payload, on
simulated time from the first /clock it sees, exactly as the demo's Monitor does, and then
holds the last segment until it is stopped (SIGINT).
"""

import json
import sys

from rclpy.utilities import remove_ros_args
from walking_common.node_util import run_node

from .walking_demo import Monitor, Segment


def load_scenario(path):
    """The Segments stored in ``path`` (JSON list of their fields)."""
    with open(path) as f:
        rows = json.load(f)
    return tuple(Segment(**dict(r, torso=tuple(r.get("torso", (0.0, 0.0, 0.0)))))
                 for r in rows)


def save_scenario(scenario, path):
    with open(path, "w") as f:
        json.dump([dict(s.__dict__, torso=list(s.torso)) for s in scenario], f)


def main(argv=None):
    argv = sys.argv if argv is None else argv
    args = remove_ros_args(argv)[1:]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    scenario = load_scenario(args[0])
    return run_node(lambda: Monitor(scenario, teleop=True, observe=False, name="teleop"),
                    argv, name="teleop")

if __name__ == "__main__":
    sys.exit(main())
