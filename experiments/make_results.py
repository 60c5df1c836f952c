"""Runs every experiment and writes docs/RESULTS.md with its figures in docs/results/.

    python experiments/make_results.py                 # the full budget (a few minutes)
    python experiments/make_results.py --budget tiny --out /tmp/r --results /tmp/r/RESULTS.md

Every number in RESULTS.md is read from the experiments' JSON outputs; the comparisons in its
text are computed from them, so a re-run with other results changes the verdicts too.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

from common import REPO, fmt, parser, runner_args
from goal_seeking import results_section as goal_section
from movers import results_section as movers_section
from robots import results_section as robots_section
from sb3_baselines import results_section
from sb3_goal import results_section as sb3_goal_section

HERE = Path(__file__).resolve().parent
SCRIPTS = ["paper_setting.py", "learning_curves.py", "sensitivity.py", "wander_suite.py"]


def overlap(a: list[float], b: list[float]) -> bool:
    """Whether two (mean, half-width) intervals overlap."""
    return abs(a[0] - b[0]) <= a[1] + b[1]


def compare_learners(curves: dict[str, Any]) -> str:
    """The claim, tested: sentences comparing the Kohonen agent with each baseline."""
    kohonen = next(
        r for r in curves["learners"] if r["label"].startswith("kohonen") and "greedy" in r["label"]
    )
    lines = []
    for r in curves["learners"]:
        if r is kohonen:
            continue
        k_fail, r_fail = kohonen["total_failures"], r["total_failures"]
        if overlap(k_fail, r_fail):
            verdict = "the 95 % intervals overlap: no difference shown"
        elif r_fail[0] < k_fail[0]:
            verdict = f"**{r['label']} fails less** than the Kohonen agent"
        else:
            verdict = "the Kohonen agent fails less"
        k_med, r_med = kohonen["median_steps_to_criterion"], r["median_steps_to_criterion"]
        if k_med is None and r_med is None:
            crit = "neither reaches the criterion on most seeds"
        elif r_med is None:
            crit = "only the Kohonen agent reaches the criterion on most seeds"
        elif k_med is None:
            crit = f"only {r['label']} reaches the criterion on most seeds"
        elif r_med < k_med:
            crit = f"{r['label']} reaches the criterion sooner (median {r_med:,.0f} vs {k_med:,.0f} steps)"
        elif r_med > k_med:
            crit = (
                f"the Kohonen agent reaches the criterion sooner (median {k_med:,.0f} vs {r_med:,.0f} steps)"
            )
        else:
            crit = f"both reach the criterion at a median of {k_med:,.0f} steps"
        k_w, r_w = kohonen["median_steps_to_wandering_criterion"], r["median_steps_to_wandering_criterion"]
        if r_w is not None and (k_w is None or r_w < k_w):
            wander = f"while wandering, {r['label']} is sooner ({_steps(r_w)} vs {_steps(k_w)})"
        elif k_w is not None and (r_w is None or k_w < r_w):
            wander = f"while wandering, the Kohonen agent is sooner ({_steps(k_w)} vs {_steps(r_w)})"
        else:
            wander = f"while wandering, no difference ({_steps(k_w)} vs {_steps(r_w)})"
        cov = (
            f"final coverage {fmt(r['tail_coverage'][0])} vs {fmt(kohonen['tail_coverage'][0])}, "
            f"circling seeds {r['circling_seeds']} vs {kohonen['circling_seeds']} of {len(r['seeds'])}"
        )
        lines.append(
            f"- **{r['label']}** vs **{kohonen['label']}**: {fmt(r_fail[0], 1)} ± {fmt(r_fail[1], 1)} vs "
            f"{fmt(k_fail[0], 1)} ± {fmt(k_fail[1], 1)} failures over the run, so {verdict}; {crit}; "
            f"{wander}; {cov}."
        )
    return "\n".join(lines) + "\n"


def verdict(curves: dict[str, Any]) -> str:
    """The short answer, computed: who is fastest by each criterion, who covers most."""
    learners = curves["learners"]
    kohonen = learners[0]
    n = len(kohonen["seeds"])

    def fastest(key: str) -> dict[str, Any] | None:
        reached = [r for r in learners if r[key] is not None]
        return min(reached, key=lambda r: r[key]) if reached else None

    plain, wander = fastest("median_steps_to_criterion"), fastest("median_steps_to_wandering_criterion")
    widest = max(learners, key=lambda r: r["tail_coverage"][0])

    def who(r: dict[str, Any] | None) -> str:
        return "no learner" if r is None else f"**{r['label']}**"

    def holds(r: dict[str, Any] | None) -> str:
        # Kohonen coding: the paper's fixed N, its stochastic policies, or grown clusters.
        kohonen_coding = r is not None and r["label"].startswith(("kohonen", "grow"))
        return "holds" if kohonen_coding else "does **not** hold"

    return (
        f"**Verdict.** Fastest to the criterion: {who(plain)}"
        + ("" if plain is None else f" ({plain['circling_seeds']}/{n} of its seeds end up circling)")
        + f"; fastest while wandering: {who(wander)}; widest final coverage: {who(widest)} "
        f"({fmt(widest['tail_coverage'][0])} vs the Kohonen agent's {fmt(kohonen['tail_coverage'][0])}). "
        f"So the paper's claim that Kohonen coding (fixed or grown) converges fastest {holds(plain)} by "
        f"the plain criterion and {holds(wander)} while wandering; the paper's agent (N = 30) "
        + (
            "also ends up covering the most."
            if widest is kohonen
            else f"does not end up wandering the most: {kohonen['circling_seeds']}/{n} of its seeds "
            "circle in the last 10 % of the run."
        )
        + "\n"
    )


def _steps(median_steps: float | None) -> str:
    return "not reached by most seeds" if median_steps is None else f"median {median_steps:,.0f} steps"


def paper_figures(paper: dict[str, Any]) -> str:
    """The trajectory figures as a Markdown table, two per row (N = 20, N = 30)."""
    rows = ["| world | N = 20 | N = 30 |", "|---|---|---|"]
    worlds = sorted({r["world"] for r in paper["runs"]}, key=[r["world"] for r in paper["runs"]].index)
    for w in worlds:
        cells = [f"![{w} N={r['clusters']}](results/{r['figure']})" for r in paper["runs"] if r["world"] == w]
        rows.append(f"| {w} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def write_results(out: Path, results: Path, budget: str) -> None:
    """Assembles RESULTS.md from the experiments' outputs in ``out``."""
    paper = json.loads((out / "paper_setting.json").read_text())
    curves = json.loads((out / "learning_curves.json").read_text())
    sens = json.loads((out / "sensitivity.json").read_text())
    rel = os.path.relpath(out, results.parent)
    crit = curves["criterion"]
    n_seeds = len(curves["learners"][0]["seeds"])
    goals = goal_section(out, rel) + sb3_goal_section(out)
    import sonarq

    text = f"""# Results

Generated by `python experiments/make_results.py --budget {budget}` with sonarq {sonarq.__version__}
(every table and comparison below is computed from the runs; re-running gives the same numbers,
bit for bit, on the same build). Each run trains online for {curves["steps"]:,} policy steps
(0.10 m each) from a fresh agent; seeds 0–{n_seeds - 1}; ± is the half-width of the 95 % t
interval over seeds. "Last 10 %" is the final tenth of the run's steps. Coverage is the fraction
of the world's free 0.5 m cells visited (per window in the curves).

The criterion: {crit["m_per_failure"]:.0f} m or more per failure over {crit["windows"]} consecutive
windows of {curves["window"]:,} steps (at most {crit["windows"]} failures in about
{crit["windows"] * curves["window"] / 10:,.0f} m); "while wandering" also asks a mean window
coverage of at least {crit["wandering_coverage"]} (a robot circling on the spot covers about 0.02
per window, one following the corridor 0.3–0.5). "Median" is over the seeds that reach it, shown
only when most do. A seed "circles" when the last 10 % of its run covered less than 0.1 of the
world (the whole corridor loop is about 0.9).

## 1. The paper's setting: N = 20 and 30 on the shipped corridors

{(out / "paper_setting.md").read_text()}
The robot's path over the last 3 000 steps of seed 0's run (walls black, the path coloured from
blue to amber by time, failures as red crosses), like the paper's Figures 2–5:

{paper_figures(paper).replace("results/", rel + "/")}
## 2. Learning curves: the Kohonen agent against the baselines, stochastic exploration and grown clusters

![learning curves]({rel}/learning_curves.png)

{(out / "learning_curves.md").read_text()}
The claim that discrete Kohonen coding converges faster, tested on `{curves["world"]}`:

{verdict(curves)}
{compare_learners(curves)}
{READING}
## 3. Sensitivity to N, λ, η and α

![sensitivity]({rel}/sensitivity.png)

{(out / "sensitivity.md").read_text()}
{sensitivity_notes(sens)}
## 4. Wandering on unseen worlds: the suite

`experiments/wander_suite.py` trains every variant on every world of the suite (the shipped
worlds, the public maps that step fast, generated worlds) for each seed, clean and with 2 % range
noise and 5 % dropouts, then evaluates the agent greedily for {suite_eval_steps(out)} steps from
the world's start pose; each evaluation is classed by `summary.json`'s `behaviour` (stuck, circle,
wander, unreliable; see the README). The target is ≥ 9 of 10 seeds wandering on every world, with
and without noise. "worlds ≥ 9/10" counts the worlds that meet it.

{(out / "wander_suite.md").read_text().replace("](suite_", "](" + rel + "/suite_")}
{SUITE_READING}
{results_section(out, rel)}{goals}{movers_section(out)}{robots_section(out)}## How to reproduce

```sh
make wheel WHEEL_PROFILE=release             # or: pip install ".[experiments]"
.venv/bin/pip install "matplotlib>=3.5"      # the figures (part of the [experiments] extra)
.venv/bin/python experiments/make_results.py # about {estimate_minutes(curves)} on 2 cores
```

`--runner ray` (with `pip install "sonarq[sweep]"`) runs the sweeps on a local Ray instance,
`--address HOST:PORT` on a Ray cluster; without Ray a local process pool is used. The SB3
baselines (`experiments/sb3_baselines.py`, `pip install "sonarq[sb3]"`) are not run by this
script: they run at Python speed and need PyTorch; §5 shows their last outputs when OUT has them,
and §6 those of `experiments/movers.py` (not run by this script either).
"""
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(text)


