"""Type stubs of the native module ``sonarq._sonarq``."""

import pathlib
from collections.abc import Sequence
from os import PathLike
from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = [
    "Agent",
    "Env",
    "GoalTask",
    "Mapper",
    "MultiEnv",
    "VecEnv",
    "World",
    "__version__",
    "cli",
    "coarse_code",
    "config",
    "evaluate",
    "train",
]
__version__: str

_Path = str | PathLike[str]
_Vector = npt.ArrayLike

@final
class Agent:
    """Any learner of the learning core: ``learner="kohonen"`` (the paper's: a Kohonen
    winner-take-all layer feeding a Q-table with replacing traces), ``"grid"``, ``"linear"`` or
    ``"grow"``.

    Keywords are the config file's ``[agent]`` keys (``n_clusters=30``, ``n_inputs=8``,
    ``n_actions=3``, ``eta=0.01``, ``alpha=0.05``, ``gamma=0.99``, ``lam=0.05``,
    ``policy="greedy"``, ``epsilon``, ``temperature``, ``watkins_cut``,
    ``bootstrap_on_failure``), plus ``learner``, ``seed`` and the learner's own table
    (``grid={"bins": 3}``, ``linear={"tilings": 8, ...}``, ``grow={"max_clusters": 60, ...}``).
    ``config`` is a TOML file's path or a dict shaped like one; keywords win key by key.
    """

    def __new__(cls, *, config: _Path | dict[str, Any] | None = None, **keywords: Any) -> Self: ...
    def step(self, x: _Vector, reward: float) -> int:
        """One learning step on coded input ``x`` with the reward of the previous action."""
    def fail(self, x: _Vector, reward: float = -1.0) -> None:
        """The failure step: terminal update, traces reset."""
    def reset_traces(self) -> None:
        """End the trial without a terminal update."""
    def act(self, x: _Vector) -> int:
        """The greedy action for ``x``, without learning."""
    def state(self, x: _Vector) -> int:
        """The discrete state ``act(x)`` uses: the winning cluster, or the grid cell."""
    def winner(self, x: _Vector) -> int:
        """The winning cluster for ``x`` (the same as ``state(x)``)."""
    def q_values(self, x: _Vector) -> npt.NDArray[np.float64]:
        """The action values for ``x``, shape (M,), without learning."""
    def save(self, path: _Path) -> None:
        """Write a checkpoint atomically (a symlink is written through)."""
    @staticmethod
    def load(path: _Path) -> Agent:
        """Read a checkpoint of any learner."""
    @property
    def learner(self) -> str:
        """``kohonen``, ``grid``, ``linear`` or ``grow``."""
    @property
    def n_states(self) -> int:
        """Discrete states (clusters, grid cells) or, for ``linear``, features."""
    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """Kohonen weights (N, L) or linear weights (M, F), a copy (not for ``grid``)."""
    @weights.setter
    def weights(self, value: npt.ArrayLike) -> None: ...
    @property
    def q(self) -> npt.NDArray[np.float64]:
        """The Q-table (states, M), a copy (not for ``linear``)."""
    @q.setter
    def q(self, value: npt.ArrayLike) -> None: ...
    @property
    def traces(self) -> npt.NDArray[np.float64]:
        """Eligibility traces (states, M), or (M, F) for ``linear``, a copy."""
    @property
    def config(self) -> dict[str, Any]:
        """The ``[agent]`` parameters as a dict."""
    @property
    def learner_config(self) -> dict[str, Any] | None:
        """The learner's own table as a dict; None for ``kohonen``."""
    @property
    def previous(self) -> tuple[int, int] | None:
        """The previous (state, action) of the current trial, or None."""

def coarse_code(
    ranges: npt.ArrayLike, range_min: float = 0.15, range_max: float = 2.5
) -> npt.NDArray[np.float64]:
    """Code sonar ranges (metres, any shape) into [-1, 1] by eq. 12."""

