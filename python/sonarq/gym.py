"""Gymnasium environments backed by ``sonarq.Env`` and ``sonarq.VecEnv``.

Importing this module registers ``sonarq/World-v0`` (pass ``world=``), ``sonarq/Goal-v0``
(goal seeking: ``sonarq.gym_goal``) and one id per shipped world (``sonarq/Corridor-v0``,
``sonarq/LCorridor-v0``, ...). The task of the World ids is the paper's continuing one:
``terminated`` is true on a failure, and the next ``reset()`` runs the recovery rules and
continues from where the robot is (its info's ``"recovery"`` is ``Env.last_recovery``, the
failure-loop escape included); ``reset(seed=s)`` restarts from scratch: the RNG reseeded
with ``s`` and, with ``start="random"`` (the default), the robot at a free pose drawn from
that RNG, so two seeds give two different rollouts and one seed repeats exactly
(``start="fixed"``: the world's start pose). ``options={"restart": True}`` asks for a new
random free pose without reseeding.

``gymnasium.make_vec(id, n, vectorization_mode="vector_entry_point")`` gives
``SonarqVectorEnv``: the same keywords, observations, rewards, flags and ``info`` as the
``sync`` mode of the id, with Gymnasium's next-step autoreset, on the native ``VecEnv``.
Frames (``render_mode="rgb_array"`` or ``"human"``) come from ``sonarq.render``. Install with
``pip install 'sonarq[gym]'`` (``sonarq[human]`` adds pygame for the window).
"""

from __future__ import annotations

from typing import Any

try:
    import gymnasium
except ImportError as err:  # pragma: no cover - depends on the environment
    raise ImportError(
        "sonarq.gym needs gymnasium, which is not installed: pip install 'sonarq[gym]'"
    ) from err
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from sonarq._sonarq import Env, VecEnv, World, coarse_code
from sonarq.render import TopView, Trail, Window

__all__ = ["SonarqEnv", "SonarqVectorEnv", "env_id"]

RENDER_MODES = ["rgb_array", "human"]
RENDER_FPS = 10

DEFAULT_MAX_EPISODE_STEPS = 5000


def env_id(world_name: str) -> str:
    """The registered id of a shipped world, e.g. ``l_corridor`` -> ``sonarq/LCorridor-v0``."""
    return "sonarq/" + "".join(part.capitalize() for part in world_name.split("_")) + "-v0"


def _check_render_mode(render_mode: str | None) -> None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")


def _check_seed(seed: Any) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")


def _check_steppable(started: bool, needs_recovery: bool) -> None:
    """Refuses a step before the first reset, or after a failure that awaits ``reset()``."""
    if not started:
        raise RuntimeError("call reset() before step()")
    if needs_recovery:
        raise RuntimeError("the episode terminated with a failure: call reset() to recover")


def _show_or_return(window: Window | None, frame: np.ndarray) -> np.ndarray | None:
    """A single env's ``render()``: ``frame`` shown in ``window`` (``human``, None returned), or
    returned (``rgb_array``)."""
    if window is not None:
        window.show(frame)
        return None
    return frame


def _autoreset_mode(mode: AutoresetMode | str) -> AutoresetMode:
    """An ``AutoresetMode``, or its name in any case with or without ``_``/``-``."""
    if isinstance(mode, AutoresetMode):
        return mode
    wanted = str(mode).replace("_", "").replace("-", "").lower()
    for member in AutoresetMode:
        if member.value.lower() == wanted:
            return member
    raise ValueError(f"autoreset_mode must be 'next_step' or 'disabled', got {mode!r}")


def _observation_space(observation: str, n_sonars: int, max_range: float) -> spaces.Box:
    if observation == "ranges":
        return spaces.Box(0.0, max_range, (n_sonars,), np.float32)
    if observation == "coded":
        return spaces.Box(-1.0, 1.0, (n_sonars,), np.float32)
    raise ValueError(f"observation must be 'ranges' or 'coded', got {observation!r}")


