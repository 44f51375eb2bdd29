"""teleop_keyboard: keys (a TTY's stdin and/or /teleop/keys) -> /cmd_vel.

The teleop_twist_keyboard layout (see teleop_keys.py). Keys come from stdin when it is a
terminal (cbreak mode: single key presses, Ctrl-C still stops the node) and from /teleop/keys
(std_msgs/String, every character one key) so that it can be driven without a terminal.
/cmd_vel is published at ``publish_rate``; no key for ``key_timeout`` [s] -> zero.
Parameters: config/teleop_keyboard.yaml.
"""

import queue
import select
import sys
import threading

from geometry_msgs.msg import Twist
from rclpy.node import Node
from std_msgs.msg import String

from walking_common.node_util import ParameterGroups, run_node

from .node_util import ThrottledLogger
from .teleop_keys import KeyboardSettings, KeyboardTeleop

NODE_NAME = "teleop_keyboard"
GROUPS = {"": KeyboardSettings}
#: Longest key-topic string taken at once (a flood of keys is cut, not queued forever).
MAX_KEYS_PER_MESSAGE = 64
STDIN_POLL_S = 0.1
#: Throttle period of the warnings [s].
LOG_THROTTLE_S = 2.0

USAGE = """Keyboard teleop (teleop_twist_keyboard layout), publishing /cmd_vel
   u    i    o       U    I    O        i/, forward/back   j/l turn   J/L side step
   j    k    l       J    K    L        q/z all speeds x1.1 / x0.9
   m    ,    .       M    <    >        w/x linear only    e/c turn only
k, space: stop.  Ctrl-C: quit."""


class TeleopKeyboardNode(Node):
    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.params = ParameterGroups(self, GROUPS, self._apply)
        self.teleop = KeyboardTeleop(self.params.build()[""])
        self.log = ThrottledLogger(self.get_logger(), LOG_THROTTLE_S)
        self.keys = queue.SimpleQueue()
        self.pub = self.create_publisher(Twist, "/cmd_vel", 10)
        self.create_subscription(String, "/teleop/keys", self._on_keys, 10)
        self.timer = self.create_timer(1.0 / self.teleop.settings.publish_rate, self._tick)
        self._stop = threading.Event()
        self._tty = None
        if sys.stdin is not None and sys.stdin.isatty():
            self._start_tty()

    def _apply(self, groups):
        settings = groups[""]
        self.teleop.settings = settings
        self.teleop.speed = min(max(self.teleop.speed, settings.min_speed), settings.max_speed)
        self.teleop.turn = min(max(self.teleop.turn, settings.min_turn), settings.max_turn)
        if hasattr(self, "timer"):
            self.timer.cancel()
            self.destroy_timer(self.timer)
            self.timer = self.create_timer(1.0 / settings.publish_rate, self._tick)

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_keys(self, msg):
        data = msg.data
        if len(data) > MAX_KEYS_PER_MESSAGE:
            self.log.warn(f"/teleop/keys message of {len(data)} keys: only the last "
                          f"{MAX_KEYS_PER_MESSAGE} are used")
            data = data[-MAX_KEYS_PER_MESSAGE:]
        for key in data:
            self._press(key)

    def _press(self, key):
        what = self.teleop.press(key, self._now())
        self.get_logger().debug(f"key {key!r}: {what}")
        if what.startswith("speed"):
            self.get_logger().info(what)

    def _tick(self):
        while True:
            try:
                self._press(self.keys.get_nowait())
            except queue.Empty:
                break
        vx, vy, wz = self.teleop.twist(self._now())
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self.pub.publish(msg)

    # -- terminal ---------------------------------------------------------------------------

    def _start_tty(self):
        import termios
        import tty

        fd = sys.stdin.fileno()
        self._tty = (fd, termios.tcgetattr(fd))
        tty.setcbreak(fd)
        print(USAGE, flush=True)
        threading.Thread(target=self._read_tty, args=(fd,), daemon=True).start()

    def _read_tty(self, fd):
        import os

        while not self._stop.is_set():
            ready, _, _ = select.select([fd], [], [], STDIN_POLL_S)
            if ready:
                data = os.read(fd, MAX_KEYS_PER_MESSAGE)
                if not data:
                    return
                for ch in data.decode(errors="ignore"):
                    self.keys.put(ch)

    def destroy_node(self):
        self._stop.set()
        if self._tty is not None:
            import termios

            termios.tcsetattr(self._tty[0], termios.TCSADRAIN, self._tty[1])
            self._tty = None
        # leave the robot with a zero command
        if self.context.ok():   # after Ctrl-C the context is gone; the planner's dead-man stops
            self.pub.publish(Twist())
        return super().destroy_node()


def main(args=None):
    return run_node(TeleopKeyboardNode, args, name=NODE_NAME,
                    params=("footprint_planner", "teleop_keyboard.yaml"))


if __name__ == "__main__":
    main()
