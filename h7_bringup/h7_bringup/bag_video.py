"""A GIF of a recorded walk: the bag's /joint_states and /odom replayed kinematically.

    python -m h7_bringup.bag_video out/demo/walk.mcap --out out/demo/walk.gif [--fps 10]

No physics runs: every frame puts the H7 of a PyBullet scene (DIRECT, TinyRenderer, no
display needed) into the measured joint angles and the measured root pose at that simulated
time, and draws a carried payload (/walking/payload) as the simulator's orange sphere at the
hand. What the GIF shows is therefore exactly what the simulated robot did.

The camera follows the robot: it looks at the root's (x, y) and turns with its heading
(smoothed over ``HEADING_SMOOTHING`` so the sway of every step does not shake the picture),
so that the robot is seen from the same side through turns; 640 x 480, where the limbs can be
told apart.
"""

import argparse
import dataclasses
import logging
import math
import sys

import numpy as np
import pybullet as p

import h7_description as hd
from h7_sim_bridge.errors import InvalidReference
from h7_sim_bridge.pybullet_backend import PAYLOAD_RADIUS, PyBulletBackend
from h7_sim_bridge.render import Camera, render_image, write_gif

_log = logging.getLogger(__name__)

#: Frames per second of simulated time in the GIF.
DEFAULT_FPS = 10.0
#: The camera: looking at the robot's right side (where a payload is carried), a little from
#: the front, following it; ``yaw`` is relative to the robot's heading [deg].
DEFAULT_CAMERA = Camera(width=640, height=480, distance=2.4, yaw=135.0, pitch=-12.0,
                        target_height=0.55)
#: The heading the camera turns with is the root's yaw averaged over this window [s].
HEADING_SMOOTHING = 1.0
#: Colour of the drawn payload (the simulator's sphere colour).
PAYLOAD_RGBA = (0.9, 0.3, 0.1, 1.0)


def _stamp(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def load_replay(bag):
    """(t (N,), q (N, 36), odom t (M,), base pos (M, 3), base quat (M, 4) xyzw, payload events
    [(t, mass, link, (3,) offset)]) from a bag, simulated time [s]."""
    from trajectory_manager.bag import read_messages

    js_t, js_q, od_t, od_p, od_q, payload = [], [], [], [], [], []
    for m in read_messages(bag, topics=["/joint_states", "/odom", "/walking/payload"]):
        msg = m.message
        if m.topic == "/joint_states":
            names = list(msg.name)
            try:
                order = [names.index(n) for n in hd.JOINT_NAMES]
            except ValueError:
                continue
            js_t.append(_stamp(msg.header))
            js_q.append(np.asarray(msg.position, float)[order])
        elif m.topic == "/odom":
            pp, qq = msg.pose.pose.position, msg.pose.pose.orientation
            od_t.append(_stamp(msg.header))
            od_p.append((pp.x, pp.y, pp.z))
            od_q.append((qq.x, qq.y, qq.z, qq.w))
        else:
            c = msg.inertia.com
            # The message has no sim stamp of its own meaning: use the bag's log time.
            payload.append((m.log_time_ns * 1e-9, float(msg.inertia.m), msg.header.frame_id,
                            (c.x, c.y, c.z)))
    if not js_t or not od_t:
        raise InvalidReference(f"{bag!r} has no /joint_states or no /odom to replay")
    return (np.array(js_t), np.array(js_q), np.array(od_t), np.array(od_p), np.array(od_q),
            payload)


def _payload_at(events, t):
    current = None
    for e in events:
        if e[0] <= t:
            current = e if e[1] > 0 else None
    return current


def smoothed_heading(od_t, od_q, times, window=HEADING_SMOOTHING):
    """The root's yaw [rad] (unwrapped) averaged over ``window`` [s] around each of ``times``."""
    x, y, z, w = od_q.T
    yaw = np.unwrap(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
    out = np.empty(len(times))
    for k, t in enumerate(times):
        sel = np.abs(od_t - t) <= window / 2
        out[k] = yaw[sel].mean() if sel.any() else np.interp(t, od_t, yaw)
    return out


def render_bag(bag, out, fps=DEFAULT_FPS, camera=DEFAULT_CAMERA, max_frames=None):
    """Write the GIF of ``bag`` to ``out``; returns ``out``. ``camera.yaw`` is taken relative
    to the robot's smoothed heading."""
    js_t, js_q, od_t, od_p, od_q, events = load_replay(bag)
    t0, t1 = max(js_t[0], od_t[0]), min(js_t[-1], od_t[-1])
    times = np.arange(t0, t1, 1.0 / fps)
    if max_frames is not None:
        times = times[:max_frames]
    heading = smoothed_heading(od_t, od_q, times)
    # Measured angles may sit a hair outside the joint ranges (servo overshoot at a stop).
    lower, upper, _, _ = hd.joint_limit_arrays()
    js_q = np.clip(js_q, lower, upper)
    backend = PyBulletBackend()
    c = backend.client_id
    links = backend.link_names()
    sphere = None
    frames = []
    try:
        for t, yaw in zip(times, heading):
            k = min(int(np.searchsorted(js_t, t)), js_t.size - 1)
            j = min(int(np.searchsorted(od_t, t)), od_t.size - 1)
            backend.reset(js_q[k], od_p[j], od_q[j])
            pl = _payload_at(events, t)
            if pl is not None and pl[2] in links:
                if sphere is None:
                    visual = p.createVisualShape(p.GEOM_SPHERE, radius=2 * PAYLOAD_RADIUS,
                                                 rgbaColor=PAYLOAD_RGBA, physicsClientId=c)
                    sphere = p.createMultiBody(0.0, -1, visual, physicsClientId=c)
                li = links.index(pl[2]) - 1       # base_link is first, PyBullet's -1
                if li < 0:
                    lpos, lorn = p.getBasePositionAndOrientation(backend.robot_id,
                                                                 physicsClientId=c)
                else:
                    st = p.getLinkState(backend.robot_id, li, computeForwardKinematics=1,
                                        physicsClientId=c)
                    lpos, lorn = st[4], st[5]
                wpos, _ = p.multiplyTransforms(lpos, lorn, pl[3], (0, 0, 0, 1))
                p.resetBasePositionAndOrientation(sphere, wpos, (0, 0, 0, 1),
                                                  physicsClientId=c)
            elif sphere is not None:
                p.resetBasePositionAndOrientation(sphere, (0, 0, -10.0), (0, 0, 0, 1),
                                                  physicsClientId=c)
            frames.append(render_image(backend, dataclasses.replace(
                camera, yaw=camera.yaw + math.degrees(yaw), follow=True)))
    finally:
        backend.close()
    write_gif(frames, out, fps)
    _log.info("%s: %d frames (%.1f s) from %s", out, len(frames), len(frames) / fps, bag)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    parser.add_argument("--out", required=True, help="the .gif to write")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS)
    parser.add_argument("--max-frames", type=int, default=None)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    try:
        render_bag(args.bag, args.out, args.fps, max_frames=args.max_frames)
    except (InvalidReference, OSError) as exc:
        print(f"bag_video: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
