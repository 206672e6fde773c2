"""Rendered video of a recorded rollout: MuJoCo's offscreen renderer, camera on the load.

Replays the recorded `qpos` series on the native (CPU) MuJoCo model, so no MJX is involved and
the physics model is untouched: the goal pose is drawn as a ghost (a translucent copy of the
load box plus its x/y/z axes in red/green/blue) through the scene's user geoms, added after
`mjv_updateScene`. The OpenGL context comes from the backend picked by `find_gl_backend`
(EGL on a GPU host or with Mesa's software EGL, OSMesa otherwise), chosen here rather than
through `MUJOCO_GL` at import time, so it works whichever module imported mujoco first.
Frames go to MP4 through imageio-ffmpeg (its wheel ships an ffmpeg binary), or to a GIF where
that encoder is missing.
"""

import copy
import functools
import importlib
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np

from multilift.console import exec_children_only
from multilift.sim.mjcf import LOOSE_ITEM_PREFIX

GL_BACKENDS = ("egl", "osmesa")  # tried in this order unless MUJOCO_GL names one
GHOST_RGBA = (0.2, 0.9, 0.3, 0.35)
AXIS_RGBA = ((0.9, 0.1, 0.1, 0.8), (0.1, 0.8, 0.1, 0.8), (0.1, 0.2, 0.9, 0.8))
AXIS_LENGTH_M, AXIS_WIDTH_M = 0.4, 0.012
HEADLIGHT_AMBIENT, HEADLIGHT_DIFFUSE = 0.45, 0.6
LOAD_ALPHA_WITH_ITEMS = 0.45
CAMERA_DISTANCE_M, CAMERA_AZIMUTH_DEG, CAMERA_ELEVATION_DEG = 5.0, 120.0, -20.0

_PROBE = ("import mujoco; from mujoco.{0} import GLContext; c = GLContext(16, 16); "
          "c.make_current(); mujoco.MjrContext(mujoco.MjModel.from_xml_string('<mujoco/>'), 100)")


@functools.cache
def find_gl_backend() -> str | None:
    """First OpenGL backend that can create a MuJoCo render context here (None: none can).

    `MUJOCO_GL`, when set, is the only candidate. Each candidate is probed (once per process)
    in a subprocess, because a failed backend can leave PyOpenGL bound to the wrong platform.
    """
    wanted = os.environ.get("MUJOCO_GL", "").strip().lower()
    for name in (wanted,) if wanted else GL_BACKENDS:
        if name not in ("egl", "osmesa", "glfw"):
            continue
        with exec_children_only():
            probe = subprocess.run([sys.executable, "-c", _PROBE.format(name)],
                                   capture_output=True, timeout=120,
                                   env={**os.environ, "MUJOCO_GL": name})
        if probe.returncode == 0:
            return name
    return None


def frame_steps(num_steps: int, dt_s: float, fps: float) -> np.ndarray:
    """Indices of the recorded steps shown, one per 1/fps (at least one): step k holds the state
    at (k+1) dt."""
    count = max(1, int(np.floor(num_steps * dt_s * fps + 1e-9)))
    shown = np.round((np.arange(count) + 1) / (fps * dt_s)).astype(int) - 1
    return np.clip(shown, 0, num_steps - 1)


