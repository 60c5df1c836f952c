"""Stable-Baselines3 PPO and DQN on ``sonarq/Goal-v0``, beside the goal-seeking variants of
``goal_seeking.py``: the deep-RL baselines of issue 18, an optional extra.

Needs ``pip install "sonarq[sb3]"`` (Stable-Baselines3 and PyTorch); without it the script says
so and exits successfully. Not part of CI: it runs at Python speed.

Each algorithm trains with SB3's defaults (``MlpPolicy``) on one vectorised ``sonarq/Goal-v0``
per training world of ``goal_seeking.py`` (``TRAIN_WORLDS``, the generated family expanded), for
the given total of policy steps, then acts greedily (``predict(deterministic=True)``) on each of
``goal_seeking.EVAL_WORLDS``, worlds it never saw, for ``eval_steps`` steps through the same gym
env (recovering after each failure, the next goal given after each reach or time-out). Figures
pool every goal of a seed's evals, as in ``goal_seeking.py``. Training CPU time is the process
CPU time of ``learn`` alone, one PyTorch thread. Writes ``sb3_goal.json`` and ``sb3_goal.md``.

    python experiments/sb3_goal.py --budget full --out docs/results
"""

from __future__ import annotations

import argparse
import concurrent.futures
import importlib.util
import json
import sys
import time
from pathlib import Path
from typing import Any

from common import REPO, fmt, markdown_table, mean_ci, write_json
from goal_seeking import EVAL_WORLDS, TRAIN_WORLDS, pooled

ALGORITHMS = ["ppo", "dqn"]
BUDGETS = {
    "tiny": {"train_steps": 1_000, "eval_steps": 200, "seeds": 1},
    # About 15 CPU minutes for the 6 runs (PPO about 1.6 ms, DQN 1.2 ms a step).
    "full": {"train_steps": 100_000, "eval_steps": 5_000, "seeds": 3},
}
INSTALL = 'pip install "sonarq[sb3]"'
KEYS = ["success_rate", "failures_per_goal", "spl"]


def training_worlds() -> list[str]:
    """``TRAIN_WORLDS`` with each ``gen:kind:a..b`` family spelt out seed by seed."""
    out = []
    for w in TRAIN_WORLDS:
        kind, _, seeds = w.rpartition(":")
        if ".." in seeds:
            a, b = (int(s) for s in seeds.split(".."))
            out += [f"{kind}:{s}" for s in range(a, b)]
        else:
            out.append(w)
    return out


def greedy_goals(model: Any, world: str, seed: int, steps: int) -> dict[str, float]:
    """``model`` acting greedily on ``sonarq/Goal-v0`` in ``world`` for ``steps`` steps: goals
    attempted and reached, failures, and the ended goals' mean SPL (``summary.json``'s shape)."""
    import gymnasium
    import sonarq.gym  # noqa: F401  (registers the ids)

    env = gymnasium.make("sonarq/Goal-v0", world=world, seed=seed)
    obs, _ = env.reset(seed=seed)
    ended: list[dict[str, Any]] = []
    failures = 0
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(int(model.predict(obs, deterministic=True)[0]))
        failures += bool(info["bumped"] or info["danger"])
        if "goal_end" in info:
            ended.append(info["goal_end"])
        if terminated or truncated:
            obs, info = env.reset()
            if "goal_end" in info:
                ended.append(info["goal_end"])
    env.close()
    return {
        "goals_attempted": float(len(ended)),
        "goals_reached": float(sum(g["end"] == "reached" for g in ended)),
        "failures": float(failures),
        "spl": float(sum(g["spl"] for g in ended)) / max(len(ended), 1),
    }


