"""Loaders of the H7 URDF, one per backend (as robot_descriptions.py does)."""

from .paths import urdf_path


def load_pinocchio():
    """The H7 as a ``pinocchio.Model`` with a free-flyer root (nq = 7 + 36, nv = 6 + 36).

    Pinocchio is imported here, not at module load, so that the description stays importable
    without it.
    """
    import pinocchio as pin

    return pin.buildModelFromUrdf(urdf_path(), pin.JointModelFreeFlyer())


def load_pybullet(client_id, base_position=(0.0, 0.0, 1.0), base_orientation=(0, 0, 0, 1),
                  self_collision=True, urdf=None):
    """Load the H7 into a connected PyBullet client; returns the body unique id.

    ``base_position`` [m] and ``base_orientation`` (x, y, z, w) place ``base_link``.
    With ``self_collision`` the links of the robot collide with each other (except
    parent-child pairs), which the simulator needs to tell a leg hitting the other leg.
    The URDF's inertias are used as given (URDF_USE_INERTIA_FROM_FILE). ``urdf``: another
    URDF file of the same robot (a simulator's perturbed copy), default the H7's.
    """
    import pybullet as p

    flags = p.URDF_USE_INERTIA_FROM_FILE
    if self_collision:
        flags |= p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    return p.loadURDF(urdf or urdf_path(), base_position, base_orientation, flags=flags,
                      physicsClientId=client_id)
