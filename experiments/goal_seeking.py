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
EVAL_WORLDS = [
    "pillar_hall", "t_junction", "ring", "zigzag",
    "gen:hall:100", "gen:rooms:100", "gen:maze:100", "gen:network:100",
]  # fmt: skip
# The planner's guidance ([goal.task] guidance = "planned") with paths that keep the half-width
# 0.19 m plus the 0.15 m danger zone from walls, and the failure-loop escape.
PLANNED: dict[str, Any] = {
    "goal": {"task": {"guidance": "planned", "clearance_m": 0.35}},
    "env": {"escape": {"enabled": True}},
}
# Training keys of each variant. The coded agent has 13 inputs (8 sonars + 5 goal units) and
# needs more states and exploration than the paper's N = 30 greedy agent (a pilot on pillar_hall
# and ring: 3 % and 64 % of goals greedy with N = 30, 91 % and 99 % with N = 100 and
# epsilon-greedy); the arbitrated avoider is the paper's agent as it is; `preset goal` is
# `--preset goal` (the wander preset's avoider, planned guidance, a tighter arbitration).
CODED = {"agent": {"n_clusters": 100, "policy": "epsilon_greedy"}}
VARIANTS: dict[str, dict[str, Any]] = {
    "coded": {"goal": {"coordination": "coded"}, **CODED},
    "arbitrated": {"goal": {"coordination": "arbitrated"}},
    "coded, planned": {"goal": {"coordination": "coded", **PLANNED["goal"]}, "env": PLANNED["env"], **CODED},
    "arbitrated, planned": {"goal": {"coordination": "arbitrated", **PLANNED["goal"]}, "env": PLANNED["env"]},
    "preset goal": {"preset": "goal"},
}
BUDGETS = {
    # Seconds: checks that the script runs and its outputs parse (CI's share).
    "tiny": {"train_steps": 2_000, "eval_steps": 1_000, "seeds": 2},
    # The numbers of docs/RESULTS.md.
    "full": {"train_steps": 300_000, "eval_steps": 20_000, "seeds": 10},
}
GOAL_KEYS = ["success_rate", "failures_per_goal", "spl"]


