"""Leg kinematics the balancer needs each tick, from h7_description's model through Pinocchio.

All quantities are in the ``base_link`` frame (the root held at the identity): the centre of
mass, each sole frame's pose, and each leg's 6x6 sole Jacobian over its hip yaw ... ankle roll
joints (the toe joint is left as referenced). One ``evaluate`` is one forward kinematics pass.
"""

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import h7_description as hd
from h7_description.names import SIDES

#: Leg joints the balancer moves, hip to ankle (the toe stays as referenced).
LEG_JOINT_SUFFIXES = ("hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch",
                      "ankle_roll")


@dataclass(frozen=True)
class LegState:
    """Kinematics of one configuration, base_link frame.

    com: (3,) [m]; sole_pos: (2, 3) [m]; sole_rot: (2, 3, 3); rows in ``SIDES`` order.
    jacobian: (2, 6, 6) per leg, rows (linear x y z [m], angular x y z [rad]) of the sole frame
    expressed in base_link axes, columns ``LEG_JOINT_SUFFIXES``; None unless asked for.
    """

    com: np.ndarray
    sole_pos: np.ndarray
    sole_rot: np.ndarray
    jacobian: np.ndarray = None


class LegKinematics:
    """Pinocchio model of the H7 with the free-flyer root fixed at the identity."""

    def __init__(self):
        self.model = hd.load_pinocchio()
        self.data = self.model.createData()
        m = self.model
        self._q = pin.neutral(m)
        # Column of every h7_description joint in Pinocchio's configuration and velocity.
        self._iq = np.array([m.joints[m.getJointId(n)].idx_q for n in hd.JOINT_NAMES])
        self._sole = [m.getFrameId(hd.SOLE_FRAMES[s]) for s in SIDES]
        #: (2, 6) columns of the leg joints in JOINT_NAMES, SIDES order.
        self.leg_columns = np.array([[hd.JOINT_NAMES.index(f"{s}_{j}") for j in
                                      LEG_JOINT_SUFFIXES] for s in SIDES])
        self._iv = np.array([[m.joints[m.getJointId(hd.JOINT_NAMES[c])].idx_v for c in row]
                             for row in self.leg_columns])
        self.total_mass = float(sum(i.mass for i in m.inertias))

    def evaluate(self, q, jacobian=False):
        """LegState of joint angles ``q`` (36,) [rad], ``h7_description.JOINT_NAMES`` order."""
        m, d = self.model, self.data
        self._q[self._iq] = q
        com = pin.centerOfMass(m, d, self._q, False).copy()
        pin.updateFramePlacements(m, d)
        pos = np.array([d.oMf[f].translation for f in self._sole])
        rot = np.array([d.oMf[f].rotation for f in self._sole])
        jac = None
        if jacobian:
            pin.computeJointJacobians(m, d, self._q)
            jac = np.array([pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)[:, iv]
                            for f, iv in zip(self._sole, self._iv)])
        return LegState(com, pos, rot, jac)
