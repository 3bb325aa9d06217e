"""Offscreen MuJoCo rendering of an evaluation trial: robot (left) beside its reference (right)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np


def _camera(lookat: np.ndarray) -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [lookat[0], lookat[1], 0.7]
    cam.distance, cam.azimuth, cam.elevation = 3.2, 150.0, -12.0
    return cam


def render_side_by_side(model: mujoco.MjModel, robot_qpos: np.ndarray, ref_qpos: np.ndarray, path: Path,
                        fps: float, max_frames: int = 150, size: tuple[int, int] = (320, 240)) -> int:
    """Write an animated GIF of ``robot_qpos`` and ``ref_qpos`` (K, nq) at ``fps``, thinned to at
    most ``max_frames`` frames (every 2nd frame or sparser); each panel's camera follows its own
    pelvis. Shadows are off (software OpenGL renders them slowly). Returns the frames written."""
    from PIL import Image, ImageDraw

    w, h = size
    every = max(2, int(np.ceil(len(robot_qpos) / max_frames)))
    data = mujoco.MjData(model)
    frames = []
    with mujoco.Renderer(model, height=h, width=w) as renderer:
        for k in range(0, len(robot_qpos), every):
            panels = []
            for qpos, label in ((robot_qpos[k], "robot"), (ref_qpos[k], "reference")):
                data.qpos[:] = qpos
                mujoco.mj_kinematics(model, data)
                renderer.update_scene(data, camera=_camera(qpos[:3]))
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
                img = Image.fromarray(renderer.render())
                ImageDraw.Draw(img).text((8, 6), f"{label}  t={k / fps:4.1f}s", fill=(255, 255, 255))
                panels.append(img)
            frame = Image.new("RGB", (2 * w, h))
            frame.paste(panels[0], (0, 0))
            frame.paste(panels[1], (w, 0))
            frames.append(frame.quantize(colors=128, method=Image.Quantize.FASTOCTREE))
    if frames:
        frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 * every / fps), loop=0)
    return len(frames)
