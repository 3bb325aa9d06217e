"""``plot``: a contact sheet (PNG grid) of GRSI poses rendered offscreen by MuJoCo, the robot of
each tile in the colour of its posture (:data:`POSTURE_COLOURS`: supine blue, prone orange), so
chest up and chest down are told apart at a glance."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from kfa.files import atomic_write
from kfa.grsi.info import POSTURES, posture
from kfa.grsi.poses import inspect_poses
from kfa.grsi.store import SOURCE_NAMES, GrsiStates

# RGB in 0..1 per posture (kfa.grsi.info.POSTURES): blue and orange stay apart for colour-blind readers
POSTURE_COLOURS = {"supine": (0.20, 0.45, 0.95), "prone": (0.95, 0.45, 0.10), "side": (0.30, 0.75, 0.30),
                   "sitting": (0.80, 0.80, 0.80), "inverted": (0.80, 0.30, 0.85)}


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


def tint_robot(scene: mujoco.MjvScene, model: mujoco.MjModel, rgb: tuple[float, float, float]) -> int:
    """Paint every robot geom of ``scene`` (those not on the world body: the floor stays) in
    ``rgb``; returns how many."""
    n = 0
    for g in scene.geoms[: scene.ngeom]:
        if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and model.geom_bodyid[g.objid] > 0:
            g.rgba[:3] = rgb
            n += 1
    return n


def contact_sheet(states: GrsiStates, robot, out: str | Path, num: int = 36, seed: int = 0,
                  tile: tuple[int, int] = (240, 180)) -> int:
    """Render ``num`` states (a near-square grid), each framed on its pelvis from a fixed
    azimuth, the robot in its posture's colour, labelled with row, source and posture (the
    label in that colour too); write ``out`` atomically. Returns the tiles drawn. Raises
    :class:`RenderUnavailable` when no OpenGL context can be made."""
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
            rgb = POSTURE_COLOURS[POSTURES[pose[k]]]
            tint_robot(renderer.scene, m, rgb)
            img = Image.fromarray(renderer.render())
            label = f"#{row} {SOURCE_NAMES[states.source[row]]} {POSTURES[pose[k]]}"
            ImageDraw.Draw(img).text((6, 4), label, fill=tuple(int(255 * min(1.0, c + 0.25)) for c in rgb))
            sheet.paste(img, ((k % cols) * w, (k // cols) * h))
    atomic_write(Path(out), lambda tmp: sheet.save(tmp, format="PNG"))
    return len(idx)
