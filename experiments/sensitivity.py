"""Sensitivity of the Kohonen agent to N (clusters), lambda (trace decay), eta (Kohonen rate)
and alpha (Q rate), one at a time around the paper's defaults, on the shipped corridor.

    python experiments/sensitivity.py --budget full --out docs/results
"""

from __future__ import annotations

from typing import Any

from common import (
    BUDGETS,
    RunSpec,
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
DEFAULTS = {"n_clusters": 30, "lam": 0.05, "eta": 0.01, "alpha": 0.05}
SWEEPS: dict[str, list[Any]] = {
    "n_clusters": [5, 10, 20, 30, 50, 100],
    "lam": [0.0, 0.05, 0.3, 0.7, 0.9],
    "eta": [0.001, 0.01, 0.05, 0.2],
    "alpha": [0.01, 0.05, 0.2, 0.5],
}
SYMBOL = {"n_clusters": "N", "lam": "λ", "eta": "η", "alpha": "α"}
LOG_X = {"n_clusters", "eta", "alpha"}


def main() -> None:
    args = parser(__doc__).parse_args()
    budget = BUDGETS[args.budget]
    run_root = runs_dir(args, "sensitivity")
    specs = [
        RunSpec(
            f"{name}={value}",
            WORLD,
            seed,
            budget.steps,
            str(run_root / f"{name}-{value}" / f"seed-{seed}"),
            {"window": budget.window, "agent": {name: value}},
        )
        for name, values in SWEEPS.items()
        for value in values
        for seed in range(budget.seeds)
    ]
    done = run_all(specs, args)
    results: dict[str, list[dict[str, Any]]] = {}
    rows = []
    for name, values in SWEEPS.items():
        results[name] = []
        for value in values:
            runs = [r for r in done if r["label"] == f"{name}={value}"]
            tails = [r["summary"]["last_window"] for r in runs]
            entry = {
                "value": value,
                "seeds": [r["seed"] for r in runs],
                "failures_per_100m": mean_ci([r["summary"]["failures_per_100m"] for r in runs]),
                "tail_failures_per_100m": mean_ci([t["failures_per_100m"] for t in tails]),
                "tail_coverage": mean_ci([t["coverage"] for t in tails]),
            }
            results[name].append(entry)
            default = " (default)" if value == DEFAULTS[name] else ""
            rows.append(
                [
                    f"{SYMBOL[name]} = {value}{default}",
                    f"{fmt(entry['failures_per_100m'][0])} ± {fmt(entry['failures_per_100m'][1])}",
                    f"{fmt(entry['tail_failures_per_100m'][0])} ± {fmt(entry['tail_failures_per_100m'][1])}",
                    f"{fmt(entry['tail_coverage'][0])} ± {fmt(entry['tail_coverage'][1])}",
                ]
            )
    args.out.mkdir(parents=True, exist_ok=True)
    header = ["parameter", "failures/100 m (whole run)", "failures/100 m (last 10 %)", "coverage (last 10 %)"]
    text = markdown_table(header, rows)
    write_json(
        args.out / "sensitivity.json",
        {
            "world": WORLD,
            "budget": args.budget,
            "steps": budget.steps,
            "defaults": DEFAULTS,
            "sweeps": results,
        },
    )
    (args.out / "sensitivity.md").write_text(text)
    plot(results, args)
    print(text)


def plot(results: dict[str, list[dict[str, Any]]], args: Any) -> None:
    """Two rows of four panels: whole-run failure rate and final coverage against each parameter."""
    plt = pyplot()
    fig, axes = plt.subplots(2, len(SWEEPS), figsize=(14, 6.5))
    for col, (name, entries) in enumerate(results.items()):
        xs = [e["value"] for e in entries]
        # lambda = 0 cannot sit on a log axis; the others are all positive.
        for row, (key, label) in enumerate(
            [("failures_per_100m", "failures/100 m, whole run"), ("tail_coverage", "coverage, last 10 %")]
        ):
            ax = axes[row][col]
            ys = [e[key][0] for e in entries]
            err = [e[key][1] for e in entries]
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3)
            ax.axvline(DEFAULTS[name], color="grey", linestyle=":", linewidth=1)
            if name in LOG_X:
                ax.set_xscale("log")
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(label)
            if row == 1:
                ax.set_xlabel(SYMBOL[name])
    n = len(next(iter(results.values()))[0]["seeds"])
    fig.suptitle(
        f"{WORLD}: Kohonen agent, one parameter at a time (dotted: default); mean ± 95 % CI, {n} seeds"
    )
    fig.tight_layout()
    fig.savefig(args.out / "sensitivity.png", dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