def _observe(observation: str, ranges: np.ndarray, max_range: float) -> np.ndarray:
    """The observation of ``ranges``: the coarse code, or the ranges clipped to the sonar's."""
    if observation == "coded":
        return coarse_code(ranges).astype(np.float32)
    return np.clip(ranges, 0.0, max_range).astype(np.float32)


def _recovery_info(recoveries: dict[str, np.ndarray], infos: dict[str, Any]) -> dict[str, Any]:
    """Adds a batch's ``last_recoveries`` to ``infos`` as ``recovery`` (each field masked by
    ``recovered``, zero elsewhere), when any robot recovered."""
    recovered = recoveries.pop("recovered")
    if recovered.any():
        nested: dict[str, Any] = {}
        for key, values in recoveries.items():
            values[~recovered] = 0
            nested[key], nested[f"_{key}"] = values, recovered.copy()
        infos["recovery"], infos["_recovery"] = nested, recovered
    return infos


def _check_max_episode_steps(max_episode_steps: int | None) -> None:
    if max_episode_steps is not None and max_episode_steps < 1:
        raise ValueError(f"max_episode_steps must be None or at least 1, got {max_episode_steps}")


def _extend_trails(
    trails: list[Trail], poses: np.ndarray, failures: np.ndarray, stepped: np.ndarray | None = None
) -> None:
    """Adds each robot's position (``poses[i]``) to its trail, and to its failures where it
    failed; only the robots that stepped (all when ``stepped`` is None)."""
    for i, trail in enumerate(trails):
        if stepped is None or stepped[i]:
            trail.path.append((poses[i, 0], poses[i, 1]))
            if failures[i]:
                trail.failures.append((poses[i, 0], poses[i, 1]))


def _truncated(elapsed: np.ndarray, stepped: np.ndarray, max_episode_steps: int | None) -> np.ndarray:
    """Which robots' episodes end by time: those that stepped and reached ``max_episode_steps``."""
    if max_episode_steps is None:
        return np.zeros(elapsed.shape, dtype=bool)
    return stepped & (elapsed >= max_episode_steps)


