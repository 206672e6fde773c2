"""Rendered video: frame sampling, a short MP4 with the right frames, the ghost at the goal."""

import numpy as np
import pytest

from multilift.eval.video import FrameRenderer, find_gl_backend, frame_steps, render_video
from multilift.sim.mjcf import build_model
from multilift.sim.team import TeamConfig

BACKEND = find_gl_backend()
needs_gl = pytest.mark.skipif(
    BACKEND is None, reason="no OpenGL backend can render here (tried MUJOCO_GL or egl, osmesa: "
    "install libegl1 + libegl-mesa0 or libosmesa6)")
TEAM = TeamConfig(num_mavs=3, loose_items=4)
LEVEL = np.array([1.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def model():
    return build_model(TEAM)


@pytest.fixture(scope="module")
def renderer(model):
    r = FrameRenderer(model, 320, 240, BACKEND)
    yield r
    r.close()


def _project(renderer, point) -> np.ndarray:
    """Pixel (column, row) of a world point through the scene's pinhole camera."""
    cam = renderer.scene.camera[0]
    forward, up = np.asarray(cam.forward, float), np.asarray(cam.up, float)
    rel = np.asarray(point, float) - np.asarray(cam.pos, float)
    x, y, z = rel @ np.cross(forward, up), rel @ up, rel @ forward
    focal = renderer.height / 2 / np.tan(np.deg2rad(renderer.model.vis.global_.fovy) / 2)
    return np.array([renderer.width / 2 + focal * x / z, renderer.height / 2 - focal * y / z])


def test_frame_steps_sample_one_state_per_frame():
    shown = frame_steps(100, 0.01, 30.0)  # 1 s of 100 Hz states at 30 fps
    assert len(shown) == 30 and shown[0] == 2 and shown[-1] == 99
    assert np.all(np.diff(shown) >= 3) and np.all(np.diff(shown) <= 4)
    assert frame_steps(2, 0.01, 30.0).tolist() == [1]  # a crash within one frame: one frame


@needs_gl
def test_short_render_writes_every_frame_and_none_is_blank(model, tmp_path):
    import imageio.v2 as imageio

    steps = 100  # 1 s at 100 Hz, the load gliding 0.5 m along x
    qpos = np.repeat(model.qpos0[None], steps, 0)
    qpos[:, 0] = np.linspace(0.0, 0.5, steps)
    goal = np.tile([1.0, 0.5, 1.2], (steps, 1))
    path = render_video(model, qpos, goal, np.tile(LEVEL, (steps, 1)), 0.01,
                        tmp_path / "rep0.mp4", BACKEND, width=160, height=120, fps=30.0)
    frames = np.stack(imageio.mimread(path, memtest=False))
    assert path.stat().st_size > 1000 and frames.shape == (30, 120, 160, 3)
    assert np.all(frames.reshape(30, -1).std(-1) > 10.0)  # not blank
    assert np.abs(frames[0].astype(float) - frames[-1]).mean() > 1.0  # the scene moves


def _ghost_centroid(renderer, model, goal) -> np.ndarray:
    """Mean pixel (column, row) of what drawing the ghost at `goal` changes in the frame."""
    plain = renderer.render(model.qpos0).astype(float)
    ghosted = renderer.render(model.qpos0, np.asarray(goal, float), LEVEL).astype(float)
    changed = np.argwhere(np.abs(ghosted - plain).sum(-1) > 30.0)  # (row, column)
    assert len(changed) > 200
    return changed.mean(0)[::-1]


@needs_gl
def test_ghost_is_drawn_where_the_goal_projects(model, renderer):
    """Ghost centroid on the goal's projection (the axis arrows bias it by ~3 px); moving the
    goal 0.7 m moves it by the projected displacement."""
    a, b = np.array([0.6, 0.0, 1.3]), np.array([0.8, -0.6, 1.0])
    at_a, at_b = _ghost_centroid(renderer, model, a), _ghost_centroid(renderer, model, b)
    np.testing.assert_allclose(at_a, _project(renderer, a), atol=5.0)
    np.testing.assert_allclose(at_b - at_a, _project(renderer, b) - _project(renderer, a),
                               atol=1.5)
