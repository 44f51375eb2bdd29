"""Shared scenario builders for the pattern generator tests (not a test module)."""

import numpy as np

from pattern_generator.connection import connection_state
from pattern_generator.footprints import Footprint, Step
from pattern_generator.generator import PatternGenerator, generate_from_standing, standing_state


def forward_steps(feet, first_swing, n, length, cycle, ds_share=0.2, stop=True, lateral=0.0,
                  turn=0.0, cfg=None):
    """n walking steps of ``length`` [m] along the feet's heading, then the stopping step."""
    ds = round(cycle * ds_share / 0.005) * 0.005
    ss = cycle - ds
    feet = dict(feet)
    side = first_swing
    steps = []
    for i in range(n + (1 if stop else 0)):
        last = stop and i == n
        other = "l" if side == "r" else "r"
        sup = feet[other]
        yaw = sup.yaw + (0.0 if last else turn)
        width = 0.176 if side == "l" else -0.176
        fwd = 0.0 if last else length
        lat = 0.0 if last else lateral
        c, s = np.cos(yaw), np.sin(yaw)
        x = sup.x + c * fwd - s * (width + lat) if not last else sup.x - s * width
        y = sup.y + s * fwd + c * (width + lat) if not last else sup.y + c * width
        fp = Footprint(side, float(x), float(y), float(yaw))
        if last:
            steps.append(Step(fp, cfg.stopping_single_support if cfg else 0.5,
                              cfg.stopping_zmp_transfer if cfg else 0.3))
        else:
            steps.append(Step(fp, ss, ds))
        feet[side] = fp
        side = other
    return steps


def walk_pair(cycle=1.0, length=0.2, generator=None, **kw):
    """A trajectory from standing and the one connected to it at its next connection time."""
    g = generator or PatternGenerator()
    st = standing_state()
    first = generate_from_standing(g, st, forward_steps(st.feet, "r", 2, length, cycle,
                                                        cfg=g.cfg, **kw))
    c = connection_state(first)
    second = g.generate(c, forward_steps(c.feet, c.next_swing, 2, length, cycle, cfg=g.cfg,
                                         **kw))
    return g, first, second
