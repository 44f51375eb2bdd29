"""Fall reaction: a robot whose attitude is beyond recovery is no longer commanded to walk.

The IMU's tilt from the attitude the references give the base (the angle between the base z
axis and the referenced one, h7_description.attitude; a torso posture command tilts the base
on purpose) above ``fall_tilt`` [rad] (params.FallParams) latches a fall in the manager
(``TrajectoryManager.fall``): it goes to ``safe_stop``, stops asking for trajectories and
holds the reference it had at that instant (a robot on the floor must not run the rest of a
walk). Only a restart of the manager (or of simulated time) clears it.
"""

import math

import h7_description as hd


def is_fall(orientation, params, reference=None):
    """(fallen, reason) for an IMU orientation (x, y, z, w), FallParams and the referenced base
    attitude (3, 3) (h7_description.referenced_base_attitude; None: upright)."""
    tilt = float(hd.tilt_of(orientation))
    if not params.fall_reaction or not math.isfinite(tilt):
        return False, ""
    if reference is not None:
        tilt = hd.tilt_from(hd.quaternion_matrix(orientation), reference)
    if tilt <= params.fall_tilt:
        return False, ""
    return True, (f"IMU tilt {math.degrees(tilt):.1f} deg"
                  + ("" if reference is None else " from its reference")
                  + f" > {math.degrees(params.fall_tilt):.1f} deg")
