"""The browser view: the walking H7 in meshcat, from /joint_states and /odom, at 30 Hz.

Subscribes the measured joints, the root pose, the footprint plan, the ZMPs and the sole
wrenches, keeps them in a ``trajectory_manager.scene`` ``Scene`` (the bag's and the Foxglove
server's kinematics) and redraws the robot, its footprints and the ZMPs at ``rate`` (wall
time) when something new arrived. The meshcat server (a child process of this node, on
localhost) serves the page; its address is logged and written to ``url_file``. Open it in any
browser: no app needed.

Run: ``python -m h7_viewer.meshcat_node --ros-args --params-file h7_viewer/config/meshcat_view.yaml``
"""

import os
import sys

from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from walking_common.node_util import ParameterGroups, run_node

from trajectory_manager import scene as scene_mod

from .meshcat_scene import MeshcatScene, ViewSettings

NODE_NAME = "meshcat_view"
#: The parameters (fixed at start): ViewSettings, unprefixed.
PARAMETER_GROUPS = {"": ViewSettings}
LOG_THROTTLE_S = 5.0
_TYPES = {"/joint_states": JointState, "/odom": Odometry, "/walking/footprints": Path,
          "/zmp/desired": PointStamped, "/zmp/measured": PointStamped,
          "/l_sole/wrench": WrenchStamped, "/r_sole/wrench": WrenchStamped}


class MeshcatViewNode(Node):
    """Draws the walking robot in meshcat; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        if "use_sim_time" not in self._parameter_overrides:
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        settings = ParameterGroups(self, PARAMETER_GROUPS, None).build()[""]
        rate = settings.rate
        self.follow = settings.follow
        import meshcat

        self.vis = meshcat.Visualizer()
        # Every sample is kept (tf_period 0): the 30 Hz timer draws the latest one.
        self.scene = scene_mod.h7_scene(scene_mod.SceneParams(tf_period=0.0))
        self.view = MeshcatScene(self.vis, self.scene)
        self.view.build()
        self.url = self.vis.url()
        url_file = settings.url_file
        if url_file:
            os.makedirs(os.path.dirname(os.path.abspath(url_file)), exist_ok=True)
            with open(url_file, "w", encoding="utf-8") as f:
                f.write(self.url + "\n")
        self._fresh = False
        for topic, cls in _TYPES.items():
            self.create_subscription(cls, topic, lambda m, t=topic: self._on_message(t, m), 10)
        self.create_timer(1.0 / rate, self._on_timer,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"meshcat view: open {self.url} in a browser ({rate:g} Hz)")

    def _on_message(self, topic, msg):
        try:
            self.scene.feed(topic, msg)
        except Exception as e:  # noqa: BLE001 - a bad message must not stop the view
            self.get_logger().error(f"cannot use a {topic} message: {e}",
                                    throttle_duration_sec=LOG_THROTTLE_S)
            return
        self._fresh = self._fresh or topic in ("/joint_states", "/odom")

    def _on_timer(self):
        if not self._fresh:
            return
        self._fresh = False
        if self.view.draw() and self.follow:
            pose = self.scene.link_pose(self.scene.tree.root)
            if pose is not None:
                x, y, _ = pose[0]
                self.view.follow_camera((x, y, 0.6))

    def close(self):
        window = getattr(self.vis, "window", None)
        proc = getattr(window, "server_proc", None)
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()


def main(args=None):
    return run_node(MeshcatViewNode, args, name=NODE_NAME, close=MeshcatViewNode.close,
                    startup_errors=(ValueError, OSError, RuntimeError))

if __name__ == "__main__":
    sys.exit(main())
