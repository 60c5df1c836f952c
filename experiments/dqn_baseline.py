"""DQN (Stable-Baselines3) on the Gymnasium corridor: the deep-RL baseline, an optional extra.

Needs ``pip install "sonarq[dqn]"`` (Stable-Baselines3 and PyTorch); without it the script says
so and exits successfully, so that sweeps and tests can call it anyway. Not part of CI or of
``make_results.py``: it runs at Python speed (thousands of steps per second, not 100 000).
Measured like the other learners: failures and distance per window of policy steps, written as
``dqn.json`` (the same curve format as ``learning_curves.json``) and ``dqn.md``.

    python experiments/dqn_baseline.py --budget full --out docs/results
"""

from __future__ import annotations

import sys
from typing import Any

from common import (
    BUDGETS,
    CRITERION_M,
    CRITERION_WINDOWS,
    fmt,
    markdown_table,
    mean_ci,
    parser,
    steps_to_criterion,
    write_json,
)

WORLD = "corridor"


def train_one(seed: int, steps: int, window: int) -> list[dict[str, float]]:
    """Trains DQN for ``steps`` and returns one metrics row per ``window`` steps."""
    import gymnasium
    import sonarq.gym
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback

    class Windows(BaseCallback):
        """Counts failures and distance per window from the env's infos and dones."""

        def __init__(self) -> None:
            super().__init__()
            self.rows: list[dict[str, float]] = []
            self.distance = 0.0
            self.failures = 0
            self.steps = 0

        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                self.steps += 1
                self.distance += float(info.get("distance", 0.0))
                # A failure terminates the episode; a time-limit truncation is not a failure.
                if done and not info.get("TimeLimit.truncated", False):
                    self.failures += 1
                if self.steps % window == 0:
                    self.rows.append(
                        {
                            "end_step": float(self.steps),
                            "steps": float(window),
                            "distance_m": self.distance,
                            "failures": float(self.failures),
                            "failures_per_100m": 100.0 * self.failures / self.distance
                            if self.distance
                            else 0.0,
                            "mean_distance_between_failures_m": self.distance / max(self.failures, 1),
                        }
                    )
                    self.distance, self.failures = 0.0, 0
            return True

    env = gymnasium.make(sonarq.gym.env_id(WORLD), observation="coded", seed=seed)
    model = DQN("MlpPolicy", env, seed=seed, learning_starts=min(1000, steps // 4), verbose=0, device="cpu")
    callback = Windows()
    model.learn(total_timesteps=steps, callback=callback)
    return callback.rows


def main() -> None:
    p = parser(__doc__)
    args = p.parse_args()
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        print(
            'dqn_baseline: skipped: Stable-Baselines3 is not installed (pip install "sonarq[dqn]")',
            file=sys.stderr,
        )
        return
    budget = BUDGETS[args.budget]
    runs: list[dict[str, Any]] = []
    for seed in range(budget.seeds):
        windows = train_one(seed, budget.steps, budget.window)
        runs.append({"seed": seed, "windows": windows})
    total = [sum(w["failures"] for w in r["windows"]) for r in runs]
    crit = [steps_to_criterion(r["windows"], CRITERION_M, CRITERION_WINDOWS) for r in runs]
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(
        args.out / "dqn.json", {"world": WORLD, "budget": args.budget, "runs": runs, "to_criterion": crit}
    )
    m, ci = mean_ci(total)
    reached = sum(c is not None for c in crit)
    text = markdown_table(
        ["learner", "failures (whole run)", "reached the criterion"],
        [["DQN (SB3, MLP, coded input)", f"{fmt(m, 1)} ± {fmt(ci, 1)}", f"{reached}/{len(runs)}"]],
    )
    (args.out / "dqn.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
