"""Stable-Baselines3 DQN and PPO beside the Kohonen agent on three shipped worlds: the deep-RL
baselines, an optional extra.

Needs ``pip install "sonarq[sb3]"`` (Stable-Baselines3 and PyTorch); without it the script says
so and exits successfully, so that sweeps and tests can call it anyway. Not part of CI or of
``make_results.py`` (which only copies its table into RESULTS.md): it runs at Python speed.

Each learner trains online for the same number of policy steps on the same world and seed: DQN
and PPO with SB3's defaults (``MlpPolicy``, the coded input ``observation="coded"``, the gym
id's 5000-step ``TimeLimit``), the Kohonen agent with ``sonarq.train``'s defaults. Every trained
policy is then evaluated greedily by one Python loop over ``sonarq.Env`` from the world's start
pose (``reset(seed=seed)``), recovering after each failure as the gym env and the Rust loop do.
Coverage is the fraction of sonarq's free 0.5 m cells (``free_cells`` of ``summary.json``)
that the robot's position entered during the evaluation, on the same grid as sonarq's metric;
for the Kohonen agent ``sonarq.evaluate``'s own figures are kept beside it as a cross-check.
Training CPU time is the process CPU time (``time.process_time``) of the training call alone,
one PyTorch thread. Writes ``sb3_baselines.json`` and ``sb3_baselines.md``.

    python experiments/sb3_baselines.py --budget full --out docs/results --runs runs/experiments --workers 2
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Callable

from common import (
    CIRCLING_COVERAGE,
    Budget,
    RunSpec,
    fmt,
    markdown_table,
    mean_ci,
    parser,
    run_all,
    runs_dir,
    write_json,
)

WORLDS = ["corridor", "office", "pillar_hall"]
LEARNERS = ["kohonen", "dqn", "ppo"]
LABELS = {
    "kohonen": "Kohonen agent (sonarq, N = 30)",
    "dqn": "DQN (SB3 defaults, MLP)",
    "ppo": "PPO (SB3 defaults, MLP)",
}
# Training steps, seeds and the greedy evaluation's steps (``window``) per budget: the full one
# fits about 15 minutes of one core for the 30 SB3 runs (DQN about 1.2 ms, PPO 1.6 ms a step).
SB3_BUDGETS = {
    "tiny": Budget(steps=2_000, seeds=2, window=500),
    "full": Budget(steps=20_000, seeds=5, window=5_000),
}
COVERAGE_CELL_M = 0.5
INSTALL = 'pip install "sonarq[sb3]"'


def free_cells(world: str) -> int:
    """sonarq's count of the world's free coverage cells (from a one-step run's summary)."""
    import sonarq

    return int(sonarq.train(world=world, steps=1, seed=0)["free_cells"])


def greedy_eval(act: Callable[[Any], int], world: str, seed: int, steps: int) -> dict[str, float]:
    """Runs ``act`` (coded input → action) on a ``sonarq.Env`` for ``steps`` steps from the
    world's start pose, recovering after each failure as the gym env's ``reset()`` and the Rust
    loop do; failures, distance, failures per 100 m and coverage."""
    import numpy as np
    import sonarq

    env = sonarq.Env(world, seed=seed)
    world_bounds = env.world.bounds
    origin = (world_bounds[0] - COVERAGE_CELL_M, world_bounds[1] - COVERAGE_CELL_M)
    ranges = env.reset(seed=seed)
    failures, distance, visited = 0, 0.0, set()
    for _ in range(steps):
        ranges, _, failed, info = env.step(act(sonarq.coarse_code(ranges).astype(np.float32)))
        distance += float(info["distance"])
        x, y, _ = env.pose
        visited.add(
            (math.floor((x - origin[0]) / COVERAGE_CELL_M), math.floor((y - origin[1]) / COVERAGE_CELL_M))
        )
        if failed:
            failures += 1
            ranges = env.recover()
    cells = free_cells(world)
    return {
        "steps": float(steps),
        "failures": float(failures),
        "distance_m": distance,
        "failures_per_100m": 100.0 * failures / distance if distance else math.nan,
        "visited_cells": float(len(visited)),
        "free_cells": float(cells),
        "coverage": len(visited) / cells,
    }


def run_learner(spec: RunSpec) -> dict[str, Any]:
    """Trains one learner on one world and seed (timed by process CPU), then evaluates it greedily."""
    eval_steps = int(spec.options["eval_steps"])
    extra: dict[str, Any] = {}
    if spec.label == "kohonen":
        import sonarq

        started = time.process_time()
        summary = sonarq.train(
            world=spec.world, steps=spec.steps, seed=spec.seed, out=spec.out, record="off", overwrite=True
        )
        cpu_s = time.process_time() - started
        agent = sonarq.Agent.load(Path(spec.out) / "agent.json")
        act: Callable[[Any], int] = agent.act
        native = sonarq.evaluate(
            world=spec.world,
            agent=Path(spec.out) / "agent.json",
            steps=eval_steps,
            seed=spec.seed,
            record="off",
        )
        extra["sonarq_evaluate"] = {k: native[k] for k in ("failures_per_100m", "coverage", "free_cells")}
        extra["train_failures"] = summary["failures"]
    else:
        import gymnasium
        import sonarq.gym
        import torch
        from stable_baselines3 import DQN, PPO

        torch.set_num_threads(1)
        env = gymnasium.make(sonarq.gym.env_id(spec.world), observation="coded", seed=spec.seed)
        started = time.process_time()
        model = {"dqn": DQN, "ppo": PPO}[spec.label](
            "MlpPolicy", env, seed=spec.seed, verbose=0, device="cpu"
        )
        model.learn(total_timesteps=spec.steps)
        cpu_s = time.process_time() - started

        def act(obs: Any) -> int:
            return int(model.predict(obs, deterministic=True)[0])

    return {
        "learner": spec.label,
        "world": spec.world,
        "seed": spec.seed,
        "train_steps": spec.steps,
        "train_cpu_s": cpu_s,
        "eval": greedy_eval(act, spec.world, spec.seed, eval_steps),
        **extra,
    }


def aggregate(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean, 95 % half-width and worst seed of the evaluation figures and the training CPU time."""
    fail = [r["eval"]["failures_per_100m"] for r in rows]
    cov = [r["eval"]["coverage"] for r in rows]
    cpu = [r["train_cpu_s"] for r in rows]
    return {
        "seeds": [r["seed"] for r in rows],
        "train_steps": rows[0]["train_steps"],
        "failures_per_100m": [*mean_ci(fail), max(fail)],
        "coverage": [*mean_ci(cov), min(cov)],
        "circling_seeds": sum(c < CIRCLING_COVERAGE for c in cov),
        "train_cpu_s": [*mean_ci(cpu), max(cpu)],
    }


def table(groups: list[dict[str, Any]], eval_steps: int) -> str:
    """The Markdown table: one row per world and learner."""

    def cell(v: list[float], digits: int) -> str:
        return f"{fmt(v[0], digits)} ± {fmt(v[1], digits)} ({fmt(v[2], digits)})"

    rows = [
        [
            g["world"],
            LABELS[g["learner"]],
            f"{g['train_steps']:,}",
            cell(g["train_cpu_s"], 2),
            cell(g["failures_per_100m"], 2),
            cell(g["coverage"], 2),
            f"{g['circling_seeds']}/{len(g['seeds'])}",
        ]
        for g in groups
    ]
    header = [
        "world",
        "learner",
        "training steps",
        "training CPU s (slowest)",
        f"failures/100 m, greedy {eval_steps:,} steps (worst)",
        "coverage (worst)",
        f"circling seeds (coverage < {CIRCLING_COVERAGE})",
    ]
    return markdown_table(header, rows)


def _compare(kohonen: dict[str, Any], other: dict[str, Any]) -> str:
    k, o = kohonen["failures_per_100m"], other["failures_per_100m"]
    worst = f"worst seed {fmt(o[2])} vs {fmt(k[2])}"
    if abs(k[0] - o[0]) <= k[1] + o[1]:
        return f"the failure intervals overlap; {worst}"
    return f"it fails **less** than the Kohonen agent; {worst}" if o[0] < k[0] else f"it fails more; {worst}"


def results_section(out: Path, rel: str) -> str:
    """RESULTS.md's section on these baselines from OUT's ``sb3_baselines.json`` and ``.md``
    (written by a run of this script), or "" when there are none; never runs a learner."""
    if not (out / "sb3_baselines.md").exists() or not (out / "sb3_baselines.json").exists():
        return ""
    data = json.loads((out / "sb3_baselines.json").read_text())
    groups = data["groups"]
    n = len(groups[0]["seeds"])
    lines = []
    for w in dict.fromkeys(g["world"] for g in groups):
        by = {g["learner"]: g for g in groups if g["world"] == w}
        k = by["kohonen"]
        parts = []
        for name in ("dqn", "ppo"):
            g = by[name]
            ratio = g["train_cpu_s"][0] / k["train_cpu_s"][0]
            parts.append(
                f"{name.upper()} {fmt(g['failures_per_100m'][0])} ± {fmt(g['failures_per_100m'][1])} "
                f"failures/100 m ({_compare(k, g)}), coverage {fmt(g['coverage'][0])}, "
                f"{g['circling_seeds']}/{n} circling, {ratio:,.0f}× its training CPU"
            )
        lines.append(
            f"- `{w}`: Kohonen agent {fmt(k['failures_per_100m'][0])} ± {fmt(k['failures_per_100m'][1])} "
            f"failures/100 m, coverage {fmt(k['coverage'][0])}, {k['circling_seeds']}/{n} circling; "
            + "; ".join(parts)
            + "."
        )
    return (
        f"""## 5. Deep-RL baselines: Stable-Baselines3 DQN and PPO (optional, not in CI)

`experiments/sb3_baselines.py` (`pip install "sonarq[sb3]"`; run by hand, `make_results.py` only
copies its last table here) trains DQN and PPO with Stable-Baselines3's defaults (`MlpPolicy`,
the coded input, the gym id's 5000-step time limit) and the Kohonen agent with `sonarq.train`'s
defaults for {groups[0]["train_steps"]:,} steps on each world, seeds 0–{n - 1}, then evaluates each
trained policy greedily for {data["eval_steps"]:,} steps from the world's start pose in one Python
loop (the same loop for all three). Cells are the mean ± the 95 % half-width over seeds, the worst
seed in brackets (highest failure rate, lowest coverage, slowest training). Coverage is the
fraction of sonarq's free {data["coverage_cell_m"]} m cells that the robot's position entered
during the evaluation; training CPU is the process CPU time of the training call (one PyTorch
thread). Nothing was tuned. Outputs:
[sb3_baselines.json]({rel}/sb3_baselines.json).

{(out / "sb3_baselines.md").read_text()}
"""
        + "\n".join(lines)
        + "\n\n"
        + SB3_READING
        + "\n"
    )


SB3_READING = f"""How to read this (true whatever the numbers above):

- Each evaluation is one greedy run per seed (0.10 m a step): one failure in 5 000 steps is about
  0.2 per 100 m, and a mean over a few seeds with one bad seed has a wide interval, so read
  the worst seed beside it.
- The −1-only reward does not punish circling: a failure rate near 0 with a coverage under
  {CIRCLING_COVERAGE} is circling on the spot or in a small loop, not wandering (the whole corridor
  loop is about 0.9).
- The CPU ratio is what the same number of steps costs: PyTorch gradient updates at Python speed
  against the Rust loop. It says nothing about which learner needs fewer steps.
- One small budget, SB3's defaults and sonarq's defaults, untuned; other budgets, worlds or
  tunings may order the learners differently.
"""


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--steps", type=int, default=None, help="training steps per run [default: the budget's]")
    p.add_argument(
        "--seeds", type=int, default=None, help="seeds per learner and world [default: the budget's]"
    )
    args = p.parse_args()
    if importlib.util.find_spec("stable_baselines3") is None:
        print(f"sb3_baselines: skipped: Stable-Baselines3 is not installed ({INSTALL})", file=sys.stderr)
        return
    budget = SB3_BUDGETS[args.budget]
    steps, seeds = args.steps or budget.steps, args.seeds or budget.seeds
    runs = runs_dir(args, "sb3_baselines")
    specs = [
        RunSpec(n, w, s, steps, str(runs / f"{n}-{w}-{s}"), {"eval_steps": budget.window})
        for w in WORLDS
        for n in LEARNERS
        for s in range(seeds)
    ]
    results = run_all(specs, args, run_learner)
    groups = []
    for w in WORLDS:
        for learner in LEARNERS:
            rows = [r for r in results if r["world"] == w and r["learner"] == learner]
            groups.append({"world": w, "learner": learner, **aggregate(rows)})
    total_cpu = sum(r["train_cpu_s"] for r in results)
    write_json(
        args.out / "sb3_baselines.json",
        {
            "budget": args.budget,
            "eval_steps": budget.window,
            "coverage_cell_m": COVERAGE_CELL_M,
            "total_train_cpu_s": total_cpu,
            "groups": groups,
            "runs": results,
        },
    )
    text = table(groups, budget.window)
    (args.out / "sb3_baselines.md").write_text(text)
    print(text)
    print(f"total training CPU: {total_cpu:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
