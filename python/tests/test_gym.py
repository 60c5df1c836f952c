"""sonarq.gym: registration, Gymnasium's checker, the continuing-task reset semantics."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
import sonarq
import sonarq.gym as sgym
from gymnasium.utils.env_checker import check_env
from sonarq import render


def test_every_shipped_world_is_registered() -> None:
    for name in sonarq.World.shipped():
        assert sgym.env_id(name) in gymnasium.registry
    assert "sonarq/World-v0" in gymnasium.registry
    assert sgym.env_id("l_corridor") == "sonarq/LCorridor-v0"


def test_passes_gymnasiums_checker_without_warnings() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gymnasium.make("sonarq/Corridor-v0")
        check_env(env.unwrapped, skip_render_check=False)
        coded = gymnasium.make("sonarq/World-v0", world="ring", observation="coded")
        check_env(coded.unwrapped)


def test_spaces_and_types() -> None:
    env = gymnasium.make("sonarq/Corridor-v0")
    obs, info = env.reset(seed=0)
    assert env.observation_space.shape == (8,) and env.observation_space.dtype == np.float32
    assert env.action_space == gymnasium.spaces.Discrete(3)
    assert obs in env.observation_space and info == {}
    obs, reward, terminated, truncated, info = env.step(0)
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert all(not isinstance(v, float) or k == "distance" for k, v in info.items())


def test_terminated_on_failure_and_reset_recovers_in_place() -> None:
    env = gymnasium.make("sonarq/Corridor-v0").unwrapped
    env.reset(seed=0)
    for _ in range(2000):
        obs, reward, terminated, _, _ = env.step(0)
        if terminated:
            break
    assert terminated and reward == -1.0
    before = env.sim.pose
    with pytest.raises(RuntimeError):
        env.step(0)
    obs, info = env.reset()
    assert info["recovery"] == env.sim.last_recovery and info["recovery"]["moves"] >= 1, info
    assert not info["recovery"]["escaped"], "the failure-loop escape is off by default"
    after = env.sim.pose
    assert np.hypot(after[0] - before[0], after[1] - before[1]) < 2.0, "recovery continues nearby"
    assert obs.min() > 0.25 - 1e-6


def test_seeded_resets_are_identical_and_restart_is_random() -> None:
    env = gymnasium.make("sonarq/Corridor-v0", env={"sonar": {"range_noise_const_m": 0.05}}).unwrapped
    a, _ = env.reset(seed=3)
    env.step(1)
    b, _ = env.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    start = env.sim.pose
    env.reset(options={"restart": True})
    assert env.sim.pose != start


def test_time_limit_truncates() -> None:
    env = gymnasium.make("sonarq/Ring-v0", max_episode_steps=5)
    env.reset(seed=0)
    truncated = False
    for _ in range(5):
        _, _, terminated, truncated, _ = env.step(0)
        if terminated:
            env.reset()
    assert truncated


def test_render_rgb_array() -> None:
    env = gymnasium.make("sonarq/Office-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (259, 400, 3) and frame.dtype == np.uint8, "the longer side 400, the world's aspect"
    assert (frame == np.array(render.WALL, np.uint8)).all(axis=2).any(), "walls are drawn"
    assert (frame == np.array(render.ECHO, np.uint8)).all(axis=2).any(), "sonar cones are drawn"


def test_vector_env() -> None:
    envs = gymnasium.make_vec("sonarq/Corridor-v0", num_envs=4, vectorization_mode="vector_entry_point")
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (4, 8) and obs.dtype == np.float32
    obs, rewards, terminated, _truncated, _info = envs.step(np.array([0, 1, 2, 0]))
    assert rewards.shape == (4,) and terminated.dtype == np.bool_
    short = gymnasium.make_vec(
        "sonarq/Ring-v0", num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=3
    )
    short.reset(seed=1)
    truncations = [short.step(np.array([0, 0]))[3] for _ in range(3)]
    assert truncations[-1].all() and not truncations[0].any()


def _assert_obs_ok(space: gymnasium.spaces.Box, obs: object, where: str) -> None:
    """Stable-Baselines3's `_check_obs`: an ndarray of the space's dtype and shape, inside it,
    finite (`VecCheckNan`)."""
    assert isinstance(obs, np.ndarray), f"{where}: {type(obs)}"
    assert obs.dtype == space.dtype and obs.shape == space.shape, f"{where}: {obs.dtype} {obs.shape}"
    assert np.all(np.isfinite(obs)) and space.contains(obs), f"{where}: {obs}"


@pytest.mark.parametrize("observation", ["ranges", "coded"])
def test_follows_stable_baselines3s_check_env_rules(observation: str) -> None:
    """SB3's `check_env` (stable_baselines3/common/env_checker.py), rule by rule, so that the env
    is SB3-ready without installing SB3 (torch) in CI; the real checker runs below if present."""
    env = gymnasium.make("sonarq/World-v0", world="corridor", observation=observation).unwrapped
    # _check_spaces: Gymnasium spaces; supported kinds only (Box observation, Discrete action
    # starting at 0); _check_box_obs: finite bounds, not an image, float32.
    obs_space, act_space = env.observation_space, env.action_space
    assert isinstance(obs_space, gymnasium.spaces.Box) and isinstance(act_space, gymnasium.spaces.Discrete)
    assert act_space.start == 0 and act_space.n == 3
    assert np.all(np.isfinite(obs_space.low)) and np.all(np.isfinite(obs_space.high))
    assert obs_space.dtype == np.float32 and len(obs_space.shape) == 1
    # _check_returned_values: reset -> (obs, dict), step -> (obs, float, bool, bool, dict).
    reset = env.reset(seed=3)
    assert isinstance(reset, tuple) and len(reset) == 2 and isinstance(reset[1], dict)
    _assert_obs_ok(obs_space, reset[0], "reset")
    rng = np.random.default_rng(0)
    terminations = 0
    for t in range(3000):
        result = env.step(int(rng.integers(0, 3)))
        assert isinstance(result, tuple) and len(result) == 5
        obs, reward, terminated, truncated, info = result
        _assert_obs_ok(obs_space, obs, f"step {t}")
        assert isinstance(reward, (float, int)) and np.isfinite(reward)
        assert isinstance(terminated, bool) and isinstance(truncated, bool) and isinstance(info, dict)
        if terminated or truncated:
            terminations += 1
            _assert_obs_ok(obs_space, env.reset()[0], f"reset after step {t}")
    assert terminations > 0, "random actions in a corridor must fail sometimes"
    # Seeding: the same seed gives the same first observation (SB3 relies on reset(seed=...)).
    first = env.reset(seed=11)[0]
    env.step(1)
    assert np.array_equal(first, env.reset(seed=11)[0])
    # _check_render: rgb_array frames are uint8 H x W x 3.
    frame = gymnasium.make("sonarq/Corridor-v0", render_mode="rgb_array").unwrapped
    frame.reset(seed=0)
    image = frame.render()
    assert isinstance(image, np.ndarray) and image.dtype == np.uint8
    assert image.ndim == 3 and image.shape[2] == 3


def test_stable_baselines3s_own_checker_when_installed() -> None:
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(gymnasium.make("sonarq/Corridor-v0").unwrapped, warn=True)


def test_a_bad_reset_seed_is_a_value_error() -> None:
    env = gymnasium.make("sonarq/Corridor-v0")
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="seed"):
        sonarq.Env("corridor").reset(seed=-1)
    with pytest.raises(ValueError, match="seed"):
        sonarq.Env("corridor").reset(seed=2**64)
    with pytest.raises(TypeError, match="seed"):
        sonarq.Env("corridor").reset(seed="x")  # type: ignore[arg-type]


def test_reset_seeds_draw_different_starts_and_one_seed_repeats() -> None:
    env = gymnasium.make("sonarq/Office-v0")

    def rollout(seed: int) -> list[float]:
        obs, _ = env.reset(seed=seed)
        out = [float(obs.sum())]
        for _ in range(20):
            obs, _, terminated, _, _ = env.step(0)
            out.append(float(obs.sum()))
            if terminated:
                env.reset()
        return out

    assert rollout(3) == rollout(3), "one seed repeats exactly"
    assert rollout(3) != rollout(4), "two seeds differ"
    fixed = sgym.SonarqEnv("office", start="fixed")
    a, _ = fixed.reset(seed=3)
    b, _ = fixed.reset(seed=4)
    np.testing.assert_array_equal(a, b)  # the world's start pose, noiseless
    with pytest.raises(ValueError, match="start"):
        sgym.SonarqEnv("office", start="anywhere")
