"""The simulator behind a small interface (reset, step, set references, observe, close).

Anything that drives the H7 (the bridge node, the standing demo, tests, the renderer) talks to
a ``SimBackend``; ``PyBulletBackend`` is the one implementation.
"""

import abc

import numpy as np


class SimBackend(abc.ABC):
    """A simulated H7. Joint arrays are (36,) in ``h7_description.JOINT_NAMES`` order."""

    #: Integration step [s].
    timestep: float

    @abc.abstractmethod
    def reset(self, joint_positions=None, base_position=None, base_orientation=None):
        """Put the robot in ``joint_positions`` [rad] (default: ``reset_pose()``), at rest.

        ``base_position`` [m] of ``base_link`` in odom: None puts it at (0, 0) with the lower
        sole exactly on the ground; a 2-vector gives x, y and the same grounded height; a
        3-vector is used as is. ``base_orientation`` xyzw (default upright, facing +x).
        The servo references become ``joint_positions``. Returns the first Observation.
        """

    @abc.abstractmethod
    def step(self, n=1):
        """Advance ``n`` ticks of ``timestep`` holding the current references (plus the
        robot-side sole feedback of sole_feedback.py, updated every tick)."""

    @abc.abstractmethod
    def set_joint_references(self, positions, velocities=None):
        """Servo references: positions [rad] and velocities [rad/s] (default 0), (36,) each.

        Clamped to the joint limits of h7_description; raises InvalidReference on NaN/inf or a
        wrong shape (the previous references stay in force).
        """

    @abc.abstractmethod
    def observe(self):
        """The Observation of the current state."""

    @abc.abstractmethod
    def attach_payload(self, mass, link, position):
        """Carry a point mass ``mass`` [kg] at ``position`` (3,) [m] in ``link``'s frame.

        Replaces any previous payload; ``mass == 0`` clears it.
        """

    @abc.abstractmethod
    def clear_payload(self):
        """Remove the payload (no-op without one)."""

    @abc.abstractmethod
    def close(self):
        """Release the simulator; the backend is unusable afterwards."""

    @property
    def sole_feedback_offsets(self):
        """Ankle (pitch, roll) offsets [rad] (2, 2) the sole feedback adds now (l, r)."""
        return np.zeros((2, 2))

    @property
    @abc.abstractmethod
    def time(self):
        """Simulated time [s] since reset."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
