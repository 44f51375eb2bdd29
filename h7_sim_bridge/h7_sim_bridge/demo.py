"""``python -m h7_sim_bridge.demo``: the standing demo, same options (``make demo`` runs the
walking demo, h7_bringup.walking_demo)."""

import sys

from .standing_demo import main

if __name__ == "__main__":
    sys.exit(main())
