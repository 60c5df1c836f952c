"""What every experiment script shares: budgets, the sweep runner, metrics, statistics, figures.

Runs go through the installed ``sonarq`` package (``sonarq.train`` with ``out=``, which writes
``metrics.csv`` and ``summary.json`` per run). Sweeps run on Ray when it is installed
(``pip install "sonarq[sweep]"``): a local Ray instance by default, a cluster with ``--address``.
Without Ray, a clear message and a local process pool. Figures need matplotlib
(``pip install "sonarq[experiments]"``).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Budget:
    """How much an experiment runs: policy steps per run, seeds, steps per metrics window."""

    steps: int
    seeds: int
    window: int


BUDGETS = {
    # Seconds in total: only checks that the scripts run and their outputs parse.
    "tiny": Budget(steps=2_000, seeds=2, window=500),
    # The numbers of docs/RESULTS.md: 10 seeds of the README's default 100 000 steps (about 10 km).
    "full": Budget(steps=100_000, seeds=10, window=1_000),
}


@dataclass
class RunSpec:
    """One training run: a label for grouping, the world, the seed and ``sonarq.train`` keywords."""

    label: str
    world: str
    seed: int
    steps: int
    out: str
    options: dict[str, Any] = field(default_factory=dict)


def parser(doc: str | None) -> argparse.ArgumentParser:
    """The command line every script shares: ``--budget``, ``--out``, the runner's options; the
    script's docstring gives the description (its first paragraph, whole) and the epilog."""
    first, _, rest = (doc or "").strip().partition("\n\n")
    p = argparse.ArgumentParser(
        description=" ".join(first.split()),
        epilog=rest.strip() or None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--budget", choices=sorted(BUDGETS), default="full", help="tiny (seconds) or full")
    p.add_argument("--out", type=Path, required=True, help="folder for the figures and tables")
    p.add_argument("--runs", type=Path, default=None, help="folder for the run folders [default: OUT/runs]")
    p.add_argument(
        "--runner",
        choices=["auto", "ray", "pool"],
        default="auto",
        help="ray, a local process pool, or auto: Ray if installed, else the pool [default: auto]",
    )
    p.add_argument("--address", default=None, help="a Ray cluster's address (implies --runner ray)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="process-pool workers")
    return p


def runs_dir(args: argparse.Namespace, experiment: str) -> Path:
    """Where an experiment's run folders go: ``--runs`` (or ``OUT/runs``) / ``experiment``."""
    return (args.runs or args.out / "runs") / experiment


def runner_args(args: argparse.Namespace) -> list[str]:
    """The runner's options as command-line arguments (to pass to another script)."""
    out = ["--runner", args.runner, "--workers", str(args.workers)]
    return out + (["--address", args.address] if args.address else [])


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Runs one training run into ``spec.out``; its summary and metrics rows."""
    import sonarq

    summary = sonarq.train(
        world=spec.world, steps=spec.steps, seed=spec.seed, out=spec.out, record="off", **spec.options
    )
    return {"label": spec.label, "seed": spec.seed, "summary": summary, "windows": read_metrics(spec.out)}


def read_metrics(run_dir: str | Path) -> list[dict[str, float]]:
    """A run folder's ``metrics.csv`` as a list of rows (column name → number)."""
    with open(Path(run_dir) / "metrics.csv", newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def _ray_available() -> bool:
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def run_all(
    specs: list[RunSpec],
    args: argparse.Namespace,
    job: Callable[[RunSpec], dict[str, Any]] = run_one,
) -> list[dict[str, Any]]:
    """Runs ``job`` (by default one training run) on every spec on Ray or a process pool (see
    the module doc); results in spec order.

    Everything the script will need afterwards is checked first (matplotlib for the figures, a
    reachable Ray cluster), so a missing piece fails at once, not after the sweep."""
    pyplot()
    want_ray = args.runner == "ray" or args.address is not None
    if want_ray and not _ray_available():
        sys.exit('error: Ray is not installed; pip install "sonarq[sweep]" (or use --runner pool)')
    if args.address is not None:
        check_reachable(args.address)
    if args.runner == "auto" and args.address is None and not _ray_available():
        print(
            f'Ray is not installed (pip install "sonarq[sweep]" for Ray); running {len(specs)} runs '
            f"on a local process pool of {args.workers} workers",
            file=sys.stderr,
        )
    if args.runner != "pool" and (want_ray or _ray_available()):
        return _run_on_ray(specs, args.address, job)
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        return list(pool.map(job, specs))


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Exits with a clear message unless a TCP connection to ``HOST:PORT`` opens within
    ``timeout_s`` (Ray's own connect retries for minutes)."""
    import socket

    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        sys.exit(f"error: --address must be HOST:PORT, got {address!r}")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as e:
        sys.exit(
            f"error: no Ray cluster answers at {address} ({e}); "
            "start one with `ray start --head` or drop --address"
        )


def _run_on_ray(
    specs: list[RunSpec], address: str | None, job: Callable[[RunSpec], dict[str, Any]]
) -> list[dict[str, Any]]:
    import ray

    ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    print(f"running {len(specs)} runs on Ray ({address or 'local instance'})", file=sys.stderr)
    remote = ray.remote(job)
    try:
        return list(ray.get([remote.remote(s) for s in specs]))
    finally:
        ray.shutdown()


# Two-sided 95 % Student t quantiles for 1..30 degrees of freedom (beyond: the normal 1.96).
_T95 = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
]  # fmt: skip


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95 % t interval (0 for a single value)."""
    n = len(values)
    if n == 0:
        return (math.nan, math.nan)
    m = sum(values) / n
    if n == 1:
        return (m, 0.0)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = _T95[n - 2] if n - 1 <= len(_T95) else 1.96
    return (m, t * sd / math.sqrt(n))


def median(values: list[float]) -> float:
    """The median (NaN for no values)."""
    s = sorted(values)
    if not s:
        return math.nan
    mid = len(s) // 2
    return s[mid] if len(s) % 2 else (s[mid - 1] + s[mid]) / 2


# Criterion: at least CRITERION_M metres per failure over CRITERION_WINDOWS consecutive windows;
# "while wandering" also asks a mean window coverage of at least WANDER_COVERAGE (a robot circling
# on the spot covers about 0.02 of the corridor per 1000-step window, one following it 0.3-0.5).
CRITERION_M = 100.0
CRITERION_WINDOWS = 5
WANDER_COVERAGE = 0.1
# A run whose last 10 % covered less than this circled (the whole loop is about 0.9).
CIRCLING_COVERAGE = 0.1


def steps_to_criterion(
    windows: list[dict[str, float]], m_per_failure: float, span: int, min_coverage: float = 0.0
) -> float | None:
    """The first step at which the last ``span`` windows together drove ``m_per_failure`` metres
    or more per failure (distance / max(failures, 1)) with a mean window coverage of at least
    ``min_coverage``; ``None`` if never."""
    for end in range(span, len(windows) + 1):
        chunk = windows[end - span : end]
        distance = sum(w["distance_m"] for w in chunk)
        failures = sum(w["failures"] for w in chunk)
        coverage = sum(w.get("coverage", 0.0) for w in chunk) / span
        if distance / max(failures, 1.0) >= m_per_failure and coverage >= min_coverage:
            return chunk[-1]["end_step"]
    return None


def criterion_figures(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Steps to both criteria per seed, their medians (when most seeds reach them) and circling."""
    plain = [steps_to_criterion(r["windows"], CRITERION_M, CRITERION_WINDOWS) for r in runs]
    wander = [steps_to_criterion(r["windows"], CRITERION_M, CRITERION_WINDOWS, WANDER_COVERAGE) for r in runs]

    def med(values: list[float | None]) -> float | None:
        reached = [v for v in values if v is not None]
        return median(reached) if len(reached) * 2 > len(values) else None

    tails = [r["summary"]["last_window"]["coverage"] for r in runs if r["summary"]["last_window"]]
    return {
        "steps_to_criterion": plain,
        "reached": sum(v is not None for v in plain),
        "median_steps_to_criterion": med(plain),
        "steps_to_wandering_criterion": wander,
        "reached_wandering": sum(v is not None for v in wander),
        "median_steps_to_wandering_criterion": med(wander),
        "tail_coverage_per_seed": tails,
        "circling_seeds": sum(c < CIRCLING_COVERAGE for c in tails),
    }


def criterion_cells(entry: dict[str, Any]) -> list[str]:
    """Table cells: both criteria (median and how many seeds reached them) and circling seeds."""
    n = len(entry["tail_coverage_per_seed"])

    def cell(med: float | None, reached: int) -> str:
        return f"{'–' if med is None else f'{med:,.0f}'} ({reached}/{n})"

    return [
        cell(entry["median_steps_to_criterion"], entry["reached"]),
        cell(entry["median_steps_to_wandering_criterion"], entry["reached_wandering"]),
        f"{entry['circling_seeds']}/{n}",
    ]


CRITERION_HEADER = [
    f"steps to ≥ {CRITERION_M:.0f} m/failure: median (reached)",
    f"… while wandering (coverage ≥ {WANDER_COVERAGE}): median (reached)",
    f"circling seeds (last-10 % coverage < {CIRCLING_COVERAGE})",
]


def write_json(path: Path, value: Any) -> None:
    """Writes ``value`` as pretty JSON (NaN as null)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_nan_to_none(value), indent=2) + "\n")


def _nan_to_none(v: Any) -> Any:
    if isinstance(v, float) and math.isnan(v):
        return None
    if isinstance(v, dict):
        return {k: _nan_to_none(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_nan_to_none(x) for x in v]
    return v


def pyplot() -> Any:
    """matplotlib's pyplot on the file-only Agg backend, or a clear exit if it is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit('error: the figures need matplotlib: pip install "sonarq[experiments]"')
    return plt


def fmt(value: float | None, digits: int = 2) -> str:
    """A number for a Markdown table ("–" for none or NaN)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:.{digits}f}"


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A GitHub Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"
