"""sonarq/Goal-v0 and sonarq.GoalTask: the goal task's rules from Python, and conformance."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sonarq

gymnasium = pytest.importorskip("gymnasium")
import sonarq.gym  # noqa: E402  (registers the ids)
from sonarq.gym_goal import SonarqGoalEnv  # noqa: E402

# A 10 x 4 m hall with one named point 1.5 m ahead of the start: forward steps reach it.
HALL = """
name = "hall"
[start]
x = 1.0
y = 2.0
theta_deg = 0.0
[[wall]]
points = [[0, 0], [10, 0], [10, 4], [0, 4]]
closed = true
[[point]]
name = "ahead"
x = 2.5
y = 2.0
[[point]]
name = "far"
x = 8.5
y = 2.0
"""


def hall_env(**keywords: object) -> SonarqGoalEnv:
    return SonarqGoalEnv(sonarq.World.from_toml(HALL), start="fixed", **keywords)


def test_goal_v0_passes_gymnasiums_env_checker() -> None:
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("sonarq/Goal-v0", world="office")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (env.unwrapped.sim.n_sonars + 2,)


def test_goal_v0_passes_stable_baselines3s_env_checker() -> None:
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(SonarqGoalEnv("office"), warn=True)


def test_driving_into_the_radius_reaches_the_goal_and_terminates_with_plus_one() -> None:
    env = hall_env(goal={"source": "points"}, progress_reward=0.0)
    obs, info = env.reset()
    assert info["goal"] == pytest.approx((2.5, 2.0))
    assert obs[-2] == pytest.approx(1.5, abs=1e-6) and obs[-1] == pytest.approx(0.0, abs=1e-6)
    rewards, terminated = [], False
    for _ in range(30):
        obs, reward, terminated, truncated, info = env.step(0)  # straight ahead
        rewards.append(reward)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert rewards[-1] == 1.0 and all(r == 0.0 for r in rewards[:-1])
    assert info["goal_end"]["end"] == "reached"
    assert 0.9 < info["goal_end"]["spl"] <= 1.0
    # The next goal is given at once, and the robot goes on from where it is.
    assert info["goal"] == pytest.approx((8.5, 2.0))
    pose = env.sim.pose
    env.reset()
    assert env.sim.pose == pose
    assert env.task.summary()["goals_reached"] == 1


def test_a_spent_budget_truncates_the_episode_as_a_time_out() -> None:
    env = hall_env(goal={"source": "points", "steps_per_goal": 4})
    env.reset()
    flags = [env.step(1)[2:4] for _ in range(4)]  # turning left: never near the goal
    assert flags[:3] == [(False, False)] * 3
    assert flags[3] == (False, True)
    summary = env.task.summary()
    assert summary["timeouts"] == 1 and summary["goals_reached"] == 0


def test_progress_toward_the_goal_is_rewarded_per_metre_of_path() -> None:
    env = hall_env(goal={"source": "points"}, progress_reward=0.5)
    env.reset()
    _, reward, *_ = env.step(0)
    assert reward == pytest.approx(0.5 * 0.1, rel=0.05)  # 0.1 m closer along the path
    _, reward, *_ = env.step(1)  # a left turn then 0.1 m: a little less progress
    assert 0.0 < reward < 0.05


def test_one_seed_repeats_a_rollout_exactly_and_two_seeds_draw_different_goals() -> None:
    def rollout(seed: int) -> tuple[tuple[float, float], list[np.ndarray]]:
        env = SonarqGoalEnv("office", goal={"source": "drawn"})
        obs, info = env.reset(seed=seed)
        seen = [obs]
        for a in [0, 1, 0, 2, 0] * 4:
            obs, _, terminated, truncated, _ = env.step(a)
            seen.append(obs)
            if terminated or truncated:
                env.reset()
        return info["goal"], seen

    goal_a, obs_a = rollout(3)
    goal_b, obs_b = rollout(3)
    assert goal_a == goal_b and all(np.array_equal(x, y) for x, y in zip(obs_a, obs_b))
    assert rollout(4)[0] != goal_a


def test_drawn_goals_keep_their_minimum_distance_and_lie_in_the_world() -> None:
    env = SonarqGoalEnv("office", goal={"source": "drawn", "min_distance_m": 3.0})
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        assert obs[-2] >= 3.0 - 1e-6
        x0, y0, x1, y1 = env.sim.world.bounds
        assert x0 < info["goal"][0] < x1 and y0 < info["goal"][1] < y1
        assert -math.pi <= obs[-1] <= math.pi


def test_frames_draw_the_goal_as_a_green_ring() -> None:
    env = hall_env(goal={"source": "points"}, render_mode="rgb_array")
    env.reset()
    frame = env.render()
    green = (frame[..., 0] < 40) & (frame[..., 1] > 140) & (frame[..., 2] < 90)
    assert green.sum() > 20
    view = sonarq.render.TopView(env.sim.world)
    cols, rows = np.nonzero(green.T)
    gc, gr = view.to_pixels(2.5, 2.0)
    assert abs(cols.mean() - gc) < 3 and abs(rows.mean() - gr) < 3


def test_bad_goal_keys_and_values_are_named() -> None:
    with pytest.raises(ValueError, match="unknown goal keys"):
        hall_env(goal={"radius": 0.3})
    with pytest.raises(ValueError, match="goal_radius_m"):
        hall_env(goal={"goal_radius_m": -1.0})
    with pytest.raises(ValueError, match="progress_reward"):
        hall_env(progress_reward=float("nan"))
    env = sonarq.Env("corridor")
    with pytest.raises(ValueError, match="steps_per_goal"):
        sonarq.GoalTask(env, steps_per_goal=0)


def test_goal_task_from_python_senses_the_goal_in_the_robots_frame() -> None:
    env = sonarq.Env(sonarq.World.from_toml(HALL))
    env.set_pose(2.5, 1.0, math.pi / 2)  # the first point straight ahead, 1 m away
    task = sonarq.GoalTask(env, source="points")
    distance, bearing = task.sense(env)
    assert task.goal == pytest.approx((2.5, 2.0))
    assert distance == pytest.approx(1.0) and bearing == pytest.approx(0.0, abs=1e-12)
    assert task.path_distance(env) == pytest.approx(1.0, abs=0.15)


# A 10 x 6 m room split by a wall from (5, 0) to (5, 4); the goal point lies behind it.
WALLED = """
name = "walled"
[start]
x = 2.0
y = 2.0
theta_deg = 0.0
[[wall]]
points = [[0, 0], [10, 0], [10, 6], [0, 6]]
closed = true
[[wall]]
points = [[5, 0], [5, 4]]
[[point]]
name = "behind"
x = 8.0
y = 2.0
"""


def test_planned_guidance_senses_the_path_round_a_wall_from_python_and_goal_v0() -> None:
    env = sonarq.Env(sonarq.World.from_toml(WALLED))
    direct = sonarq.GoalTask(env, source="points")
    planned = sonarq.GoalTask(env, source="points", guidance="planned")
    (d_direct, b_direct), (d_planned, b_planned) = direct.sense(env), planned.sense(env)
    assert b_direct == pytest.approx(0.0, abs=1e-12) and d_direct == pytest.approx(6.0)
    assert b_planned > 0.1, "planned: left, up round the wall's end"
    assert d_planned == pytest.approx(planned.path_distance(env)) and d_planned > 7.0
    gym_env = SonarqGoalEnv(
        sonarq.World.from_toml(WALLED), start="fixed", goal={"source": "points", "guidance": "planned"}
    )
    obs, _ = gym_env.reset(seed=0)
    assert obs[-1] == pytest.approx(b_planned) and obs[-2] == pytest.approx(d_planned)
    with pytest.raises(ValueError, match="guidance"):
        sonarq.GoalTask(env, guidance="magic")
