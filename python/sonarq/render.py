"""Pictures of a run: top-view frames as NumPy arrays, a pygame window, animated GIFs.

``TopView(world)`` draws frames of one world, fitted to the world's bounds with a small margin
and centred: the walls (dark), each sonar's cone as a translucent wedge out to its reading with
the echo arc solid, the movers (violet), the robot's footprint (blue) with its heading, the tail
of its path, the places it failed (red crosses) and a goal (a green ring) when given. Drawing is
vectorised NumPy over small bounding boxes; the walls are drawn once per ``TopView``.
``render_gif`` rolls an ``Env`` with an ``Agent`` or a policy and writes an animated GIF (needs
Pillow: ``pip install 'sonarq[gif]'``); ``Window`` shows frames in a pygame window
(``pip install 'sonarq[human]'``).
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from sonarq._sonarq import Agent, Env, World, coarse_code

__all__ = ["TopView", "Trail", "Window", "render_gif"]

BACKGROUND = (255, 255, 255)
WALL = (40, 40, 40)
CONE = (235, 80, 60)
ECHO = (200, 30, 20)
ROBOT = (40, 90, 220)
HEADING = (255, 210, 0)
TAIL = (120, 170, 120)
FAILURE = (220, 0, 0)
GOAL = (0, 160, 60)
MOVER = (150, 75, 215)
OTHER_ROBOT = (25, 165, 150)  # the other robots of a run of several (teal)
CONE_ALPHA = 0.3

Colour = tuple[int, int, int]


class Trail:
    """The last ``tail`` positions of the robot and the last ``tail`` places it failed."""

    def __init__(self, tail: int = 200) -> None:
        if tail < 0:
            raise ValueError(f"tail must be >= 0, got {tail}")
        self.path: deque[tuple[float, float]] = deque(maxlen=max(tail, 1))
        self.failures: deque[tuple[float, float]] = deque(maxlen=max(tail, 1))
        self._keep = tail > 0

    def record(self, env: Env, failure: bool = False) -> None:
        """Adds the robot's position (and a failure mark there when ``failure``)."""
        if not self._keep:
            return
        x, y, _ = env.pose
        self.path.append((x, y))
        if failure:
            self.failures.append((x, y))

    def clear(self) -> None:
        """Forgets the path and the failures (after a jump, e.g. a seeded reset)."""
        self.path.clear()
        self.failures.clear()


def _mover_outline(mover: dict[str, Any]) -> np.ndarray:
    """A mover's outline about its centre (P, 2), metres: a 24-gon for a circle, the box's corners."""
    if mover["shape"] == "circle":
        a = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
        return float(mover["radius"]) * np.column_stack([np.cos(a), np.sin(a)])
    w, h = (float(v) / 2.0 for v in mover["size"])
    return np.array([[-w, -h], [w, -h], [w, h], [-w, h]])


