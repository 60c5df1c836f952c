"""Gymnasium environments backed by ``sonarq.Env`` and ``sonarq.VecEnv``.

Importing this module registers ``sonarq/World-v0`` (pass ``world=``) and one id per shipped
world (``sonarq/Corridor-v0``, ``sonarq/LCorridor-v0``, ...). The task is the paper's continuing
one: ``terminated`` is true on a failure, and the next ``reset()`` runs the recovery rules and
continues from where the robot is (its info's ``"recovery"`` is ``Env.last_recovery``, the
failure-loop escape included); ``reset(seed=s)`` restarts from scratch: the RNG reseeded
with ``s`` and, with ``start="random"`` (the default), the robot at a free pose drawn from
that RNG, so two seeds give two different rollouts and one seed repeats exactly
(``start="fixed"``: the world's start pose). ``options={"restart": True}`` asks for a new
random free pose without reseeding.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from sonarq._sonarq import Env, VecEnv, World, coarse_code

__all__ = ["SonarqEnv", "SonarqVectorEnv", "env_id"]

DEFAULT_MAX_EPISODE_STEPS = 5000


def env_id(world_name: str) -> str:
    """The registered id of a shipped world, e.g. ``l_corridor`` -> ``sonarq/LCorridor-v0``."""
    return "sonarq/" + "".join(part.capitalize() for part in world_name.split("_")) + "-v0"


def _observation_space(observation: str, n_sonars: int, max_range: float) -> spaces.Box:
    if observation == "ranges":
        return spaces.Box(0.0, max_range, (n_sonars,), np.float32)
    if observation == "coded":
        return spaces.Box(-1.0, 1.0, (n_sonars,), np.float32)
    raise ValueError(f"observation must be 'ranges' or 'coded', got {observation!r}")


class SonarqEnv(gymnasium.Env):
    """A sonar robot in a world; reward -1 on a failure (bumper or danger zone), else 0.

    Observations are the sonar ranges in metres (``observation="ranges"``) or their coarse
    coding in [-1, 1] (``observation="coded"``). ``start`` is where ``reset(seed=...)`` puts the
    robot: ``"random"`` (a free pose drawn from the seed) or ``"fixed"`` (the world's start
    pose). Keywords other than those below go to ``sonarq.Env`` (``config=``, ``preset=``, or
    any config key: ``env={"sonar": {"dropout_prob": 0.05}}``, ...).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(
        self,
        world: Any = "corridor",
        *,
        observation: str = "ranges",
        render_mode: str | None = None,
        seed: int = 0,
        start: str = "random",
        **env_options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if start not in ("random", "fixed"):
            raise ValueError(f"start must be 'random' or 'fixed', got {start!r}")
        self._start = start
        self._env = Env(world, seed=seed, **env_options)
        self._seed = seed
        self._observation = observation
        self.render_mode = render_mode
        self.observation_space = _observation_space(observation, self._env.n_sonars, self._env.max_range)
        self.action_space = spaces.Discrete(self._env.n_actions)
        self._needs_recovery = False
        self._started = False

    @property
    def sim(self) -> Env:
        """The underlying ``sonarq.Env``."""
        return self._env

    def _obs(self, ranges: np.ndarray) -> np.ndarray:
        if self._observation == "coded":
            return coarse_code(ranges).astype(np.float32)
        return np.clip(ranges, 0.0, self._env.max_range).astype(np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None and (
            isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0
        ):
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"restart"}
        if unknown:
            raise ValueError(f"unknown reset options: {sorted(unknown)}")
        info: dict[str, Any] = {}
        if seed is not None or not self._started:
            ranges = self._env.reset(seed=self._seed if seed is None else seed)
            if self._start == "random":
                ranges = self._env.reset_random()
        elif self._needs_recovery:
            ranges = self._env.recover()
            info["recovery"] = self._env.last_recovery
        else:
            ranges = self._env.ranges
        if options.get("restart"):
            ranges = self._env.reset_random()
        self._started = True
        self._needs_recovery = False
        return self._obs(ranges), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._needs_recovery:
            raise RuntimeError("the episode terminated with a failure: call reset() to recover")
        ranges, reward, failure, info = self._env.step(int(action))
        self._needs_recovery = failure
        return self._obs(ranges), float(reward), bool(failure), False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return top_view(self._env)


def top_view(env: Env, size: int = 400) -> np.ndarray:
    """A ``size`` x ``size`` RGB top view: walls black, robot blue, sonar beams red."""
    bounds = env.world.bounds
    span = max(bounds[2] - bounds[0], bounds[3] - bounds[1], 1e-6)
    scale = (size - 1) / span
    image = np.full((size, size, 3), 255, dtype=np.uint8)

    def draw(segments: np.ndarray, colour: tuple[int, int, int]) -> None:
        for x1, y1, x2, y2 in segments:
            n = int(max(abs(x2 - x1), abs(y2 - y1)) * scale) + 2
            xs = ((np.linspace(x1, x2, n) - bounds[0]) * scale).astype(int)
            ys = (size - 1 - (np.linspace(y1, y2, n) - bounds[1]) * scale).astype(int)
            keep = (xs >= 0) & (xs < size) & (ys >= 0) & (ys < size)
            image[ys[keep], xs[keep]] = colour

    x, y, theta = env.pose
    c, s = np.cos(theta), np.sin(theta)
    beams = []
    for (mx, my, heading), r in zip(env.sonar_poses(), env.ranges):
        ox, oy = x + c * mx - s * my, y + s * mx + c * my
        beams.append((ox, oy, ox + r * np.cos(theta + heading), oy + r * np.sin(theta + heading)))
    draw(np.array(beams), (220, 40, 40))
    draw(env.world.segments, (0, 0, 0))
    outline = env.outline()
    draw(np.hstack([outline, np.roll(outline, -1, axis=0)]), (30, 80, 220))
    return image


class SonarqVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` robots stepped together by ``sonarq.VecEnv`` (the GIL released).

    A failed robot recovers (the paper's rule-based recovery) before its next action, so every
    step executes every action: the task stays continuing, and ``terminated`` marks failures.
    """

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.SAME_STEP}  # noqa: RUF012

    def __init__(
        self,
        world: Any = "corridor",
        num_envs: int = 8,
        *,
        seed: int = 0,
        max_episode_steps: int | None = None,
        **env_options: Any,
    ) -> None:
        self._vec = VecEnv(world, num_envs, seed=seed, **env_options)
        self._max_episode_steps = max_episode_steps
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._seed = seed
        self._options = dict(env_options)
        self._world = world
        self.num_envs = num_envs
        max_range = self._vec.max_range
        self.single_observation_space = spaces.Box(0.0, max_range, (self._vec.n_sonars,), np.float32)
        self.single_action_space = spaces.Discrete(self._vec.n_actions)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        self._max_range = max_range

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self._seed = seed
            self._vec = VecEnv(self._world, self.num_envs, seed=seed, **self._options)
        ranges = self._vec.reset()
        self._elapsed[:] = 0
        return np.clip(ranges, 0.0, self._max_range).astype(np.float32), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        ranges, rewards, failures, bumped = self._vec.step(np.asarray(actions))
        obs = np.clip(ranges, 0.0, self._max_range).astype(np.float32)
        self._elapsed += 1
        self._elapsed[failures] = 0
        if self._max_episode_steps is None:
            truncated = np.zeros(self.num_envs, dtype=bool)
        else:
            truncated = self._elapsed >= self._max_episode_steps
            self._elapsed[truncated] = 0
        return obs, rewards, failures, truncated, {"bumped": bumped}


def _register() -> None:
    gymnasium.register(
        id="sonarq/World-v0",
        entry_point="sonarq.gym:SonarqEnv",
        max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
        vector_entry_point="sonarq.gym:SonarqVectorEnv",
    )
    for name in World.shipped():
        gymnasium.register(
            id=env_id(name),
            entry_point="sonarq.gym:SonarqEnv",
            max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
            kwargs={"world": name},
            vector_entry_point="sonarq.gym:SonarqVectorEnv",
        )


_register()
