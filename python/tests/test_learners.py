"""Every learner from Python behind one ``sonarq.Agent``: built from the config schema, stepped in
an ``Env``, inspected, saved and loaded (any kind), with what a learner lacks a clear error."""

from __future__ import annotations

import numpy as np
import pytest
import sonarq

LEARNERS = {
    "kohonen": {"n_clusters": 12},
    "grid": {"grid": {"bins": 2}},
    "linear": {"linear": {"tilings": 2, "tiles": 3}},
    "grow": {"grow": {"max_clusters": 20, "threshold": 0.4}},
}


def drive(agent: sonarq.Agent, env: sonarq.Env, steps: int) -> int:
    """The paper's loop: learn on every step, the failure update after a failure."""
    x = sonarq.coarse_code(env.reset())
    failures = 0
    for _ in range(steps):
        ranges, _reward, failure, _ = env.step(agent.step(x, 0.0))
        x = sonarq.coarse_code(ranges)
        if failure:
            failures += 1
            agent.fail(x)
            x = sonarq.coarse_code(env.recover())
    return failures


@pytest.mark.parametrize("learner", sorted(LEARNERS))
def test_each_learner_steps_inspects_saves_and_loads(learner: str, tmp_path) -> None:
    agent = sonarq.Agent(learner=learner, seed=3, **LEARNERS[learner])
    assert agent.learner == learner and agent.n_states > 0
    drive(agent, sonarq.Env("corridor", seed=1), 2000)
    x = sonarq.coarse_code(np.array([0.4, 0.9, 2.0, 3.0, 3.0, 2.0, 0.9, 0.4]))
    values = agent.q_values(x)
    assert values.shape == (3,) and np.isfinite(values).all()
    assert agent.act(x) == int(np.argmax(values)), "act is the greedy action of q_values"
    assert 0 <= agent.state(x) < max(agent.n_states, 3**8)
    assert agent.traces.ndim == 2
    if learner == "kohonen":
        assert agent.learner_config is None
    else:
        assert agent.learner_config == sonarq.Agent(learner=learner, **LEARNERS[learner]).learner_config
    path = tmp_path / f"{learner}.json"
    agent.save(path)
    again = sonarq.Agent.load(path)
    assert again.learner == learner and again.config == agent.config
    np.testing.assert_array_equal(again.q_values(x), agent.q_values(x))
    probe = sonarq.Env("ring", seed=2)
    assert drive(again, probe, 500) == drive(sonarq.Agent.load(path), sonarq.Env("ring", seed=2), 500)


def test_what_a_learner_lacks_is_a_value_error_that_says_so() -> None:
    with pytest.raises(ValueError, match="grid learner has no weights"):
        _ = sonarq.Agent(learner="grid").weights
    with pytest.raises(ValueError, match="linear learner has no Q-table"):
        _ = sonarq.Agent(learner="linear").q
    with pytest.raises(ValueError, match="only the kohonen"):
        sonarq.Agent(learner="grow").q = np.zeros((1, 3))
    assert sonarq.Agent(learner="grow").weights.shape[1] == 8
    assert sonarq.Agent(learner="linear").weights.shape[0] == 3


def test_agent_keywords_are_the_agent_table_and_bad_ones_name_their_key() -> None:
    agent = sonarq.Agent(n_clusters=7, eta=0.2, seed=4)
    assert (agent.config["n_clusters"], agent.config["eta"]) == (7, 0.2)
    same = sonarq.Agent(config={"seed": 4, "agent": {"n_clusters": 7, "eta": 0.2}})
    np.testing.assert_array_equal(agent.weights, same.weights)
    with pytest.raises(TypeError, match=r"agent\.colour"):
        sonarq.Agent(colour=1)
    with pytest.raises(ValueError, match=r"agent\.n_clusters.*limit"):
        sonarq.Agent(n_clusters=2**63)
    with pytest.raises(ValueError, match=r"agent\.n_actions"):
        sonarq.Agent(n_actions=2**63)
    with pytest.raises(ValueError, match=r"grid\.bins"):
        sonarq.Agent(learner="grid", grid={"bins": 0})
