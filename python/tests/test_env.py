"""sonarq.World, Env and VecEnv: geometry against hand computation, the failure/recovery
protocol, determinism, and errors."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest
import sonarq
from hypothesis import given, settings
from hypothesis import strategies as st


def test_world_geometry(box: sonarq.World) -> None:
    np.testing.assert_allclose(box.bounds, [0, 0, 4, 3])
    assert box.segments.shape == (4, 4)
    assert box.start == (2.0, 1.5, 0.0)
    assert box.name == "box"
    assert "corridor" in sonarq.World.shipped()


def test_shipped_worlds_load_by_name_and_path(repo) -> None:
    for name in sonarq.World.shipped():
        by_name = sonarq.World.load(name)
        by_path = sonarq.World.load(repo / "worlds" / f"{name}.toml")
        np.testing.assert_array_equal(by_name.segments, by_path.segments)
        assert by_name.start is not None


def test_single_ray_readings_equal_exact_distances(box: sonarq.World) -> None:
    env = sonarq.Env(box, env={"robot": {"preset": "disc"}, "sonar": {"rays": 1, "reduction": "single"}})
    ranges = env.set_pose(2.0, 1.5, 0.0)
    poses = env.sonar_poses()
    for (mx, my, heading), r in zip(poses, ranges):
        ox, oy = 2.0 + mx, 1.5 + my
        dx, dy = math.cos(heading), math.sin(heading)
        hits = []
        if dx > 1e-12:
            hits.append((4.0 - ox) / dx)
        if dx < -1e-12:
            hits.append(-ox / dx)
        if dy > 1e-12:
            hits.append((3.0 - oy) / dy)
        if dy < -1e-12:
            hits.append(-oy / dy)
        assert r == pytest.approx(min(hits), abs=1e-4)


def test_reset_step_protocol(box: sonarq.World) -> None:
    env = sonarq.Env(box, seed=1)
    ranges = env.reset()
    assert ranges.shape == (8,) and ranges.dtype == np.float64
    ranges, reward, failure, info = env.step(0)
    assert type(reward) is float and type(failure) is bool
    assert set(info) >= {"bumped", "distance"} and type(info["bumped"]) is bool
    assert info["distance"] == pytest.approx(0.1)
    x, y, theta = env.pose
    assert (x, y, theta) == pytest.approx((2.1, 1.5, 0.0))
    for _ in range(200):
        ranges, reward, failure, info = env.step(0)
        if failure:
            break
    assert failure and reward == -1.0, "driving straight at a wall fails"
    with pytest.raises(RuntimeError, match="recover"):
        env.step(0)
    ranges = env.recover()
    assert not env.failed
    assert ranges.min() > 0.25 - 1e-9, "recovery ends in the safe zone"
    env.step(1)


def test_failure_is_bumper_or_danger_zone(box: sonarq.World) -> None:
    env = sonarq.Env(box, seed=0)
    for _ in range(500):
        ranges, _reward, failure, info = env.step(0)
        assert failure == (info["bumped"] or bool(ranges.min() < 0.15))
        assert env.clearance >= 0.0
        if failure:
            env.recover()


def test_same_seed_same_run(box: sonarq.World) -> None:
    def run(seed: int) -> bytes:
        env = sonarq.Env(box, seed=seed, env={"sonar": {"range_noise_const_m": 0.02, "dropout_prob": 0.05}})
        out = [env.reset()]
        rng = np.random.default_rng(0)
        for a in rng.integers(0, 3, 400):
            ranges, _, failure, _ = env.step(int(a))
            out.append(ranges)
            if failure:
                out.append(env.recover())
        return np.concatenate(out).tobytes()

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_reset_with_seed_restarts_identically(box: sonarq.World) -> None:
    env = sonarq.Env(box, env={"sonar": {"range_noise_const_m": 0.05}})
    a = env.reset(seed=9)
    env.step(0)
    b = env.reset(seed=9)
    np.testing.assert_array_equal(a, b)
    assert env.pose == (2.0, 1.5, 0.0)


def test_bad_arguments(box: sonarq.World, tmp_path) -> None:
    env = sonarq.Env(box)
    with pytest.raises(ValueError, match="action"):
        env.step(3)
    with pytest.raises(ValueError, match="action"):
        env.step(-1)
    with pytest.raises(TypeError):
        env.step("left")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        env.step(1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        env.set_pose(0.05, 1.5, 0.0)
    with pytest.raises(ValueError, match="tank"):
        sonarq.Env(box, env={"robot": {"preset": "tank"}})
    with pytest.raises(ValueError, match=r"env\.danger_zone_m"):
        sonarq.Env(box, env={"danger_zone_m": -1.0})
    with pytest.raises(TypeError, match="colour"):
        sonarq.Env(box, colour="red")
    with pytest.raises(TypeError, match=r"env\.sonar\.rayz"):
        sonarq.Env(box, env={"sonar": {"rayz": 3}})
    with pytest.raises(TypeError, match=r"env\.sonar\.rays"):
        sonarq.Env(box, env={"sonar": {"rays": "three"}})
    with pytest.raises(ValueError, match=r"env\.sonar\.rays"):
        sonarq.Env(box, env={"sonar": {"rays": -1}})
    with pytest.raises(FileNotFoundError):
        sonarq.Env(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[[wall]]\npoints = 3\n")
    with pytest.raises(ValueError, match=r"bad\.toml:3"):
        sonarq.World.load(bad)
    assert env.pose == (2.0, 1.5, 0.0), "rejected calls change nothing"


def test_vec_env_matches_single_envs(box: sonarq.World) -> None:
    n = 4
    vec = sonarq.VecEnv(box, n, seed=5, env={"sonar": {"range_noise_const_m": 0.01}})
    obs = vec.reset()
    assert obs.shape == (n, 8) and len(vec) == n
    rng = np.random.default_rng(1)
    actions = rng.integers(0, 3, (300, n))
    history = []
    for a in actions:
        ranges, rewards, failures, _bumped = vec.step(a)
        assert ranges.shape == (n, 8) and rewards.shape == (n,) and failures.dtype == np.bool_
        history.append(ranges.copy())
    vec2 = sonarq.VecEnv(box, n, seed=5, env={"sonar": {"range_noise_const_m": 0.01}})
    vec2.reset()
    for a, h in zip(actions, history):
        np.testing.assert_array_equal(vec2.step(a)[0], h)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros(n + 1))
    with pytest.raises(ValueError, match="action"):
        vec.step(np.full(n, 7))
    with pytest.raises(ValueError):
        sonarq.VecEnv(box, 0)


@settings(max_examples=150, deadline=None)
@given(
    action=st.one_of(st.integers(-5, 10), st.floats(allow_nan=True), st.text(max_size=3), st.none()),
    pose=st.tuples(*[st.floats(allow_nan=True, allow_infinity=True, width=32)] * 3),
    kwargs=st.dictionaries(
        st.sampled_from(
            [
                "rays",
                "beam_width_deg",
                "max_range_m",
                "range_noise_const_m",
                "dropout_prob",
                "angle_noise_deg",
            ]
        ),
        st.one_of(
            st.integers(-3, 100), st.integers(2**62, 2**70), st.floats(allow_nan=True, allow_infinity=True)
        ),
        max_size=2,
    ),
)
def test_no_argument_panics(action: object, pose: tuple[float, float, float], kwargs: dict) -> None:
    try:
        env = sonarq.Env("ring", env={"sonar": kwargs})
    except (ValueError, TypeError):
        return
    for call in (lambda: env.step(action), lambda: env.set_pose(*pose), env.recover):
        with contextlib.suppress(ValueError, TypeError, RuntimeError):
            call()


def test_the_flat_keywords_of_earlier_versions_still_work_and_warn(box: sonarq.World) -> None:
    with pytest.warns(DeprecationWarning, match="deprecated") as caught:
        old = sonarq.Env(box, seed=2, dropout=0.5, robot="disc")
    messages = sorted(str(w.message) for w in caught)
    assert "`dropout`" in messages[0] and "env.sonar.dropout_prob" in messages[0], messages
    assert "`robot`" in messages[1] and "env.robot.preset" in messages[1], messages
    new = sonarq.Env(box, seed=2, env={"sonar": {"dropout_prob": 0.5}, "robot": {"preset": "disc"}})
    rng = np.random.default_rng(3)
    for a in rng.integers(0, 3, 200):
        r_old, _, f_old, _ = old.step(int(a))
        r_new, _, _, _ = new.step(int(a))
        np.testing.assert_array_equal(r_old, r_new)
        if f_old:
            np.testing.assert_array_equal(old.recover(), new.recover())


def test_config_dicts_files_and_keywords_mean_the_same(box: sonarq.World, tmp_path) -> None:
    file = tmp_path / "c.toml"
    file.write_text("seed = 4\n[env.sonar]\nrays = 3\ndropout_prob = 0.2\n")
    by_file = sonarq.Env(box, config=file)
    by_dict = sonarq.Env(box, config={"seed": 4, "env": {"sonar": {"rays": 3, "dropout_prob": 0.2}}})
    by_keywords = sonarq.Env(box, seed=4, env={"sonar": {"rays": 3, "dropout_prob": 0.2}})
    runs = []
    for env in (by_file, by_dict, by_keywords):
        readings = []
        for a in [1, 2, 0] * 7:
            ranges, _, failure, _ = env.step(a)
            readings.append(env.recover() if failure else ranges)
        runs.append(np.concatenate(readings))
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(runs[0], runs[2])
    merged = sonarq.Env(box, config=file, env={"sonar": {"rays": 1}})
    assert merged.seed == 4, "keywords win key by key, the rest of config= stays"


def test_the_failure_loop_escape_is_reported_by_recover(repo) -> None:
    """A wall-seeking policy at a doorway jamb is pinned; the escape (issue 14) frees it."""
    world = sonarq.World.load(repo / "crates" / "sonarq-sim" / "tests" / "data" / "doorway.toml")

    def run(enabled: bool) -> tuple[sonarq.Env, int, list[dict]]:
        env = sonarq.Env(world, seed=3, env={"escape": {"enabled": enabled}})
        ranges = env.set_pose(2.0, 1.3, 0.0)
        failures, recoveries = 0, []
        for _ in range(1500):
            action = 1 if ranges[0] + ranges[1] < ranges[6] + ranges[7] else 2
            ranges, _, failure, _ = env.step(action)
            if failure:
                failures += 1
                ranges = env.recover()
                recoveries.append(env.last_recovery)
        return env, failures, recoveries

    off, off_failures, off_recoveries = run(False)
    on, on_failures, on_recoveries = run(True)
    assert off.escapes == 0 and not any(r["escaped"] for r in off_recoveries)
    assert on.escapes == sum(r["escaped"] for r in on_recoveries) > 0
    assert on.escape_resets == sum(r["escape_reset"] for r in on_recoveries)
    assert on.escape_failures == sum(r["escape_failures"] for r in on_recoveries)
    assert 2 * on_failures < off_failures, (on_failures, off_failures)
    escaped = next(r for r in on_recoveries if r["escaped"])
    assert set(escaped) == {
        "moves",
        "external_reset",
        "escaped",
        "escape_reset",
        "escape_moves",
        "escape_failures",
        "escape_collisions",
    }
    assert isinstance(escaped["escaped"], bool) and escaped["escape_moves"] >= 1


def test_vec_env_counts_recoveries_and_escapes_as_env_does() -> None:
    keywords = {"seed": 4, "env": {"escape": {"enabled": True}}}
    vec = sonarq.VecEnv("office", 1, **keywords)
    env = sonarq.Env("office", **keywords)
    np.testing.assert_array_equal(vec.reset(), env.reset()[None, :])
    rng = np.random.default_rng(0)
    for _ in range(3000):
        a = int(rng.integers(0, 3))
        if env.failed:
            env.recover()
        env.step(a)
        vec.step(np.array([a]))
    np.testing.assert_array_equal(vec.poses[0], env.pose)
    counters = vec.counters
    assert counters["escapes"][0] > 0, "random driving in the office loops into failures"
    for key in ("external_resets", "escapes", "escape_resets", "escape_failures"):
        assert counters[key].dtype == np.uint64 and counters[key][0] == getattr(env, key), key