def one_seed(algorithm: str, seed: int, budget: dict[str, int]) -> dict[str, Any]:
    """Trains one algorithm on every training world at once, evaluates it on every unseen world."""
    import gymnasium
    import sonarq.gym  # noqa: F401  (registers the ids)
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch.set_num_threads(1)
    makers = [
        (lambda w=w, i=i: gymnasium.make("sonarq/Goal-v0", world=w, seed=seed + 1000 * i))
        for i, w in enumerate(training_worlds())
    ]
    venv = DummyVecEnv(makers)
    started = time.process_time()
    model = {"ppo": PPO, "dqn": DQN}[algorithm]("MlpPolicy", venv, seed=seed, verbose=0, device="cpu")
    model.learn(total_timesteps=budget["train_steps"])
    cpu_s = time.process_time() - started
    evals = {w: greedy_goals(model, w, seed, budget["eval_steps"]) for w in EVAL_WORLDS}
    return {
        "algorithm": algorithm,
        "seed": seed,
        "train_steps": budget["train_steps"],
        "train_cpu_s": cpu_s,
        "eval": evals,
        **pooled(evals),
    }


def table(runs: list[dict[str, Any]]) -> str:
    """One row per algorithm: mean ± 95 % half-width (worst seed) of each figure."""
    rows = []
    for a in ALGORITHMS:
        rs = [r for r in runs if r["algorithm"] == a]
        if not rs:
            continue
        cells = [a.upper()]
        for k in KEYS:
            values = [r[k] for r in rs]
            mean, half = mean_ci(values)
            worst = max(values) if k == "failures_per_goal" else min(values)
            cells.append(f"{fmt(mean, 3)} ± {fmt(half, 3)} (worst {fmt(worst, 3)})")
        on_target = sum(r["success_rate"] >= 0.9 and r["failures_per_goal"] <= 0.1 for r in rs)
        cells += [
            f"{on_target}/{len(rs)}",
            f"{rs[0]['train_steps']:,}",
            fmt(mean_ci([r["train_cpu_s"] for r in rs])[0], 0),
        ]
        rows.append(cells)
    header = [
        "algorithm",
        "success rate",
        "failures / goal",
        "SPL",
        "seeds on target",
        "training steps",
        "training CPU s",
    ]
    return markdown_table(header, rows)


def results_section(out: Path) -> str:
    """RESULTS.md's paragraph from OUT's ``sb3_goal.json``, or "" when there is none."""
    path = out / "sb3_goal.json"
    if not path.exists():
        return ""
    data = json.loads(path.read_text())
    b = data["budget"]
    runs = data["runs"]

    def mean_of(a: str, k: str) -> float:
        return mean_ci([r[k] for r in runs if r["algorithm"] == a])[0]

    best = max(
        ALGORITHMS, key=lambda a: mean_of(a, "success_rate") if any(r["algorithm"] == a for r in runs) else -1
    )
    reading = (
        f"{best.upper()} does best: {fmt(mean_of(best, 'success_rate'), 3)} of the goals with "
        f"{fmt(mean_of(best, 'failures_per_goal'), 3)} failures per goal, sensing the goal directly — "
        "where the direct Kohonen variants above stall at walls. Its shaping reward, though, is the "
        "A* path progress, so the map informs its training (not its eval)."
    )
    return f"""**Deep-RL baselines on `sonarq/Goal-v0`** (`experiments/sb3_goal.py --budget full`, optional,
not in CI): SB3's PPO and DQN with their defaults (`MlpPolicy` over the 8 ranges, distance and
bearing; reward +1 reach, −1 failure, 0.1 per metre of path progress), trained on the same
training worlds at once ({b["train_steps"]:,} steps in total), seeds 0–{b["seeds"] - 1}, then
greedy for {b["eval_steps"]:,} steps on each of the same unseen worlds. They sense the goal
directly (`guidance = "direct"`).

{table(runs)}
{reading}

"""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", choices=sorted(BUDGETS), default="tiny")
    p.add_argument("--out", default=str(REPO / "docs" / "results"))
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    if importlib.util.find_spec("stable_baselines3") is None:
        print(f"sb3_goal: Stable-Baselines3 is not installed ({INSTALL}); nothing to do", file=sys.stderr)
        return
    budget = BUDGETS[args.budget]
    jobs = [(a, s, budget) for a in ALGORITHMS for s in range(budget["seeds"])]
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(one_seed, *zip(*jobs)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "sb3_goal.json", {"budget": budget, "eval_worlds": EVAL_WORLDS, "runs": runs})
    (out / "sb3_goal.md").write_text(table(runs) + "\n")
    print(table(runs))


if __name__ == "__main__":
    main()
