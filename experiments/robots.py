"""Several robots (issue 20): what a second robot in the same world does to the paper's agent.

Each seed trains once alone (``train --world corridor``) and once with a second robot
(``train --robots 2``, one learner each; robot 0 keeps the lone robot's learner seed, start and
simulator stream), for the same steps. Figures are each run's whole training run's, per robot:
failures per 100 m, collisions, collisions with the other robot, and coverage of the free
0.5 m cells. Writes ``robots.json`` and ``robots.md`` into ``--out``.

    python experiments/robots.py --budget full --out docs/results
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

from common import REPO, fmt, markdown_table, mean_ci, write_json

WORLD = "corridor"
BUDGETS = {
    "tiny": {"steps": 2_000, "seeds": 2},
    "full": {"steps": 100_000, "seeds": 10},
}
KEPT = ["failures_per_100m", "collisions", "coverage"]


def one_run(robots: int, seed: int, steps: int) -> dict[str, Any]:
    """One training run with ``robots`` robots; each robot's figures (temp folder removed)."""
    import sonarq

    work = Path(tempfile.mkdtemp(prefix=f"robots-{robots}-{seed}-"))
    try:
        s = sonarq.train(
            world=WORLD,
            robots=robots,
            seed=seed,
            steps=steps,
            out=work,
            record={"every": 0},
            trajectory_steps=0,
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    per_robot = s.get("robots") or [{**s, "robot": 0, "robot_collisions": 0}]
    return {
        "robots": robots,
        "seed": seed,
        "per_robot": [{k: r[k] for k in [*KEPT, "robot", "robot_collisions"]} for r in per_robot],
    }


def cell(values: list[float], digits: int = 2) -> str:
    mean, half = mean_ci(values)
    return f"{fmt(mean, digits)} ± {fmt(half, digits)}"


def results_section(out: Path) -> str:
    """RESULTS.md's subsection from OUT's ``robots.json``, or "" when there is none."""
    path = out / "robots.json"
    if not path.exists():
        return ""
    data = json.loads(path.read_text())
    runs, b = data["runs"], data["budget"]
    alone = [r["per_robot"][0] for r in runs if r["robots"] == 1]
    pair = [r["per_robot"] for r in runs if r["robots"] == 2]
    rows = [["one robot", *(cell([r[k] for r in alone]) for k in KEPT), "—"]]
    for i in range(2):
        rs = [p[i] for p in pair]
        rows.append(
            [
                f"two robots: robot {i}",
                *(cell([r[k] for r in rs]) for k in KEPT),
                cell([r["robot_collisions"] for r in rs]),
            ]
        )
    header = ["run", "failures/100 m", "collisions", "coverage", "collisions with the other robot"]
    ratio = mean_ci([p[0]["failures_per_100m"] for p in pair])[0] / max(
        mean_ci([r["failures_per_100m"] for r in alone])[0], 1e-9
    )
    return f"""### A second robot (issue 20)

`experiments/robots.py --budget full`: `train --robots 2 --world {WORLD}` against the one-robot
run of the same seed, {b["steps"]:,} steps, seeds 0–{b["seeds"] - 1}, one learner each (robot 0
keeps the lone robot's learner seed, start and simulator stream); whole training runs, mean ± 95 %
t half-width over seeds:

{markdown_table(header, rows)}
A second robot multiplies robot 0's failures/100 m by {fmt(ratio, 1)}: in a corridor loop 1.5 m
wide the robots meet, and each meeting costs danger-zone failures or a collision.

"""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", choices=sorted(BUDGETS), default="tiny")
    p.add_argument("--out", default=str(REPO / "docs" / "results"))
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    b = BUDGETS[args.budget]
    jobs = [(k, s, b["steps"]) for k in (1, 2) for s in range(b["seeds"])]
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        runs = list(pool.map(one_run, *zip(*jobs)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "robots.json", {"budget": b, "world": WORLD, "runs": runs})
    section = results_section(out)
    (out / "robots.md").write_text(section)
    print(section)


if __name__ == "__main__":
    main()
