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
