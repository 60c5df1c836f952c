"""sonarq.render: top-view frames (shape, centring, what they show), the pygame window's
dependency error, and GIF export."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
import sonarq
import sonarq.gym as sgym
from sonarq import render


def _mask(frame: np.ndarray, colour: tuple[int, int, int]) -> np.ndarray:
    return (frame == np.array(colour, dtype=np.uint8)).all(axis=2)


@pytest.mark.parametrize("world", ["office", "corridor", "ring"])
def test_frames_fit_and_centre_the_world(world: str) -> None:
    env = sgym.SonarqEnv(world, render_mode="rgb_array", render_size=300)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert max(frame.shape[:2]) == 300
    rows, cols = np.nonzero(_mask(frame, render.WALL))
    left, right = cols.min(), frame.shape[1] - 1 - cols.max()
    top, bottom = rows.min(), frame.shape[0] - 1 - rows.max()
    assert abs(left - right) <= 2 and abs(top - bottom) <= 2, f"centred: {left, right, top, bottom}"
    assert min(left, top) <= 0.03 * 300 + 2, f"scaled to fit with a small margin: {left, top}"
    assert min(left, right, top, bottom) >= 1, "nothing of the world is cut off"


def test_a_frame_shows_robot_heading_cones_tail_and_failures() -> None:
    env = sgym.SonarqEnv("corridor", render_mode="rgb_array", render_size=400, start="fixed")
    env.reset(seed=0)
    for _ in range(1000):
        _, _, terminated, _, _ = env.step(0)
        if terminated:
            env.reset()
            break
    for _ in range(5):
        env.step(1)
    frame = env.render()
    view = render.TopView(env.sim.world, size=400)
    x, y, theta = env.sim.pose
    col, row = (int(np.floor(v)) for v in view.to_pixels(x, y))
    assert tuple(frame[row, col]) in (render.ROBOT, render.HEADING), "the robot is where its pose says"
    back = view.to_pixels(x - 0.12 * np.cos(theta), y - 0.12 * np.sin(theta))
    behind_c, behind_r = (int(np.floor(v)) for v in back)
    assert tuple(frame[behind_r, behind_c]) == render.ROBOT, "the footprint is filled"
    assert _mask(frame, render.HEADING).sum() >= 4, "the heading is drawn"
    assert _mask(frame, render.ECHO).any(), "each cone ends in its echo arc"
    tinted = (frame[..., 0] > frame[..., 2] + 40) & (frame[..., 0] < 255) & ~_mask(frame, render.ECHO)
    assert tinted.sum() > 200, "translucent cones"
    assert _mask(frame, render.TAIL).any(), "the path tail"
    assert _mask(frame, render.FAILURE).sum() >= 7, "the failure is marked"


def test_render_returns_fresh_identical_frames() -> None:
    env = sgym.SonarqEnv("office", render_mode="rgb_array")
    env.reset(seed=0)
    frames = [env.render() for _ in range(3)]
    np.testing.assert_array_equal(frames[0], frames[2])
    assert frames[0] is not frames[1], "fresh arrays"


def test_human_mode_without_pygame_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pygame", None)
    with pytest.raises(ImportError, match=r"pygame.*sonarq\[human\]"):
        sgym.SonarqEnv("corridor", render_mode="human")
    with pytest.raises(ImportError, match="pygame"):
        sgym.SonarqVectorEnv("corridor", 2, render_mode="human")


def test_human_mode_shows_frames_in_a_window(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = sgym.SonarqEnv("ring", render_mode="human", render_size=120)
    env.reset(seed=0)
    assert env.step(0)[0].shape == (8,) and env.render() is None
    env.close()


def test_render_gif_writes_one_frame_per_step(tmp_path) -> None:
    image = pytest.importorskip("PIL.Image")
    path = tmp_path / "run.gif"
    assert sonarq.render_gif(path, "ring", steps=12, size=120, seed=1) == 12
    with image.open(path) as gif:
        assert gif.n_frames == 12 and max(gif.size) == 120
    agent = sonarq.Agent()
    written = sonarq.render_gif(tmp_path / "a.gif", sonarq.Env("corridor"), steps=5, agent=agent, learn=True)
    assert written == 5
    env = sonarq.Env("corridor")
    sonarq.render_gif(os.fspath(tmp_path / "p.gif"), env, steps=4, policy=lambda ranges: 0)
    assert env.pose[0] == pytest.approx(sonarq.Env("corridor").pose[0] + 0.4), "rolled on from where it is"
    with pytest.raises(ValueError, match="not both"):
        sonarq.render_gif(path, "ring", agent=agent, policy=lambda r: 0)


def test_render_gif_without_pillow_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(ImportError, match=r"Pillow.*sonarq\[gif\]"):
        sonarq.render_gif(tmp_path / "x.gif", "ring", steps=2)
