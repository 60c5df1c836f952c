"""A Gymnasium vector interface over ``sonarq.MultiEnv``: several robots in one world.

``SonarqMultiRobotEnv`` is a ``gymnasium.vector.VectorEnv`` whose sub-environments are the
robots of one ``sonarq.MultiEnv`` (they see and stop at one another), with batched spaces and
Gymnasium's next-step autoreset: ``terminated`` is true on a robot's failure, and its next step
is a reset step — it recovers in place, reward 0, not terminated, its action ignored — while the
other robots act. ``reset(seed=s)`` (or the first reset) builds the robots afresh from seed
``s`` (robot 0 at the world's start, the others at seeded free poses clear of one another);
a later unseeded reset only recovers failed robots. ``info`` holds ``bumped``, ``danger``,
``distance``, ``mover_collision`` and ``robot_collision`` of the robots that acted, each with its
``_key`` mask, and after a recovery the ``recovery`` dict as ``SonarqVectorEnv`` gives it.
``render()`` (``render_mode="rgb_array"``) returns one frame per robot — its own sonar cones,
path tail and failures, every other robot drawn in teal — and ``"human"`` shows robot 0's.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from sonarq._sonarq import MultiEnv
from sonarq.gym import (
    RENDER_FPS,
    RENDER_MODES,
    _check_max_episode_steps,
    _check_render_mode,
    _check_seed,
    _extend_trails,
    _observation_space,
    _observe,
    _recovery_info,
    _truncated,
)
from sonarq.render import TopView, Trail, Window

__all__ = ["SonarqMultiRobotEnv"]

STEP_KEYS = ("bumped", "danger", "distance", "mover_collision", "robot_collision")


class SonarqMultiRobotEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` robots in one ``world``, stepped together by ``sonarq.MultiEnv`` (the GIL
    released). ``observation`` is ``"ranges"`` (metres, clipped to the sonar range) or
    ``"coded"`` (the coarse code); ``max_episode_steps`` truncates each robot's episode; any
    other keyword is a ``sonarq.MultiEnv`` keyword (``env={...}``, ...); ``render_mode`` and
    ``render_size`` as for ``sonarq/World-v0``."""

    metadata = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": RENDER_MODES,
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        world: Any = "corridor",
        num_envs: int = 2,
        *,
        observation: str = "ranges",
        seed: int = 0,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        render_size: int = 400,
        **env_options: Any,
    ) -> None:
        _check_render_mode(render_mode)
        _check_max_episode_steps(max_episode_steps)
        _check_seed(seed)
        self._world = world
        self._options = env_options
        self._multi = MultiEnv(world, num_envs, seed=seed, **env_options)
        self.num_envs = num_envs
        self.render_mode = render_mode
        self._view = (
            TopView(self._multi.robot(0).world, size=render_size) if render_mode is not None else None
        )
        self._window = Window("sonarq", RENDER_FPS) if render_mode == "human" else None
        self._trails = [Trail() for _ in range(num_envs)]
        self._observation = observation
        self._max_range = self._multi.max_range
        self._max_episode_steps = max_episode_steps
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._started = False
        self.single_observation_space = _observation_space(observation, self._multi.n_sonars, self._max_range)
        self.single_action_space = spaces.Discrete(self._multi.n_actions)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)

    @property
    def sim(self) -> MultiEnv:
        """The underlying ``sonarq.MultiEnv``."""
        return self._multi

    def _obs(self, ranges: np.ndarray) -> np.ndarray:
        return _observe(self._observation, ranges, self._max_range)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Seeded (or first): the robots built afresh from ``seed``; otherwise failed robots
        recover in place. No options are taken."""
        if options:
            raise ValueError(f"unknown reset options: {sorted(options)}")
        infos: dict[str, Any] = {}
        if seed is not None or not self._started:
            if seed is not None:
                _check_seed(seed)
                self._multi = MultiEnv(self._world, self.num_envs, seed=seed, **self._options)
            ranges = self._multi.ranges
        else:
            resets = np.ones(self.num_envs, dtype=bool)
            ranges = self._multi.step_or_reset(np.zeros(self.num_envs, dtype=np.int64), resets)[0]
            _recovery_info(self._multi.last_recoveries, infos)
        self._started = True
        self._elapsed[:] = 0
        self._autoreset[:] = False
        for trail in self._trails:
            trail.clear()
        self._record(np.zeros(self.num_envs, dtype=bool))
        return self._obs(ranges), infos

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        resets = self._autoreset.copy()
        ranges, rewards, failures, info = self._multi.step_or_reset(np.asarray(actions), resets)
        stepped = ~resets
        infos: dict[str, Any] = {}
        if stepped.any():
            for key in STEP_KEYS:
                infos[key], infos[f"_{key}"] = info[key], stepped.copy()
        _recovery_info(self._multi.last_recoveries, infos)
        self._elapsed[resets] = 0
        self._elapsed[stepped] += 1
        truncated = _truncated(self._elapsed, stepped, self._max_episode_steps)
        self._autoreset = failures | truncated
        self._record(failures, stepped)
        return self._obs(ranges), rewards, failures, truncated, infos

    def _record(self, failures: np.ndarray, stepped: np.ndarray | None = None) -> None:
        """Extends the robots' trails (those that stepped), when rendering."""
        if self._view is None:
            return
        _extend_trails(self._trails, self._multi.poses, failures, stepped)
        if self._window is not None:
            self.render()

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One frame per robot (``rgb_array``): its cones, trail and failures, the others in
        teal; ``human`` shows robot 0's and returns None."""
        if self._view is None:
            return None
        robots = [self._multi.robot(i) for i in range(self.num_envs)]
        outlines = [r.outline() for r in robots]

        def frame(i: int) -> np.ndarray:
            others = [o for j, o in enumerate(outlines) if j != i]
            return self._view.frame(robots[i], self._trails[i], others=others)  # type: ignore[union-attr]

        if self._window is not None:
            self._window.show(frame(0))
            return None
        return tuple(frame(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._window is not None:
            self._window.close()
