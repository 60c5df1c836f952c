"""sonarq.train: the Rust loop from Python, its summary and outputs."""

from __future__ import annotations

import json

import pytest
import sonarq


def test_train_returns_the_cli_summary_and_writes_outputs(tmp_path) -> None:
    out = tmp_path / "run"
    summary = sonarq.train(world="corridor", steps=2000, seed=1, out=out, n_clusters=20, window=500)
    assert summary["steps"] == 2000 and summary["clusters"] == 20 and summary["seed"] == 1
    for f in ["agent.json", "metrics.csv", "summary.json", "trajectory.png", "learning.png", "run.mcap"]:
        assert (out / f).stat().st_size > 0, f
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["failures"] == summary["failures"]
    agent = sonarq.Agent.load(out / "agent.json")
    assert agent.config["n_clusters"] == 20


def test_train_is_deterministic_without_outputs() -> None:
    a = sonarq.train(world="ring", steps=1500, seed=4)
    b = sonarq.train(world="ring", steps=1500, seed=4)
    for key in ["failures", "distance_m", "coverage", "collisions"]:
        assert a[key] == b[key]


def test_train_rejects_bad_keywords() -> None:
    with pytest.raises(TypeError, match="colour"):
        sonarq.train(world="corridor", steps=10, colour=1)
    with pytest.raises(ValueError, match="n_clusters"):
        sonarq.train(world="corridor", steps=10, n_clusters=0)
    with pytest.raises(ValueError, match="steps"):
        sonarq.train(world="corridor", steps=0)
    with pytest.raises(FileNotFoundError):
        sonarq.train(world="/no/such.toml", steps=10)


def test_train_passes_the_learner_and_its_keywords_through(tmp_path) -> None:
    out = tmp_path / "grid"
    summary = sonarq.train(world="corridor", steps=1000, seed=2, out=out, learner="grid", bins=2)
    assert summary["learner"] == "grid" and summary["states"] == 2**8 and summary["clusters"] is None
    checkpoint = json.loads((out / "agent.json").read_text())
    assert (checkpoint["format"], checkpoint["learner"], checkpoint["grid"]["bins"]) == (
        "sonarq-learner",
        "grid",
        2,
    )
    lin = sonarq.train(
        world="corridor", steps=500, learner="linear", tilings=2, tiles=3, traces="accumulating"
    )
    assert lin["learner"] == "linear" and lin["states"] == 8 * 2 * 4 + 7 * 2 * 16
    assert sonarq.train(world="corridor", steps=500)["learner"] == "kohonen"
    with pytest.raises(ValueError, match="dqn"):
        sonarq.train(world="corridor", steps=10, learner="dqn")
    with pytest.raises(ValueError, match="traces"):
        sonarq.train(world="corridor", steps=10, learner="linear", traces="dutch")
    with pytest.raises(ValueError, match=r"grid\.bins"):
        sonarq.train(world="corridor", steps=10, learner="grid", bins=0)