class TopView:
    """Frames of ``world``: ``width`` x ``height`` pixels, the longer side ``size``.

    The world's bounds fill the frame up to ``margin`` (a fraction of ``size``) on every side
    and are centred in it; the frame's aspect follows the world's (the shorter side at least a
    quarter of ``size``).
    """

    def __init__(self, world: World, size: int = 400, margin: float = 0.03) -> None:
        if size < 16:
            raise ValueError(f"size must be at least 16 pixels, got {size}")
        if not 0.0 <= margin < 0.5:
            raise ValueError(f"margin must be in [0, 0.5), got {margin}")
        x0, y0, x1, y1 = (float(v) for v in world.bounds)
        span_x, span_y = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
        usable = size * (1.0 - 2.0 * margin)
        self.scale = usable / max(span_x, span_y)  # pixels per metre
        pad = size * margin
        self.width = size if span_x >= span_y else max(round(span_x * self.scale + 2 * pad), size // 4)
        self.height = size if span_y > span_x else max(round(span_y * self.scale + 2 * pad), size // 4)
        self._centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
        self._background = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._background[:] = BACKGROUND
        segments = np.asarray(world.segments, dtype=np.float64).reshape(-1, 4)
        self._lines(self._background, segments, WALL, thick=True)
        self._mover_outlines = [_mover_outline(m) for m in world.movers]

    def to_pixels(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """World metres to (column, row) pixel coordinates, as floats (row 0 at the top)."""
        cols = (np.asarray(x, dtype=np.float64) - self._centre[0]) * self.scale + self.width / 2.0
        rows = self.height / 2.0 - (np.asarray(y, dtype=np.float64) - self._centre[1]) * self.scale
        return cols, rows

    def frame(
        self,
        env: Env,
        trail: Trail | None = None,
        goal: tuple[float, float, float] | None = None,
        others: Sequence[np.ndarray] = (),
    ) -> np.ndarray:
        """A fresh ``(height, width, 3)`` ``uint8`` frame of ``env`` (and ``trail``, if given;
        ``goal = (x, y, radius)`` draws a goal as a green ring of that radius, metres;
        ``others`` are other robots' outlines, ``(P, 2)`` metres each, drawn in teal)."""
        image = self._background.copy()
        for outline in others:
            self._polygon(image, np.asarray(outline, dtype=np.float64), OTHER_ROBOT)
        if goal is not None:
            self._ring(image, *goal, GOAL)
        if trail is not None and len(trail.path) > 1:
            path = np.asarray(trail.path)
            self._lines(image, np.hstack([path[:-1], path[1:]]), TAIL, thick=False)
        self._cones(image, env)
        for local, (mx, my) in zip(self._mover_outlines, env.mover_positions):
            self._polygon(image, local + np.array([mx, my]), MOVER)
        outline = env.outline()
        self._polygon(image, outline, ROBOT)
        x, y, theta = env.pose
        reach = 0.8 * float(np.max(np.hypot(outline[:, 0] - x, outline[:, 1] - y)))
        heading = np.array([[x, y, x + reach * np.cos(theta), y + reach * np.sin(theta)]])
        self._lines(image, heading, HEADING, thick=True)
        if trail is not None:
            for fx, fy in trail.failures:
                self._cross(image, fx, fy, FAILURE)
        return image

    def _lines(self, image: np.ndarray, segments: np.ndarray, colour: Colour, thick: bool) -> None:
        """Draws segments ``[x1, y1, x2, y2]`` (metres), one or two pixels wide."""
        if len(segments) == 0:
            return
        c1, r1 = self.to_pixels(segments[:, 0], segments[:, 1])
        c2, r2 = self.to_pixels(segments[:, 2], segments[:, 3])
        counts = (np.ceil(np.maximum(np.abs(c2 - c1), np.abs(r2 - r1)) * 2.0) + 2).astype(np.int64)
        seg = np.repeat(np.arange(len(segments)), counts)
        starts = np.cumsum(counts) - counts
        t = (np.arange(counts.sum()) - starts[seg]) / (counts[seg] - 1)
        cols = c1[seg] + (c2 - c1)[seg] * t
        rows = r1[seg] + (r2 - r1)[seg] * t
        cols, rows = np.floor(cols).astype(np.int64), np.floor(rows).astype(np.int64)
        for dc, dr in ((0, 0), (0, 1), (1, 0), (1, 1)) if thick else ((0, 0),):
            self._put(image, cols + dc, rows + dr, colour)

    def _put(self, image: np.ndarray, cols: np.ndarray, rows: np.ndarray, colour: Colour) -> None:
        keep = (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        image[rows[keep], cols[keep]] = colour

    def _box(self, cols: np.ndarray, rows: np.ndarray) -> tuple[slice, slice] | None:
        """The pixel box around the given points, clipped to the frame (None if outside)."""
        c0, c1 = max(int(np.floor(cols.min())), 0), min(int(np.ceil(cols.max())) + 1, self.width)
        r0, r1 = max(int(np.floor(rows.min())), 0), min(int(np.ceil(rows.max())) + 1, self.height)
        if c0 >= c1 or r0 >= r1:
            return None
        return slice(r0, r1), slice(c0, c1)

    def _cones(self, image: np.ndarray, env: Env) -> None:
        """Each sonar's wedge (translucent) out to its reading, and the echo arc (solid)."""
        x, y, theta = env.pose
        half = env.beam_width / 2.0
        ranges = np.clip(env.ranges, 0.0, env.max_range)
        c, s = np.cos(theta), np.sin(theta)
        fill = np.zeros((self.height, self.width), dtype=bool)
        arc = np.zeros_like(fill)
        for (mx, my, mount), r in zip(env.sonar_poses(), ranges):
            ox, oy = x + c * mx - s * my, y + s * mx + c * my
            h = theta + mount
            fan = h + np.linspace(-half, half, 5)
            box = self._box(*self.to_pixels(np.r_[ox, ox + r * np.cos(fan)], np.r_[oy, oy + r * np.sin(fan)]))
            if box is None:
                continue
            rows, cols = np.mgrid[box]
            pc, pr = self.to_pixels(ox, oy)
            dx, dy = cols + 0.5 - pc, pr - (rows + 0.5)
            dist = np.hypot(dx, dy) / self.scale
            off = np.abs((np.arctan2(dy, dx) - h + np.pi) % (2.0 * np.pi) - np.pi)
            inside = (off <= half) & (dist <= r)
            fill[box] |= inside
            arc[box] |= inside & (dist >= r - 1.5 / self.scale)
        blend = image[fill].astype(np.float64) * (1.0 - CONE_ALPHA) + np.array(CONE) * CONE_ALPHA
        image[fill] = blend.astype(np.uint8)
        image[arc] = ECHO

    def _polygon(self, image: np.ndarray, outline: np.ndarray, colour: Colour) -> None:
        """Fills the polygon ``outline`` (P, 2), metres (even-odd rule at pixel centres)."""
        pc, pr = self.to_pixels(outline[:, 0], outline[:, 1])
        box = self._box(pc, pr)
        if box is None:
            return
        rows, cols = np.mgrid[box]
        px, py = cols + 0.5, rows + 0.5
        inside = np.zeros(px.shape, dtype=bool)
        for (ax, ay), (bx, by) in zip(zip(pc, pr), zip(np.roll(pc, -1), np.roll(pr, -1))):
            if ay == by:
                continue
            crosses = ((ay > py) != (by > py)) & (px < (bx - ax) * (py - ay) / (by - ay) + ax)
            inside ^= crosses
        image[box][inside] = colour

    def _ring(self, image: np.ndarray, x: float, y: float, radius: float, colour: Colour) -> None:
        """A circle of ``radius`` metres (at least 4 pixels) about ``(x, y)``, two pixels wide."""
        r = max(radius, 4.0 / self.scale)
        a = np.linspace(0.0, 2.0 * np.pi, 49)
        px, py = x + r * np.cos(a), y + r * np.sin(a)
        self._lines(image, np.column_stack([px[:-1], py[:-1], px[1:], py[1:]]), colour, thick=True)

    def _cross(self, image: np.ndarray, x: float, y: float, colour: Colour) -> None:
        pc, pr = self.to_pixels(x, y)
        k = np.arange(-3, 4)
        c, r = int(np.floor(pc)), int(np.floor(pr))
        for sign in (1, -1):
            for d in (0, 1):
                self._put(image, c + k + d, r + sign * k, colour)


def _pygame() -> Any:
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as err:
        raise ImportError(
            "render_mode='human' needs pygame, which is not installed: pip install 'sonarq[human]'"
        ) from err
    return pygame


class Window:
    """A pygame window showing frames at up to ``fps`` frames per second."""

    def __init__(self, title: str = "sonarq", fps: float = 10.0) -> None:
        self._pg = _pygame()
        self._title = title
        self._fps = fps
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        """Shows ``frame`` ((H, W, 3) ``uint8``), waiting to keep the frame rate."""
        pg = self._pg
        if self._screen is None:
            pg.init()
            pg.display.init()
            pg.display.set_caption(self._title)
            self._screen = pg.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pg.time.Clock()
        surface = pg.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
        self._screen.blit(surface, (0, 0))
        pg.event.pump()
        pg.display.flip()
        self._clock.tick(self._fps)

    def close(self) -> None:
        """Closes the window (a no-op if none was opened)."""
        if self._screen is not None:
            self._pg.display.quit()
            self._pg.quit()
            self._screen = None


def _pillow() -> Any:
    try:
        from PIL import Image
    except ImportError as err:
        raise ImportError(
            "render_gif needs Pillow, which is not installed: pip install 'sonarq[gif]'"
        ) from err
    return Image


def render_gif(
    path: str | os.PathLike[str],
    env: Env | World | str = "corridor",
    *,
    steps: int = 300,
    agent: Agent | None = None,
    policy: Callable[[np.ndarray], int] | None = None,
    learn: bool = False,
    fps: float = 15.0,
    size: int = 320,
    tail: int = 200,
    seed: int = 0,
    **env_options: Any,
) -> int:
    """Rolls an environment for ``steps`` steps and writes an animated GIF of it to ``path``.

    ``env`` is a ``sonarq.Env`` (rolled on from where it is) or a world (a new
    ``Env(world, seed=seed, **env_options)``). The actions come from ``agent`` (greedy on the
    coded readings; with ``learn=True`` it learns as it drives, as ``train`` does), or from
    ``policy(ranges) -> action``, or, with neither, uniformly at random from ``seed``. After a
    failure the robot recovers in place (marked with a red cross). One frame per step, ``fps``
    frames per second, the longer side ``size`` pixels, the last ``tail`` positions drawn.
    Needs Pillow (``pip install 'sonarq[gif]'``). Returns the number of frames written.
    """
    image_module = _pillow()
    if steps < 1:
        raise ValueError(f"steps must be at least 1, got {steps}")
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    if agent is not None and policy is not None:
        raise ValueError("give an agent or a policy, not both")
    if learn and agent is None:
        raise ValueError("learn=True needs an agent")
    sim = env if isinstance(env, Env) else Env(env, seed=seed, **env_options)
    view = TopView(sim.world, size=size)
    frames = list(_roll(sim, steps, _Driver(sim, agent, policy, learn, seed), Trail(tail), view))
    images = [image_module.fromarray(f).quantize(colors=64) for f in frames]
    duration_ms = max(round(1000.0 / fps), 20)
    images[0].save(os.fspath(path), save_all=True, append_images=images[1:], duration=duration_ms, loop=0)
    return len(images)


class _Driver:
    """Chooses the actions of ``render_gif``: an agent (greedy, or learning), a policy, or random."""

    def __init__(
        self,
        env: Env,
        agent: Agent | None,
        policy: Callable[[np.ndarray], int] | None,
        learn: bool,
        seed: int,
    ) -> None:
        self._agent, self._policy, self._learn = agent, policy, learn
        self._rng = np.random.default_rng(seed)
        self._n_actions = env.n_actions
        self._reward = 0.0

    def act(self, ranges: np.ndarray) -> int:
        """The action for ``ranges`` (a learning agent first learns from the previous reward)."""
        if self._agent is not None and self._learn:
            return self._agent.step(coarse_code(ranges), self._reward)
        if self._agent is not None:
            return self._agent.act(coarse_code(ranges))
        if self._policy is not None:
            return int(self._policy(ranges))
        return int(self._rng.integers(0, self._n_actions))

    def outcome(self, ranges: np.ndarray, reward: float, failure: bool) -> None:
        """What the action gave; a failure ends a learning agent's trial."""
        self._reward = 0.0 if failure else reward
        if failure and self._agent is not None and self._learn:
            self._agent.fail(coarse_code(ranges), reward)


def _roll(env: Env, steps: int, driver: _Driver, trail: Trail, view: TopView) -> Iterable[np.ndarray]:
    """Steps ``env`` ``steps`` times, recovering after failures; a frame after each step."""
    if env.failed:
        env.recover()
    trail.record(env)
    for _ in range(steps):
        ranges, reward, failure, _ = env.step(driver.act(env.ranges))
        driver.outcome(ranges, reward, failure)
        trail.record(env, failure)
        yield view.frame(env, trail)
        if failure:
            env.recover()
