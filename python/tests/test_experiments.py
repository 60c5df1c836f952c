"""Every experiment script (experiments/) runs on a tiny budget and writes outputs that parse,
so none of them rots (issue 9). The figures need matplotlib (the ``experiments`` extra)."""

from __future__ import annotations

import importlib.util
import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
PNG = b"\x89PNG\r\n\x1a\n"

sys.path.insert(0, str(EXPERIMENTS))
import common  # noqa: E402


def run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, str(EXPERIMENTS / script), "--budget", "tiny", "--runner", "pool", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)


def test_make_results_runs_every_script_and_writes_the_page(tmp_path: Path) -> None:
    out, page = tmp_path / "results", tmp_path / "RESULTS.md"
    done = run("make_results.py", "--out", str(out), "--results", str(page), "--runs", str(tmp_path / "runs"))
    assert done.returncode == 0, done.stderr
    for script in ["paper_setting.py", "learning_curves.py", "sensitivity.py"]:
        assert script in done.stderr, f"make_results did not run {script}"
    curves = json.loads((out / "learning_curves.json").read_text())
    labels = [r["label"] for r in curves["learners"]]
    assert any(x.startswith("grid") for x in labels) and any(x.startswith("linear") for x in labels)
    for r in curves["learners"]:
        assert len(r["seeds"]) == common.BUDGETS["tiny"].seeds
        assert len(r["curves"]["failures_per_100m"]["mean"]) == len(r["steps"]) > 0
    paper = json.loads((out / "paper_setting.json").read_text())
    assert {r["clusters"] for r in paper["runs"]} == {20, 30}
    sens = json.loads((out / "sensitivity.json").read_text())
    assert set(sens["sweeps"]) == {"n_clusters", "lam", "eta", "alpha"}
    figures = ["learning_curves.png", "sensitivity.png", *[r["figure"] for r in paper["runs"]]]
    for name in figures:
        assert (out / name).read_bytes().startswith(PNG), name
    text = page.read_text()
    for name in figures:
        assert f"results/{name}" in text, f"RESULTS.md does not show {name}"
    assert "Kohonen agent" in text and "| grid 3^8 greedy |" in text
    assert not (out / "runs").exists(), "run folders go to --runs, not among the figures"


def test_a_script_alone_writes_its_outputs(tmp_path: Path) -> None:
    done = run("learning_curves.py", "--out", str(tmp_path), "--workers", "1", "--runner", "auto")
    assert done.returncode == 0, done.stderr
    if importlib.util.find_spec("ray") is None:
        assert "local process pool" in done.stderr, done.stderr
    assert (tmp_path / "learning_curves.md").read_text().count("\n") >= 7
    assert (tmp_path / "runs" / "learning_curves").is_dir()


def test_ray_without_ray_installed_is_a_clear_error(tmp_path: Path) -> None:
    if importlib.util.find_spec("ray") is not None:
        pytest.skip("Ray is installed")
    done = run("sensitivity.py", "--out", str(tmp_path), "--address", "127.0.0.1:6379")
    assert done.returncode != 0
    assert 'pip install "sonarq[sweep]"' in done.stderr, done.stderr


