"""irsim-x's C++ batch (``irsim.make(yaml, batch_size=B)``) on the 20-wall corridor; prints JSON.

Runs in its own venv (``.venv-compare-x``: irsim-x's module is also named ``irsim``, so it cannot
share ``.venv-compare`` with ir-sim); ``compare.py`` calls it in a subprocess. The corridor comes
from ``corridor20.py``, the same description ``compare.py`` builds its worlds from.

irsim-x's ``BatchEnvBase`` reads only the robot and its lidar from the YAML; the 20 walls are
added with ``add_obstacle`` as linestrings, which its lidar casts against one by one (no spatial
grid is built for linestrings) and its collision check tests against every step. Before timing,
the first scans of robot 0 are checked against a NumPy ray cast on the same walls, and during
timing the share of beams that hit a wall (range below the maximum) is counted, so a world without
walls cannot pass for a fast one.

All B robots start at the corridor's start pose and get the fixed command (v, w) of
``corridor20.COMMAND`` every step (irsim-x's batch action is ``vx, vy, omega`` per robot); the
8-beam scan (``get_lidar_scan()``, B x 8) is read after every step. ``--threads`` sets
``OMP_NUM_THREADS`` (irsim-x is built with OpenMP when the compiler has it): with 1 the work runs
on the calling thread and the thread's CPU time is the rate's clock, checked against the wall
clock; with more only the wall clock means anything.

Run: ``.venv-compare-x/bin/python benches/irsimx_batch.py --batch 1 64 1024 --repeats 5``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")  # irsim imports matplotlib; never open a window
sys.path.insert(0, str(Path(__file__).resolve().parent))
from corridor20 import COMMAND, LIDAR_ANGLE_RANGE_RAD, LIDAR_BEAMS, MAX_RANGE_M, corridor_segments, irsim_yaml

ENV_STEPS_PER_REPEAT = 320_000
MAX_BATCH_STEPS = 20_000
WARM_UP_STEPS = 200
CHECKED_STEPS = 50


def numpy_scan(pose: tuple[float, float, float]) -> list[float]:
    """The lidar's 8 ranges from ``pose`` against the corridor's walls, by plain ray casting."""
    import numpy as np

    x, y, theta = pose
    ranges = []
    for angle in np.linspace(-LIDAR_ANGLE_RANGE_RAD / 2, LIDAR_ANGLE_RANGE_RAD / 2, LIDAR_BEAMS):
        d = np.array([np.cos(theta + angle), np.sin(theta + angle)])
        best = MAX_RANGE_M
        for a, b in corridor_segments():
            a, b = np.array(a), np.array(b)
            e = b - a
            denom = d[0] * e[1] - d[1] * e[0]
            if abs(denom) < 1e-12:
                continue
            w = a - np.array([x, y])
            t = (w[0] * e[1] - w[1] * e[0]) / denom  # along the ray
            s = (w[0] * d[1] - w[1] * d[0]) / denom  # along the wall, 0 to 1
            if t >= 0 and 0 <= s <= 1:
                best = min(best, t)
        ranges.append(float(best))
    return ranges


def make_env(yaml_path: Path, batch: int):
    """irsim-x's batch env with the corridor's 20 walls added."""
    import irsim
    from irsim.env.batch_env_base import BatchEnvBase

    # irsim.make returns the per-robot EnvBase for batch_size 1; the batch build is asked for then.
    env = irsim.make(str(yaml_path), batch_size=batch) if batch > 1 else BatchEnvBase(str(yaml_path), 1)
    assert isinstance(env, BatchEnvBase), type(env)
    for a, b in corridor_segments():
        env.add_obstacle({"type": "linestring", "x": 0, "y": 0, "vertices": [list(a), list(b)]})
    return env


def check_scans(yaml_path: Path) -> float:
    """Steps a 2-robot batch and compares robot 0's scans with ``numpy_scan``; the largest error."""
    import numpy as np

    env = make_env(yaml_path, 2)
    action = np.tile(np.array([COMMAND[0], 0.0, COMMAND[1]], dtype=np.float32), (2, 1))
    worst = 0.0
    for _ in range(CHECKED_STEPS):
        env.step(action)
        pose = tuple(float(v) for v in env.get_robot_state()[0, :, 0])
        got = env.get_lidar_scan()[0]
        worst = max(worst, float(np.abs(got - np.array(numpy_scan(pose))).max()))
    assert worst < 1e-3, f"irsim-x's scan differs from the NumPy ray cast by {worst} m"
    assert not env.batch_cpp.collisions.any(), "the fixed command's circle hits a wall"
    return worst


def measure(yaml_path: Path, batch: int, repeats: int) -> dict[str, object]:
    """Env-steps/s of ``repeats`` runs at batch size ``batch``, by thread CPU time and wall clock."""
    import numpy as np

    env = make_env(yaml_path, batch)
    action = np.tile(np.array([COMMAND[0], 0.0, COMMAND[1]], dtype=np.float32), (batch, 1))
    for _ in range(WARM_UP_STEPS):
        env.step(action)
        env.get_lidar_scan()
    steps = min(MAX_BATCH_STEPS, max(WARM_UP_STEPS, ENV_STEPS_PER_REPEAT // batch))
    cpu, wall = [], []
    hits = beams = 0
    for _ in range(repeats):
        hits_here = 0
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(steps):
            env.step(action)
            scan = env.get_lidar_scan()
            hits_here += int((scan < MAX_RANGE_M).sum())
        c1, w1 = time.thread_time(), time.perf_counter()
        cpu.append(batch * steps / (c1 - c0))
        wall.append(batch * steps / (w1 - w0))
        hits += hits_here
        beams += steps * scan.size
    assert scan.shape == (batch, LIDAR_BEAMS), scan.shape
    assert hits > 0, "every beam came back at the maximum range: no walls in the world"
    return {
        "batch": batch,
        "batch_steps_per_repeat": steps,
        "cpu_steps_per_s": cpu,
        "wall_steps_per_s": wall,
        "beams_hitting_a_wall": hits / beams,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, nargs="+", default=[64], help="batch sizes B")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS")
    args = parser.parse_args()
    # Before irsim-x's extension (and with it libgomp) loads.
    os.environ["OMP_NUM_THREADS"] = str(args.threads)
    import irsim

    with tempfile.TemporaryDirectory() as tmp:
        yaml_path = Path(tmp) / "corridor20_batch.yaml"
        yaml_path.write_text(irsim_yaml(batch=True))
        scan_error = check_scans(yaml_path)
        rows = [measure(yaml_path, b, args.repeats) for b in args.batch]
    print(
        json.dumps(
            {
                "irsim_x": irsim.__version__,
                "omp_threads": args.threads,
                "scan_error_m": scan_error,
                "rows": rows,
            }
        )
    )


if __name__ == "__main__":
    main()
