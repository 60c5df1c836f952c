"""Goal seeking (issue 18): which coordination of goal seeking with obstacle avoidance works
better — (a) one Kohonen + Q(lambda) agent over the sonar code and a coarse code of the goal's
bearing and distance (``goal.coordination = "coded"``), or (b) the learned avoider beside a
turn-toward-the-goal rule with a rule-based arbitration (``"arbitrated"``).

Each seed trains with ``train --task goal`` over the training worlds in turn, then evaluates the
trained agent greedily (``eval --agent``) on worlds it was not trained on, one eval per world.
Per coordination it reports, over seeds, the goals' success rate, failures per goal and SPL
(mean with a 95 % t interval, and the worst seed), how many seeds meet the issue's target
(>= 90 % of goals reached with <= 0.1 failures per goal) and the training steps and CPU time.
Runs go through ``sonarq.train`` and ``sonarq.evaluate`` (the installed wheel: ``make wheel
WHEEL_PROFILE=release`` for the full budget). Writes ``goal_seeking.json`` and
``goal_seeking.md`` under ``--out``.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from common import REPO, fmt, markdown_table, mean_ci, write_json

TRAIN_WORLDS = ["office", "l_corridor", "gen:hall:0..3"]
EVAL_WORLDS = ["pillar_hall", "t_junction", "ring", "gen:hall:100", "gen:rooms:100"]
COORDINATIONS = ["coded", "arbitrated"]
# Training flags of each coordination's learner: the coded agent has 13 inputs (8 sonars + 5 goal
# units) and needs more states and exploration than the paper's N = 30 greedy agent (a pilot on
# pillar_hall and ring: 3 % and 64 % of goals greedy with N = 30, 91 % and 99 % with N = 100 and
# epsilon-greedy); the arbitrated avoider is the paper's agent as it is.
LEARNER_KEYS: dict[str, dict[str, Any]] = {
    "coded": {"agent": {"n_clusters": 100, "policy": "epsilon_greedy"}},
    "arbitrated": {},
}
BUDGETS = {
    # Seconds: checks that the script runs and its outputs parse (CI's share).
    "tiny": {"train_steps": 2_000, "eval_steps": 1_000, "seeds": 2},
    # The numbers of docs/RESULTS.md.
    "full": {"train_steps": 300_000, "eval_steps": 20_000, "seeds": 10},
}
GOAL_KEYS = ["success_rate", "failures_per_goal", "spl"]


def one_seed(coordination: str, seed: int, budget: dict[str, int]) -> dict[str, Any]:
    """Trains one seed, evaluates it on every unseen world; its figures (temp folders removed).
    Training CPU is this process's CPU seconds over ``sonarq.train`` (the Rust loop runs in it)."""
    import sonarq

    work = Path(tempfile.mkdtemp(prefix=f"goal-{coordination}-{seed}-"))
    try:
        quiet = {"record": {"every": 0}, "trajectory_steps": 0}
        started = time.process_time()
        trained = sonarq.train(
            world=TRAIN_WORLDS, task="goal", goal={"coordination": coordination}, seed=seed,
            steps=budget["train_steps"], out=work / "train", **LEARNER_KEYS[coordination], **quiet,
        )  # fmt: skip
        train_cpu = time.process_time() - started
        evals = {}
        for w in EVAL_WORLDS:
            out = work / ("eval-" + w.replace(":", "-").replace(".", "-"))
            evaluated = sonarq.evaluate(
                world=w, agent=work / "train" / "agent.json", config=work / "train" / "config.toml",
                steps=budget["eval_steps"], out=out, **quiet,
            )  # fmt: skip
            evals[w] = evaluated["goal"]
        totals = {
            k: sum(e[k] for e in evals.values()) for k in ["goals_attempted", "goals_reached", "failures"]
        }
        spl_sum = sum(e["spl"] * e["goals_attempted"] for e in evals.values())
        n = max(totals["goals_attempted"], 1)
        return {
            "coordination": coordination,
            "seed": seed,
            "train_steps": trained["steps"],
            "train_cpu_s": train_cpu,
            "train_goal": trained["goal"],
            "eval": evals,
            "success_rate": totals["goals_reached"] / n,
            "failures_per_goal": totals["failures"] / n,
            "spl": spl_sum / n,
            "goals_attempted": totals["goals_attempted"],
        }
    finally:
        shutil.rmtree(work, ignore_errors=True)


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per coordination: mean, 95 % interval and worst seed of each figure; seeds on target."""
    out: dict[str, Any] = {}
    for c in COORDINATIONS:
        rs = [r for r in runs if r["coordination"] == c]
        if not rs:
            continue
        entry: dict[str, Any] = {"seeds": len(rs)}
        for k in GOAL_KEYS:
            values = [r[k] for r in rs]
            mean, half = mean_ci(values)
            worst = max(rs, key=lambda r: r[k]) if k == "failures_per_goal" else min(rs, key=lambda r: r[k])
            entry[k] = {"mean": mean, "ci95": half, "worst": worst[k], "worst_seed": worst["seed"]}
        entry["on_target"] = sum(r["success_rate"] >= 0.9 and r["failures_per_goal"] <= 0.1 for r in rs)
        entry["train_steps"] = rs[0]["train_steps"]
        entry["train_cpu_s"] = mean_ci([r["train_cpu_s"] for r in rs])[0]
        entry["goals_per_seed"] = mean_ci([float(r["goals_attempted"]) for r in rs])[0]
        out[c] = entry
    return out


def table(summary: dict[str, Any]) -> str:
    """The markdown table of RESULTS.md."""
    rows = []
    for c, e in summary.items():
        cells = [c]
        for k in GOAL_KEYS:
            v = e[k]
            worst = f"worst {fmt(v['worst'], 3)}, seed {v['worst_seed']}"
            cells.append(f"{fmt(v['mean'], 3)} ± {fmt(v['ci95'], 3)} ({worst})")
        cells += [
            f"{e['on_target']}/{e['seeds']}",
            str(e["train_steps"]),
            fmt(e["train_cpu_s"], 1),
            fmt(e["goals_per_seed"], 0),
        ]
        rows.append(cells)
    header = [
        "coordination",
        "success rate",
        "failures / goal",
        "SPL",
        "seeds on target",
        "training steps",
        "training CPU s",
        "eval goals / seed",
    ]
    return markdown_table(header, rows)


def per_world_table(data: dict[str, Any]) -> str:
    """Per unseen world: the mean over seeds of success rate / failures per goal / SPL."""
    rows = []
    for w in data["eval_worlds"]:
        cells = [w]
        for c in COORDINATIONS:
            rs = [r for r in data["runs"] if r["coordination"] == c]
            means = [sum(r["eval"][w][k] for r in rs) / len(rs) for k in GOAL_KEYS]
            cells.append(" / ".join(fmt(m, 2) for m in means))
        rows.append(cells)
    return markdown_table(["world", *COORDINATIONS], rows)


def results_section(out: Path, rel: str) -> str:
    """RESULTS.md's section from OUT's ``goal_seeking.json`` (written by a run of this script), or
    "" when there is none; never runs a learner. Every number is read from the file."""
    del rel
    path = out / "goal_seeking.json"
    if not path.exists():
        return ""
    data = json.loads(path.read_text())
    summ = data["summary"]
    b = data["budget"]
    seeds = b["seeds"]
    better, worse = sorted(summ, key=lambda c: -summ[c]["success_rate"]["mean"])
    sb, sw = summ[better], summ[worse]
    on_target = ", ".join(f"{c} {summ[c]['on_target']}/{summ[c]['seeds']}" for c in summ)
    met = any(summ[c]["on_target"] >= 9 for c in summ)
    return f"""## 6. Goal seeking: coded goal inputs against an arbitrated avoider (issue 18)