class FrameRenderer:
    """Offscreen RGB frames [H, W, 3] of a model state, the free camera looking at the load."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, backend: str):
        vis = model.vis.global_
        if width > vis.offwidth or height > vis.offheight:
            raise ValueError(f"video size {width}x{height} exceeds the model's offscreen buffer "
                             f"{vis.offwidth}x{vis.offheight}")
        model = copy.copy(model)  # drawing changes only, on a copy: brighter headlight for
        # the software renderer, a see-through box where loose items ride inside
        model.vis.headlight.ambient[:] = HEADLIGHT_AMBIENT
        model.vis.headlight.diffuse[:] = HEADLIGHT_DIFFUSE
        box = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "load")
        if any(model.body(b).name.startswith(LOOSE_ITEM_PREFIX) for b in range(model.nbody)):
            model.geom_rgba[box, 3] = LOAD_ALPHA_WITH_ITEMS  # see the loose items inside
        self.model, self.width, self.height = model, width, height
        self._gl = importlib.import_module(f"mujoco.{backend}").GLContext(width, height)
        self._gl.make_current()
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self.scene = mujoco.MjvScene(model, maxgeom=model.ngeom + model.nsite + 16)
        # Shadows and reflections cost most of a software-rendered frame and show nothing new.
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._opt = mujoco.MjvOption()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._cam.distance, self._cam.azimuth = CAMERA_DISTANCE_M, CAMERA_AZIMUTH_DEG
        self._cam.elevation = CAMERA_ELEVATION_DEG
        self._data = mujoco.MjData(model)
        self._load = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "load")
        self._load_half_size = np.array(model.geom_size[box], dtype=float)
        self._viewport = mujoco.MjrRect(0, 0, width, height)

    def _add_geom(self, geom_type, size, pos, mat, rgba) -> mujoco.MjvGeom:
        if self.scene.ngeom >= self.scene.maxgeom:
            raise RuntimeError("video scene is out of geoms")
        geom = self.scene.geoms[self.scene.ngeom]
        mujoco.mjv_initGeom(geom, geom_type, np.asarray(size, float), np.asarray(pos, float),
                            np.asarray(mat, float).ravel(), np.asarray(rgba, np.float32))
        self.scene.ngeom += 1
        return geom

    def _add_ghost(self, pos: np.ndarray, quat: np.ndarray) -> None:
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, np.asarray(quat, float))
        mat = mat.reshape(3, 3)
        self._add_geom(mujoco.mjtGeom.mjGEOM_BOX, self._load_half_size, pos, mat, GHOST_RGBA)
        for axis, rgba in enumerate(AXIS_RGBA):
            geom = self._add_geom(mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), pos, np.eye(3), rgba)
            tip = np.asarray(pos, float) + AXIS_LENGTH_M * mat[:, axis]
            mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, AXIS_WIDTH_M,
                                 np.asarray(pos, float), tip)

    def render(self, qpos: np.ndarray, goal_pos=None, goal_quat=None) -> np.ndarray:
        """One frame of the state `qpos` [nq]; the goal ghost when a goal pose is given."""
        self._gl.make_current()
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self._data)
        self._cam.lookat[:] = self._data.xpos[self._load]
        mujoco.mjv_updateScene(self.model, self._data, self._opt, None, self._cam,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        if goal_pos is not None:
            self._add_ghost(goal_pos, goal_quat)
        mujoco.mjr_render(self._viewport, self.scene, self._con)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, self._viewport, self._con)
        return np.flipud(rgb)

    def close(self) -> None:
        """Release the GL context."""
        self._con.free()
        self._gl.free()


def _encode(path: Path, frames: list[np.ndarray], fps: float) -> Path:
    """MP4 (H.264 through imageio-ffmpeg) or, without that encoder, a GIF next to it."""
    import imageio.v2 as imageio

    try:
        import imageio_ffmpeg  # noqa: F401  (the encoder imageio's ffmpeg plugin needs)
    except ImportError:
        path = path.with_suffix(".gif")
        imageio.mimwrite(path, frames, duration=1000.0 / fps, loop=0)
        return path
    imageio.mimwrite(path, frames, fps=fps, codec="libx264", quality=5,
                     pixelformat="yuv420p", macro_block_size=8)
    return path


def render_video(model: mujoco.MjModel, qpos: np.ndarray, goal_pos: np.ndarray,
                 goal_quat: np.ndarray, dt_s: float, path: Path, backend: str,
                 width: int = 320, height: int = 240, fps: float = 30.0) -> Path:
    """Write the video of one recorded episode; returns its path (.mp4, or .gif as fallback).

    Args:
      qpos: [T, nq] recorded states, step k at time (k + 1) dt_s; goal_pos / goal_quat:
        [T, 3] / [T, 4] the goal pose at each step.
    """
    renderer = FrameRenderer(model, width, height, backend)
    try:
        frames = [renderer.render(qpos[k], goal_pos[k], goal_quat[k])
                  for k in frame_steps(len(qpos), dt_s, fps)]
    finally:
        renderer.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    return _encode(Path(path), frames, fps)