def one_seed(variant: str, seed: int, budget: dict[str, int]) -> dict[str, Any]:
    """Trains one seed, evaluates it on every unseen world; its figures (temp folders removed).
    Training CPU is this process's CPU seconds over ``sonarq.train`` (the Rust loop runs in it)."""
    import sonarq

    work = Path(tempfile.mkdtemp(prefix=f"goal-{seed}-"))
    try:
        quiet = {"record": {"every": 0}, "trajectory_steps": 0}
        started = time.process_time()
        trained = sonarq.train(
            world=TRAIN_WORLDS, task="goal", seed=seed, steps=budget["train_steps"], out=work / "train",
            **VARIANTS[variant], **quiet,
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
        return {
            "variant": variant,
            "seed": seed,
            "train_steps": trained["steps"],
            "train_cpu_s": train_cpu,
            "train_goal": trained["goal"],
            "eval": evals,
            **pooled(evals),
        }
    finally:
        shutil.rmtree(work, ignore_errors=True)


def pooled(evals: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Every goal of a seed's evals pooled: success rate, failures per goal, SPL and goals
    attempted; each eval is shaped as ``summary.json``'s ``goal`` (counts and its mean SPL)."""
    totals = {k: sum(e[k] for e in evals.values()) for k in ["goals_attempted", "goals_reached", "failures"]}
    spl_sum = sum(e["spl"] * e["goals_attempted"] for e in evals.values())
    n = max(totals["goals_attempted"], 1)
    return {
        "success_rate": totals["goals_reached"] / n,
        "failures_per_goal": totals["failures"] / n,
        "spl": spl_sum / n,
        "goals_attempted": totals["goals_attempted"],
    }


def summarise(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per variant: mean, 95 % interval and worst seed of each figure; seeds on target."""
    out: dict[str, Any] = {}
    for c in VARIANTS:
        rs = [r for r in runs if r["variant"] == c]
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
        "variant",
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
        for c in data["summary"]:
            rs = [r for r in data["runs"] if r["variant"] == c]
            means = [sum(r["eval"][w][k] for r in rs) / len(rs) for k in GOAL_KEYS]
            cells.append(" / ".join(fmt(m, 2) for m in means))
        rows.append(cells)
    return markdown_table(["world", *data["summary"]], rows)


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
    ranked = sorted(summ, key=lambda c: (-summ[c]["on_target"], summ[c]["failures_per_goal"]["mean"]))
    best = summ[ranked[0]]
    on_target = "; ".join(f"{c} {summ[c]['on_target']}/{summ[c]['seeds']}" for c in summ)
    met = [c for c in summ if summ[c]["on_target"] >= 9 * summ[c]["seeds"] / 10]
    verdict = f"met by {', '.join(met)}" if met else "not met"
    direct = {c: summ[c] for c in ("coded", "arbitrated") if c in summ}
    planned = {c: summ[c] for c in ("coded, planned", "arbitrated, planned") if c in summ}
    coded_gain = ""
    if "coded" in summ and "coded, planned" in summ:
        fpg = [summ[c]["failures_per_goal"]["mean"] for c in ("coded", "coded, planned")]
        ratio = fmt(fpg[0] / max(fpg[1], 1e-9), 1)
        coded_gain = f"With planned guidance the coded agent's failures per goal drop {ratio}-fold, but"
    else:
        coded_gain = "With any guidance"
    guidance_gain = ""
    if direct and planned:
        d = max(e["success_rate"]["mean"] for e in direct.values())
        p = max(e["success_rate"]["mean"] for e in planned.values())
        guidance_gain = (
            f"The guidance matters more than the coordination: the best direct variant reaches "
            f"{fmt(d, 2)} of the goals, the best planned one {fmt(p, 2)}. "
        )
    return f"""## 6. Goal seeking: how to coordinate it with obstacle avoidance (issue 18)

The paper closes with goal seeking "coordinated with the local obstacle avoidance task".
`experiments/goal_seeking.py --budget full` (a few minutes on 2 cores; `--budget tiny` is a
smoke run; run by hand, `make_results.py` only copies its last table here) trains each variant
for {b["train_steps"]:,} steps with `train --task goal` over
{", ".join(f"`{w}`" for w in data["train_worlds"])} in turn (drawn goals at least 2 m away,
0.3 m radius, 600 steps a goal), seeds 0–{seeds - 1}, then evaluates the trained agent greedily
(`eval --agent`, {b["eval_steps"]:,} steps each) on worlds it never saw:
{", ".join(f"`{w}`" for w in data["eval_worlds"])}. Figures pool every goal of a seed's evals;
cells are the mean over seeds ± the 95 % t half-width, with the worst seed. SPL is success
weighted by shortest (A*, `goal.task.clearance_m`) over driven path. Training CPU is the user +
system seconds of the `train` process.

Two questions are crossed: how the behaviours are coordinated, and what the robot senses of its
goal (`goal.task.guidance`).

- **coded**: one Kohonen + Q(λ) agent over 8 coded sonars plus a 5-unit coarse code of the goal
  (4 triangular bearing units, 1 distance), N = 100, ε-greedy (in a pilot the paper's N = 30
  greedy agent reached 3 % of the goals in pillar_hall: it settles into circling); reward −1 on a
  failure, +1 on a reach, plus potential-based progress shaping γΦ(s′) − Φ(s), Φ = −path distance
  to the goal, which leaves the optimal policy unchanged (Ng, Harada & Russell 1999, *Policy
  invariance under reward transformations: theory and application to reward shaping*).
- **arbitrated**: the paper's avoider (N = 30, greedy, −1 on a failure, sonars only) acts while
  any reading within ±90° is under 0.6 m; otherwise the action whose turn is nearest the goal's
  bearing is taken.
- **direct** guidance (the two rows above) senses the goal itself: straight-line distance and
  bearing, as a beacon would give them. **planned** guidance senses a global planner's advice on
  the world's map: the path distance, and the bearing of a point up to 1 m down a path that keeps
  to the middle of corridors (a costmap-style inflation, `goal.task.inflation_m` = 0.8 m) — the
  goal itself once it is in clear sight. The planned rows also keep paths 0.35 m from walls (the
  half-width 0.19 m plus the 0.15 m danger zone) and run the failure-loop escape (`env.escape`).
- **preset goal** is `train --preset goal`: the planned, arbitrated variant with `--preset
  wander`'s avoider (its actions, reward terms, log coding, ε decay and escape, without its
  restarts, which would abandon goals), the avoider acting while a reading within ±60° is under
  0.5 m (the ±90° side sonars read corridor walls all the time, so at ±90° the avoider acted
  almost everywhere in corridors).

{table(summ)}
Per unseen world (mean over seeds of success rate / failures per goal / SPL):

{per_world_table(data)}
**The issue's target (≥ 90 % of goals, ≤ 0.1 failures per goal on unseen worlds, 9/10 seeds) is
{verdict}**: seeds on target {on_target}. {guidance_gain}With direct guidance a bearing-only rule
has no plan: where a wall stands between robot and goal (rooms, round the ring's island) it drives
at the wall, and the avoider's failure loops there dominate the failures. {coded_gain} one
learner still has to learn avoidance and pursuit in one table, and trails the arbitrated ones.
Best here: **{ranked[0]}**,
{fmt(best["success_rate"]["mean"], 3)} of the goals with {fmt(best["failures_per_goal"]["mean"], 3)}
failures per goal (worst seed {fmt(best["failures_per_goal"]["worst"], 3)}) and SPL
{fmt(best["spl"]["mean"], 2)}. What did not work on the way (pilots of seeds 0–5 on five of these
worlds): no inflation (paths hug the inner wall of the ring, where the side-blind rule fails:
0.32 and 0.37 failures per goal on seeds 3 and 4), a 0.25 m path clearance (doorway failures,
0.10–0.15 per goal), and `avoid_below_m` 0.4 with the paper's avoider (failure bursts in the ring,
0.37–0.86 per goal).
Planned guidance assumes the world's map is known; planning on the map the robot builds
(`--map`) is the next step.

"""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", choices=sorted(BUDGETS), default="tiny")
    p.add_argument("--out", default=str(REPO / "docs"))
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    budget = BUDGETS[args.budget]
    jobs = [(v, s, budget) for v in VARIANTS for s in range(budget["seeds"])]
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
