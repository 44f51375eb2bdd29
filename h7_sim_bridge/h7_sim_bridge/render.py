"""Offscreen rendering (PyBullet TinyRenderer, no display needed) with a camera that follows
the robot, and GIF writing with PIL."""

import logging
from dataclasses import dataclass

import numpy as np
import pybullet as p

from .errors import InvalidReference

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Camera:
    """A camera looking at a point above the robot's base.

    ``width`` x ``height`` [px], ``distance`` [m] from the target, ``yaw``/``pitch`` [deg]
    (PyBullet's debug-camera convention; yaw 45 looks at the robot's front-left side),
    ``target_height`` [m] above the ground, ``fov`` [deg], ``near``/``far`` clip planes [m].
    With ``follow`` the target moves with the base in x and y.
    """

    width: int = 320
    height: int = 240
    distance: float = 2.2
    yaw: float = 45.0
    pitch: float = -15.0
    target_height: float = 0.5
    fov: float = 50.0
    near: float = 0.05
    far: float = 20.0
    follow: bool = True


def render_image(backend, camera=Camera()):
    """One RGB image, (height, width, 3) uint8, of a PyBulletBackend's current state."""
    target = [0.0, 0.0, camera.target_height]
    if camera.follow:
        base = backend.base_pose()[0]
        target[0], target[1] = float(base[0]), float(base[1])
    view = p.computeViewMatrixFromYawPitchRoll(target, camera.distance, camera.yaw,
                                               camera.pitch, 0.0, 2)
    proj = p.computeProjectionMatrixFOV(camera.fov, camera.width / camera.height, camera.near,
                                        camera.far)
    _, _, rgba, _, _ = p.getCameraImage(camera.width, camera.height, view, proj,
                                        renderer=p.ER_TINY_RENDERER,
                                        physicsClientId=backend.client_id)
    img = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)
    return img[..., :3].copy()


def render_frames(backend, positions=None, velocities=None, reference_dt=None, duration=None,
                  fps=25.0, camera=Camera()):
    """Drive ``backend`` through a script of joint references and render it.

    ``positions`` (N, 36) [rad] and optional ``velocities`` (N, 36) [rad/s] are references
    every ``reference_dt`` [s] (default: the backend's timestep), applied from the backend's
    current time; after the script the last reference is held until ``duration`` [s] (default:
    the script's length). With no script the current references are held for ``duration``.
    Returns the list of RGB frames (one every 1/``fps`` s of simulated time).
    """
    dt = backend.timestep
    ref_dt = dt if reference_dt is None else float(reference_dt)
    q = None if positions is None else np.asarray(positions, dtype=float)
    if q is not None and (q.ndim != 2 or q.shape[1] != len(backend.joint_names) or not len(q)):
        raise InvalidReference(f"positions must be (N, {len(backend.joint_names)}), got "
                               f"{None if q is None else q.shape}")
    dq = None if velocities is None else np.asarray(velocities, dtype=float)
    if dq is not None and dq.shape != q.shape:
        raise InvalidReference(f"velocities shape {dq.shape} != positions shape {q.shape}")
    script_len = 0.0 if q is None else len(q) * ref_dt
    total = script_len if duration is None else float(duration)
    n_ticks = int(round(total / dt))
    frame_every = max(1, int(round(1.0 / (fps * dt))))
    frames = []
    for k in range(n_ticks):
        if q is not None:
            i = min(int(k * dt / ref_dt + 1e-9), len(q) - 1)
            backend.set_joint_references(q[i], None if dq is None else dq[i])
        backend.step()
        if k % frame_every == 0:
            frames.append(render_image(backend, camera))
    return frames


def write_gif(frames, path, fps=25.0):
    """Write RGB frames ((H, W, 3) uint8 each) as an animated GIF at ``fps``."""
    from PIL import Image

    if not frames:
        raise InvalidReference(f"no frames to write to {path!r}")
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=int(round(1000.0 / fps)), loop=0, optimize=False)
    _log.info("wrote %d frames to %s", len(images), path)
    return path
