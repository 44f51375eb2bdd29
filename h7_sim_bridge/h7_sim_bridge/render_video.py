"""Render a simulation of a joint-reference script to a GIF (PIL) or MP4 (imageio-ffmpeg, only
if installed).

    render_video --out out/video.gif [--script refs.npz] [--seconds 3] [--fps 25]

``--script``: an .npz with ``positions`` (N, 36) [rad] in h7_description.JOINT_NAMES order,
optional ``velocities`` (N, 36) [rad/s] and ``dt`` [s] (default 0.001). Without a script the
robot waves its right arm from the reset pose (a smoke test of the pipeline). Others can call
``h7_sim_bridge.render.render_frames(backend, ...)`` and ``write_gif`` directly (e.g. to
replay a bag's /joint_commands).
"""

import argparse
import logging
import os
import sys

import numpy as np

import h7_description as hd

from .errors import InvalidReference
from .pybullet_backend import PyBulletBackend
from .render import Camera, render_frames, write_gif


def wave_script(seconds, dt=1e-3):
    """(positions (N, 36), velocities (N, 36)): right arm raised sideways and waved."""
    n = int(round(seconds / dt))
    t = dt * np.arange(n)
    q = np.tile(hd.reset_pose_array(), (n, 1))
    dq = np.zeros_like(q)
    j_roll = hd.JOINT_NAMES.index("r_shoulder_roll")
    j_elbow = hd.JOINT_NAMES.index("r_elbow_pitch")
    ramp = np.clip(t / 1.0, 0.0, 1.0)
    s = 0.5 * (1 - np.cos(np.pi * ramp))
    q[:, j_roll] = -1.2 * s
    q[:, j_elbow] = -0.8 * s + 0.4 * np.sin(2 * np.pi * 1.0 * t) * s
    dq[:, j_roll] = np.gradient(q[:, j_roll], dt)
    dq[:, j_elbow] = np.gradient(q[:, j_elbow], dt)
    return q, dq


def load_script(path):
    """(positions, velocities or None, dt) from an .npz script file."""
    with np.load(path) as z:
        if "positions" not in z:
            raise InvalidReference(f"{path!r} has no 'positions' array")
        q = np.asarray(z["positions"], dtype=float)
        dq = np.asarray(z["velocities"], dtype=float) if "velocities" in z else None
        dt = float(z["dt"]) if "dt" in z else 1e-3
    return q, dq, dt


def write_video(frames, path, fps):
    """GIF by PIL; MP4 only when imageio-ffmpeg is importable."""
    if path.lower().endswith(".mp4"):
        try:
            import imageio_ffmpeg
        except ImportError:
            raise InvalidReference(f"MP4 needs imageio-ffmpeg (not installed); write a .gif "
                                   f"instead of {path!r}") from None
        h, w = frames[0].shape[:2]
        writer = imageio_ffmpeg.write_frames(path, (w, h), fps=fps)
        writer.send(None)
        for f in frames:
            writer.send(np.ascontiguousarray(f))
        writer.close()
        return path
    return write_gif(frames, path, fps)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/video.gif", help=".gif (or .mp4) to write")
    ap.add_argument("--script", help=".npz joint reference script (default: arm wave)")
    ap.add_argument("--seconds", type=float, default=None,
                    help="simulated time [s] (default: the script's length, 3 s for the wave)")
    ap.add_argument("--fps", type=float, default=25.0)
    ap.add_argument("--width", type=int, default=Camera.width)
    ap.add_argument("--height", type=int, default=Camera.height)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if args.script:
        q, dq, ref_dt = load_script(args.script)
    else:
        ref_dt = 1e-3
        q, dq = wave_script(args.seconds or 3.0, ref_dt)
    camera = Camera(width=args.width, height=args.height)
    with PyBulletBackend() as backend:
        frames = render_frames(backend, q, dq, reference_dt=ref_dt, duration=args.seconds,
                               fps=args.fps, camera=camera)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    write_video(frames, args.out, args.fps)
    print(f"wrote {len(frames)} frames to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
