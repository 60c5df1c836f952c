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
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from sonarq._sonarq import MultiEnv
from sonarq.gym import _check_seed, _observation_space, _observe, _recovery_info, _truncated

__all__ = ["SonarqMultiRobotEnv"]

STEP_KEYS = ("bumped", "danger", "distance", "mover_collision", "robot_collision")


class SonarqMultiRobotEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` robots in one ``world``, stepped together by ``sonarq.MultiEnv`` (the GIL
    released). ``observation`` is ``"ranges"`` (metres, clipped to the sonar range) or
    ``"coded"`` (the coarse code); ``max_episode_steps`` truncates each robot's episode; any
    other keyword is a ``sonarq.MultiEnv`` keyword (``env={...}``, ...)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        world: Any = "corridor",
        num_envs: int = 2,
        *,
        observation: str = "ranges",
        seed: int = 0,
        max_episode_steps: int | None = None,
        **env_options: Any,
    ) -> None:
        if max_episode_steps is not None and max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be None or at least 1, got {max_episode_steps}")
        _check_seed(seed)
        self._world = world
        self._options = env_options
        self._multi = MultiEnv(world, num_envs, seed=seed, **env_options)
        self.num_envs = num_envs
        self.render_mode = None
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
        return self._obs(ranges), rewards, failures, truncated, infos
