"""pattern_generator_node with the arm presets' periodic motions (Figure 10's bottle swing).

    python -m h7_sim_bridge.bottle_demo --ros-args --params-file pattern_generator.yaml

The generator core takes a periodic upper-body motion (``generate(...,
upper_body_motion=callable(t_abs) -> (N, 22))``) and pattern_generator.upper_body defines one
per preset (``PERIODIC``, ``preset_motion(name)``, e.g. ``shake_bottle``), but
pattern_generator_node passes only the preset's fixed target. Until it also passes
``upper_body_motion=preset_motion(self.arm_preset)``, this stand-in runs the same node with
every generation given the current preset's motion (a motion the node passes itself is kept).
Same node name, topics and parameters; ``walking_demo --variant bottle`` starts it in place of
pattern_generator.node.
"""

import rclpy
from rclpy.executors import ExternalShutdownException

from pattern_generator.node import PatternGeneratorNode
from pattern_generator.upper_body import preset_motion


class _WithPresetMotion:
    """A PatternGenerator whose generate() adds the node's current preset motion."""

    def __init__(self, generator, node):
        self._generator = generator
        self._node = node

    def __getattr__(self, name):
        return getattr(self._generator, name)

    def generate(self, connection, steps, **kwargs):
        if kwargs.get("upper_body_motion") is None:
            kwargs["upper_body_motion"] = preset_motion(self._node.arm_preset)
        return self._generator.generate(connection, steps, **kwargs)


class PeriodicArmsGeneratorNode(PatternGeneratorNode):
    """PatternGeneratorNode whose generator (also a rebuilt one after a parameter change)
    follows the periodic part of the arm preset."""

    @property
    def gen(self):
        return self._periodic_gen

    @gen.setter
    def gen(self, generator):
        self._periodic_gen = _WithPresetMotion(generator, self)


def main(args=None):
    rclpy.init(args=args)
    node = None
    try:
        node = PeriodicArmsGeneratorNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