def sensitivity_notes(sens: dict[str, Any]) -> str:
    """For each parameter: the value with the fewest whole-run failures, and the default's rank."""
    lines = []
    for name, entries in sens["sweeps"].items():
        best = min(entries, key=lambda e: e["failures_per_100m"][0])
        default = next(e for e in entries if e["value"] == sens["defaults"][name])
        same = "the default" if best is default else f"{best['value']} (default {default['value']})"
        lines.append(
            f"- `{name}`: fewest failures per 100 m over the run at {same}: "
            f"{fmt(best['failures_per_100m'][0])} ± {fmt(best['failures_per_100m'][1])}"
            + (
                ""
                if best is default
                else f" vs {fmt(default['failures_per_100m'][0])} ± {fmt(default['failures_per_100m'][1])}"
            )
            + (
                "; the intervals overlap."
                if overlap(best["failures_per_100m"], default["failures_per_100m"])
                else "."
            )
        )
    return "\n".join(lines) + "\n"


def suite_eval_steps(out: Path) -> str:
    """The suite's greedy evaluation length, from its runs."""
    runs = json.loads((out / "wander_suite.json").read_text())["runs"]
    return f"{runs[0]['run']['eval_steps']:,}" if runs else "–"


SUITE_READING = """How to read the suite (true whatever the numbers above):

- A class comes from the greedy evaluation only, never from training: the last 10 % of training
  can look clean while the agent, started afresh from the world's start pose, fails hundreds of
  times per 100 m or circles.
- The wander preset was put together in `experiments/wander_lab/` on the shipped worlds and on
  generated worlds of other seeds; the public maps and the suite's generated worlds are unseen.
- Escapes (the simulator's failure-loop escape) are counted inside the failures they follow;
  a stuck run is one the escape could not break.
- How the preset was put together, the variants screened on the way and what did not work:
  [wander_notes.md](wander_notes.md).
"""