@final
class World:
    """A world: obstacle outlines as segments, bounds, and an optional start pose."""

    @staticmethod
    def load(path: _Path) -> World:
        """Load a world file of any supported format, a shipped world by name, or a generated
        world by its spec (``gen:maze:3:width=1.4``)."""
    @staticmethod
    def from_toml(text: str, *, source: str = "<string>") -> World:
        """Parse a world in the native TOML format."""
    @staticmethod
    def generate(kind: str, seed: int, **params: float) -> World:
        """Generate a world of ``kind`` (maze, rooms, hall, network) from ``seed``.

        Keywords are the kind's parameters (``width=1.4``, ``cols=8``, ...); the same arguments
        give the same world bit for bit, named by its canonical spec (``gen:maze:3:width=1.4``).
        """
    @staticmethod
    def generated_kinds() -> dict[str, dict[str, tuple[float, float, float]]]:
        """The generated kinds and their parameters: ``{kind: {key: (default, min, max)}}``."""
    @staticmethod
    def shipped() -> list[str]:
        """The names of the worlds shipped with sonarq."""
    @property
    def name(self) -> str:
        """The world's name."""
    @property
    def source(self) -> str:
        """Where it came from: ``shipped:<name>``, a file's canonical path, a generated world's
        spec, or its ``source``."""
    @property
    def bounds(self) -> npt.NDArray[np.float64]:
        """``[x_min, y_min, x_max, y_max]`` in metres."""
    @property
    def segments(self) -> npt.NDArray[np.float64]:
        """Obstacle outlines as segments ``[x1, y1, x2, y2]``, shape (K, 4), metres."""
    @property
    def start(self) -> tuple[float, float, float] | None:
        """The start pose ``(x, y, theta)`` in metres and radians, or None."""
    @property
    def movers(self) -> list[dict[str, Any]]:
        """The moving obstacles (``[[mover]]`` tables), one dict each: ``shape`` (``"circle"``
        with ``radius``, or ``"box"`` with ``size`` ``(width, height)``, metres), ``waypoints``
        (a list of ``(x, y)``), ``speed_mps`` and ``mode`` (``"loop"``, ``"bounce"``,
        ``"wander"``)."""
    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        """``pickle`` support: the world by value (its definition), never re-read from its source."""

_World = World | _Path

@final
class Env:
    """One robot in one world: actions in, sonar ranges (metres) and a sparse penalty out.

    ``preset="wander"`` is the base layer; ``config`` (a TOML file's path or a dict shaped like
    one) goes over it; keywords are its top-level keys
    (``seed=0``, ``env={"robot": {"preset": "disc"}, "sonar": {"rays": 3, "dropout_prob":
    0.05}}``, ...), exactly as in the file. The flat keywords of earlier versions (``robot``,
    ``sonar_rays``, ``max_range``, ``noise_std``, ``dropout``, ...) still work and warn.

    Actions (the default ``env.actions``): 0 forward 0.10 m, 1 turn left 30 degrees then
    forward 0.10 m, 2 the same to the right. ``copy.deepcopy`` and ``pickle`` carry the whole
    running state (pose, RNG, failure and escape state, counters): the copy steps bit for bit
    as the original would.
    """

    def __new__(
        cls, world: _World, *, config: _Path | dict[str, Any] | None = None, **keywords: Any
    ) -> Self: ...
    def __copy__(self) -> Self:
        """A copy with its own running state (the immutable world is shared)."""
    def __deepcopy__(self, memo: Any, /) -> Self:
        """As ``__copy__``: nothing is shared but the immutable world."""
    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        """``pickle`` support: the world by value and the whole running state."""
    def reset(self, *, seed: int | None = None) -> npt.NDArray[np.float64]:
        """Back to the start pose (or a seeded random free pose); ``seed`` reseeds first."""
    def reset_random(self) -> npt.NDArray[np.float64]:
        """To a seeded random free pose in the safe zone."""
    def step(self, action: int) -> tuple[npt.NDArray[np.float64], float, bool, dict[str, Any]]:
        """Execute an action: ``(ranges, reward, failure, {"bumped", "danger", "distance"})``."""
    def recover(self) -> npt.NDArray[np.float64]:
        """Run the recovery rules (and the failure-loop escape, when enabled) after a failure;
        the new ranges. ``last_recovery`` tells what it did."""
    def set_pose(self, x: float, y: float, theta: float) -> npt.NDArray[np.float64]:
        """Place the robot (metres, radians); the ranges there."""
    def outline(self) -> npt.NDArray[np.float64]:
        """The robot's outline in the world frame, shape (P, 2)."""
    def sonar_poses(self) -> npt.NDArray[np.float64]:
        """Sonar mounts ``(x, y, heading)`` in the robot frame, shape (S, 3)."""
    @property
    def pose(self) -> tuple[float, float, float]:
        """``(x, y, theta)`` in metres and radians."""
    @property
    def ranges(self) -> npt.NDArray[np.float64]:
        """The latest ranges, metres."""
    @property
    def mover_positions(self) -> npt.NDArray[np.float64]:
        """Every mover's centre ``(x, y)``, metres, shape (M, 2), in the order of ``World.movers``."""
    @property
    def clearance(self) -> float:
        """Distance from the footprint to the nearest obstacle, metres."""
    @property
    def failed(self) -> bool:
        """Whether a failure awaits ``recover()``."""
    @property
    def external_resets(self) -> int:
        """Recoveries that gave up and placed the robot at a random free pose."""
    @property
    def escapes(self) -> int:
        """Failure-loop escape manoeuvres run (``env={"escape": {"enabled": True}}``)."""
    @property
    def escape_resets(self) -> int:
        """Failure-loop escapes that placed the robot at a random free pose."""
    @property
    def escape_failures(self) -> int:
        """Failures of escape moves (bumper or danger zone during a manoeuvre)."""
    @property
    def last_recovery(self) -> dict[str, int | bool]:
        """What the latest ``recover()`` did: ``moves``, ``external_reset``, ``escaped``,
        ``escape_reset``, ``escape_moves``, ``escape_failures``, ``escape_collisions``."""
    @property
    def n_actions(self) -> int:
        """Number of actions."""
    @property
    def n_sonars(self) -> int:
        """Number of sonars."""
    @property
    def max_range(self) -> float:
        """Sonar maximum range, metres."""
    @property
    def beam_width(self) -> float:
        """Sonar beam width (the cone's full opening), radians."""
    @property
    def seed(self) -> int:
        """The seed of the current RNG stream."""
    @property
    def world(self) -> World:
        """The world."""

