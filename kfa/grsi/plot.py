"""``plot``: a contact sheet (PNG grid) of GRSI poses rendered offscreen by MuJoCo."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from kfa.grsi.info import POSTURES, posture
from kfa.grsi.poses import inspect_poses
from kfa.grsi.store import SOURCE_NAMES, GrsiStates
from kfa.motion.io import atomic_write


class RenderUnavailable(RuntimeError):
    """No OpenGL context could be made (headless machine without EGL/OSMesa)."""


def open_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """``mujoco.Renderer`` or :class:`RenderUnavailable` with the backend's reason."""
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # the backends fail with ImportError, RuntimeError, FatalError...
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise RenderUnavailable(f"{reason} (MUJOCO_GL={os.environ.get('MUJOCO_GL', 'unset')})") from None


def pick(num_states: int, num: int, seed: int) -> np.ndarray:
    """Sorted indices of min(num, num_states) distinct states, drawn uniformly with ``seed``."""
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(num_states, size=min(num, num_states), replace=False))


def contact_sheet(states: GrsiStates, robot, out: str | Path, num: int = 36, seed: int = 0,
                  tile: tuple[int, int] = (240, 180)) -> int:
    """Render ``num`` states (a near-square grid), each framed on its pelvis from a fixed
    azimuth, labelled with row, source and posture; write ``out`` atomically. Returns the tiles
    drawn. Raises :class:`RenderUnavailable` when no OpenGL context can be made."""
    from PIL import Image, ImageDraw

    idx = pick(states.num_states, num, seed)
    q = states.qpos[idx]
    anchor = robot.body_id(robot.cfg.anchor_body)
    pose = posture(inspect_poses(robot, q).body_quat[:, anchor])
    w, h = tile
    cols = int(np.ceil(np.sqrt(len(idx))))
    rows = int(np.ceil(len(idx) / cols))
    sheet = Image.new("RGB", (cols * w, rows * h), (30, 30, 30))
    m = robot.model
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.azimuth, cam.elevation = 1.8, 135.0, -35.0
    with open_renderer(m, h, w) as renderer:
        for k, (row, qpos) in enumerate(zip(idx, q)):
            d.qpos[:] = qpos
            mujoco.mj_kinematics(m, d)
            cam.lookat[:] = [qpos[0], qpos[1], 0.2]
            renderer.update_scene(d, camera=cam)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            img = Image.fromarray(renderer.render())
            label = f"#{row} {SOURCE_NAMES[states.source[row]]} {POSTURES[pose[k]]}"
            ImageDraw.Draw(img).text((6, 4), label, fill=(255, 255, 255))
            sheet.paste(img, ((k % cols) * w, (k // cols) * h))
    atomic_write(Path(out), lambda tmp: sheet.save(tmp, format="PNG"))
    return len(idx)