def estimate_minutes(curves: dict[str, Any]) -> str:
    """A rough wall-time figure for the whole page from the measured runs."""
    per_run = sum(r["wall_time_s"][0] for r in curves["learners"]) / len(curves["learners"])
    # paper setting, learning curves, sensitivity, and the suite (2 variants × 18 worlds × 2
    # noises × 10 seeds, each 1.2 trainings long) at the full budget
    runs = 80 + 50 + 190 + 2 * 18 * 2 * 10 * 1.2
    minutes = max(1, round(per_run * runs / 2 / 60 * 1.5))
    return f"{minutes} minute{'s' if minutes > 1 else ''}"


READING = """How to read this (true whatever the numbers above):

- The −1-only reward does not punish circling on the spot. A learner that learns to turn in a
  tight circle stops failing and covers almost nothing: a low failure rate with low coverage
  means circling, not corridor following. Coverage is part of the result, not a footnote, and
  the "while wandering" criterion only counts windows in which the robot really moved along.
- Of the paper's future directions, two are measured, untuned: stochastic exploration on the
  Kohonen agent (ε-greedy with ε = 0.05, softmax with T = 0.05) and an adaptive number of
  clusters (`learner = "grow"`: start with one cluster, grow one at the input whenever it is
  farther than 0.3 from every cluster, at most 60; "states at the end" is how many it grew).
  "States" of the grid are its 3⁸ cells, of the linear learner its features per action.
- Failures during learning are counted under the learning policy: ε-greedy and softmax pay for
  their random actions in these curves, as they would on a real robot.
- "Converges faster" is measured here as failures over the run and steps to the criterion on one
  simulated corridor with the paper's parameters for every learner; the baselines were not tuned
  (the grid uses 3 bins per sonar, the tile coder 8 tilings of 4 tiles per sonar and per adjacent
  pair), and other worlds, budgets or tunings may order them differently.
"""


def main() -> None:
    p = parser(__doc__)
    p.set_defaults(out=REPO / "docs" / "results")
    for action in p._actions:
        if action.dest == "out":
            action.required = False
    p.add_argument("--results", type=Path, default=REPO / "docs" / "RESULTS.md", help="the page to write")
    p.add_argument("--page-only", action="store_true", help="only rewrite the page from OUT's outputs")
    args = p.parse_args()
    runs = args.runs or REPO / "runs" / "experiments"
    for script in [] if args.page_only else SCRIPTS:
        cmd = [sys.executable, str(HERE / script), "--budget", args.budget, "--out", str(args.out)]
        cmd += ["--runs", str(runs), *runner_args(args)]
        print("+", " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True)
    write_results(args.out, args.results, args.budget)
    print(f"wrote {args.results}", file=sys.stderr)


if __name__ == "__main__":
    main()