@final
class GoalTask:
    """The goal task of one robot (``train --task goal``'s rules): one goal at a time, given from
    the world's points or drawn, reached within the radius or timed out."""

    def __new__(cls, env: Env, *, seed: int | None = None, **keywords: Any) -> Self: ...
    def after_step(self, env: Env, distance: float, failure: bool) -> dict[str, Any] | None:
        """After one ``env.step`` that drove ``distance`` metres: the goal that ended, if one did."""
    def after_recovery(self, start: tuple[float, float, float], env: Env) -> dict[str, Any] | None:
        """After ``env.recover()`` from pose ``start``: the goal if the recovery reached it."""
    def placed(self, env: Env) -> dict[str, Any] | None:
        """The robot was put elsewhere: the goal is abandoned and the next one given."""
    def sense(self, env: Env) -> tuple[float, float]:
        """``(distance_m, bearing_rad)`` of the goal in the robot's frame, with the task's noise."""
    def path_distance(self, env: Env) -> float | None:
        """The A* path distance (metres) from the robot to the goal, or None."""
    @property
    def goal(self) -> tuple[float, float]:
        """The current goal's position, metres."""
    @property
    def goal_radius(self) -> float:
        """The reach radius, metres."""
    @property
    def steps_per_goal(self) -> int:
        """The step budget of one goal."""
    @property
    def goal_steps(self) -> int:
        """Policy steps spent on the current goal."""
    def summary(self) -> dict[str, Any]:
        """The totals over finished goals, as ``summary.json``'s ``goal`` block."""

