"""``python -m h7_sim_bridge.demo``: the standing demo, same options (``make demo`` runs the
walking demo, walking_demo.py)."""

import sys

from .standing_demo import main

if __name__ == "__main__":
    sys.exit(main())
