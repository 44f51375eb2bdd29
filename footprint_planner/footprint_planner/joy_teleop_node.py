"""joy_teleop: sensor_msgs/Joy on /joy -> /cmd_vel, /walking/torso_posture,
/walking/arm_posture, /walking/step_cycle (mapping in teleop_joy.py, config/joy_teleop.yaml).

/cmd_vel is published at ``limits.publish_rate`` (zero once no Joy came for
``limits.joy_timeout``); posture, arm preset and step cycle on change and every
``limits.refresh_period``.
"""

from geometry_msgs.msg import Twist, Vector3
from rclpy.node import Node
from sensor_msgs.msg import Joy
from std_msgs.msg import Float64, String

from walking_common.node_util import ParameterGroups, run_node

from .node_util import ThrottledLogger
from .teleop_joy import JoyLimits, JoyMapping, JoyTeleop

NODE_NAME = "joy_teleop"
GROUPS = {"mapping": JoyMapping, "limits": JoyLimits}
LOG_THROTTLE_S = 2.0


class JoyTeleopNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.params = ParameterGroups(self, GROUPS, self._apply)
        groups = self.params.build()
        self.teleop = JoyTeleop(groups["mapping"], groups["limits"])
        self.log = ThrottledLogger(self.get_logger(), LOG_THROTTLE_S)
        self.pub_cmd = self.create_publisher(Twist, "/cmd_vel", 10)
        self.pub_torso = self.create_publisher(Vector3, "/walking/torso_posture", 10)
        self.pub_arm = self.create_publisher(String, "/walking/arm_posture", 10)
        self.pub_cycle = self.create_publisher(Float64, "/walking/step_cycle", 10)
        self.create_subscription(Joy, "/joy", self._on_joy, 10)
        self._dead = True
        self._make_timers(groups["limits"])

    def _make_timers(self, limits):
        for name in ("timer", "refresh_timer"):
            if hasattr(self, name):
                getattr(self, name).cancel()
                self.destroy_timer(getattr(self, name))
        self.timer = self.create_timer(1.0 / limits.publish_rate, self._tick)
        self.refresh_timer = self.create_timer(limits.refresh_period, self._refresh)

    def _apply(self, groups):
        self.teleop.mapping, self.teleop.limits = groups["mapping"], groups["limits"]
        self._make_timers(groups["limits"])

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_joy(self, msg):
        out = self.teleop.update(list(msg.axes), list(msg.buttons), self._now())
        for w in out.warnings:
            self.log.warn(w)
        if out.torso_posture is not None:
            self._publish_torso()
        if out.arm_posture is not None:
            self.get_logger().info(f"arm posture {out.arm_posture}")
            self._publish_arm()
        if out.step_cycle is not None:
            self.get_logger().info(f"step cycle {out.step_cycle:.2f} s")
            self._publish_cycle()

    def _publish_torso(self):
        x, y, z = self.teleop.torso
        self.pub_torso.publish(Vector3(x=x, y=y, z=z))

    def _publish_arm(self):
        self.pub_arm.publish(String(data=self.teleop.arm))

    def _publish_cycle(self):
        self.pub_cycle.publish(Float64(data=float(self.teleop.step_cycle)))

    def _refresh(self):
        self._publish_torso()
        self._publish_arm()
        self._publish_cycle()

    def _tick(self):
        now = self._now()
        dead = self.teleop.expired(now)
        if dead != self._dead:
            self._dead = dead
            if dead:
                self.get_logger().warning(
                    f"no /joy for {self.teleop.limits.joy_timeout} s: zero velocity")
        vx, vy, wz = self.teleop.twist(now)
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self.pub_cmd.publish(msg)

    def destroy_node(self):
        if self.context.ok():   # after Ctrl-C the context is gone; the planner's dead-man stops
            self.pub_cmd.publish(Twist())
        return super().destroy_node()


def main(args=None):
    return run_node(JoyTeleopNode, args, name=NODE_NAME,
                    params=("footprint_planner", "joy_teleop.yaml"))


if __name__ == "__main__":
    main()
