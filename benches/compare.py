"""sonarq against IR-SIM, irsim-x and a NumPy learning step, side by side in one run.

The same 20-wall corridor (a staircase of 9 straight legs, 1.5 m wide, closed at both ends) is
built from one description (``benches/corridor20.py``) as an IR-SIM YAML world (20 linestring
obstacles, a diff-drive disc robot of radius 0.25 m with an 8-beam 180° lidar, no rendering) and
a sonarq TOML world (20 walls, the `disc` robot with 8 single-ray sonars). Measured, each ``REPEATS`` times:

- IR-SIM ``env.step`` with a fixed velocity command (a small circle that stays clear of the
  walls), the lidar scan read every step;
- ``sonarq.Env.step`` from Python on that corridor: random actions, ``recover()`` after each
  failure; and on ``worlds/corridor.toml`` with the defaults (p2dx, 5-ray 15° cones);
- ``sonarq.train`` (the fused Rust loop: agent and simulator, recording off) on that corridor
  with the same robot and sonars, and on ``worlds/corridor.toml`` with the defaults (p2dx,
  5-ray 15° cones);
- the learning step (coarse coding, then ``step``, a failure every 211th step) in NumPy
  (``benches/numpy_agent.py``, checked against ``sonarq.Agent`` first), with ``sonarq.Agent``
  from Python, and natively in Rust (``examples/agent_throughput.rs``);
- CartPole-v1 ``.unwrapped`` and ``sonarq.VecEnv`` at n = 1, 64, 1024 (issue 6's targets);
- irsim-x's C++ batch (``irsim.make(yaml, batch_size=B)``, ``benches/irsimx_batch.py``, run in
  its own venv ``.venv-compare-x`` in a subprocess) at B = 1, 64, 1024 on one OpenMP thread
  (thread CPU time), and at B = 64 on two (wall clock): the fixed command for all B robots, the
  8-beam scan read every step. The target row "``VecEnv`` n = 64 ≥ 2x irsim-x batch B = 64"
  (issue 17) divides the ``VecEnv`` n = 64 rate (2 cores) by irsim-x's 1-thread B = 64 rate.
  Without that venv irsim-x is not measured: its stored figure (637k env-steps/s, from issue 17,
  on a machine not recorded) stands in, labelled as stored.

Single-threaded rates are timed by the calling thread's CPU time (``time.thread_time``), so
that other load on a shared machine inflates them less; ``sonarq.train`` runs its one loop on a
worker thread while the caller polls for Ctrl-C every 50 ms, so it is timed by the process's CPU
time (``time.process_time``: that thread plus the polls); ``VecEnv`` runs on rayon's threads and
is timed by the wall clock. The medians, the ratios and the machine go to ``benches/RESULTS.md``.

Run: ``make bench-compare`` (creates ``.venv-compare`` with ir-sim, numpy and gymnasium and
``.venv-compare-x`` with irsim-x, builds the release wheel and ``examples/agent_throughput``).
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")  # IR-SIM imports matplotlib; never open a window

import gymnasium
import irsim
import numpy as np
import sonarq

sys.path.insert(0, str(Path(__file__).resolve().parent))
from corridor20 import COMMAND, START, corridor_segments, irsim_yaml
from numpy_agent import NumpyAgent, coarse_code

ROOT = Path(__file__).resolve().parent.parent
REAL_MAPS_MARKER = "\n## Real maps"
REPEATS = 5
CARGO_EXAMPLE = ["cargo", "run", "--release", "--quiet", "--example", "agent_throughput", "--"]
FAIL_EVERY = 211
# irsim-x (its own venv, `make bench-compare` creates it) and its stored figure, used without it.
IRSIMX_PYTHON = Path(os.environ.get("IRSIMX_PYTHON", ROOT / ".venv-compare-x/bin/python"))
IRSIMX_STORED_B64 = 637_000.0

LABELS = {
    "irsim": "IR-SIM `env.step` (diff drive, 8-beam lidar, no rendering)",
    "env": "`sonarq.Env.step` from Python (disc, 8 single-ray sonars)",
    "env_default": "`sonarq.Env.step` from Python on `corridor.toml`, defaults (p2dx, 5-ray cones)",
    "train_disc": "`sonarq.train`, the fused Rust loop (disc, 8 single-ray sonars)",
    "train_default": "`sonarq.train` on `corridor.toml`, defaults (p2dx, 5-ray cones)",
    "numpy": "learning step in NumPy (`benches/numpy_agent.py`)",
    "agent_py": "`sonarq.Agent.step` from Python (+ `sonarq.coarse_code`)",
    "agent_rust": "`Agent::step` in Rust (+ coarse coding; `examples/agent_throughput`)",
    "cartpole": "CartPole-v1 `.unwrapped` `step`",
    "irsimx1": "irsim-x C++ batch B = 1 (`batch_size`, 8-beam lidar; 1 OpenMP thread)",
    "irsimx64": "irsim-x C++ batch B = 64 (env-steps/s; 1 OpenMP thread)",
    "irsimx1024": "irsim-x C++ batch B = 1024 (env-steps/s; 1 OpenMP thread)",
    "irsimx64_omp2": "irsim-x C++ batch B = 64 (env-steps/s; 2 OpenMP threads, wall clock)",
    "vec1": "`sonarq.VecEnv` n = 1 (`corridor.toml`, defaults; env-steps/s, wall clock)",
    "vec64": "`sonarq.VecEnv` n = 64 (env-steps/s, wall clock)",
    "vec1024": "`sonarq.VecEnv` n = 1024 (env-steps/s, wall clock)",
}
IRSIM_COMMAND = list(COMMAND)


def write_worlds(folder: Path) -> tuple[Path, Path]:
    """The corridor as a sonarq TOML world and an IR-SIM YAML world; their paths."""
    segments = corridor_segments()
    toml = [
        'name = "compare corridor (20 walls)"',
        "[start]",
        f"x = {START[0]}",
        f"y = {START[1]}",
        f"theta_deg = {np.degrees(START[2])}",
    ]
    for a, b in segments:
        toml += ["[[wall]]", f"points = [[{a[0]}, {a[1]}], [{b[0]}, {b[1]}]]", "closed = false"]
    toml_path = folder / "corridor20.toml"
    toml_path.write_text("\n".join(toml) + "\n")
    yaml_path = folder / "corridor20.yaml"
    yaml_path.write_text(irsim_yaml())
    return toml_path, yaml_path


def rate(run: Callable[[], int], clock: Callable[[], float] = time.thread_time) -> list[float]:
    """Steps per second of ``REPEATS`` runs of ``run`` (which returns its step count)."""
    rates = []
    for _ in range(REPEATS):
        start = clock()
        steps = run()
        rates.append(steps / (clock() - start))
    return rates


def irsim_step(yaml_path: Path, n: int = 2_000) -> Callable[[], int]:
    env = irsim.make(str(yaml_path), display=False, disable_all_plot=True, log_level="WARNING")
    for _ in range(200):
        env.step(IRSIM_COMMAND)

    def run() -> int:
        for _ in range(n):
            env.step(IRSIM_COMMAND)
            _ = env.get_lidar_scan()["ranges"]
        return n

    return run


def sonarq_env_step(world: str, n: int = 100_000, **options: object) -> Callable[[], int]:
    env = sonarq.Env(world, seed=0, **options)
    env.reset()
    actions = np.random.default_rng(0).integers(0, 3, n).tolist()

    def run() -> int:
        for a in actions:
            _, _, failure, _ = env.step(a)
            if failure:
                env.recover()
        return n

    return run


def sonarq_train(world: str, n: int, **options: object) -> Callable[[], int]:
    seed = iter(range(1_000))

    def run() -> int:
        sonarq.train(world=world, steps=n, seed=next(seed), record="off", **options)
        return n

    return run


def range_pool(size: int = 4096) -> np.ndarray:
    """Uniform random sonar ranges in [0, 5] m, as the Rust example draws them."""
    return np.random.default_rng(1).uniform(0.0, 5.0, (size, 8))


def check_numpy_agent(steps: int = 600) -> float:
    """Runs the NumPy step beside ``sonarq.Agent``; the largest difference of Q, weights, traces."""
    rust = sonarq.Agent(n_clusters=30, seed=3)
    ours = NumpyAgent(rust.weights, rust.q)
    pool = range_pool()
    worst = 0.0
    for t in range(steps):
        ranges = pool[t % len(pool)]
        x = coarse_code(ranges)
        assert np.abs(x - sonarq.coarse_code(ranges)).max() < 1e-12, "coarse coding differs"
        if t % FAIL_EVERY == FAIL_EVERY - 1:
            rust.fail(x, -1.0)
            ours.fail(x, -1.0)
        else:
            a_rust, a_ours = rust.step(x, 0.0), ours.step(x, 0.0)
            assert a_rust == a_ours, f"step {t}: sonarq chose {a_rust}, NumPy {a_ours}"
        for name, got, want in [
            ("q", ours.q, rust.q),
            ("weights", ours.weights, rust.weights),
            ("traces", ours.traces, rust.traces),
        ]:
            diff = float(np.abs(got - want).max())
            assert diff < 1e-6, f"step {t}: {name} differs by {diff}"
            worst = max(worst, diff)
    return worst


def agent_loop(agent: sonarq.Agent | NumpyAgent, code: Callable, n: int) -> Callable[[], int]:
    pool = list(range_pool())
    for t in range(20_000):  # warm-up: traces flushed, weights settled
        x = code(pool[t % len(pool)])
        if t % FAIL_EVERY == FAIL_EVERY - 1:
            agent.fail(x, -1.0)
        else:
            agent.step(x, 0.0)
    start = iter(range(20_000, 10**9, n))

    def run() -> int:
        t0 = next(start)
        for t in range(t0, t0 + n):
            x = code(pool[t % len(pool)])
            if t % FAIL_EVERY == FAIL_EVERY - 1:
                agent.fail(x, -1.0)
            else:
                agent.step(x, 0.0)
        return n

    return run


def rust_agent() -> list[float]:
    """``examples/agent_throughput`` (release), thread CPU-time rates."""
    out = subprocess.run(
        [*CARGO_EXAMPLE, "--clusters", "30", "--steps", "2000000", "--repeats", str(REPEATS)],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])["cpu_steps_per_s"]


def cartpole(n: int = 30_000) -> Callable[[], int]:
    env = gymnasium.make("CartPole-v1").unwrapped
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, n).tolist()

    def run() -> int:
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        return n

    return run


def vec_step(envs: int, steps: int, cores: list[float]) -> Callable[[], int]:
    """``VecEnv.step`` at ``envs``; each run appends the cores it kept busy to ``cores``.

    Cores busy = the process's CPU time over the wall clock: 2 on 2 idle cores, about 1 when
    another process holds one of them (then the wall-clock rate says little about rayon's split).
    """
    vec = sonarq.VecEnv(str(ROOT / "worlds/corridor.toml"), envs, seed=0)
    vec.reset()
    actions = np.random.default_rng(0).integers(0, 3, (steps, envs))
    for a in actions[: max(20, 2_000 // envs)]:
        vec.step(a)

    def run() -> int:
        cpu, wall = time.process_time(), time.perf_counter()
        for a in actions:
            vec.step(a)
        cores.append((time.process_time() - cpu) / (time.perf_counter() - wall))
        return envs * steps

    return run


def irsimx(threads: int, batches: list[int]) -> dict | None:
    """``benches/irsimx_batch.py`` in irsim-x's venv (None without it): its JSON."""
    if not IRSIMX_PYTHON.exists():
        return None
    args = ["--threads", str(threads), "--repeats", str(REPEATS), "--batch", *map(str, batches)]
    script = str(ROOT / "benches/irsimx_batch.py")
    out = subprocess.run([str(IRSIMX_PYTHON), script, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def irsimx_rows() -> tuple[dict[str, tuple[str, list[float]]], list[str], str]:
    """irsim-x's rows (1 thread: thread CPU time; 2 threads: wall clock), notes, and its version.

    Without its venv, one row: the stored B = 64 figure, labelled as such.
    """
    one = irsimx(1, [1, 64, 1024])
    if one is None:
        label = "irsim-x C++ batch B = 64: stored figure (issue 17; 1 thread, machine unknown), not measured"
        note = f"irsim-x was not measured: no {IRSIMX_PYTHON} (`make bench-compare` creates it)."
        return {"irsimx64": (label, [IRSIMX_STORED_B64])}, [note], "not installed"
    two = irsimx(2, [64])
    assert two is not None
    rows = {f"irsimx{r['batch']}": (LABELS[f"irsimx{r['batch']}"], r["cpu_steps_per_s"]) for r in one["rows"]}
    rows["irsimx64_omp2"] = (LABELS["irsimx64_omp2"], two["rows"][0]["wall_steps_per_s"])
    walls = ", ".join(
        f"B = {r['batch']}: {statistics.median(r['wall_steps_per_s']):,.0f}" for r in one["rows"]
    )
    hits = ", ".join(f"{r['beams_hitting_a_wall']:.0%}" for r in one["rows"])
    notes = [
        f"irsim-x at 1 thread by the wall clock (the CPU-time rows' check): {walls} env-steps/s. "
        f"Its scans matched a NumPy ray cast on the 20 walls to {one['scan_error_m']:.1e} m; "
        f"beams hitting a wall while timed (B = 1, 64, 1024): {hits}.",
    ]
    return rows, notes, one["irsim_x"]


def machine() -> dict[str, str]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    git = ["git", "describe", "--always", "--dirty"]
    commit = subprocess.run(git, cwd=ROOT, capture_output=True, text=True).stdout.strip() or "unknown"
    return {
        "date (UTC)": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
        "CPU": cpu,
        "cores": str(os.cpu_count()),
        "load average at start (1, 5, 15 min)": ", ".join(f"{v:.2f}" for v in os.getloadavg()),
        "Python": platform.python_version(),
        "NumPy": np.__version__,
        "IR-SIM": irsim.__version__,
        "Gymnasium": gymnasium.__version__,
        "sonarq": f"{sonarq.__version__} (commit {commit})",
        "rustc": rustc,
    }


def main() -> None:
    info = machine()
    print(json.dumps(info, indent=1), flush=True)
    worst = check_numpy_agent()
    print(f"NumPy step matches sonarq.Agent (max abs diff {worst:.1e})", flush=True)
    corridor = str(ROOT / "worlds/corridor.toml")
    with tempfile.TemporaryDirectory() as tmp:
        toml_path, yaml_path = write_worlds(Path(tmp))
        disc = {"robot": "disc", "sonar_rays": 1}
        wall, process = time.perf_counter, time.process_time
        plan: list[tuple[str, Callable[[], list[float]]]] = [
            ("irsim", lambda: rate(irsim_step(yaml_path))),
            ("env", lambda: rate(sonarq_env_step(str(toml_path), **disc))),
            ("env_default", lambda: rate(sonarq_env_step(corridor))),
            ("train_disc", lambda: rate(sonarq_train(str(toml_path), 300_000, **disc), process)),
            ("train_default", lambda: rate(sonarq_train(corridor, 200_000), process)),
            ("numpy", lambda: rate(agent_loop(NumpyAgent.random(), coarse_code, 20_000))),
            ("agent_py", lambda: rate(agent_loop(sonarq.Agent(n_clusters=30), sonarq.coarse_code, 100_000))),
            ("agent_rust", rust_agent),
            ("cartpole", lambda: rate(cartpole())),
        ]
        cores: dict[int, list[float]] = {1: [], 64: [], 1024: []}
        batches: list[tuple[str, Callable[[], list[float]]]] = [
            ("vec1", lambda: rate(vec_step(1, 20_000, cores[1]), wall)),
            ("vec64", lambda: rate(vec_step(64, 1_000, cores[64]), wall)),
            ("vec1024", lambda: rate(vec_step(1024, 100, cores[1024]), wall)),
        ]
        rows: dict[str, tuple[str, list[float]]] = {}

        def record(key: str, label: str, rates: list[float]) -> None:
            rows[key] = (label, rates)
            print(f"{label}: median {statistics.median(rates):,.0f} steps/s", flush=True)

        for key, measure in plan:
            record(key, LABELS[key], measure())
        irsimx_measured, notes, info["irsim-x"] = irsimx_rows()
        for key, (label, rates) in irsimx_measured.items():
            record(key, label, rates)
        for key, measure in batches:
            record(key, LABELS[key], measure())
        busy = ", ".join(f"n = {n}: {statistics.median(c):.2f}" for n, c in cores.items())
        notes.append(
            f"`VecEnv`'s process kept this many of the {os.cpu_count()} cores busy (median): {busy}."
        )
    info["load average at end (1, 5, 15 min)"] = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    write_results(info, rows, worst, notes)


def write_results(
    info: dict[str, str], rows: dict[str, tuple[str, list[float]]], worst: float, notes: list[str]
) -> None:
    med = {k: statistics.median(r) for k, (_, r) in rows.items()}
    lines = [
        "# sonarq against IR-SIM, irsim-x and NumPy",
        "",
        "Written by `make bench-compare` (`benches/compare.py`); one run, every figure the median of "
        f"{REPEATS} repetitions. Single-threaded rows are timed by the thread's CPU time (`sonarq.train`, "
        "whose loop runs on a worker thread, by the process's), `VecEnv` and irsim-x on 2 threads by "
        "the wall clock. The corridor: 20 walls, 1.5 m wide, a 9-leg staircase (see the script). "
        f"The NumPy step was checked against `sonarq.Agent` first (max abs diff {worst:.1e}).",
        "",
        "| machine | |",
        "|---|---|",
        *[f"| {k} | {v} |" for k, v in info.items()],
        "",
        "| what | steps/s (median) | min to max | vs IR-SIM | vs NumPy |",
        "|---|---:|---:|---:|---:|",
    ]
    for key, (label, rates) in rows.items():
        vs_irsim = f"{med[key] / med['irsim']:,.0f}x" if key.startswith(("env", "train")) else ""
        vs_numpy = f"{med[key] / med['numpy']:,.0f}x" if key.startswith("agent") else ""
        measured = info["irsim-x"] != "not installed" or not key.startswith("irsimx")
        spread = f"{min(rates):,.0f} to {max(rates):,.0f}" if measured else "stored"
        lines.append(f"| {label} | {med[key]:,.0f} | {spread} | {vs_irsim} | {vs_numpy} |")
    lines += ["", *notes]
    targets = [
        ("`Env.step` from Python ≥ 100x IR-SIM", med["env"] / med["irsim"], 100, "x"),
        ("`Env.step` from Python, defaults ≥ 1x CartPole-v1", med["env_default"] / med["cartpole"], 1, "x"),
        ("fused Rust loop (`sonarq.train`) ≥ 500x IR-SIM", med["train_disc"] / med["irsim"], 500, "x"),
        ("agent update (Rust) ≥ 100x NumPy", med["agent_rust"] / med["numpy"], 100, "x"),
        ("train loop, default cones, one core ≥ 150k steps/s", med["train_default"], 150_000, " steps/s"),
        ("`VecEnv` n = 64 ≥ 640k env-steps/s on 2 cores", med["vec64"], 640_000, " steps/s"),
        (
            "`VecEnv` n = 64 ≥ 2x irsim-x batch B = 64 (1 thread"
            + ("" if info["irsim-x"] != "not installed" else "; stored figure, machine unknown")
            + ")",
            med["vec64"] / med["irsimx64"],
            2,
            "x",
        ),
    ]
    lines += ["", "| target | measured | met |", "|---|---:|---|"]
    for name, value, goal, unit in targets:
        verdict = "yes" if value >= goal else f"no ({value / goal:.0%} of it)"
        lines.append(f"| {name} | {value:,.1f}{unit} | {verdict} |")
    text = "\n".join(lines) + "\n"
    results = ROOT / "benches/RESULTS.md"
    # The real-map figures (criterion `train_loop_world`, written by hand) are kept below.
    kept = ""
    if results.exists() and REAL_MAPS_MARKER in results.read_text():
        old = results.read_text()
        kept = old[old.index(REAL_MAPS_MARKER) :]
    results.write_text(text + kept)
    print(text)


if __name__ == "__main__":
    main()
