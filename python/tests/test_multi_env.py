"""Several robots in one world from Python (issue 20): sonarq.MultiEnv's shapes and outcomes,
one robot reading exactly as Env, determinism, robots that cannot pass through one another,
clear errors, and sonarq.train(robots=K)'s summary."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import sonarq

ROOM = """
name = "room"
[start]
x = 1.0
y = 3.0
theta_deg = 0
[[wall]]
points = [[0, 0], [10, 0], [10, 6], [0, 6]]
closed = true
[[mover]]
circle = { radius = 0.3 }
waypoints = [[3, 1], [8, 1]]
speed_mps = 0.5
mode = "bounce"
"""


@pytest.fixture
def room() -> sonarq.World:
    return sonarq.World.from_toml(ROOM, source="room.toml")


def run(env: sonarq.MultiEnv, steps: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    seen = []
    for _ in range(steps):
        ranges, rewards, failures, info = env.step(rng.integers(0, env.n_actions, size=len(env)))
        seen += [ranges, rewards, failures, info["robot_collision"], env.poses]
    return seen


def test_arrays_have_one_row_per_robot(room: sonarq.World) -> None:
    env = sonarq.MultiEnv(room, 3, seed=2)
    assert len(env) == 3 and env.n_sonars == 8 and env.n_actions == 3
    assert env.ranges.shape == (3, 8) and env.poses.shape == (3, 3)
    assert env.mover_positions.shape == (1, 2)
    ranges, rewards, failures, info = env.step(np.array([0, 1, 2]))
    assert ranges.shape == (3, 8) and rewards.shape == (3,) and failures.dtype == np.bool_
    for key in ["bumped", "danger", "distance", "mover_collision", "robot_collision"]:
        assert info[key].shape == (3,), key
    assert env.last_recoveries["recovered"].shape == (3,)
    assert env.reset().shape == (3, 8)
    assert env.poses[0].tolist() == [1.0, 3.0, 0.0], "robot 0 starts at the world's start"


def test_one_robot_reads_exactly_as_env(room: sonarq.World) -> None:
    multi = sonarq.MultiEnv(room, 1, seed=5)
    single = sonarq.Env(room, seed=5)
    rng = np.random.default_rng(0)
    for t in range(300):
        action = int(rng.integers(0, 3))
        if single.failed:
            single.recover()
        ranges, reward, failure, _ = single.step(action)
        m_ranges, m_rewards, m_failures, _ = multi.step([action])
        assert np.array_equal(m_ranges[0], ranges), t
        assert (float(m_rewards[0]), bool(m_failures[0])) == (reward, failure), t


def test_one_seed_one_run_and_copies_go_on_alike(room: sonarq.World) -> None:
    a, b = sonarq.MultiEnv(room, 3, seed=7), sonarq.MultiEnv(room, 3, seed=7)
    for x, y in zip(run(a, 200, 1), run(b, 200, 1), strict=True):
        assert np.array_equal(x, y)
    c = copy.deepcopy(a)
    for x, y in zip(run(a, 50, 2), run(c, 50, 2), strict=True):
        assert np.array_equal(x, y)
    other = sonarq.MultiEnv(room, 3, seed=8)
    assert not np.array_equal(other.poses, sonarq.MultiEnv(room, 3, seed=7).poses)


def test_robots_never_overlap(room: sonarq.World) -> None:
    env = sonarq.MultiEnv(room, 4, seed=3, env={"robot": {"preset": "disc"}})
    for _ in range(300):
        env.step(np.zeros(4, dtype=np.int64))
        xy = env.poses[:, :2]
        gaps = np.linalg.norm(xy[:, None, :] - xy[None, :, :], axis=-1) + np.eye(4) * 9
        assert gaps.min() >= 0.5, "disc robots of radius 0.25 never overlap"


def test_bad_counts_and_actions_are_clear_errors(room: sonarq.World) -> None:
    with pytest.raises(ValueError, match=r"robots.*\[1, 64\]"):
        sonarq.MultiEnv(room, 0)
    with pytest.raises(ValueError, match=r"robots.*\[1, 64\]"):
        sonarq.MultiEnv(room, 65)
    env = sonarq.MultiEnv(room, 2)
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step([0])
    with pytest.raises(ValueError, match=r"0\.\.3"):
        env.step([0, 5])
    with pytest.raises(ValueError, match=r"0\.\.2"):
        env.is_failed(2)


def test_train_with_robots_reports_every_robot(room: sonarq.World) -> None:
    summary = sonarq.train(world=room, robots=2, steps=400, record={"every": 0})
    robots = summary["robots"]
    assert [r["robot"] for r in robots] == [0, 1]
    assert sum(r["failures"] for r in robots) == summary["failures"]
    assert summary["steps"] == 800
    assert "robots" not in sonarq.train(world=room, steps=50), "one robot: no robots list"
    same = sonarq.train(world=room, robots={"count": 2}, steps=400, record={"every": 0})
    assert same["robots"] == robots, "robots=2 is short for robots={'count': 2}"
