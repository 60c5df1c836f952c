"""The Gymnasium vector interface over sonarq.MultiEnv (issue 20): batched spaces, next-step
autoreset of a failed robot while the others act, determinism and reseeding."""

from __future__ import annotations

import numpy as np
import pytest
from sonarq.gym_multi import SonarqMultiRobotEnv


def rollout(env: SonarqMultiRobotEnv, steps: int) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(steps):
        obs, rewards, terminated, truncated, _ = env.step(rng.integers(0, 3, size=env.num_envs))
        seen += [obs, rewards, terminated, truncated]
    return seen


def test_spaces_are_batched_and_observations_fit_them() -> None:
    env = SonarqMultiRobotEnv("corridor", 3, seed=1)
    assert env.observation_space.shape == (3, 8) and env.single_observation_space.shape == (8,)
    assert env.action_space.shape == (3,)
    obs, info = env.reset()
    assert obs.dtype == np.float32 and obs in env.observation_space and info == {}
    obs, rewards, terminated, truncated, info = env.step(env.action_space.sample())
    assert obs in env.observation_space
    assert rewards.shape == terminated.shape == truncated.shape == (3,)
    for key in ["bumped", "danger", "distance", "mover_collision", "robot_collision"]:
        assert info[key].shape == (3,) and info[f"_{key}"].all(), key
    coded = SonarqMultiRobotEnv("corridor", 2, observation="coded")
    assert coded.reset()[0] in coded.observation_space
    with pytest.raises(ValueError, match="observation"):
        SonarqMultiRobotEnv("corridor", 2, observation="pixels")


def test_a_failed_robot_takes_a_reset_step_while_the_others_act() -> None:
    env = SonarqMultiRobotEnv("corridor", 3, seed=2)
    env.reset()
    rng = np.random.default_rng(4)
    for _ in range(2000):
        _, _, terminated, _, _ = env.step(rng.integers(0, 3, size=3))
        if terminated.any():
            break
    assert terminated.any(), "a random policy fails in the corridor"
    _, rewards, again, _, info = env.step(rng.integers(0, 3, size=3))
    assert not again[terminated].any() and (rewards[terminated] == 0.0).all(), "a reset step"
    assert (info["_bumped"] == ~terminated).all(), "only the others acted"
    assert (info["recovery"]["_moves"] == terminated).all(), "the failed robots recovered"


def test_one_seed_one_rollout_and_a_seeded_reset_starts_over() -> None:
    a, b = SonarqMultiRobotEnv("corridor", 2, seed=5), SonarqMultiRobotEnv("corridor", 2, seed=5)
    a.reset()
    b.reset()
    first = rollout(a, 300)
    for x, y in zip(first, rollout(b, 300), strict=True):
        assert np.array_equal(x, y)
    a.reset(seed=5)
    for x, y in zip(first, rollout(a, 300), strict=True):
        assert np.array_equal(x, y), "reset(seed=5) repeats the run"
    with pytest.raises(RuntimeError, match="reset"):
        SonarqMultiRobotEnv("corridor", 2).step([0, 0])


def test_frames_show_each_robot_with_the_others_in_teal() -> None:
    from sonarq.render import OTHER_ROBOT, ROBOT, TopView

    env = SonarqMultiRobotEnv("pillar_hall", 2, seed=3, render_mode="rgb_array", render_size=300)
    env.reset()
    for _ in range(5):
        env.step(np.zeros(2, dtype=np.int64))
    frames = env.render()
    assert isinstance(frames, tuple) and len(frames) == 2
    view = TopView(env.sim.robot(0).world, size=300)
    for i, frame in enumerate(frames):
        assert frame.shape == (view.height, view.width, 3) and frame.dtype == np.uint8
        own, other = env.sim.robot(i).pose, env.sim.robot(1 - i).pose
        # Behind its centre (the heading line starts at the centre).
        behind = (own[0] - 0.1 * np.cos(own[2]), own[1] - 0.1 * np.sin(own[2]))
        for (x, y), colour in ((behind, ROBOT), ((other[0], other[1]), OTHER_ROBOT)):
            c, r = (int(v) for v in view.to_pixels(x, y))
            assert tuple(frame[r, c]) == colour, (i, colour)
    assert SonarqMultiRobotEnv("corridor", 2).render() is None, "no render_mode: no frame"
    with pytest.raises(ValueError, match="render_mode"):
        SonarqMultiRobotEnv("corridor", 2, render_mode="video")