@final
class Mapper:
    """A log-odds occupancy grid built from an ``Env``'s sonar readings (``train --map``'s mapper).

    ``world_or_bounds`` is a world (``World``, path or shipped name: its bounds) or
    ``[x_min, y_min, x_max, y_max]`` in metres; keywords are the ``[map]`` table's keys
    (``resolution_m=0.05``, ``l_occ``, ``l_free``, ...).
    """

    def __new__(cls, world_or_bounds: _World | npt.ArrayLike, **keywords: Any) -> Self: ...
    def update(self, env: Env, *, pose: tuple[float, float, float] | None = None) -> None:
        """Add ``env``'s latest readings at its pose (or at ``pose``, metres and radians)."""
    def to_numpy(self, *, log_odds: bool = False) -> npt.NDArray[np.float32]:
        """Occupancy probabilities (or natural log-odds), shape ``shape``, row 0 the bottom row."""
    def save(self, path: _Path) -> tuple[pathlib.Path, pathlib.Path]:
        """Write ``<stem>.yaml`` + ``<stem>.pgm`` as ROS ``map_saver`` does; the two paths."""
    def save_png(self, path: _Path, *, world: _World | None = None) -> None:
        """Write the map as a PNG, with ``world``'s true walls over it when given."""
    def metrics(self, world: _World) -> dict[str, Any]:
        """Occupied precision and recall, explored free fraction, and their cell counts."""
    def clear(self) -> None:
        """Forget everything: every cell back to unknown."""
    @property
    def resolution_m(self) -> float:
        """Cell side, metres."""
    @property
    def origin(self) -> tuple[float, float]:
        """The lower-left corner of cell (0, 0), metres."""
    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` in cells."""
    @property
    def updates(self) -> int:
        """How many updates were applied."""

@final
class VecEnv:
    """``n`` environments stepped in parallel with the GIL released; failed ones recover first.

    ``config`` and keywords as for ``Env``; environment ``i`` draws from stream ``i`` of the
    seed until ``reseed``. ``copy.deepcopy`` and ``pickle`` carry every running state.
    """

    def __new__(
        cls, world: _World, n: int, *, config: _Path | dict[str, Any] | None = None, **keywords: Any
    ) -> Self: ...
    def __copy__(self) -> Self:
        """A copy with its own running state (the immutable world is shared)."""
    def __deepcopy__(self, memo: Any, /) -> Self:
        """As ``__copy__``: nothing is shared but the immutable world."""
    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        """``pickle`` support: the world by value and the whole running state."""
    def reset(self) -> npt.NDArray[np.float64]:
        """Reset every environment to the start pose; ranges of shape (n, sonars)."""
    def reset_random(self) -> npt.NDArray[np.float64]:
        """Every environment to a seeded random free pose in the safe zone; ranges (n, sonars)."""
    def reseed(self, seeds: Sequence[int]) -> None:
        """Reseed environment ``i`` with ``seeds[i]``, as ``Env.reset(seed=seeds[i])`` does."""
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
    ]:
        """Step every environment: ``(ranges, rewards, failures, bumped)``."""
    def step_or_reset(
        self, actions: npt.ArrayLike, resets: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float64],
    ]:
        """Step, or where ``resets[i]`` take a reset step (recover if failed, else stay; reward
        0): ``(ranges, rewards, failures, bumped, danger, distance)``."""
    @property
    def last_recoveries(self) -> dict[str, npt.NDArray[Any]]:
        """The last step's recoveries: ``recovered`` (n,) and the ``Env.last_recovery`` fields
        as (n,) arrays."""
    @property
    def counters(self) -> dict[str, npt.NDArray[np.uint64]]:
        """Per-environment (n,) counts: ``external_resets``, ``escapes``, ``escape_resets``,
        ``escape_failures`` (as ``Env``'s attributes of those names)."""
    def env(self, index: int) -> Env:
        """A copy of environment ``index`` as a lone ``Env`` (e.g. to render it)."""
    def __len__(self) -> int: ...
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """Poses of every environment, shape (n, 3)."""
    @property
    def n_actions(self) -> int:
        """Number of actions."""
    @property
    def n_sonars(self) -> int:
        """Number of sonars."""
    @property
    def max_range(self) -> float:
        """Sonar maximum range, metres."""

@final
class MultiEnv:
    """``robots`` robots in one world that see and stop at one another, stepped together with
    the GIL released: robot 0 first, each against the others' new poses; a robot that failed
    recovers at the start of the next step. ``config`` and keywords as for ``Env``; robot ``i``
    draws from stream ``i`` of the seed (one robot reads exactly as ``Env`` does)."""

    def __new__(
        cls, world: _World, robots: int, *, config: _Path | dict[str, Any] | None = None, **keywords: Any
    ) -> Self: ...
    def __copy__(self) -> Self:
        """A copy with its own running state (the immutable world is shared)."""
    def __deepcopy__(self, memo: Any, /) -> Self:
        """As ``__copy__``: nothing is shared but the immutable world."""
    def reset(self) -> npt.NDArray[np.float64]:
        """Every robot back (robot 0 to the start, the others to seeded random free poses clear
        of one another); ranges of shape (robots, sonars)."""
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_], dict[str, npt.NDArray[Any]]
    ]:
        """Step every robot: ``(ranges, rewards, failures, info)``, ``info`` holding (robots,)
        arrays ``bumped``, ``danger``, ``distance``, ``mover_collision``, ``robot_collision``."""
    def step_or_reset(
        self, actions: npt.ArrayLike, resets: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_], dict[str, npt.NDArray[Any]]
    ]:
        """As ``step``, but where ``resets[i]`` robot ``i`` takes a reset step (recovers if it
        failed, else stands still; reward 0)."""
    @property
    def last_recoveries(self) -> dict[str, npt.NDArray[Any]]:
        """The recoveries at the start of the last step: ``recovered`` (robots,) and the
        ``Env.last_recovery`` fields as (robots,) arrays."""
    @property
    def ranges(self) -> npt.NDArray[np.float64]:
        """The latest readings of every robot, shape (robots, sonars)."""
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """Poses of every robot, shape (robots, 3)."""
    @property
    def mover_positions(self) -> npt.NDArray[np.float64]:
        """Every mover's centre, metres, shape (movers, 2)."""
    def robot(self, i: int) -> Env:
        """A copy of robot ``i`` as a lone ``Env`` (pose, readings, sonars, outline), e.g. to
        render it; stepping the copy moves it alone."""
    def is_failed(self, i: int) -> bool:
        """Whether robot ``i`` failed in the last step (it recovers at the start of the next)."""
    def __len__(self) -> int: ...
    @property
    def n_actions(self) -> int:
        """Number of actions."""
    @property
    def n_sonars(self) -> int:
        """Number of sonars of each robot."""
    @property
    def max_range(self) -> float:
        """Sonar maximum range, metres."""

def train(
    *,
    world: _World | list[_World],
    out: _Path | bool | None = None,
    overwrite: bool = False,
    config: _Path | dict[str, Any] | None = None,
    live: bool | str | dict[str, Any] | None = None,
    **keywords: Any,
) -> dict[str, Any]:
    """Train with the Rust loop (GIL released); the run's ``summary.json`` as a dict.

    ``world`` is a World, a path, a shipped name or a generated world's spec, or a list of them
    (trained over in turn); a spec ``gen:<kind>:<a>..<b>`` is one world per seed ``a`` to
    ``b - 1``.

    ``preset="wander"`` is the base layer; ``config`` (a TOML file's path or a dict shaped like
    one) goes over it; keywords are its top-level keys
    (``steps``, ``seed``, ``learner``, ``window``, ``agent={...}``, ``env={...}``,
    ``record={"every": 0}``, ``robots=3`` (short for ``robots={"count": 3}``: several robots in
    one world, ``summary["robots"]`` one entry each), ...) and win key by key. With ``out``,
    every output file is written
    there (a folder holding an earlier run's files needs ``overwrite=True``; ``out=True`` picks a
    fresh ``runs/<world>-<seed>-<time>`` folder). The flat keywords of earlier versions
    (``n_clusters``, ``bins``, ``record="off"``, ...) still work and warn.
    ``live`` serves the run over the Foxglove WebSocket protocol while it goes on, as
    ``train --live`` does (in Foxglove: Open connection, ``ws://127.0.0.1:8765``): ``True``,
    ``"HOST:PORT"`` (or ``"PORT"``; port 0 picks a free one), or the ``[live]`` table as a dict
    (``{"enabled": True, "rate": "max"}``, exactly as in a config file). The run goes at real time
    (10 steps a second) unless ``"rate"`` is ``"max"`` or a number of steps per second; the URL
    is printed on stderr; the run's numbers are the same as without it. A taken port raises
    ``OSError`` naming the address.

    Ctrl-C (``KeyboardInterrupt``) stops the run at its next step; its files are written and the
    live view closed before the ``KeyboardInterrupt`` is raised.
    """

def evaluate(
    *,
    world: _World,
    agent: Agent | _Path,
    out: _Path | bool | None = None,
    overwrite: bool = False,
    config: _Path | dict[str, Any] | None = None,
    live: bool | str | dict[str, Any] | None = None,
    **keywords: Any,
) -> dict[str, Any]:
    """Evaluate a trained agent greedily (no learning) with the Rust loop: what ``eval`` does.

    ``agent`` is an ``Agent`` or a checkpoint's path; its learner and ``[agent]`` keys are kept
    (setting one to something else raises ValueError; a preset's give way). The other arguments
    are ``train``'s: pass the training run's ``config.toml`` or its ``preset`` so that the eval
    senses and moves as training did; ``live`` and Ctrl-C are as in ``train``. Returns the run's
    ``summary.json`` as a dict.
    """

def config(
    *, config: _Path | dict[str, Any] | None = None, validate: bool = True, **keywords: Any
) -> dict[str, Any]:
    """The effective configuration as a dict (what ``train --print-config`` prints)."""

def cli(argv: list[str]) -> int:
    """Run the command line (``argv[1]`` is ``train``, ``eval`` or ``convert``); its exit code."""
