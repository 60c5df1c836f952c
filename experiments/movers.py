"""Moving obstacles: what movers do to the paper's agent and to `--preset wander`.

Both agents train on two worlds with movers and on the same worlds without them, for every seed:
the corridor loop with four movers bouncing along its legs (worlds/corridor_movers.toml) beside
the corridor, and the pillar hall with four wanderers (worlds/hall_wanderers.toml) beside the
pillar hall. Each run's figures are its whole training run's: failures per 100 m, the share of
them that movers caused (mover collisions), and coverage of the free 0.5 m cells. Writes
movers.json and movers.md into --out.

    python experiments/movers.py --budget full --out docs/results
    python experiments/movers.py --budget tiny --out /tmp/movers
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from common import BUDGETS, REPO, RunSpec, fmt, markdown_table, mean_ci, parser, run_all, runs_dir, write_json

# (label, world with movers, the same world without them)
WORLDS = [
    ("corridor", str(REPO / "worlds" / "corridor_movers.toml"), "corridor"),
    ("hall", str(REPO / "worlds" / "hall_wanderers.toml"), "pillar_hall"),
]
AGENTS = {"paper": {}, "wander": {"preset": "wander"}}
KEPT = ["failures_per_100m", "failures", "collisions", "mover_collisions", "coverage", "distance_m"]


def specs(budget: str, out: Path) -> list[RunSpec]:
    """Every run: agent × world × movers on/off × seed."""
    b = BUDGETS[budget]
    runs = []
    for agent, options in AGENTS.items():
        for label, moving, still in WORLDS:
            for movers, world in (("movers", moving), ("static", still)):
                for seed in range(b.seeds):
                    name = f"{agent}-{label}-{movers}-{seed}"
                    runs.append(
                        RunSpec(
                            f"{agent}/{label}/{movers}",
                            world,
                            seed,
                            b.steps,
                            str(out / name),
                            {"window": b.window, **options},
                        )
                    )
    return runs


def table(results: list[dict[str, Any]]) -> tuple[str, dict[str, Any]]:
    """The Markdown table (mean ± 95 % CI over seeds) and the figures per group."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        groups.setdefault(r["label"], []).append({k: r["summary"].get(k) for k in KEPT})
    rows, figures = [], {}
    for label, runs in groups.items():
        agent, world, movers = label.split("/")
        cell = {}
        for key in ("failures_per_100m", "mover_collisions", "coverage"):
            cell[key] = mean_ci([float(r[key] or 0.0) for r in runs])
        figures[label] = {"runs": runs, **{k: {"mean": m, "ci95": c} for k, (m, c) in cell.items()}}
        rows.append(
            [
                agent,
                world,
                movers,
                str(len(runs)),
                f"{fmt(cell['failures_per_100m'][0])} ± {fmt(cell['failures_per_100m'][1])}",
                f"{fmt(cell['mover_collisions'][0], 1)} ± {fmt(cell['mover_collisions'][1], 1)}",
                f"{fmt(cell['coverage'][0], 3)} ± {fmt(cell['coverage'][1], 3)}",
            ]
        )
    header = ["agent", "world", "obstacles", "seeds", "failures/100 m", "mover collisions", "coverage"]
    return markdown_table(header, rows), figures


def results_section(out: Path) -> str:
    """RESULTS.md's section on moving obstacles from OUT's ``movers.md`` (written by a run of
    this script), or "" when there is none; never runs a learner."""
    table_md, data = out / "movers.md", out / "movers.json"
    if not table_md.exists() or not data.exists():
        return ""
    return f"""## 7. Moving obstacles: the corridor with movers, the hall with wanderers

`experiments/movers.py` trains the paper's agent and `--preset wander` on the corridor loop with
four movers bouncing along its legs (`worlds/corridor_movers.toml`) and on the pillar hall with
four wanderers (`worlds/hall_wanderers.toml`), and on the same two worlds without movers. A mover
collision is a failure (counted in failures/100 m too); the figures are whole training runs'.

{table_md.read_text()}
{reading(json.loads(data.read_text())["groups"])}
"""


def reading(groups: dict[str, Any]) -> str:
    """One line per agent and world: what the movers did to failures/100 m and coverage."""
    lines = []
    for agent in AGENTS:
        for label, _, _ in WORLDS:
            moving, still = groups[f"{agent}/{label}/movers"], groups[f"{agent}/{label}/static"]
            f_m, f_s = moving["failures_per_100m"]["mean"], still["failures_per_100m"]["mean"]
            ratio = f"{f_m / f_s:.1f}×" if f_s > 0 else "–"
            share = sum(r["mover_collisions"] for r in moving["runs"]) / max(
                sum(r["failures"] for r in moving["runs"]), 1
            )
            lines.append(
                f"- `{agent}` on the {label}: {ratio} the failures/100 m without movers "
                f"({fmt(f_m)} against {fmt(f_s)}; {100 * share:.0f} % of them mover collisions, "
                "the rest danger-zone readings and the robot's own bumps), coverage "
                f"{fmt(moving['coverage']['mean'], 3)} against {fmt(still['coverage']['mean'], 3)}."
            )
    return "\n".join(lines) + "\n"


def main() -> None:
    args = parser(__doc__).parse_args()
    b = BUDGETS[args.budget]
    results = run_all(specs(args.budget, runs_dir(args, "movers")), args)
    text, figures = table(results)
    write_json(args.out / "movers.json", {"budget": args.budget, "steps": b.steps, "groups": figures})
    note = (
        f"Training runs of {b.steps} steps, {b.seeds} seeds each; mean ± 95 % CI over seeds. "
        "`paper` is the default configuration, `wander` is `--preset wander`.\n\n"
    )
    (args.out / "movers.md").write_text(note + text)
    print(note + text)


if __name__ == "__main__":
    main()
