"""sonarq.train: the Rust loop from Python, its summary and outputs."""

from __future__ import annotations

import json

import pytest
import sonarq


def test_train_returns_the_cli_summary_and_writes_outputs(tmp_path) -> None:
    out = tmp_path / "run"
    summary = sonarq.train(
        world="corridor", steps=2000, seed=1, out=out, agent={"n_clusters": 20}, window=500
    )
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
    with pytest.raises(ValueError, match=r"agent\.n_clusters"):
        sonarq.train(world="corridor", steps=10, agent={"n_clusters": 0})
    with pytest.raises(ValueError, match="steps"):
        sonarq.train(world="corridor", steps=0)
    with pytest.raises(FileNotFoundError):
        sonarq.train(world="/no/such.toml", steps=10)


def test_train_passes_the_learner_and_its_keywords_through(tmp_path) -> None:
    out = tmp_path / "grid"
    summary = sonarq.train(world="corridor", steps=1000, seed=2, out=out, learner="grid", grid={"bins": 2})
    assert summary["learner"] == "grid" and summary["states"] == 2**8 and summary["clusters"] is None
    checkpoint = json.loads((out / "agent.json").read_text())
    assert (checkpoint["format"], checkpoint["learner"], checkpoint["grid"]["bins"]) == (
        "sonarq-learner",
        "grid",
        2,
    )
    lin = sonarq.train(
        world="corridor",
        steps=500,
        learner="linear",
        linear={"tilings": 2, "tiles": 3, "traces": "accumulating"},
    )
    assert lin["learner"] == "linear" and lin["states"] == 8 * 2 * 4 + 7 * 2 * 16
    assert sonarq.train(world="corridor", steps=500)["learner"] == "kohonen"
    with pytest.raises(ValueError, match="dqn"):
        sonarq.train(world="corridor", steps=10, learner="dqn")
    with pytest.raises(ValueError, match="traces"):
        sonarq.train(world="corridor", steps=10, learner="linear", linear={"traces": "dutch"})
    with pytest.raises(ValueError, match=r"grid\.bins"):
        sonarq.train(world="corridor", steps=10, learner="grid", grid={"bins": 0})


def test_a_world_built_in_python_trains_exactly_as_its_file(repo) -> None:
    text = (repo / "worlds" / "ring.toml").read_text()
    built = sonarq.World.from_toml(text, source="my ring")
    from_file = sonarq.train(world=repo / "worlds" / "ring.toml", steps=1500, seed=4)
    from_value = sonarq.train(world=built, steps=1500, seed=4)
    for key in ["failures", "distance_m", "coverage", "collisions", "recovery_moves"]:
        assert from_value[key] == from_file[key], key
    assert from_value["world_source"] == "my ring"


def test_an_out_folder_with_an_earlier_run_needs_overwrite(tmp_path) -> None:
    out = tmp_path / "run"
    sonarq.train(world="corridor", steps=300, out=out)
    with pytest.raises(FileExistsError, match="overwrite"):
        sonarq.train(world="corridor", steps=300, out=out)
    summary = sonarq.train(world="corridor", steps=400, out=out, overwrite=True, record={"every": 0})
    assert summary["steps"] == 400 and not (out / "run.mcap").exists()


def test_config_shows_the_effective_keys_and_flat_keywords_warn() -> None:
    defaults = sonarq.config()
    assert defaults["agent"]["n_clusters"] == 30 and defaults["env"]["sonar"]["rays"] == 5
    assert sonarq.config(agent={"eta": 0.02})["agent"]["eta"] == 0.02
    with pytest.warns(DeprecationWarning, match=r"agent\.n_clusters"):
        summary = sonarq.train(world="corridor", steps=300, n_clusters=12)
    assert summary["clusters"] == 12
    with pytest.raises(ValueError, match=r"agent\.n_clusters"):
        sonarq.train(world="corridor", steps=10, agent={"n_clusters": 2**70})


def test_train_over_several_worlds_given_as_values_and_names(repo) -> None:
    ring = sonarq.World.load(repo / "worlds" / "ring.toml")
    summary = sonarq.train(world=["corridor", ring], steps=2000, worlds={"switch_every": 400})
    assert [w["steps"] for w in summary["worlds"]] == [1200, 800]
    assert summary["worlds"][1]["source"] == ring.source
    with pytest.raises(ValueError, match="empty"):
        sonarq.train(world=[], steps=10)


def test_the_wander_preset_is_a_base_layer_from_python() -> None:
    shown = sonarq.config(preset="wander", agent={"gamma": 0.9})
    assert shown["agent"]["n_actions"] == 4 and shown["coding"]["scale"] == "log"
    assert shown["agent"]["gamma"] == 0.9, "keywords override the preset"
    with pytest.raises(ValueError, match="wander"):
        sonarq.config(preset="fast")
    with pytest.raises(TypeError, match="preset"):
        sonarq.config(preset=3)


def test_evaluate_runs_a_trained_agent_greedily_as_the_eval_command(tmp_path) -> None:
    run = tmp_path / "run"
    sonarq.train(world="office", preset="wander", steps=2000, seed=3, out=run, record={"every": 0})
    kw = {"world": "office", "steps": 500, "record": {"every": 0}}
    by_path = sonarq.evaluate(agent=run / "agent.json", config=run / "config.toml", **kw)
    by_object = sonarq.evaluate(agent=sonarq.Agent.load(run / "agent.json"), preset="wander", **kw)
    assert by_path["mode"] == "eval" and by_path["policy"] == "greedy"
    for key in ["failures", "distance_m", "visited_cells"]:
        assert by_path[key] == by_object[key], f"{key}: the same greedy run, however the agent came"
    with pytest.raises(ValueError, match=r"agent\.n_clusters"):
        sonarq.evaluate(agent=run / "agent.json", config={"agent": {"n_clusters": 5}}, **kw)
