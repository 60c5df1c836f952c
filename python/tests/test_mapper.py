"""sonarq.Mapper: the sonar occupancy grid of ``train --map`` from Python — updates from an Env,
the array it exposes, the ROS map it saves (read back as a world), its metrics, and errors."""

from __future__ import annotations

import numpy as np
import pytest
import sonarq


def scanned(world: sonarq.World, spots: tuple[tuple[float, float], ...] = ((2.0, 1.5),)) -> sonarq.Mapper:
    """A map of ``world`` from each of ``spots``, turning in place in 5 degree steps there."""
    env = sonarq.Env(world)
    mapper = sonarq.Mapper(world)
    for x, y in spots:
        for k in range(72):
            env.set_pose(x, y, np.deg2rad(5.0 * k))
            mapper.update(env)
    return mapper


def test_an_empty_map_is_unknown_everywhere(box: sonarq.World) -> None:
    mapper = sonarq.Mapper(box, resolution_m=0.1)
    # 4 m x 3 m plus the default 0.5 m margin on every side, at 0.1 m.
    assert mapper.shape == (40, 50)
    assert mapper.resolution_m == 0.1
    assert mapper.origin == pytest.approx((-0.5, -0.5))
    grid = mapper.to_numpy()
    assert grid.dtype == np.float32 and grid.shape == mapper.shape
    assert np.all(grid == 0.5), "probability 0.5: unknown"
    assert np.all(mapper.to_numpy(log_odds=True) == 0.0)
    assert sonarq.Mapper([0.0, 0.0, 4.0, 3.0], resolution_m=0.1).shape == mapper.shape


def test_updates_free_the_room_and_mark_its_walls(box: sonarq.World) -> None:
    mapper = scanned(box)
    assert mapper.updates == 72
    p = mapper.to_numpy()
    row = lambda y: int((y - mapper.origin[1]) / mapper.resolution_m)  # noqa: E731
    col = lambda x: int((x - mapper.origin[0]) / mapper.resolution_m)  # noqa: E731
    assert p[row(1.5), col(1.0)] < 0.25, "free between the robot and the wall"
    assert p[row(1.5), col(4.0)] > 0.65, "the wall ahead is occupied"
    assert p[row(1.5), col(4.4)] == 0.5, "nothing is known behind the wall"
    lo = mapper.to_numpy(log_odds=True)
    np.testing.assert_allclose(p, 1.0 - 1.0 / (1.0 + np.exp(lo)), rtol=1e-6, atol=1e-7)
    m = mapper.metrics(box)
    # One spot, turning: the front cones reach every wall, the corners least.
    assert m["occupied_recall"] > 0.8 and m["explored_free_fraction"] > 0.9, m
    assert 0.0 < m["occupied_precision"] <= 1.0, m


def test_a_given_pose_overrides_the_envs(box: sonarq.World) -> None:
    env = sonarq.Env(box)
    at_env, elsewhere = sonarq.Mapper(box), sonarq.Mapper(box)
    at_env.update(env)
    elsewhere.update(env, pose=(1.0, 1.0, 0.0))
    assert not np.array_equal(at_env.to_numpy(), elsewhere.to_numpy())


def test_the_saved_map_loads_back_as_a_world(box: sonarq.World, tmp_path) -> None:
    # From four spots, so that the cells under the robot at the room's centre are seen too (an
    # unknown cell is an obstacle of the loaded world, as in ROS).
    mapper = scanned(box, ((1.2, 1.0), (2.8, 1.0), (1.2, 2.0), (2.8, 2.0)))
    yaml, pgm = mapper.save(tmp_path / "room")
    assert (yaml.name, pgm.name) == ("room.yaml", "room.pgm")
    assert pgm.read_bytes().startswith(b"P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n")
    assert mapper.save(tmp_path / "again.yaml")[0] == tmp_path / "again.yaml"
    world = sonarq.World.load(yaml)
    assert len(world.segments) > 0
    np.testing.assert_allclose(world.bounds, [-0.5, -0.5, 4.5, 3.5], atol=0.051)
    # The mapped room is free space of the loaded world, its wall where the true one is.
    env = sonarq.Env(world)
    ranges = env.set_pose(2.0, 1.5, 0.0)
    ahead = ranges[3:5]  # the two forward sonars of the p2dx ring, 0.17 m ahead of the centre
    # Within 0.25 m: a 15 degree cone marks its whole arc at the nearest echo, so a sonar map's
    # walls are blurred inwards, and the loaded world's sonars see the nearest such arc.
    np.testing.assert_allclose(ahead, 4.0 - 2.0 - 0.17, atol=0.25)
    mapper.save_png(tmp_path / "room.png", world=box)
    assert (tmp_path / "room.png").read_bytes().startswith(b"\x89PNG")


def test_train_with_map_reports_the_maps_figures(tmp_path) -> None:
    summary = sonarq.train(
        world="corridor", steps=2000, record={"every": 0}, map={"enabled": True}, out=tmp_path / "run"
    )
    m = summary["map"]
    assert m["world"] == "corridor loop"
    for key in ("occupied_precision", "occupied_recall", "explored_free_fraction"):
        assert 0.0 < m[key] <= 1.0, (key, m)
    assert sonarq.World.load(tmp_path / "run" / "map.yaml").segments.shape[1] == 4
    assert "map" not in sonarq.train(world="corridor", steps=200, record={"every": 0})


def test_bad_keys_and_arguments_are_named(box: sonarq.World) -> None:
    with pytest.raises(ValueError, match=r"`map\.resolution_m` = 0"):
        sonarq.Mapper(box, resolution_m=0.0)
    with pytest.raises(TypeError, match=r"map\.resolutoin_m"):
        sonarq.Mapper(box, resolutoin_m=0.1)
    with pytest.raises(ValueError, match=r"map\.odometry"):
        sonarq.Mapper(box, odometry={"trans_per_m": 0.1})
    with pytest.raises(ValueError, match="bounds"):
        sonarq.Mapper([4.0, 3.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="stem"):
        sonarq.Mapper(box).save("bad name/with space")