def test_sb3_baselines_without_sb3_says_so_and_succeeds(tmp_path: Path) -> None:
    if importlib.util.find_spec("stable_baselines3") is not None:
        pytest.skip("Stable-Baselines3 is installed; the DQN and PPO runs are too slow for the suite")
    done = run("sb3_baselines.py", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert 'pip install "sonarq[sb3]"' in done.stderr, done.stderr
    assert not list(tmp_path.iterdir()), "nothing is written when SB3 is missing"


def test_sb3_on_goal_v0_without_sb3_says_so_and_its_section_reads_the_numbers(tmp_path: Path) -> None:
    import sb3_goal

    if importlib.util.find_spec("stable_baselines3") is None:
        cmd = [sys.executable, str(EXPERIMENTS / "sb3_goal.py"), "--out", str(tmp_path)]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr
        assert 'pip install "sonarq[sb3]"' in done.stderr, done.stderr
        assert not list(tmp_path.iterdir()), "nothing is written when SB3 is missing"
    assert sb3_goal.results_section(tmp_path / "none") == ""
    assert sb3_goal.training_worlds() == ["office", "l_corridor", "gen:hall:0", "gen:hall:1", "gen:hall:2"]
    run_of = {"train_steps": 100, "train_cpu_s": 1.0, "eval": {}}
    runs = [
        {
            **run_of,
            "algorithm": "ppo",
            "seed": 0,
            "success_rate": 0.95,
            "failures_per_goal": 0.05,
            "spl": 0.9,
        },
        {**run_of, "algorithm": "dqn", "seed": 0, "success_rate": 0.25, "failures_per_goal": 3.0, "spl": 0.1},
    ]
    budget = {"train_steps": 100, "eval_steps": 10, "seeds": 1}
    (tmp_path / "sb3_goal.json").write_text(json.dumps({"budget": budget, "runs": runs}))
    text = sb3_goal.results_section(tmp_path)
    assert "| PPO | 0.950" in text and "| 1/1 |" in text and "| DQN | 0.250" in text and "| 0/1 |" in text


def test_results_page_keeps_the_sb3_table_only_when_its_outputs_exist(tmp_path: Path) -> None:
    import sb3_baselines as sb3

    assert sb3.results_section(tmp_path, "results") == ""
    groups = []
    for learner, fail, cpu in [("kohonen", 9.0, 0.1), ("dqn", 1.0, 30.0), ("ppo", 9.5, 40.0)]:
        rows = [
            {
                "seed": s,
                "train_steps": 100,
                "train_cpu_s": cpu + s,
                "eval": {"failures_per_100m": fail + 0.1 * s, "coverage": 0.5 - 0.1 * s},
            }
            for s in range(2)
        ]
        groups.append({"world": "corridor", "learner": learner, **sb3.aggregate(rows)})
    assert groups[1]["failures_per_100m"][2] == 1.1 and groups[1]["coverage"][2] == 0.4
    assert groups[1]["circling_seeds"] == 0
    (tmp_path / "sb3_baselines.md").write_text(sb3.table(groups, 50))
    common.write_json(
        tmp_path / "sb3_baselines.json", {"eval_steps": 50, "coverage_cell_m": 0.5, "groups": groups}
    )
    text = sb3.results_section(tmp_path, "results")
    assert "| corridor | DQN (SB3 defaults, MLP) | 100 |" in text and "| 0/2 |" in text
    assert "DQN 1.05 ± " in text and "it fails **less** than the Kohonen agent" in text
    assert "PPO 9.55 ± " in text and "the failure intervals overlap" in text
    assert "(results/sb3_baselines.json)" in text and text.endswith("\n\n")


def test_steps_to_criterion_needs_the_whole_span() -> None:
    w = [
        {"end_step": float(i + 1) * 10, "distance_m": 50.0, "failures": f} for i, f in enumerate([9, 1, 0, 0])
    ]
    # m/failure over 2 windows: 100/10, 100/1, 100/max(0, 1): first >= 100 at step 30
    assert common.steps_to_criterion(w, 100.0, 2) == 30.0
    assert common.steps_to_criterion(w, 101.0, 2) is None
    assert common.steps_to_criterion(w, 50.0, 1) == 20.0


def test_mean_ci_is_the_t_interval() -> None:
    m, h = common.mean_ci([1.0, 2.0, 3.0])
    # sd = 1, t(2) = 4.303, n = 3
    assert m == 2.0 and abs(h - 4.303 / 3**0.5) < 1e-9
    assert common.mean_ci([5.0]) == (5.0, 0.0)


def test_help_gives_the_whole_description_and_the_example() -> None:
    done = subprocess.run(
        [sys.executable, str(EXPERIMENTS / "learning_curves.py"), "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "metres per failure and coverage against policy steps" in " ".join(done.stdout.split()), (
        done.stdout
    )
    assert "python experiments/learning_curves.py --budget full" in done.stdout


def test_a_missing_figure_library_fails_before_the_sweep(tmp_path: Path) -> None:
    script = EXPERIMENTS / "learning_curves.py"
    code = (
        "import runpy, sys; sys.modules['matplotlib'] = None; "
        f"sys.argv = [{str(script)!r}, '--budget', 'tiny', '--runner', 'pool', '--out', {str(tmp_path)!r}]; "
        f"sys.path.insert(0, {str(EXPERIMENTS)!r}); runpy.run_path({str(script)!r}, run_name='__main__')"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode != 0 and "matplotlib" in done.stderr, done.stderr
    assert not (tmp_path / "runs").exists(), "nothing ran"


def test_an_unreachable_ray_address_fails_fast() -> None:
    sys.path.insert(0, str(EXPERIMENTS))
    import common

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    started = time.monotonic()
    with pytest.raises(SystemExit, match="no Ray cluster answers"):
        common.check_reachable(f"127.0.0.1:{port}", timeout_s=2.0)
    assert time.monotonic() - started < 10
    with pytest.raises(SystemExit, match="HOST:PORT"):
        common.check_reachable("nowhere")


def test_goal_seeking_runs_tiny_and_its_section_reads_the_numbers(tmp_path: Path) -> None:
    cmd = [sys.executable, str(EXPERIMENTS / "goal_seeking.py"), "--budget", "tiny", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)
    assert done.returncode == 0, done.stderr
    import goal_seeking

    data = json.loads((tmp_path / "goal_seeking.json").read_text())
    assert {r["variant"] for r in data["runs"]} == set(goal_seeking.VARIANTS)
    for r in data["runs"]:
        assert set(r["eval"]) == set(goal_seeking.EVAL_WORLDS)
        assert 0.0 <= r["spl"] <= r["success_rate"] + 1e-12 <= 1.0 + 1e-12, r
    text = goal_seeking.results_section(tmp_path, "results")
    assert text.startswith("## 6. Goal seeking") and text.endswith("\n\n")
    assert "seeds on target coded" in text and "| pillar_hall |" in text
    assert goal_seeking.results_section(tmp_path / "none", "results") == ""


def test_the_movers_experiment_writes_every_group(tmp_path: Path) -> None:
    done = run("movers.py", "--out", str(tmp_path), "--workers", "2")
    assert done.returncode == 0, done.stderr
    groups = json.loads((tmp_path / "movers.json").read_text())["groups"]
    assert len(groups) == 8, "2 agents x 2 worlds x movers on/off"
    for label, g in groups.items():
        assert len(g["runs"]) == common.BUDGETS["tiny"].seeds, label
        if label.endswith("/static"):
            assert all(r["mover_collisions"] == 0 for r in g["runs"]), label
    assert "| paper | corridor | movers |" in (tmp_path / "movers.md").read_text()


def test_the_robots_experiment_compares_one_robot_with_two(tmp_path: Path) -> None:
    cmd = [sys.executable, str(EXPERIMENTS / "robots.py"), "--budget", "tiny", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    import robots

    data = json.loads((tmp_path / "robots.json").read_text())
    assert sorted(len(r["per_robot"]) for r in data["runs"]) == [1, 1, 2, 2]
    text = robots.results_section(tmp_path)
    assert text.startswith("### A second robot") and "| two robots: robot 1 |" in text
    assert robots.results_section(tmp_path / "none") == ""
