"""Live views of the walking H7.

The core (``live``, ``meshcat_scene``, ``ws_client``) is ROS-free; ``foxglove_node`` (the
Foxglove WebSocket server) and ``meshcat_node`` (the browser view) are the rclpy nodes.
"""

from .live import VIEW_TOPICS, LatchedCache, LiveConfig, channel_schema

__all__ = ["VIEW_TOPICS", "LatchedCache", "LiveConfig", "channel_schema"]