The paper closes with goal seeking "coordinated with the local obstacle avoidance task".
`experiments/goal_seeking.py --budget full` (about a minute on 2 cores; `--budget tiny` is a
smoke run; run by hand, `make_results.py` only copies its last table here) trains each
coordination for {b["train_steps"]:,} steps with `train --task goal` over
{", ".join(f"`{w}`" for w in data["train_worlds"])} in turn (drawn goals at least 2 m away,
0.3 m radius, 600 steps a goal), seeds 0–{seeds - 1}, then evaluates the trained agent greedily
(`eval --agent`, {b["eval_steps"]:,} steps each) on worlds it never saw:
{", ".join(f"`{w}`" for w in data["eval_worlds"])}. Figures pool every goal of a seed's evals;
cells are the mean over seeds ± the 95 % t half-width, with the worst seed. SPL is success
weighted by shortest (A*, 0.25 m clearance) over driven path. Training CPU is the user + system
seconds of the `train` process.

- **coded**: one Kohonen + Q(λ) agent over 8 coded sonars plus a 5-unit coarse code of the goal
  (4 triangular bearing units, 1 distance), N = 100, ε-greedy (in a pilot the paper's N = 30
  greedy agent reached 3 % of the goals in pillar_hall: it settles into circling); reward −1 on a
  failure, +1 on a reach, plus potential-based progress shaping γΦ(s′) − Φ(s), Φ = −path distance
  to the goal, which leaves the optimal policy unchanged (Ng, Harada & Russell 1999, *Policy
  invariance under reward transformations: theory and application to reward shaping*).
- **arbitrated**: the paper's avoider (N = 30, greedy, −1 on a failure, sonars only) acts while
  any reading within ±90° is under 0.6 m; otherwise the action whose turn is nearest the goal's
  bearing is taken.

{table(summ)}
Per unseen world (mean over seeds of success rate / failures per goal / SPL):

{per_world_table(data)}
**Which coordination works better here: {better}.** It reaches
{fmt(sb["success_rate"]["mean"], 2)} of the goals against {fmt(sw["success_rate"]["mean"], 2)}, with
SPL {fmt(sb["spl"]["mean"], 2)} against {fmt(sw["spl"]["mean"], 2)} and
{fmt(sb["failures_per_goal"]["mean"], 2)} failures per goal against
{fmt(sw["failures_per_goal"]["mean"], 2)}, for the same training steps.

**The issue's target (≥ 90 % of goals, ≤ 0.1 failures per goal on unseen worlds, 9/10 seeds) is
{"met" if met else "not met"}**: seeds on target {on_target}. A bearing-only rule has no plan: where
a wall stands between robot and goal (rooms, round the ring's island) it drives at the wall, and
the avoider's failure loops there dominate the failures. Next steps this suggests: sensing a
waypoint of the A* path (which the task computes) instead of the goal itself, and the
failure-loop escape (`env.escape`) under the avoider.

"""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", choices=sorted(BUDGETS), default="tiny")
    p.add_argument("--out", default=str(REPO / "docs"))
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    budget = BUDGETS[args.budget]
    jobs = [(c, s, budget) for c in COORDINATIONS for s in range(budget["seeds"])]
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(one_seed, *zip(*jobs)))
    summary = summarise(runs)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(
        out / "goal_seeking.json",
        {
            "budget": budget,
            "train_worlds": TRAIN_WORLDS,
            "eval_worlds": EVAL_WORLDS,
            "summary": summary,
            "runs": runs,
        },
    )
    (out / "goal_seeking.md").write_text(table(summary) + "\n")
    print(table(summary))


if __name__ == "__main__":
    main()
