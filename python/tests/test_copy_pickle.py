"""copy.deepcopy and pickle of Env, VecEnv, World and the gym envs: the whole running state
travels, so the copy and the original step bit for bit alike, and they are independent."""

from __future__ import annotations

import copy
import pickle

import gymnasium
import numpy as np
import pytest
import sonarq
import sonarq.gym as sgym

NOISY = {"sonar": {"range_noise_const_m": 0.05, "angle_noise_deg": 2.0, "dropout_prob": 0.05}}
ESCAPE = {**NOISY, "escape": {"enabled": True}}
COPIERS = [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))]


def _roll_env(env: sonarq.Env, actions: list[int]) -> list[tuple]:
    out = []
    for a in actions:
        if env.failed:
            env.recover()
            out.append(("recovery", env.last_recovery, env.escapes, env.external_resets))
        ranges, reward, failure, info = env.step(a)
        out.append((ranges.tobytes(), reward, failure, info, env.pose))
    return out


@pytest.mark.parametrize("copier", COPIERS, ids=["deepcopy", "pickle"])
def test_env_copies_continue_bit_for_bit_and_independently(copier) -> None:
    env = sonarq.Env("corridor", seed=3, env=ESCAPE)
    rng = np.random.default_rng(0)
    _roll_env(env, [int(a) for a in rng.integers(0, 3, 400)])  # mid-run, escapes likely
    clone = copier(env)
    assert clone.pose == env.pose and clone.seed == env.seed and clone.failed == env.failed
    assert clone.escapes == env.escapes and clone.last_recovery == env.last_recovery
    np.testing.assert_array_equal(clone.ranges, env.ranges)
    actions = [int(a) for a in rng.integers(0, 3, 400)]
    assert _roll_env(clone, actions) == _roll_env(env, actions)
    clone.step(0) if not clone.failed else clone.recover()
    assert clone.pose != env.pose or not np.array_equal(clone.ranges, env.ranges), "independent copies"


def test_vec_env_pickles_mid_run() -> None:
    vec = sonarq.VecEnv("office", 5, seed=2, env=ESCAPE)
    rng = np.random.default_rng(1)
    for _ in range(300):
        vec.step(rng.integers(0, 3, 5))
    for clone in (copy.deepcopy(vec), pickle.loads(pickle.dumps(vec))):
        np.testing.assert_array_equal(clone.poses, vec.poses)
        np.testing.assert_array_equal(clone.counters["escapes"], vec.counters["escapes"])
        a, b = copy.deepcopy(vec), clone
        for _ in range(200):
            actions = rng.integers(0, 3, 5)
            for x, y in zip(a.step(actions), b.step(actions)):
                np.testing.assert_array_equal(x, y)
        for key, counts in a.counters.items():
            np.testing.assert_array_equal(counts, b.counters[key], err_msg=key)


def test_world_pickles_by_value() -> None:
    world = sonarq.World.from_toml(
        'name = "box"\n[start]\nx = 2.0\ny = 1.5\ntheta_deg = 0\n[[wall]]\n'
        "points = [[0, 0], [4, 0], [4, 3], [0, 3]]\nclosed = true\n",
        source="box.toml",
    )
    back = pickle.loads(pickle.dumps(world))
    np.testing.assert_array_equal(back.segments, world.segments)
    assert (back.name, back.source, back.start) == (world.name, world.source, world.start)
    with pytest.raises(ValueError, match="pickled sonarq world"):
        sonarq.World._from_snapshot(b"not cbor")


def test_a_damaged_snapshot_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="snapshot"):
        sonarq.Env._from_snapshot(b"\x00\x01")


@pytest.mark.parametrize("copier", COPIERS, ids=["deepcopy", "pickle"])
def test_gym_envs_copy_mid_episode(copier) -> None:
    env = gymnasium.make("sonarq/Corridor-v0", env=NOISY)
    env.reset(seed=4)
    rng = np.random.default_rng(2)
    for _ in range(150):
        _, _, terminated, truncated, _ = env.step(int(rng.integers(0, 3)))
        if terminated or truncated:
            env.reset()
    clone = copier(env)
    for _ in range(300):
        a = int(rng.integers(0, 3))
        x, y = env.step(a), clone.step(a)
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]
        if x[2] or x[3]:
            np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])

    vec = sgym.SonarqVectorEnv("corridor", 3, env=NOISY, max_episode_steps=50)
    vec.reset(seed=1)
    for _ in range(60):
        vec.step(rng.integers(0, 3, 3))
    twin = copier(vec)
    for _ in range(120):
        actions = rng.integers(0, 3, 3)
        got, want = twin.step(actions), vec.step(actions)
        for x, y in zip(got[:4], want[:4]):
            np.testing.assert_array_equal(x, y)
        assert set(got[4]) == set(want[4])
