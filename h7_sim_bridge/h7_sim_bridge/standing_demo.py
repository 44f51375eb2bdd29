"""Standing demo: the H7 holds its reset pose under position control on the ground.

    python -m h7_sim_bridge.standing_demo --out out/demo [--gui] [--seconds 5] [--video]

Writes ``<out>/summary.json``: ``standing`` (no fall, root height within ``--height-tolerance``
of its start and tilt below ``--tilt-tolerance`` the whole time), ``root_height_m`` (final),
``root_height_drift_m`` (largest |height - start height|), ``max_tilt_deg``, ``sim_time_s``,
plus the final measured ZMP and sole loads; with ``--video`` also ``<out>/standing.gif``.
"""

import argparse
import json
import logging
import math
import os
import sys
import time

import numpy as np

from .config import SimConfig
from .pybullet_backend import PyBulletBackend

#: Acceptance of the demo: root height within 1 cm, tilt under 2 degrees.
HEIGHT_TOLERANCE_M = 0.01
TILT_TOLERANCE_DEG = 2.0
#: Root height and tilt are sampled every this many ticks.
SAMPLE_EVERY_TICKS = 10


def run_standing(seconds=5.0, config=None, backend=None, frame_callback=None,
                 frame_period=0.04, height_tolerance=HEIGHT_TOLERANCE_M,
                 tilt_tolerance_deg=TILT_TOLERANCE_DEG):
    """Hold the reset pose for ``seconds`` [s] of simulated time; returns the summary dict.

    ``frame_callback(backend)`` is called every ``frame_period`` [s] of simulated time (for
    rendering). A ``backend`` passed in is reset and left open; otherwise one is made and closed.
    """
    own = backend is None
    b = PyBulletBackend(config or SimConfig()) if own else backend
    try:
        obs = b.reset()
        z0 = float(obs.base_position[2])
        n_ticks = int(round(seconds / b.timestep))
        frame_every = max(1, int(round(frame_period / b.timestep)))
        heights, tilts, fallen, reasons = [], [], False, ()
        wall0 = time.perf_counter()
        for k in range(0, n_ticks, SAMPLE_EVERY_TICKS):
            b.step(min(SAMPLE_EVERY_TICKS, n_ticks - k))
            obs = b.observe()
            heights.append(float(obs.base_position[2]))
            tilts.append(obs.fall.tilt)
            if obs.fall.fallen and not fallen:
                fallen, reasons = True, obs.fall.reasons
            if frame_callback is not None and (k // SAMPLE_EVERY_TICKS) % max(
                    1, frame_every // SAMPLE_EVERY_TICKS) == 0:
                frame_callback(b)
        wall = time.perf_counter() - wall0
        heights = np.array(heights)
        drift = float(np.max(np.abs(heights - z0))) if heights.size else 0.0
        max_tilt = math.degrees(max(tilts)) if tilts else 0.0
        standing = (not fallen) and drift < height_tolerance and max_tilt < tilt_tolerance_deg
        return {
            "standing": bool(standing),
            "root_height_m": float(obs.base_position[2]),
            "root_height_start_m": z0,
            "root_height_drift_m": drift,
            "max_tilt_deg": max_tilt,
            "sim_time_s": float(b.time),
            "fallen": fallen,
            "fall_reasons": list(reasons),
            "zmp_measured_m": [float(v) for v in obs.zmp],
            "zmp_valid": obs.zmp_valid,
            "sole_normal_forces_n": [float(v) for v in obs.sole_forces[:, 2]],
            "wall_time_s": wall,
            "real_time_factor": float(b.time / wall) if wall > 0 else None,
        }
    finally:
        if own:
            b.close()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/demo", help="output directory")
    ap.add_argument("--gui", action="store_true", help="open the PyBullet window")
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated time [s]")
    ap.add_argument("--video", action="store_true", help="also render <out>/standing.gif")
    ap.add_argument("--fps", type=float, default=25.0, help="GIF frame rate [1/s]")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if not (math.isfinite(args.seconds) and args.seconds > 0):
        ap.error(f"--seconds must be > 0, got {args.seconds}")
    os.makedirs(args.out, exist_ok=True)
    frames, callback = [], None
    if args.video:
        from .render import Camera, render_image

        camera = Camera()

        def callback(backend):
            frames.append(render_image(backend, camera))
    summary = run_standing(args.seconds, SimConfig(gui=args.gui), frame_callback=callback,
                           frame_period=1.0 / args.fps)
    if args.video:
        from .render import write_gif

        path = os.path.join(args.out, "standing.gif")
        write_gif(frames, path, fps=args.fps)
        summary["video"] = path
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))
    return 0 if summary["standing"] else 1


if __name__ == "__main__":
    sys.exit(main())
