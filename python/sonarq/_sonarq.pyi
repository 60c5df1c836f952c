"""Type stubs of the native module ``sonarq._sonarq``."""

from os import PathLike
from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = ["Agent", "Env", "VecEnv", "World", "__version__", "coarse_code", "train"]
__version__: str

_Path = str | PathLike[str]
_Vector = npt.ArrayLike

@final
class Agent:
    """A Kohonen winner-take-all layer feeding a Q-table with replacing traces."""

    def __new__(
        cls,
        *,
        n_clusters: int = 30,
        n_inputs: int = 8,
        n_actions: int = 3,
        eta: float = 0.01,
        alpha: float = 0.05,
        gamma: float = 0.99,
        lam: float = 0.05,
        seed: int = 0,
        bootstrap_on_failure: bool = False,
        policy: str = "greedy",
        epsilon: float = 0.1,
        temperature: float = 1.0,
        watkins_cut: bool = False,
    ) -> Self: ...
    def step(self, x: _Vector, reward: float) -> int:
        """One learning step on coded input ``x`` with the reward of the previous action."""
    def fail(self, x: _Vector, reward: float = -1.0) -> None:
        """The failure step: terminal update, Kohonen update, traces reset."""
    def reset_traces(self) -> None:
        """End the trial without a terminal update."""
    def act(self, x: _Vector) -> int:
        """The greedy action for ``x``, without learning."""
    def winner(self, x: _Vector) -> int:
        """The winning cluster for ``x``, without learning."""
    def save(self, path: _Path) -> None:
        """Write a checkpoint atomically."""
    @staticmethod
    def load(path: _Path) -> Agent:
        """Read a checkpoint written by ``save``."""
    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """Kohonen weights, shape (N, L), a copy."""
    @weights.setter
    def weights(self, value: npt.ArrayLike) -> None: ...
    @property
    def q(self) -> npt.NDArray[np.float64]:
        """Q values, shape (N, M), a copy."""
    @q.setter
    def q(self, value: npt.ArrayLike) -> None: ...
    @property
    def traces(self) -> npt.NDArray[np.float64]:
        """Eligibility traces, shape (N, M), a copy."""
    @property
    def config(self) -> dict[str, Any]:
        """The configuration as a dict."""
    @property
    def previous(self) -> tuple[int, int] | None:
        """The previous (cluster, action) of the current trial, or None."""

def coarse_code(
    ranges: npt.ArrayLike, range_min: float = 0.15, range_max: float = 2.5
) -> npt.NDArray[np.float64]:
    """Code sonar ranges (metres, any shape) into [-1, 1] by eq. 12."""

@final
class World:
    """A world: obstacle outlines as segments, bounds, and an optional start pose."""

    @staticmethod
    def load(path: _Path) -> World:
        """Load a world file of any supported format, or a shipped world by name."""
    @staticmethod
    def from_toml(text: str, *, source: str = "<string>") -> World:
        """Parse a world in the native TOML format."""
    @staticmethod
    def shipped() -> list[str]:
        """The names of the worlds shipped with sonarq."""
    @property
    def name(self) -> str:
        """The world's name."""
    @property
    def source(self) -> str:
        """Where the world was loaded from."""
    @property
    def bounds(self) -> npt.NDArray[np.float64]:
        """``[x_min, y_min, x_max, y_max]`` in metres."""
    @property
    def segments(self) -> npt.NDArray[np.float64]:
        """Obstacle outlines as segments ``[x1, y1, x2, y2]``, shape (K, 4), metres."""
    @property
    def start(self) -> tuple[float, float, float] | None:
        """The start pose ``(x, y, theta)`` in metres and radians, or None."""

_World = World | _Path

