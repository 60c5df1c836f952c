"""A literal NumPy implementation of DESIGN.md's learning core, to test the bindings against."""

from __future__ import annotations

import numpy as np


class ReferenceAgent:
    """DESIGN.md's agent, dense and unoptimised, from given weights and Q."""

    def __init__(
        self,
        w: np.ndarray,
        q: np.ndarray,
        *,
        eta: float,
        alpha: float,
        gamma: float,
        lam: float,
        bootstrap_on_failure: bool = False,
    ) -> None:
        self.w = np.array(w, dtype=float)
        self.q = np.array(q, dtype=float)
        self.e = np.zeros_like(self.q)
        self.prev: tuple[int, int] | None = None
        self.eta, self.alpha, self.gamma, self.lam = eta, alpha, gamma, lam
        self.bootstrap_on_failure = bootstrap_on_failure

    @staticmethod
    def _normalised(x: np.ndarray) -> np.ndarray:
        n = np.linalg.norm(x)
        return x / n if n > 0 else x

    def winner(self, x: np.ndarray) -> int:
        xh = self._normalised(np.asarray(x, dtype=float))
        return int(np.argmin(np.linalg.norm(xh - self.w, axis=1)))

    def _kohonen(self, k: int, x: np.ndarray) -> None:
        xh = self._normalised(np.asarray(x, dtype=float))
        moved = self.w[k] + self.eta * (xh - self.w[k])
        n = np.linalg.norm(moved)
        if n > 0:
            self.w[k] = moved / n

    def step(self, x: np.ndarray, r: float) -> int:
        k = self.winner(x)
        a = int(np.argmax(self.q[k]))
        if self.prev is not None:
            delta = r + self.gamma * self.q[k].max() - self.q[self.prev]
            self.q += self.alpha * delta * self.e
        self.e *= self.lam
        self.e[k, a] = 1.0
        self._kohonen(k, x)
        self.prev = (k, a)
        return a

    def fail(self, x: np.ndarray, r: float = -1.0) -> None:
        k = self.winner(x)
        if self.prev is not None:
            boot = self.gamma * self.q[k].max() if self.bootstrap_on_failure else 0.0
            delta = r + boot - self.q[self.prev]
            self.q += self.alpha * delta * self.e
        self._kohonen(k, x)
        self.e[:] = 0.0
        self.prev = None
