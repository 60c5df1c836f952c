"""sonarq.Agent: the API contract, DESIGN.md's update order, errors and checkpoints."""

from __future__ import annotations

import contextlib
import json
import math

import numpy as np
import pytest
import sonarq
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import ReferenceAgent


def test_defaults_are_the_papers() -> None:
    agent = sonarq.Agent()
    c = agent.config
    assert (c["n_clusters"], c["n_inputs"], c["n_actions"]) == (30, 8, 3)
    assert (c["eta"], c["alpha"], c["gamma"], c["lam"]) == (0.01, 0.05, 0.99, 0.05)
    assert c["policy"] == "greedy" and c["bootstrap_on_failure"] is False
    assert agent.weights.shape == (30, 8) and agent.q.shape == (30, 3) and agent.traces.shape == (30, 3)
    assert agent.weights.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(agent.weights, axis=1), 1.0, atol=1e-12)
    assert np.all(np.abs(agent.q) <= 0.1)
    assert not agent.traces.any()


def test_arrays_are_copies() -> None:
    agent = sonarq.Agent()
    w = agent.weights
    w[:] = 0.0
    assert np.linalg.norm(agent.weights[0]) == pytest.approx(1.0)


@pytest.mark.parametrize("bootstrap", [False, True])
@pytest.mark.parametrize("policy_seed", [0, 1, 2])
def test_tracks_an_independent_numpy_implementation(bootstrap: bool, policy_seed: int) -> None:
    agent = sonarq.Agent(n_clusters=20, seed=policy_seed, bootstrap_on_failure=bootstrap, lam=0.3)
    ref = ReferenceAgent(
        agent.weights, agent.q, eta=0.01, alpha=0.05, gamma=0.99, lam=0.3, bootstrap_on_failure=bootstrap
    )
    rng = np.random.default_rng(policy_seed)
    for t in range(3000):
        x = sonarq.coarse_code(rng.uniform(0.0, 5.0, size=8))
        if t % 41 == 40:
            agent.fail(x)
            ref.fail(x)
        else:
            assert agent.step(x, 0.0) == ref.step(x, 0.0), f"action differs at step {t}"
        if t % 100 == 0 or t % 41 == 40:
            np.testing.assert_allclose(agent.q, ref.q, atol=1e-9)
            np.testing.assert_allclose(agent.weights, ref.w, atol=1e-9)
            np.testing.assert_allclose(agent.traces, ref.e, atol=1e-9)


def test_hand_computed_first_steps_with_set_weights_and_q() -> None:
    agent = sonarq.Agent(n_clusters=2, n_inputs=2, n_actions=2, eta=0.5, alpha=0.5, gamma=0.9, lam=0.5)
    agent.weights = np.array([[1.0, 0.0], [0.0, 1.0]])
    agent.q = [[0.1, 0.2], [0.3, 0.0]]
    assert agent.step(np.array([2.0, 0.0], dtype=np.float32), 0.0) == 1
    assert agent.previous == (0, 1)
    assert agent.step([0.0, 3.0], 0.0) == 0
    assert agent.q[0, 1] == pytest.approx(0.2 + 0.5 * 0.07)
    np.testing.assert_array_equal(agent.traces, [[0.0, 0.5], [1.0, 0.0]])
    assert agent.fail([1.0, 1.0]) is None
    assert agent.q[1, 0] == pytest.approx(0.3 - 0.5 * 1.3)
    assert agent.previous is None and not agent.traces.any()


def test_act_and_winner_do_not_learn() -> None:
    agent = sonarq.Agent(seed=3)
    x = sonarq.coarse_code(np.full(8, 1.0))
    before = (agent.weights, agent.q)
    assert 0 <= agent.winner(x) < 30 and 0 <= agent.act(x) < 3
    np.testing.assert_array_equal(agent.weights, before[0])
    np.testing.assert_array_equal(agent.q, before[1])


def test_reset_traces_ends_the_trial() -> None:
    agent = sonarq.Agent()
    agent.step(np.zeros(8) + 0.5, 0.0)
    agent.reset_traces()
    assert agent.previous is None and not agent.traces.any()


