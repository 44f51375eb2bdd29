"""ZMP distribution (Kajita et al., IROS 2010, section III-B): a commanded ZMP becomes one
centre of pressure per loaded sole and a share of the vertical force per foot.

Everything is in each sole's own frame (x forward, y left, origin at the sole centre, [m]).
A foot's CoP is the commanded ZMP clipped into that sole's rectangle shrunk by a margin; with
both feet loaded, the force share of each foot falls linearly with its CoP's distance from
the commanded ZMP (Kajita's alpha), so the net ZMP lies on the segment between the two CoPs
and equals the command whenever the command is inside one sole.
"""

import numpy as np


def clip_to_sole(points, half_length, half_width, margin):
    """Points (..., 2) [m] in sole frames clipped into the rectangle |x| <= half_length -
    margin, |y| <= half_width - margin."""
    hx = max(half_length - margin, 0.0)
    hy = max(half_width - margin, 0.0)
    return np.stack([np.clip(points[..., 0], -hx, hx), np.clip(points[..., 1], -hy, hy)],
                    axis=-1)


def distribute(zmp_in_soles, loaded, half_length, half_width, margin):
    """Per-foot CoP targets and force shares.

    zmp_in_soles: (2, 2) [m] the commanded ZMP expressed in each sole's frame (rows l, r).
    loaded: (2,) bool, soles in contact.
    Returns (cop (2, 2) [m] in each sole frame, share (2,) summing to 1 over the loaded soles,
    0 for the others; both 0 when no sole is loaded).
    """
    cop = clip_to_sole(np.asarray(zmp_in_soles, float), half_length, half_width, margin)
    loaded = np.asarray(loaded, bool)
    share = np.zeros(2)
    if loaded.all():
        d = np.linalg.norm(zmp_in_soles - cop, axis=1)
        total = d.sum()
        share[:] = (0.5, 0.5) if total < 1e-9 else (d[1] / total, d[0] / total)
    elif loaded.any():
        share[loaded] = 1.0
    return cop, share
