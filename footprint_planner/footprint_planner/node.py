"""footprint_planner_node: /walking/plan_request -> /walking/footprints (docs/interfaces.md).

Thin rclpy wrapper around FootprintPlanner: it keeps the latest /cmd_vel (with a dead-man
timeout in sim time) and /walking/step_cycle, converts each plan request into a Stance and
publishes the plan. Parameters: config/footprint_planner.yaml.
"""

import math

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64

from walking_common.messages import (quaternion_from_yaw, seconds_to_stamp, stamp_to_seconds,
                                     yaw_from_quaternion)
from walking_common.node_util import ParameterGroups, run_node

from .command import Command, Velocity
from .config import PLANNER_GROUPS
from .errors import FootprintPlannerError
from .footprint import Footprint, FootPose, Stance
from .node_util import ThrottledLogger
from .planner import FootprintPlanner

NODE_NAME = "footprint_planner_node"
SOLE_SIDES = {"l_sole": "l", "r_sole": "r"}
SIDE_SOLES = {v: k for k, v in SOLE_SIDES.items()}
#: header.frame_id of a plan request: the robot stands still / walks at t2.
STANDING, WALKING = "standing", "walking"
#: Depth of the command subscription: only the newest command matters, a flood just drops.
COMMAND_QUEUE = 1
REQUEST_QUEUE = 10


class FootprintPlannerNode(Node):
    """Plans footprints on every /walking/plan_request."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.params = ParameterGroups(self, PLANNER_GROUPS, self._apply_parameters)
        groups = self.params.build()
        self.settings = groups[""]
        self.planner = FootprintPlanner(groups["step_limits"], groups["timing"],
                                        groups["command"], tracking=groups["tracking"])
        self.log = ThrottledLogger(self.get_logger(), self.settings.log_throttle)

        self._twist = (0.0, 0.0, 0.0)
        self._twist_time = None          # sim time [s] of the last /cmd_vel
        self._unstamped_twist = None     # a /cmd_vel that came before the first /clock
        self._step_cycle = None          # last /walking/step_cycle (sanitised by the core)
        self._dead = True                # dead-man tripped (reported on change only)
        self.create_subscription(Twist, "/cmd_vel", self._on_cmd_vel,
                                 QoSProfile(depth=COMMAND_QUEUE))
        self.create_subscription(Float64, "/walking/step_cycle", self._on_step_cycle,
                                 QoSProfile(depth=COMMAND_QUEUE))
        self.create_subscription(Path, "/walking/plan_request", self._on_plan_request,
                                 QoSProfile(depth=REQUEST_QUEUE))
        self.pub = self.create_publisher(Path, "/walking/footprints", REQUEST_QUEUE)
        self.get_logger().info("footprint planner ready")

    # -- parameters -------------------------------------------------------------------------

    def _apply_parameters(self, groups):
        """A validated parameter change (raises InvalidParameter to refuse it)."""
        self.planner.reconfigure(groups["step_limits"], groups["timing"], groups["command"],
                                 groups["tracking"])
        self.settings = groups[""]
        self.log.throttle.period = self.settings.log_throttle

    # -- inputs -----------------------------------------------------------------------------

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_cmd_vel(self, msg):
        twist = (msg.linear.x, msg.linear.y, msg.angular.z)
        now = self._now()
        if now <= 0.0:
            # Sim time has not started (no /clock yet): the command has no time to age from,
            # so it counts as received when the clock starts rather than as long dead.
            self._unstamped_twist = twist
            return
        self._take_twist(twist, now)

    def _take_twist(self, twist, now):
        self._twist, self._twist_time = twist, now
        self._unstamped_twist = None     # a stamped command supersedes an unstamped one
        # The commanded path, integrated as the commands come (the dead-man ends each one).
        self.planner.track.command(now, Velocity(*twist), now + self.settings.cmd_timeout)

    def _on_step_cycle(self, msg):
        self._step_cycle = msg.data

    def _command(self):
        """The command in force: the last /cmd_vel unless older than cmd_timeout (dead-man)."""
        now = self._now()
        if self._unstamped_twist is not None and now > 0.0:
            self._take_twist(self._unstamped_twist, now)
        if self._twist_time is not None and now < self._twist_time:
            self._twist_time = now       # sim time went back (reset): count it as fresh
        age = math.inf if self._twist_time is None else now - self._twist_time
        dead = age > self.settings.cmd_timeout
        if dead != self._dead:
            self._dead = dead
            if dead:
                self.get_logger().warning(
                    f"no /cmd_vel for {age:.2f} s (> cmd_timeout {self.settings.cmd_timeout} s):"
                    " zero command")
            else:
                self.get_logger().info("/cmd_vel received: following it")
        twist = (0.0, 0.0, 0.0) if dead else self._twist
        return Command(*twist, step_cycle=self._step_cycle)

    def _stance(self, msg):
        """(Stance, previous first landing or None) from a plan request; raises ValueError."""
        if len(msg.poses) < 2:
            raise ValueError(f"plan request needs 2 feet poses, got {len(msg.poses)}")
        feet = {}
        for pose in msg.poses[:2]:
            side = SOLE_SIDES.get(pose.header.frame_id)
            if side is None:
                raise ValueError(f"plan request foot frame {pose.header.frame_id!r} is not "
                                 "l_sole/r_sole")
            feet[side] = FootPose(pose.pose.position.x, pose.pose.position.y,
                                  yaw_from_quaternion(pose.pose.orientation))
        if len(feet) != 2:
            raise ValueError("plan request has the same foot twice: "
                             f"{msg.poses[0].header.frame_id!r}")
        swing = SOLE_SIDES[msg.poses[0].header.frame_id]
        stance = Stance(stamp_to_seconds(msg.header.stamp), swing, feet["l"], feet["r"])
        previous = None
        if len(msg.poses) > 2:
            p = msg.poses[2]
            side = SOLE_SIDES.get(p.header.frame_id)
            if side is None:
                self.log.warn(f"previous landing frame {p.header.frame_id!r} unknown: ignored")
            else:
                previous = Footprint(side, p.pose.position.x, p.pose.position.y,
                                     yaw_from_quaternion(p.pose.orientation),
                                     stamp_to_seconds(p.header.stamp))
        return stance, previous

    def _on_plan_request(self, msg):
        kind = msg.header.frame_id
        if kind not in (STANDING, WALKING):
            self.log.warn(f"plan request header.frame_id {kind!r} is neither 'standing' nor "
                          "'walking': taken as walking")
        standing = kind == STANDING
        try:
            stance, previous = self._stance(msg)
            plan = self.planner.plan(stance, self._command(), previous, standing)
        except (FootprintPlannerError, ValueError) as exc:
            self.log.warn(f"plan request rejected: {exc}")
            return
        for warning in plan.warnings:
            self.log.warn(warning)
        self.pub.publish(self._to_path(msg.header.stamp, plan.footprints))

    def _to_path(self, stamp, footprints):
        out = Path()
        out.header.stamp = stamp
        out.header.frame_id = "odom"
        for fp in footprints:
            ps = PoseStamped()
            ps.header.frame_id = SIDE_SOLES[fp.side]
            ps.header.stamp = seconds_to_stamp(fp.landing_time)
            ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = fp.x, fp.y, 0.0
            quaternion_from_yaw(ps.pose.orientation, fp.yaw)
            out.poses.append(ps)
        return out


def main(args=None):
    return run_node(FootprintPlannerNode, args, name=NODE_NAME,
                    params=("footprint_planner", "footprint_planner.yaml"))


if __name__ == "__main__":
    main()
