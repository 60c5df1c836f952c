"""The paper's setting: the Kohonen agent with 20 and 30 clusters on the shipped corridors,
and the robot's path after learning (the last steps of each run), like the paper's Figures 2-5.

    python experiments/paper_setting.py --budget full --out docs/results
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from common import (
    BUDGETS,
    CRITERION_HEADER,
    RunSpec,
    criterion_cells,
    criterion_figures,
    fmt,
    markdown_table,
    mean_ci,
    parser,
    run_all,
    runs_dir,
    write_json,
)

WORLDS = ["corridor", "l_corridor", "t_junction", "zigzag"]
CLUSTERS = [20, 30]


def figure_name(world: str, n: int) -> str:
    """The file name of one trajectory figure."""
    return f"paper_{world}_N{n}.png"


def main() -> None:
    args = parser(__doc__).parse_args()
    budget = BUDGETS[args.budget]
    run_root = runs_dir(args, "paper_setting")
    specs = [
        RunSpec(
            f"{world} N={n}",
            world,
            seed,
            budget.steps,
            str(run_root / f"{world}-N{n}" / f"seed-{seed}"),
            {"agent": {"n_clusters": n}, "window": budget.window, "trajectory_steps": 3000},
        )
        for world in WORLDS
        for n in CLUSTERS
        for seed in range(budget.seeds)
    ]
    done = run_all(specs, args)
    args.out.mkdir(parents=True, exist_ok=True)
    results: list[dict[str, Any]] = []
    rows = []
    for world in WORLDS:
        for n in CLUSTERS:
            group = [r for r in done if r["label"] == f"{world} N={n}"]
            # The figure: seed 0's path over its last 3000 steps (drawn by the Rust side).
            seed0 = next(s for s in specs if s.label == f"{world} N={n}" and s.seed == 0)
            shutil.copyfile(Path(seed0.out) / "trajectory.png", args.out / figure_name(world, n))
            tails = [r["summary"]["last_window"] for r in group]
            entry = {
                "world": world,
                "clusters": n,
                "seeds": [r["seed"] for r in group],
                "total_failures": mean_ci([r["summary"]["failures"] for r in group]),
                "tail_failures_per_100m": mean_ci([t["failures_per_100m"] for t in tails]),
                "tail_coverage": mean_ci([t["coverage"] for t in tails]),
                **criterion_figures(group),
                "figure": figure_name(world, n),
            }
            results.append(entry)
            rows.append(
                [
                    world,
                    str(n),
                    f"{fmt(entry['total_failures'][0], 1)} ± {fmt(entry['total_failures'][1], 1)}",
                    f"{fmt(entry['tail_failures_per_100m'][0])} ± {fmt(entry['tail_failures_per_100m'][1])}",
                    f"{fmt(entry['tail_coverage'][0])} ± {fmt(entry['tail_coverage'][1])}",
                    *criterion_cells(entry),
                ]
            )
    header = [
        "world",
        "N",
        "failures (whole run)",
        "failures/100 m (last 10 %)",
        "coverage (last 10 %)",
        *CRITERION_HEADER,
    ]
    text = markdown_table(header, rows)
    write_json(
        args.out / "paper_setting.json", {"budget": args.budget, "steps": budget.steps, "runs": results}
    )
    (args.out / "paper_setting.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