class SonarqEnv(gymnasium.Env):
    """A sonar robot in a world; reward -1 on a failure (bumper or danger zone), else 0.

    Observations are the sonar ranges in metres (``observation="ranges"``) or their coarse
    coding in [-1, 1] (``observation="coded"``). ``start`` is where ``reset(seed=...)`` puts the
    robot: ``"random"`` (a free pose drawn from the seed) or ``"fixed"`` (the world's start
    pose). Keywords other than those below go to ``sonarq.Env`` (``config=``, ``preset=``, or
    any config key: ``env={"sonar": {"dropout_prob": 0.05}}``, ...).

    Actions: 0 forward 0.10 m, 1 turn left 30 degrees then forward 0.10 m, 2 the same to the
    right (``env={"actions": [...]}`` changes them). The registered ids wrap it in a 5000-step
    ``TimeLimit``. ``render_mode="rgb_array"`` returns top-view frames (``sonarq.render.TopView``:
    cones, heading, path tail, failures; ``render_size`` pixels on the longer side);
    ``"human"`` shows them in a pygame window (``pip install 'sonarq[human]'``).
    ``copy.deepcopy`` and ``pickle`` carry the whole state: the copy steps as the original.
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": RENDER_FPS}  # noqa: RUF012

    def __init__(
        self,
        world: Any = "corridor",
        *,
        observation: str = "ranges",
        render_mode: str | None = None,
        seed: int = 0,
        start: str = "random",
        render_size: int = 400,
        **env_options: Any,
    ) -> None:
        _check_render_mode(render_mode)
        self._window = Window("sonarq", RENDER_FPS) if render_mode == "human" else None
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
        self._view = TopView(self._env.world, size=render_size) if render_mode is not None else None
        self._trail = Trail()

    @property
    def sim(self) -> Env:
        """The underlying ``sonarq.Env``."""
        return self._env

    def _obs(self, ranges: np.ndarray) -> np.ndarray:
        return _observe(self._observation, ranges, self._env.max_range)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            _check_seed(seed)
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
        if seed is not None or options.get("restart") or not self._started:
            self._trail.clear()
        self._started = True
        self._needs_recovery = False
        self._trail.record(self._env)
        if self.render_mode == "human":
            self.render()
        return self._obs(ranges), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        _check_steppable(self._started, self._needs_recovery)
        ranges, reward, failure, info = self._env.step(int(action))
        self._needs_recovery = failure
        self._trail.record(self._env, failure)
        if self.render_mode == "human":
            self.render()
        return self._obs(ranges), float(reward), bool(failure), False, info

    def render(self) -> np.ndarray | None:
        """The frame (``rgb_array``), or shows it (``human``, returning None)."""
        if self._view is None:
            return None
        return _show_or_return(self._window, self._view.frame(self._env, self._trail))

    def close(self) -> None:
        if self._window is not None:
            self._window.close()


class SonarqVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` robots stepped together by ``sonarq.VecEnv`` (the GIL released).

    It behaves as ``gymnasium.make_vec(id, num_envs, vectorization_mode="sync")`` of the same id
    does, step for step: the same keywords as ``SonarqEnv`` (``observation``, ``render_mode``,
    ``start``, ``render_size``, any ``sonarq.Env`` keyword), the same observations, rewards,
    flags and ``info`` (``bumped``, ``danger``, ``distance`` of the stepped robots and, after a
    failure, the ``recovery`` dict, each with its ``_key`` mask). Autoreset is Gymnasium's
    ``NEXT_STEP`` by default: the step after a terminated (failure) or truncated step is a reset
    step for that robot — it recovers in place (or, after a truncation, stays where it is),
    reward 0, not terminated — and its action is ignored. ``autoreset_mode="disabled"`` leaves
    the resets to the caller (``reset(options={"reset_mask": ...})``). ``reset(seed=s)`` seeds
    robot ``i`` with ``s + i`` as ``sync`` mode does (a list gives one seed each); an unseeded
    first reset uses ``seed + i``. ``render()`` returns a tuple of frames, one per robot (as
    ``sync`` mode); ``"human"`` shows robot 0's. ``copy.deepcopy`` and ``pickle`` carry the
    whole state.
    """

    metadata = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": RENDER_MODES,
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        world: Any = "corridor",
        num_envs: int = 8,
        *,
        observation: str = "ranges",
        render_mode: str | None = None,
        seed: int = 0,
        start: str = "random",
        render_size: int = 400,
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **env_options: Any,
    ) -> None:
        _check_render_mode(render_mode)
        if start not in ("random", "fixed"):
            raise ValueError(f"start must be 'random' or 'fixed', got {start!r}")
        mode = _autoreset_mode(autoreset_mode)
        if mode is AutoresetMode.SAME_STEP:
            raise ValueError("autoreset_mode must be 'next_step' or 'disabled' (same-step is not supported)")
        _check_max_episode_steps(max_episode_steps)
        self._window = Window("sonarq", RENDER_FPS) if render_mode == "human" else None
        self._vec = VecEnv(world, num_envs, seed=seed, **env_options)
        self.metadata = {**type(self).metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.num_envs = num_envs
        self._seed = seed
        self._start = start
        self._observation = observation
        self._max_range = self._vec.max_range
        self._max_episode_steps = max_episode_steps
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._needs_recovery = np.zeros(num_envs, dtype=bool)
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._started = False
        self.single_observation_space = _observation_space(observation, self._vec.n_sonars, self._max_range)
        self.single_action_space = spaces.Discrete(self._vec.n_actions)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        self._views = [TopView(self._vec.env(0).world, size=render_size)] if render_mode is not None else []
        self._trails = [Trail() for _ in range(num_envs)]

    @property
    def sim(self) -> VecEnv:
        """The underlying ``sonarq.VecEnv``."""
        return self._vec

    def _obs(self, ranges: np.ndarray) -> np.ndarray:
        return _observe(self._observation, ranges, self._max_range)

    def _seeds(self, seed: int | list[int] | None) -> list[int]:
        if seed is None:
            seeds = [self._seed + i for i in range(self.num_envs)]
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or {self.num_envs} ints, got {len(seeds)}")
        for s in seeds:
            _check_seed(s)
        return seeds

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Seeded (or first): robot ``i`` reseeded and placed as ``SonarqEnv.reset(seed=...)``
        does; otherwise failed robots recover in place. ``options``: ``restart`` (new random
        poses), ``reset_mask`` (which robots to reset; the others are left alone)."""
        options = options or {}
        unknown = set(options) - {"restart", "reset_mask"}
        if unknown:
            raise ValueError(f"unknown reset options: {sorted(unknown)}")
        mask = np.ones(self.num_envs, dtype=bool)
        if "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            if mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask must have shape ({self.num_envs},), got {mask.shape}")
        if seed is not None or not self._started:
            if not mask.all():
                raise ValueError("a seeded (or first) reset resets every robot: give no reset_mask")
            self._vec.reseed(self._seeds(seed))
            ranges = self._vec.reset()
            if self._start == "random":
                ranges = self._vec.reset_random()
            infos: dict[str, Any] = {}
            for trail in self._trails:
                trail.clear()
        else:
            ranges, infos = self._reset_steps(mask)
        if options.get("restart"):
            ranges = self._vec.reset_random()
            for trail in self._trails:
                trail.clear()
        self._started = True
        self._elapsed[mask] = 0
        self._needs_recovery[mask] = False
        self._autoreset[mask] = False
        self._record(np.zeros(self.num_envs, dtype=bool))
        return self._obs(ranges), infos

    def _reset_steps(self, mask: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset steps for the masked robots (failed ones recover); the others stay put."""
        actions = np.zeros(self.num_envs, dtype=np.int64)
        ranges = self._vec.step_or_reset(actions, np.ones(self.num_envs, dtype=bool))[0]
        return ranges, self._recovery_info({})

    def _recovery_info(self, infos: dict[str, Any]) -> dict[str, Any]:
        return _recovery_info(self._vec.last_recoveries, infos)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions)
        if self.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP:
            resets = self._autoreset.copy()
        else:
            if self._needs_recovery.any():
                raise RuntimeError(
                    "autoreset_mode='disabled': reset(options={'reset_mask': ...}) the failed robots first"
                )
            resets = np.zeros(self.num_envs, dtype=bool)
        ranges, rewards, failures, bumped, danger, distance = self._vec.step_or_reset(actions, resets)
        stepped = ~resets
        infos: dict[str, Any] = {}
        if stepped.any():
            for key, values in (("bumped", bumped), ("danger", danger), ("distance", distance)):
                infos[key], infos[f"_{key}"] = values, stepped.copy()
        self._recovery_info(infos)
        self._elapsed[resets] = 0
        self._elapsed[stepped] += 1
        truncated = _truncated(self._elapsed, stepped, self._max_episode_steps)
        self._needs_recovery = failures.copy()
        self._autoreset = failures | truncated
        self._record(failures, stepped)
        return self._obs(ranges), rewards, failures, truncated, infos

    def _record(self, failures: np.ndarray, stepped: np.ndarray | None = None) -> None:
        if not self._views:
            return
        _extend_trails(self._trails, self._vec.poses, failures, stepped)
        if self._window is not None:
            self.render()

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One frame per robot (``rgb_array``, as ``sync`` mode gives), or shows robot 0's
        (``human``, returning None)."""
        if not self._views:
            return None
        view = self._views[0]
        if self._window is not None:
            self._window.show(view.frame(self._vec.env(0), self._trails[0]))
            return None
        return tuple(view.frame(self._vec.env(i), trail) for i, trail in enumerate(self._trails))

    def close_extras(self, **kwargs: Any) -> None:
        if self._window is not None:
            self._window.close()


def _register() -> None:
    gymnasium.register(
        id="sonarq/World-v0",
        entry_point="sonarq.gym:SonarqEnv",
        max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
        vector_entry_point="sonarq.gym:SonarqVectorEnv",
    )
    gymnasium.register(id="sonarq/Goal-v0", entry_point="sonarq.gym_goal:SonarqGoalEnv")
    for name in World.shipped():
        gymnasium.register(
            id=env_id(name),
            entry_point="sonarq.gym:SonarqEnv",
            max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
            kwargs={"world": name},
            vector_entry_point="sonarq.gym:SonarqVectorEnv",
        )


_register()