def test_same_seed_same_run_bit_for_bit() -> None:
    def run(seed: int) -> tuple[bytes, list[int]]:
        agent = sonarq.Agent(seed=seed, policy="softmax", temperature=0.05)
        rng = np.random.default_rng(9)
        actions = [agent.step(rng.uniform(-1, 1, 8), 0.0) for _ in range(500)]
        return agent.q.tobytes() + agent.weights.tobytes(), actions

    assert run(4) == run(4)
    assert run(4) != run(5)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"n_clusters": 0}, "n_clusters"),
        ({"eta": 0.0}, "eta"),
        ({"alpha": 2.0}, "alpha"),
        ({"gamma": 1.0}, "gamma"),
        ({"lam": -0.5}, "lam"),
        ({"policy": "random"}, "policy"),
        ({"epsilon": 1.5}, "epsilon"),
        ({"temperature": 0.0}, "temperature"),
    ],
)
def test_invalid_config_raises_value_error_naming_the_field(kwargs: dict, needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        sonarq.Agent(**kwargs)


def test_positional_arguments_are_rejected() -> None:
    with pytest.raises(TypeError):
        sonarq.Agent(30)  # type: ignore[misc]


def test_bad_inputs_raise_and_change_nothing() -> None:
    agent = sonarq.Agent()
    agent.step(np.full(8, 0.2), 0.0)
    snapshot = (agent.weights, agent.q, agent.traces, agent.previous)
    with pytest.raises(ValueError, match="shape"):
        agent.step(np.zeros(7), 0.0)
    with pytest.raises(ValueError, match="shape"):
        agent.step(np.zeros((2, 8)), 0.0)
    with pytest.raises(ValueError, match="NaN"):
        agent.step(np.array([0.0] * 7 + [math.nan]), 0.0)
    with pytest.raises(ValueError):
        agent.fail(np.full(8, math.inf))
    with pytest.raises(ValueError, match="reward"):
        agent.step(np.zeros(8), math.nan)
    with pytest.raises(TypeError):
        agent.step("not an array", 0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="weights"):
        agent.weights = np.zeros((3, 8))
    with pytest.raises(ValueError):
        agent.q = np.full((30, 3), math.nan)
    np.testing.assert_array_equal(agent.weights, snapshot[0])
    np.testing.assert_array_equal(agent.q, snapshot[1])
    np.testing.assert_array_equal(agent.traces, snapshot[2])
    assert agent.previous == snapshot[3]


def test_save_load_continue_equals_uninterrupted(tmp_path) -> None:
    xs = np.random.default_rng(0).uniform(-1, 1, size=(400, 8))
    full = sonarq.Agent(seed=2, policy="epsilon_greedy", epsilon=0.3)
    part = sonarq.Agent(seed=2, policy="epsilon_greedy", epsilon=0.3)
    a_full = [full.step(x, 0.0) for x in xs]
    a_part = [part.step(x, 0.0) for x in xs[:200]]
    part.save(tmp_path / "agent.json")
    resumed = sonarq.Agent.load(str(tmp_path / "agent.json"))
    a_part += [resumed.step(x, 0.0) for x in xs[200:]]
    assert a_part == a_full
    np.testing.assert_array_equal(resumed.q, full.q)
    doc = json.loads((tmp_path / "agent.json").read_text())
    assert doc["version"] == 1 and doc["format"] == "sonarq-agent"


def test_checkpoint_errors(tmp_path) -> None:
    with pytest.raises(FileNotFoundError):
        sonarq.Agent.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{ truncated")
    with pytest.raises(ValueError, match=r"bad\.json"):
        sonarq.Agent.load(bad)
    with pytest.raises(OSError):
        sonarq.Agent().save(tmp_path / "no" / "such" / "dir.json")


def test_coarse_code_matches_eq_12() -> None:
    d = np.array([0.0, 0.15, 0.62, 1.325, 2.5, 9.0])
    np.testing.assert_allclose(sonarq.coarse_code(d), [1.0, 1.0, 0.6, 0.0, -1.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(sonarq.coarse_code([1.5], range_min=1.0, range_max=3.0), [0.5])
    assert sonarq.coarse_code(np.ones((2, 4), dtype=np.float32)).shape == (2, 4)
    with pytest.raises(ValueError, match="NaN"):
        sonarq.coarse_code([1.0, math.nan])
    with pytest.raises(ValueError, match="range_max"):
        sonarq.coarse_code([1.0], range_min=2.0, range_max=1.0)


@settings(max_examples=200, deadline=None)
@given(
    x=st.lists(
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10)),
        min_size=0,
        max_size=10,
    ),
    reward=st.floats(allow_nan=True, allow_infinity=True),
)
def test_no_input_panics(x: list, reward: float) -> None:
    agent = sonarq.Agent()
    for call in (
        lambda: agent.step(x, reward),
        lambda: agent.fail(x, reward),
        lambda: agent.act(x),
        lambda: sonarq.coarse_code(x),
    ):
        with contextlib.suppress(ValueError, TypeError):
            call()
