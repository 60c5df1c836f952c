"""``sonarq/Goal-v0``: goal seeking with the sonar robot, as a Gymnasium environment.

The rules are those of ``train --task goal`` (``sonarq.GoalTask``): one goal at a time, given
from the world's named points or drawn seeded from free space, reached within
``goal_radius_m``, timed out after ``steps_per_goal`` steps. An episode is one goal:

- observation: a ``Box`` of ``n_sonars + 2`` float32 values — the sonar ranges (metres, as
  ``sonarq/World-v0`` gives them), then the goal's distance (metres, at most the world's
  diagonal) and bearing (radians in [-pi, pi], 0 ahead, positive to the left) in the robot's
  frame, with the task's sensing noise;
- reward: +1 on reaching the goal, -1 on a failure (bumper or danger zone), plus
  ``progress_reward`` per metre of shortest-path progress toward the goal (potential-based
  shaping with the A* path distance as potential, Ng et al. 1999: it does not change which
  policy is optimal; 0 turns it off);
- ``terminated`` on a reached goal or a failure; ``truncated`` when the goal's step budget is
  spent.

``reset()`` after a failure runs the recovery rules and continues with the same goal (its
budget keeps counting); after a reach or a time-out the next goal is already given and the
robot goes on from where it is. ``reset(seed=s)`` starts over: the simulator and the goals
reseeded with ``s`` and the robot placed as ``sonarq/World-v0`` does (``start``). ``info``
holds the step's ``bumped``, ``danger`` and ``distance``, the ``goal`` position, and, when a
goal ended, ``goal_end`` (``sonarq.GoalTask.after_step``'s dict: ``end``, ``steps``,
``driven_m``, ``shortest_m``, ``failures``, ``spl``). Rendered frames draw the goal as a green
ring.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from sonarq._sonarq import Env, GoalTask
from sonarq.gym import (
    RENDER_FPS,
    RENDER_MODES,
    _check_render_mode,
    _check_seed,
    _check_steppable,
    _show_or_return,
)
from sonarq.render import TopView, Trail, Window

__all__ = ["SonarqGoalEnv"]

# The goal-task keys SonarqGoalEnv passes to sonarq.GoalTask (the `[goal.task]` table).
GOAL_KEYS = (
    "goal_radius_m",
    "min_distance_m",
    "steps_per_goal",
    "source",
    "clearance_m",
    "path_cell_m",
    "distance_noise_m",
    "bearing_noise_deg",
    "guidance",
    "lookahead_m",
    "inflation_m",
)


class SonarqGoalEnv(gymnasium.Env):
    """The sonar robot seeking goals in a world; see the module docs for the spaces and rules.

    ``goal`` holds ``[goal.task]`` keys (``{"goal_radius_m": 0.3, "steps_per_goal": 600}``);
    other keywords go to ``sonarq.Env`` as for ``sonarq/World-v0`` (``preset=``, ``env={...}``).
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": RENDER_FPS}  # noqa: RUF012

    def __init__(
        self,
        world: Any = "office",
        *,
        goal: dict[str, Any] | None = None,
        progress_reward: float = 0.1,
        render_mode: str | None = None,
        seed: int = 0,
        start: str = "random",
        render_size: int = 400,
        **env_options: Any,
    ) -> None:
        _check_render_mode(render_mode)
        if start not in ("random", "fixed"):
            raise ValueError(f"start must be 'random' or 'fixed', got {start!r}")
        if not (isinstance(progress_reward, (int, float)) and math.isfinite(progress_reward)):
            raise ValueError(f"progress_reward must be a finite number, got {progress_reward!r}")
        self._goal_keys = dict(goal or {})
        unknown = set(self._goal_keys) - set(GOAL_KEYS)
        if unknown:
            raise ValueError(f"unknown goal keys {sorted(unknown)}: expected some of {list(GOAL_KEYS)}")
        self._env = Env(world, seed=seed, **env_options)
        self._task = GoalTask(self._env, seed=seed, **self._goal_keys)
        self._seed = seed
        self._start = start
        self._progress = float(progress_reward)
        x0, y0, x1, y1 = (float(v) for v in self._env.world.bounds)
        self._max_distance = math.hypot(x1 - x0, y1 - y0)
        n = self._env.n_sonars
        low = np.r_[np.zeros(n), 0.0, -math.pi].astype(np.float32)
        high = np.r_[np.full(n, self._env.max_range), self._max_distance, math.pi].astype(np.float32)
        self.observation_space = spaces.Box(low, high, (n + 2,), np.float32)
        self.action_space = spaces.Discrete(self._env.n_actions)
        self.render_mode = render_mode
        self._window = Window("sonarq goal", RENDER_FPS) if render_mode == "human" else None
        self._view = TopView(self._env.world, size=render_size) if render_mode is not None else None
        self._trail = Trail()
        self._needs_recovery = False
        self._started = False
        self._potential: float | None = None

    @property
    def sim(self) -> Env:
        """The underlying ``sonarq.Env``."""
        return self._env

    @property
    def task(self) -> GoalTask:
        """The underlying ``sonarq.GoalTask`` (its ``summary()`` totals every finished goal)."""
        return self._task

    def _obs(self, ranges: np.ndarray) -> np.ndarray:
        distance, bearing = self._task.sense(self._env)
        obs = np.r_[np.clip(ranges, 0.0, self._env.max_range), min(distance, self._max_distance), bearing]
        return obs.astype(np.float32)

    def _path_distance(self) -> float | None:
        return self._task.path_distance(self._env) if self._progress != 0.0 else None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            _check_seed(seed)
        super().reset(seed=seed)
        if options:
            raise ValueError(f"unknown reset options: {sorted(options)}")
        info: dict[str, Any] = {}
        if seed is not None or not self._started:
            s = self._seed if seed is None else seed
            ranges = self._env.reset(seed=s)
            if self._start == "random":
                ranges = self._env.reset_random()
            self._task = GoalTask(self._env, seed=s, **self._goal_keys)
            self._trail.clear()
        elif self._needs_recovery:
            start = self._env.pose
            ranges = self._env.recover()
            info["recovery"] = self._env.last_recovery
            if self._env.last_recovery["external_reset"] or self._env.last_recovery["escape_reset"]:
                ended = self._task.placed(self._env)
            else:
                ended = self._task.after_recovery(start, self._env)
            if ended is not None:
                info["goal_end"] = ended
        else:
            ranges = self._env.ranges
        self._started = True
        self._needs_recovery = False
        self._potential = self._path_distance()
        self._trail.record(self._env)
        info["goal"] = self._task.goal
        if self.render_mode == "human":
            self.render()
        return self._obs(ranges), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        _check_steppable(self._started, self._needs_recovery)
        ranges, reward, failure, info = self._env.step(int(action))
        ended = self._task.after_step(self._env, float(info["distance"]), bool(failure))
        reached = ended is not None and ended["end"] == "reached"
        timed_out = ended is not None and ended["end"] == "timed_out"
        if reached:
            reward += 1.0  # a reach on a failing step nets 0
        if ended is None and not failure:
            now = self._path_distance()
            if now is not None and self._potential is not None:
                reward += self._progress * (self._potential - now)
            self._potential = now
        else:
            self._potential = self._path_distance()
        if ended is not None:
            info["goal_end"] = ended
        info["goal"] = self._task.goal
        self._needs_recovery = bool(failure)
        self._trail.record(self._env, bool(failure))
        if self.render_mode == "human":
            self.render()
        terminated = bool(failure) or reached
        return self._obs(ranges), float(reward), terminated, timed_out and not terminated, info

    def render(self) -> np.ndarray | None:
        """The frame (``rgb_array``), or shows it (``human``, returning None)."""
        if self._view is None:
            return None
        gx, gy = self._task.goal
        frame = self._view.frame(self._env, self._trail, goal=(gx, gy, self._task.goal_radius))
        return _show_or_return(self._window, frame)

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
