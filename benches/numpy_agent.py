"""The learning step of DESIGN.md written with NumPy, as a user would write it without sonarq.

Coarse coding (eq. 12), normalisation, the Kohonen winner (eq. 7), the TD update with the
traces of the previous step (eqs. 9 and 11), replacing traces (eq. 10, flushed to zero under
1e-12 as sonarq does), the Kohonen update and renormalisation (eq. 8), in DESIGN.md's order;
greedy actions, ties to the lowest index. ``benches/compare.py`` checks it against
``sonarq.Agent`` step by step before it times it.
"""

from __future__ import annotations

import numpy as np

RANGE_MIN_M = 0.15
RANGE_MAX_M = 2.5
TRACE_FLOOR = 1e-12


def coarse_code(ranges: np.ndarray) -> np.ndarray:
    """Eq. 12: ``1 - 2 (clip(d, r_min, r_max) - r_min) / (r_max - r_min)``; NaN is an error."""
    if np.isnan(ranges).any():
        raise ValueError("a NaN range cannot be coded")
    clipped = np.clip(ranges, RANGE_MIN_M, RANGE_MAX_M)
    return 1.0 - 2.0 * (clipped - RANGE_MIN_M) / (RANGE_MAX_M - RANGE_MIN_M)


class NumpyAgent:
    """Kohonen winner-take-all states feeding a Q-table with replacing traces (greedy policy)."""

    def __init__(
        self,
        weights: np.ndarray,
        q: np.ndarray,
        *,
        eta: float = 0.01,
        alpha: float = 0.05,
        gamma: float = 0.99,
        lam: float = 0.05,
    ) -> None:
        self.weights = np.array(weights, dtype=np.float64)
        self.q = np.array(q, dtype=np.float64)
        self.traces = np.zeros_like(self.q)
        self.eta, self.alpha, self.gamma, self.lam = eta, alpha, gamma, lam
        self.previous: tuple[int, int] | None = None

    @classmethod
    def random(cls, n_clusters: int = 30, n_inputs: int = 8, n_actions: int = 3, seed: int = 0) -> NumpyAgent:
        """Weight rows uniform on the unit sphere, Q uniform in [-0.1, 0.1]."""
        rng = np.random.default_rng(seed)
        w = rng.standard_normal((n_clusters, n_inputs))
        w /= np.linalg.norm(w, axis=1, keepdims=True)
        return cls(w, rng.uniform(-0.1, 0.1, (n_clusters, n_actions)))

    def _winner(self, x: np.ndarray) -> tuple[int, np.ndarray]:
        norm = np.sqrt(x @ x)
        x_hat = x / norm if norm > 0.0 else x
        d = x_hat - self.weights
        return int(np.argmin(np.einsum("ij,ij->i", d, d))), x_hat

    def _kohonen(self, k: int, x_hat: np.ndarray) -> None:
        w = self.weights[k]
        moved = w + self.eta * (x_hat - w)
        norm = np.sqrt(moved @ moved)
        if norm > 0.0:
            self.weights[k] = moved / norm

    def step(self, x: np.ndarray, reward: float) -> int:
        """One learning step on coded input ``x`` with the previous action's reward; the action."""
        k, x_hat = self._winner(x)
        row = self.q[k]
        a = int(np.argmax(row))
        if self.previous is not None:
            delta = reward + self.gamma * row.max() - self.q[self.previous]
            self.q += (self.alpha * delta) * self.traces
        e = self.traces
        e *= self.lam
        e[e < TRACE_FLOOR] = 0.0
        e[k, a] = 1.0
        self._kohonen(k, x_hat)
        self.previous = (k, a)
        return a

    def fail(self, x: np.ndarray, reward: float = -1.0) -> None:
        """The failure step: terminal TD update (no bootstrap), Kohonen update, traces cleared."""
        k, x_hat = self._winner(x)
        if self.previous is not None:
            delta = reward - self.q[self.previous]
            self.q += (self.alpha * delta) * self.traces
        self._kohonen(k, x_hat)
        self.traces[:] = 0.0
        self.previous = None
