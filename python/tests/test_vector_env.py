"""sonarq.gym.SonarqVectorEnv: Gymnasium's vector API, step for step the same as ``sync`` mode,
next-step autoreset, seeds, and Gymnasium's vector wrappers."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
import sonarq.gym as sgym
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics

NOISY = {"sonar": {"range_noise_const_m": 0.05, "dropout_prob": 0.02}}


def _assert_same_info(a: dict, b: dict, where: str) -> None:
    assert set(a) == set(b), f"{where}: keys {sorted(a)} != {sorted(b)}"
    for key in a:
        if isinstance(a[key], dict):
            _assert_same_info(a[key], b[key], f"{where}.{key}")
        else:
            assert a[key].dtype == b[key].dtype, f"{where}.{key}: {a[key].dtype} != {b[key].dtype}"
            np.testing.assert_array_equal(a[key], b[key], err_msg=f"{where}.{key}")


@pytest.mark.parametrize("observation", ["ranges", "coded"])
def test_matches_sync_mode_step_for_step(observation: str) -> None:
    kwargs = {"num_envs": 3, "observation": observation, "env": NOISY, "max_episode_steps": 40}
    native = gymnasium.make_vec("sonarq/Corridor-v0", vectorization_mode="vector_entry_point", **kwargs)
    sync = gymnasium.make_vec("sonarq/Corridor-v0", vectorization_mode="sync", **kwargs)
    assert native.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert native.single_observation_space == sync.single_observation_space
    a, ia = native.reset(seed=5)
    b, ib = sync.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    assert ia == ib == {}
    rng = np.random.default_rng(1)
    recoveries = 0
    for t in range(300):
        actions = rng.integers(0, 3, size=3)
        got, want = native.step(actions), sync.step(actions)
        for name, x, y in zip(("obs", "reward", "terminated", "truncated"), got[:4], want[:4]):
            assert x.dtype == y.dtype, f"step {t} {name}: {x.dtype} != {y.dtype}"
            np.testing.assert_array_equal(x, y, err_msg=f"step {t} {name}")
        _assert_same_info(got[4], want[4], f"step {t} info")
        recoveries += int(got[4].get("_recovery", np.zeros(3, bool)).sum())
    assert recoveries > 0, "random actions in a corridor fail, so reset steps carry recoveries"


def test_the_step_after_a_terminal_or_truncated_step_is_a_reset_step() -> None:
    envs = gymnasium.make_vec(
        "sonarq/Corridor-v0", num_envs=4, vectorization_mode="vector_entry_point", max_episode_steps=25
    )
    envs.reset(seed=0)
    done = np.zeros(4, dtype=bool)
    seen_terminal = seen_truncated = False
    for _ in range(400):
        obs, reward, terminated, truncated, info = envs.step(np.zeros(4, dtype=np.int64))
        assert obs in envs.observation_space
        for i in np.flatnonzero(done):
            assert reward[i] == 0.0 and not terminated[i] and not truncated[i], "a reset step"
            assert not info.get("_bumped", np.zeros(4, bool))[i], "a reset step drives nothing"
        stepped = ~done
        np.testing.assert_array_equal(info.get("_distance", np.zeros(4, bool)), stepped)
        seen_terminal |= bool(terminated.any())
        seen_truncated |= bool(truncated.any())
        done = terminated | truncated
    assert seen_terminal and seen_truncated


def test_passes_gymnasiums_vector_wrappers() -> None:
    envs = gymnasium.make_vec(
        "sonarq/Corridor-v0", num_envs=4, vectorization_mode="vector_entry_point", max_episode_steps=30
    )
    envs = RecordEpisodeStatistics(NormalizeObservation(envs))
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (4, 8) and obs.dtype == np.float32
    episodes = 0
    for _ in range(200):
        obs, _, _, _, info = envs.step(envs.action_space.sample())
        assert np.isfinite(obs).all()
        if "episode" in info:
            episodes += int(info["_episode"].sum())
            assert (info["episode"]["l"][info["_episode"]] >= 1).all()
    assert episodes > 0, "RecordEpisodeStatistics saw episodes end"
    assert abs(float(obs.mean())) < 3.0, "normalised observations"


def test_reset_seeds_each_robot_two_seeds_differ_one_seed_repeats() -> None:
    envs = sgym.SonarqVectorEnv("office", 3)

    def rollout(seed: int) -> np.ndarray:
        obs, _ = envs.reset(seed=seed)
        out = [obs]
        for _ in range(10):
            out.append(envs.step(np.zeros(3, dtype=np.int64))[0])
        return np.stack(out)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))
    first = rollout(7)[0]
    assert not np.array_equal(first[0], first[1]), "robot i is seeded with s + i"
    alone = sgym.SonarqEnv("office")
    np.testing.assert_array_equal(alone.reset(seed=8)[0], first[1])
    with pytest.raises(ValueError, match="seed"):
        envs.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed"):
        envs.reset(seed=-1)


def test_disabled_autoreset_leaves_resets_to_the_caller() -> None:
    envs = sgym.SonarqVectorEnv("corridor", 2, autoreset_mode="disabled")
    assert envs.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    envs.reset(seed=0)
    for _ in range(500):
        terminated = envs.step(np.zeros(2, dtype=np.int64))[2]
        if terminated.any():
            break
    assert terminated.any()
    with pytest.raises(RuntimeError, match="reset_mask"):
        envs.step(np.zeros(2, dtype=np.int64))
    _, info = envs.reset(options={"reset_mask": terminated})
    np.testing.assert_array_equal(info["_recovery"], terminated)
    info = envs.step(np.zeros(2, dtype=np.int64))[4]
    assert info["_distance"].all(), "every robot steps again"
    with pytest.raises(ValueError, match="autoreset_mode"):
        sgym.SonarqVectorEnv("corridor", 2, autoreset_mode="same-step")


def test_renders_one_frame_per_robot_as_sync_mode() -> None:
    envs = sgym.SonarqVectorEnv("ring", 2, render_mode="rgb_array", render_size=200)
    envs.reset(seed=0)
    envs.step(np.zeros(2, dtype=np.int64))
    frames = envs.render()
    single = sgym.SonarqEnv("ring", render_mode="rgb_array", render_size=200)
    single.reset(seed=0)
    single.step(0)
    assert isinstance(frames, tuple) and len(frames) == 2
    np.testing.assert_array_equal(frames[0], single.render())
    assert frames[0].dtype == np.uint8 and not np.array_equal(frames[0], frames[1])
