"""Learning curves of every learner on the shipped corridor: failures per 100 m, metres per
failure and coverage against policy steps, mean and 95 % interval over seeds; and a
steps-to-criterion table.

The learners: the paper's Kohonen agent (N = 30, greedy), the two baselines (tabular Q(lambda)
over a 3-bin grid, linear Q(lambda) over tile coding), and two of the paper's named future
directions: stochastic exploration on the Kohonen agent (epsilon-greedy, softmax) and an adaptive
number of clusters (grown on demand, up to 60, when an input is farther than 0.3 from all).

    python experiments/learning_curves.py --budget full --out docs/results
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from common import (
    BUDGETS,
    CRITERION_HEADER,
    CRITERION_M,
    CRITERION_WINDOWS,
    WANDER_COVERAGE,
    RunSpec,
    criterion_cells,
    criterion_figures,
    fmt,
    markdown_table,
    mean_ci,
    parser,
    pyplot,
    run_all,
    runs_dir,
    write_json,
)

WORLD = "corridor"
# (label, sonarq.train keywords)
LEARNERS: list[tuple[str, dict[str, Any]]] = [
    ("kohonen N=30 greedy", {}),
    ("grid 3^8 greedy", {"learner": "grid", "grid": {"bins": 3}}),
    ("linear tiles greedy", {"learner": "linear"}),
    ("kohonen N=30 eps-greedy 0.05", {"agent": {"policy": "epsilon_greedy", "epsilon": 0.05}}),
    ("kohonen N=30 softmax T=0.05", {"agent": {"policy": "softmax", "temperature": 0.05}}),
    ("grow N<=60 d>0.3 greedy", {"learner": "grow", "grow": {"max_clusters": 60, "threshold": 0.3}}),
]
CURVES = [
    ("failures_per_100m", "failures per 100 m"),
    ("mean_distance_between_failures_m", "metres per failure"),
    ("coverage", "coverage of the window"),
]


def slug(label: str) -> str:
    """A folder name for a label."""
    return "".join(c if c.isalnum() else "-" for c in label).strip("-")


def summarise(label: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-learner figures: curves (mean, CI per window), totals, tail, steps to criterion."""
    n_windows = min(len(r["windows"]) for r in runs)
    curves = {}
    for key, _ in CURVES:
        points = [mean_ci([r["windows"][i][key] for r in runs]) for i in range(n_windows)]
        curves[key] = {"mean": [p[0] for p in points], "ci95": [p[1] for p in points]}
    steps = [runs[0]["windows"][i]["end_step"] for i in range(n_windows)]
    tails = [r["summary"]["last_window"] for r in runs if r["summary"]["last_window"]]
    return {
        "label": label,
        "seeds": [r["seed"] for r in runs],
        "steps": steps,
        "curves": curves,
        "total_failures": mean_ci([r["summary"]["failures"] for r in runs]),
        "failures_per_100m": mean_ci([r["summary"]["failures_per_100m"] for r in runs]),
        "tail_failures_per_100m": mean_ci([t["failures_per_100m"] for t in tails]),
        "tail_coverage": mean_ci([t["coverage"] for t in tails]),
        **criterion_figures(runs),
        "wall_time_s": mean_ci([r["summary"]["wall_time_s"] for r in runs]),
        "final_states": mean_ci([float(r["summary"]["states"]) for r in runs]),
    }


SMOOTH = 5


def smooth(values: list[float]) -> list[float]:
    """The running mean over the last ``SMOOTH`` windows (fewer at the start)."""
    out = []
    for i in range(len(values)):
        chunk = values[max(0, i - SMOOTH + 1) : i + 1]
        out.append(sum(chunk) / len(chunk))
    return out


def plot(results: list[dict[str, Any]], path: Path) -> None:
    """Three panels against steps, one line and 95 % band per learner."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(9, 11), sharex=True)
    for ax, (key, name) in zip(axes, CURVES):
        for r in results:
            mean, ci = smooth(r["curves"][key]["mean"]), smooth(r["curves"][key]["ci95"])
            # Rates and coverage are never negative: the band stops at 0.
            lo = [max(0.0, m - c) for m, c in zip(mean, ci)]
            hi = [m + c for m, c in zip(mean, ci)]
            ax.plot(r["steps"], mean, label=r["label"], linewidth=1.4)
            ax.fill_between(r["steps"], lo, hi, alpha=0.2)
        ax.set_ylabel(f"{name}\n({SMOOTH}-window running mean)")
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
    axes[0].set_yscale("symlog", linthresh=1.0)
    axes[1].set_yscale("symlog", linthresh=10.0)
    axes[-1].set_xlabel("policy steps (0.10 m each)")
    n = len(results[0]["seeds"])
    axes[0].set_title(f"{WORLD}: mean and 95 % interval over {n} seeds, per window")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def table(results: list[dict[str, Any]]) -> str:
    """The Markdown table of the learners."""
    header = [
        "learner",
        "states at the end",
        "failures (whole run)",
        "failures/100 m (last 10 %)",
        "coverage (last 10 %)",
        *CRITERION_HEADER,
    ]
    rows = []
    for r in results:
        rows.append(
            [
                r["label"],
                fmt(r["final_states"][0], 0),
                f"{fmt(r['total_failures'][0], 1)} ± {fmt(r['total_failures'][1], 1)}",
                f"{fmt(r['tail_failures_per_100m'][0])} ± {fmt(r['tail_failures_per_100m'][1])}",
                f"{fmt(r['tail_coverage'][0])} ± {fmt(r['tail_coverage'][1])}",
                *criterion_cells(r),
            ]
        )
    return markdown_table(header, rows)


def main() -> None:
    args = parser(__doc__).parse_args()
    budget = BUDGETS[args.budget]
    run_root = runs_dir(args, "learning_curves")
    specs = [
        RunSpec(
            label,
            WORLD,
            seed,
            budget.steps,
            str(run_root / slug(label) / f"seed-{seed}"),
            {"window": budget.window, **options},
        )
        for label, options in LEARNERS
        for seed in range(budget.seeds)
    ]
    done = run_all(specs, args)
    results = [summarise(label, [r for r in done if r["label"] == label]) for label, _ in LEARNERS]
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(
        args.out / "learning_curves.json",
        {
            "world": WORLD,
            "budget": args.budget,
            "steps": budget.steps,
            "window": budget.window,
            "criterion": {
                "m_per_failure": CRITERION_M,
                "windows": CRITERION_WINDOWS,
                "wandering_coverage": WANDER_COVERAGE,
            },
            "learners": results,
        },
    )
    (args.out / "learning_curves.md").write_text(table(results))
    plot(results, args.out / "learning_curves.png")
    print(table(results))
    assert not any(math.isnan(r["total_failures"][0]) for r in results)


if __name__ == "__main__":
    main()