@final
class Env:
    """One robot in one world: actions in, sonar ranges (metres) and a sparse penalty out.

    Simulator keywords: robot ("p2dx" or "disc"), sonar_rays, beam_width_deg, max_range,
    reduction ("nearest", "single", "mean"), noise_std, noise_proportional, angle_noise_deg,
    dropout, danger_zone, safe_margin, front_clearance, max_recovery_moves, recovery_back_off,
    recovery_turn_deg.
    """

    def __new__(
        cls,
        world: _World,
        *,
        seed: int = 0,
        robot: str = "p2dx",
        sonar_rays: int = 5,
        beam_width_deg: float = 15.0,
        max_range: float = 5.0,
        reduction: str = "nearest",
        noise_std: float = 0.0,
        noise_proportional: float = 0.0,
        angle_noise_deg: float = 0.0,
        dropout: float = 0.0,
        danger_zone: float = 0.15,
        safe_margin: float = 0.10,
        front_clearance: float = 0.5,
        max_recovery_moves: int = 200,
        recovery_back_off: float = 0.10,
        recovery_turn_deg: float = 30.0,
    ) -> Self: ...
    def reset(self, *, seed: int | None = None) -> npt.NDArray[np.float64]:
        """Back to the start pose (or a seeded random free pose); ``seed`` reseeds first."""
    def reset_random(self) -> npt.NDArray[np.float64]:
        """To a seeded random free pose in the safe zone."""
    def step(self, action: int) -> tuple[npt.NDArray[np.float64], float, bool, dict[str, Any]]:
        """Execute an action: ``(ranges, reward, failure, {"bumped", "danger", "distance"})``."""
    def recover(self) -> npt.NDArray[np.float64]:
        """Run the recovery rules after a failure; the new ranges."""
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
    def clearance(self) -> float:
        """Distance from the footprint to the nearest obstacle, metres."""
    @property
    def failed(self) -> bool:
        """Whether a failure awaits ``recover()``."""
    @property
    def external_resets(self) -> int:
        """Recoveries that gave up and placed the robot at a random free pose."""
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
    def seed(self) -> int:
        """The seed of the current RNG stream."""
    @property
    def world(self) -> World:
        """The world."""

@final
class VecEnv:
    """``n`` environments stepped in parallel with the GIL released; failed ones recover first."""

    def __new__(
        cls,
        world: _World,
        n: int,
        *,
        seed: int = 0,
        robot: str = "p2dx",
        sonar_rays: int = 5,
        beam_width_deg: float = 15.0,
        max_range: float = 5.0,
        reduction: str = "nearest",
        noise_std: float = 0.0,
        noise_proportional: float = 0.0,
        angle_noise_deg: float = 0.0,
        dropout: float = 0.0,
        danger_zone: float = 0.15,
        safe_margin: float = 0.10,
        front_clearance: float = 0.5,
        max_recovery_moves: int = 200,
        recovery_back_off: float = 0.10,
        recovery_turn_deg: float = 30.0,
    ) -> Self: ...
    def reset(self) -> npt.NDArray[np.float64]:
        """Reset every environment; ranges of shape (n, sonars)."""
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
    ]:
        """Step every environment: ``(ranges, rewards, failures, bumped)``."""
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

def train(
    *,
    world: _World,
    steps: int,
    seed: int = 0,
    out: _Path | None = None,
    config: _Path | None = None,
    **options: Any,
) -> dict[str, Any]:
    """Train with the Rust loop (GIL released); the run's summary as a dict.

    ``config`` is a TOML run config used as the base; keywords (n_clusters, eta, alpha, gamma,
    lam, policy, epsilon, temperature, watkins_cut, bootstrap_on_failure, window,
    trajectory_steps, range_min, range_max, record, and the simulator keywords of ``Env``)
    override it. ``learner="grid"`` (tabular Q(lambda) over ``bins`` per sonar) or
    ``learner="linear"`` (linear Q(lambda) over tile coding: ``tilings``, ``tiles``, ``pairs``,
    ``traces="replacing"|"accumulating"``) picks a baseline instead of the paper's Kohonen agent
    (``"kohonen"``); ``learner="grow"`` grows Kohonen clusters on demand (``max_clusters``,
    ``threshold``). With ``out``, every output file is written there; ``agent.json`` then holds
    that learner's checkpoint.
    """
