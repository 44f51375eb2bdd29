"""``make demo`` entry (``python -m h7_sim_bridge.demo``): the standing demo, same options."""

import sys

from .standing_demo import main

if __name__ == "__main__":
    sys.exit(main())
