"""The wandering suite: does a learner wander reliably on worlds it was not tuned on?

Every variant is trained on each world of the suite (the shipped worlds, the public maps of
../shared/maps that step fast, and generated worlds) for every seed, with clean sonars and with
2 % range noise and 5 % dropouts, then evaluated greedily (no learning) from the world's start
pose. Each evaluation is classified as summary.json's `behaviour` says (docs: README "What a run
did"): stuck (>= 100 failures/100 m), circle (fewer than min(10 % of the free 0.5 m cells, 40)
cells visited, or <= 4 in its last 10 %), wander (<= 0.1 failures/100 m and not circling), else
unreliable. The target is >= 9 of 10 seeds wandering on every world, with and without noise.

    python experiments/wander_suite.py --budget full --out docs/results
    python experiments/wander_suite.py --budget tiny --out /tmp/suite --variants wander
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from common import BUDGETS, REPO, RunSpec, fmt, markdown_table, parser, run_all, runs_dir, write_json

# The noise of the noisy half of the suite (the 2 % range noise and 5 % dropouts).
NOISY = {"range_noise_proportional": 0.02, "dropout_prob": 0.05}
NOISES = {"clean": {}, "noisy": NOISY}

# Greedy evaluation steps after training, per budget.
EVAL_STEPS = {"tiny": 500, "full": 20_000}

# Worlds: the shipped ones (the wander preset was tuned on these and on generated worlds of other
# seeds), the public maps that step fast (willow and columbia are slow, and the ROS test maps
# too small for the robot), and generated worlds none of the variants was tuned on.
SHIPPED = ["corridor", "l_corridor", "t_junction", "ring", "office", "pillar_hall", "zigzag"]
MAPS = ["aria/office.map", "aria/triangle.map", "aria/ActivMediaLab.map", "ros/TenByTen.yaml"]
GENERATED = [
    "gen:maze:101",
    "gen:maze:102:width=1.4",
    "gen:rooms:103",
    "gen:rooms:104:door=0.9",
    "gen:hall:105",
    "gen:network:106",
    "gen:network:107:width=1.5",
]
# The worlds the tiny budget runs (seconds): one of each kind of source.
TINY_WORLDS = ["corridor", "office", "gen:maze:101"]


@dataclass(frozen=True)
class Variant:
    """A learner setting under test: a preset (or none) and keys over it."""

    name: str
    preset: str | None
    keys: dict[str, Any]
    what: str


VARIANTS = {
    v.name: v
    for v in [
        Variant("paper", None, {}, "the paper's agent (N = 30, greedy, 3 actions, −1 only)"),
        Variant("wander", "wander", {}, "`--preset wander`"),
        Variant(
            "wander-no-escape",
            "wander",
            {"env": {"escape": {"enabled": False}}},
            "the preset without the failure-loop escape",
        ),
        Variant(
            "wander-no-terms",
            "wander",
            {"reward": {"actions": [], "proximity_cost": 0.0}},
            "the preset without its reward terms",
        ),
        Variant(
            "paper+escape",
            None,
            {"env": {"escape": {"enabled": True}}},
            "the paper's agent with the failure-loop escape",
        ),
    ]
}
# What `make results` runs: the paper's agent and the preset (the ablations take as long again
# each; run them with --variants).
DEFAULT_VARIANTS = ["paper", "wander"]


def shared_maps() -> Path:
    """The public maps folder (../shared/maps next to the repository)."""
    return REPO.parent / "shared" / "maps"


def suite_worlds(budget: str) -> list[tuple[str, str]]:
    """(label, world argument) of every world of the suite; maps that are not there are left
    out (with a note)."""
    if budget == "tiny":
        return [(w, w) for w in TINY_WORLDS]
    worlds = [(w, w) for w in SHIPPED]
    for m in MAPS:
        path = shared_maps() / m
        if path.exists():
            worlds.append((m, str(path)))
        else:
            print(f"note: {path} not found; left out of the suite")
    return worlds + [(g, g) for g in GENERATED]


@dataclass(frozen=True)
class SuiteRun:
    """One train-then-evaluate run of the suite."""

    variant: str
    world: str
    world_arg: str
    noise: str
    seed: int
    steps: int
    eval_steps: int
    out: str


def options(run: SuiteRun) -> dict[str, Any]:
    """The keywords of ``sonarq.train`` for ``run`` (over its variant's preset)."""
    v = VARIANTS[run.variant]
    keys: dict[str, Any] = {k: dict(val) if isinstance(val, dict) else val for k, val in v.keys.items()}
    env = dict(keys.pop("env", {}))
    sonar = {**env.pop("sonar", {}), **NOISES[run.noise]}
    if sonar:
        env["sonar"] = sonar
    if env:
        keys["env"] = env
    if v.preset:
        keys["preset"] = v.preset
    return keys


def train_and_evaluate(spec: RunSpec) -> dict[str, Any]:
    """Trains ``spec`` into OUT/train, evaluates the agent greedily into OUT/eval; both summaries."""
    import sonarq

    run: SuiteRun = spec.options["run"]
    out = Path(run.out)
    kw = options(run)
    train = sonarq.train(
        world=run.world_arg, steps=run.steps, seed=run.seed, out=out / "train", overwrite=True,
        record={"every": 0}, **kw,
    )  # fmt: skip
    evaluated = sonarq.evaluate(
        world=run.world_arg, agent=out / "train" / "agent.json", config=out / "train" / "config.toml",
        steps=run.eval_steps, out=out / "eval", overwrite=True, record={"every": 0}, trajectory_steps=0,
    )  # fmt: skip
    return {"run": run.__dict__, "train": train, "eval": evaluated}


# The summary.json keys the suite keeps per run (the whole summaries are in the run folders).
KEPT = [
    "steps", "distance_m", "failures", "collisions", "danger_zone", "external_resets", "escapes",
    "escape_resets", "coverage", "visited_cells", "free_cells", "failures_per_100m",
    "failures_per_1000_steps", "behaviour", "wall_time_s",
]  # fmt: skip


def compact(result: dict[str, Any]) -> dict[str, Any]:
    """One run's record for wander_suite.json: its spec, the eval's figures, the training tail."""
    tail = result["train"]["last_window"] or {}
    return {
        "run": result["run"],
        "eval": {k: result["eval"].get(k) for k in KEPT},
        "train": {"failures": result["train"]["failures"], "last_window": {
            "failures_per_100m": tail.get("failures_per_100m"), "coverage": tail.get("coverage"),
        }},
    }  # fmt: skip


def wilson(k: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson interval of a proportion k/n."""
    if n == 0:
        return (math.nan, math.nan)
    z, p = 1.96, k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (centre - half, centre + half)


CLASSES = ["wander", "circle", "stuck", "unreliable"]


def group_figures(group: list[dict[str, Any]]) -> dict[str, Any]:
    """Class counts and the eval figures (mean, worst seed) of runs of one variant/world/noise."""
    ev = [r["eval"] for r in group]
    per100 = [e["failures_per_100m"] for e in ev]
    per1000 = [e["failures_per_1000_steps"] for e in ev]
    worst = max(range(len(ev)), key=lambda i: per1000[i]) if ev else None
    return {
        "runs": len(ev),
        **{c: sum(e["behaviour"] == c for e in ev) for c in CLASSES},
        "failures_per_100m_mean": sum(per100) / len(ev) if ev else math.nan,
        "failures_per_100m_worst": max(per100, default=math.nan),
        "failures_per_1000_steps_mean": sum(per1000) / len(ev) if ev else math.nan,
        "worst_seed": group[worst]["run"]["seed"] if worst is not None else None,
        "coverage_mean": sum(e["coverage"] for e in ev) / len(ev) if ev else math.nan,
        "escapes": sum(e.get("escapes", 0) for e in ev),
        "train_tail_failures_per_100m": sum(
            (r["train"]["last_window"] or {}).get("failures_per_100m", math.nan) for r in group
        )
        / max(len(group), 1),
    }


def totals_table(results: list[dict[str, Any]], variants: list[str]) -> str:
    """One row per variant and noise: class counts over every world, the wander rate's interval,
    and how many worlds reach >= 90 % wandering."""
    rows = []
    for v in variants:
        for noise in NOISES:
            group = [r for r in results if r["run"]["variant"] == v and r["run"]["noise"] == noise]
            if not group:
                continue
            f = group_figures(group)
            worlds = sorted({r["run"]["world"] for r in group})
            good = sum(
                1
                for w in worlds
                if (lambda g: sum(r["eval"]["behaviour"] == "wander" for r in g) >= 0.9 * len(g))(
                    [r for r in group if r["run"]["world"] == w]
                )
            )
            lo, hi = wilson(f["wander"], f["runs"])
            rows.append(
                [v, noise, str(f["runs"])]
                + [str(f[c]) for c in CLASSES]
                + [
                    f"{lo:.2f}–{hi:.2f}",
                    f"{good}/{len(worlds)}",
                    fmt(f["failures_per_100m_mean"]),
                    fmt(f["failures_per_100m_worst"]),
                    fmt(f["coverage_mean"]),
                    fmt(f["train_tail_failures_per_100m"]),
                ]
            )
    header = ["variant", "noise", "runs", *CLASSES, "wander 95 % CI", "worlds ≥ 9/10"]
    header += ["eval f/100 m mean", "worst", "coverage", "train tail f/100 m"]
    return markdown_table(header, rows)


def per_world_table(results: list[dict[str, Any]], variant: str) -> str:
    """One row per world and noise for ``variant``: class counts, failures (mean, worst seed),
    coverage."""
    rows = []
    worlds = list(dict.fromkeys(r["run"]["world"] for r in results))
    for w in worlds:
        for noise in NOISES:
            group = [
                r
                for r in results
                if r["run"]["variant"] == variant and r["run"]["world"] == w and r["run"]["noise"] == noise
            ]
            if not group:
                continue
            f = group_figures(group)
            rows.append(
                [
                    w,
                    noise,
                    f"{f['wander']}/{f['runs']}",
                    *(str(f[c]) for c in CLASSES[1:]),
                    fmt(f["failures_per_100m_mean"]),
                    f"{fmt(f['failures_per_100m_worst'])} (seed {f['worst_seed']})",
                    fmt(f["coverage_mean"]),
                ]
            )
    header = ["world", "noise", "wander", *CLASSES[1:], "f/100 m mean", "worst", "coverage"]
    return markdown_table(header, rows)


def copy_examples(results: list[dict[str, Any]], variant: str, out: Path) -> dict[str, str]:
    """Copies the eval path of one typical run of each class (the first found) into ``out``;
    the markdown image of each."""
    shown = {}
    for c in ["wander", "circle", "stuck"]:
        hit = next(
            (r for r in results if r["run"]["variant"] == variant and r["eval"]["behaviour"] == c), None
        )
        if hit is None:
            continue
        name = f"suite_{variant}_{c}.png"
        shutil.copyfile(Path(hit["run"]["out"]) / "eval" / "trajectory.png", out / name)
        shown[c] = f"![{c}: {hit['run']['world']}, {hit['run']['noise']}, seed {hit['run']['seed']}]({name})"
    return shown


def main() -> None:
    p = parser(__doc__)
    p.add_argument(
        "--variants",
        default=",".join(DEFAULT_VARIANTS),
        help=f"comma-separated, of: {', '.join(VARIANTS)} [default: {','.join(DEFAULT_VARIANTS)}]",
    )
    args = p.parse_args()
    variants = [v.strip() for v in args.variants.split(",") if v.strip()]
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        p.error(f"unknown variant(s) {', '.join(unknown)}; known: {', '.join(VARIANTS)}")
    budget = BUDGETS[args.budget]
    root = runs_dir(args, "wander_suite")
    worlds = suite_worlds(args.budget)
    specs = []
    for v in variants:
        for label, world_arg in worlds:
            for noise in NOISES:
                for seed in range(budget.seeds):
                    safe = label.replace("/", "_").replace(":", "_").replace("=", "")
                    run = SuiteRun(
                        v, label, world_arg, noise, seed, budget.steps, EVAL_STEPS[args.budget],
                        str(root / v / safe / noise / f"seed-{seed}"),
                    )  # fmt: skip
                    specs.append(RunSpec(v, world_arg, seed, budget.steps, run.out, {"run": run}))
    results = run_all(specs, args, train_and_evaluate)
    args.out.mkdir(parents=True, exist_ok=True)
    results = [compact(r) for r in results]
    write_json(args.out / "wander_suite.json", {"budget": args.budget, "variants": variants, "runs": results})
    text = ["### All worlds\n", totals_table(results, variants), ""]
    for v in variants:
        text += [f"### `{v}` per world ({VARIANTS[v].what})\n", per_world_table(results, v), ""]
        examples = copy_examples(results, v, args.out)
        if examples:
            header = "| " + " | ".join(f"a typical {c} (its whole eval path)" for c in examples) + " |"
            text += [header, "|" + "---|" * len(examples), "| " + " | ".join(examples.values()) + " |", ""]
    (args.out / "wander_suite.md").write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
