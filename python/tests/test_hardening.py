"""Hostile input from Python (issue 16): huge sizes for every key that allocates, writers against
FIFOs, devices, folders and symlinks, two runs into one folder, device paths for every reader. No
case may panic, abort or grow without bound: each is a ValueError, TypeError or OSError naming
the problem, or works."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import numpy as np
import pytest
import sonarq
from hypothesis import given, settings
from hypothesis import strategies as st

HUGE = [2**31, 2**32, 2**53 + 1, 2**62, 2**63 - 1, 2**63, 2**64 - 1, 2**64, 2**70, 10**12, 10**30]

# Every config key that sizes an allocation, and where it lives.
SIZE_KEYS = {
    "agent.n_clusters": {"agent": "n_clusters"},
    "agent.n_inputs": {"agent": "n_inputs"},
    "agent.n_actions": {"agent": "n_actions"},
    "grid.bins": {"grid": "bins"},
    "linear.tilings": {"linear": "tilings"},
    "linear.tiles": {"linear": "tiles"},
    "grow.max_clusters": {"grow": "max_clusters"},
}
LEARNER_OF = {"grid": "grid", "linear": "linear", "grow": "grow", "agent": "kohonen"}


def agent_keywords(key: str, value: int) -> dict[str, object]:
    table, leaf = key.split(".")
    return {"learner": LEARNER_OF[table], table: {leaf: value}}


@pytest.mark.parametrize("key", sorted(SIZE_KEYS))
@settings(max_examples=40, deadline=None)
@given(value=st.one_of(st.sampled_from(HUGE), st.integers(-(2**70), 2**70)))
def test_a_huge_size_is_a_clear_error_never_a_panic(key: str, value: int) -> None:
    try:
        agent = sonarq.Agent(**agent_keywords(key, value))
    except (ValueError, TypeError) as e:
        message = str(e)
        assert key in message or "limit" in message or "budget" in message, message
        return
    assert agent.n_states > 0, "a value that fits builds a working learner"


@pytest.mark.parametrize("value", HUGE)
def test_huge_sizes_through_train_env_and_vec_env(value: int) -> None:
    with pytest.raises((ValueError, TypeError)):
        sonarq.train(world="corridor", steps=10, agent={"n_clusters": value})
    with pytest.raises((ValueError, TypeError)):
        sonarq.Env("corridor", env={"sonar": {"rays": value}})
    with pytest.raises((ValueError, OverflowError, TypeError)):
        sonarq.VecEnv("corridor", value)


def test_vec_env_size_names_its_limit() -> None:
    with pytest.raises(ValueError, match=r"limit|at most"):
        sonarq.VecEnv("corridor", 2**40)


def fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


def test_agent_save_never_replaces_a_non_regular_file(tmp_path) -> None:
    agent = sonarq.Agent()
    pipe = fifo(tmp_path / "agent.json")
    with pytest.raises(OSError, match="FIFO"):
        agent.save(pipe)
    assert pipe.is_fifo()
    folder = tmp_path / "dir.json"
    folder.mkdir()
    with pytest.raises(OSError, match="directory"):
        agent.save(folder)
    with pytest.raises(OSError, match="device"):
        agent.save("/dev/null")
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real.name)
    agent.save(link)
    assert link.is_symlink(), "written through, the link kept"
    np.testing.assert_array_equal(sonarq.Agent.load(real).weights, agent.weights)


def test_readers_refuse_devices_fifos_and_folders_without_blocking(tmp_path) -> None:
    pipe = fifo(tmp_path / "agent.json")
    with pytest.raises(OSError, match="FIFO"):
        sonarq.Agent.load(pipe)
    with pytest.raises(OSError):
        sonarq.Agent.load("/dev/zero")
    with pytest.raises(OSError):
        sonarq.Agent.load(tmp_path)
    config = fifo(tmp_path / "config.toml")
    with pytest.raises(OSError, match="FIFO"):
        sonarq.config(config=config)
    with pytest.raises(OSError):
        sonarq.config(config="/dev/zero")
    garbage = tmp_path / "bad.json"
    garbage.write_bytes(b"\xff\xfe{not json")
    with pytest.raises(ValueError, match="checkpoint"):
        sonarq.Agent.load(garbage)


def test_two_runs_into_one_folder_one_fails_at_once(tmp_path) -> None:
    out = tmp_path / "run"
    errors: list[BaseException] = []
    results: list[dict[str, object]] = []

    def run(steps: int) -> None:
        try:
            results.append(sonarq.train(world="corridor", steps=steps, out=out, overwrite=True))
        except OSError as e:
            errors.append(e)

    threads = [threading.Thread(target=run, args=(n,)) for n in (150_000, 150_001)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) + len(errors) == 2
    for e in errors:
        assert "another sonarq run" in str(e), e
    assert results, "one run completes"
    summary = (out / "summary.json").read_text()
    assert f'"steps": {results[0]["steps"]}' in summary, "the folder holds one run's files"
