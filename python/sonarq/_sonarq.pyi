"""Type stubs of the native module ``sonarq._sonarq``."""

from os import PathLike
from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = ["Agent", "__version__", "coarse_code"]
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
