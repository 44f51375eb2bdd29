"""Workspace-wide pytest set-up: every test session talks DDS on its own domain, locally."""

import os

# A domain of our own per session (0-101 are valid with the default port mapping; skip 0, the
# default everyone else uses), so parallel runs on one machine never see each other's nodes.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
