"""Hook for an online balancer (paper Figure 6: the manager feeds Motor Servo AND Online Balancer).

The manager passes every reference chunk through ``Balancer.adjust`` before it is sent. The
default does nothing: the simulator executes the generated trajectory as planned. A feedback
balancer (e.g. ankle torque / ZMP compensation from /zmp/measured) would subclass this, keep its
own state from ``observe`` and return modified copies; it must stay vectorised over the chunk.
"""


class Balancer:
    """No-op balancer: references pass through unchanged."""

    def observe(self, now, measurement):
        """Take a feedback measurement (any mapping) at sim time ``now`` [s]. No-op here."""

    def adjust(self, times, positions, velocities):
        """Return (positions, velocities) for ``times`` (M,) [s]; (M, 36) [rad, rad/s] each."""
        return positions, velocities
