"""Print the H7 description: joints with their source names, groups, limits, masses.

``ros2 run h7_description describe`` (or ``python -m h7_description.describe``).
"""

import argparse
import sys

from . import names
from .model import joint_limits, source_model
from .paths import urdf_path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", action="store_true", help="print the joint table as markdown")
    args = parser.parse_args(argv)
    lim = joint_limits()
    inv = {v: k for k, v in names.SOURCE_TO_URDF_JOINT.items()}
    print(f"URDF: {urdf_path()}")
    mass = sum(v["mass"] for v in source_model()["links"].values())
    print(f"total mass: {mass:.3f} kg, {len(names.JOINT_NAMES)} joints")
    if args.markdown:
        print("| URDF joint | source joint | lower [rad] | upper [rad] | velocity [rad/s] |")
        print("|---|---|---|---|---|")
    for n in names.JOINT_NAMES:
        j = lim[n]
        if args.markdown:
            print(f"| {n} | {inv[n]} | {j.lower:.4f} | {j.upper:.4f} | {j.velocity:g} |")
        else:
            print(f"{n:18s} {inv[n]:18s} {j.lower:+.4f} {j.upper:+.4f} {j.velocity:g}")
    for g, js in names.JOINT_GROUPS.items():
        print(f"group {g}: {', '.join(js)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
