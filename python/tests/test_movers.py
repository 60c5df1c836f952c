"""Moving obstacles from Python (issue 20): World.movers, Env.mover_positions, the
bumper on a mover collision, copies that carry the movers, and movers in rgb frames."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
import sonarq
from sonarq import render

ROOM = """
name = "room"
[start]
x = 1.0
y = 2.0
theta_deg = 0
[[wall]]
points = [[0, 0], [10, 0], [10, 4], [0, 4]]
closed = true
[[mover]]
circle = { radius = 0.3 }
waypoints = [[4, 2], [1, 2.5]]
speed_mps = 10
[[mover]]
box = { size = [0.6, 0.4] }
waypoints = [[8, 3]]
speed_mps = 0.5
mode = "wander"
"""


@pytest.fixture
def room() -> sonarq.World:
    return sonarq.World.from_toml(ROOM, source="room.toml")


def test_world_lists_its_movers(room: sonarq.World) -> None:
    circle, box = room.movers
    assert circle == {
        "shape": "circle",
        "radius": 0.3,
        "waypoints": [(4.0, 2.0), (1.0, 2.5)],
        "speed_mps": 10.0,
        "mode": "loop",
    }
    assert box["shape"] == "box" and box["size"] == (0.6, 0.4) and box["mode"] == "wander"
    assert pickle.loads(pickle.dumps(room)).movers == room.movers


def test_a_bad_mover_is_a_value_error_naming_line_and_field() -> None:
    bad = ROOM.replace("speed_mps = 10", "speed_mps = 99")
    with pytest.raises(ValueError, match=r"room\.toml:10: mover 1: speed_mps = 99 is outside \[0, 10\]"):
        sonarq.World.from_toml(bad, source="room.toml")


def test_a_mover_running_into_a_waiting_robot_is_a_mover_collision(room: sonarq.World) -> None:
    wait = [{"turn_deg": 0, "forward_m": 0}]
    env = sonarq.Env(room, env={"robot": {"preset": "disc"}, "actions": wait}, agent={"n_actions": 1})
    assert env.mover_positions.shape == (2, 2)
    for _ in range(3):
        _, reward, failure, info = env.step(0)
        if failure:
            break
    # (The flag itself is summary.json's `mover_collisions`; a step's info says the bumper fired.)
    assert failure and info["bumped"] is True and reward == -1.0
    assert env.pose == (1.0, 2.0, 0.0), "the robot waited"


def test_copies_carry_the_movers_bit_for_bit(room: sonarq.World) -> None:
    env = sonarq.Env(room, seed=4)
    for t in range(30):
        if env.step(t % 3)[2]:
            env.recover()
    for twin in (copy.deepcopy(env), pickle.loads(pickle.dumps(env))):
        np.testing.assert_array_equal(twin.mover_positions, env.mover_positions)
    a, b = copy.deepcopy(env), copy.deepcopy(env)
    for t in range(50):
        fa, fb = a.step(t % 3)[2], b.step(t % 3)[2]
        assert fa == fb
        if fa:
            a.recover()
            b.recover()
        np.testing.assert_array_equal(a.mover_positions, b.mover_positions)


def test_frames_draw_the_movers(room: sonarq.World) -> None:
    env = sonarq.Env(room, seed=0)
    frame = render.TopView(room, size=400).frame(env)
    violet = np.all(frame == np.array(render.MOVER, dtype=np.uint8), axis=-1)
    assert violet.sum() > 50, "both movers are filled"
