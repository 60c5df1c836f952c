"""Worlds in other tools' formats (Saphira .wld, ARIA .map, ROS map_server .yaml) load through
sonarq.World.load and sonarq.Env(world=path), and read like the geometry they describe."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sonarq

DATA = Path(__file__).resolve().parents[2] / "crates" / "sonarq-sim" / "tests" / "data"

ROOM = [(0.0, 0.0, 6.0, 4.0)]
# Each fixture's pillar: the .wld and ROS grid draw it at [4, 5] x [1.5, 2.5]; the .map's
# DATA squares of 100 mm reach 5 cm further on every side.
PILLARS = {
    "room.wld": (4.0, 1.5, 5.0, 2.5),
    "room.map": (3.95, 1.45, 5.05, 2.55),
    "room.yaml": (4.0, 1.5, 5.0, 2.5),
}


def exit_or_hit(ox: float, oy: float, dx: float, dy: float, pillar: tuple[float, ...]) -> float:
    """Distance from inside the room to its walls or to the pillar, whichever is first."""
    t = math.inf
    x0, y0, x1, y1 = ROOM[0]
    for edge, o, d in ((x1, ox, dx), (x0, ox, dx), (y1, oy, dy), (y0, oy, dy)):
        if abs(d) > 1e-12 and (edge - o) / d > 0:
            t = min(t, (edge - o) / d)
    px0, py0, px1, py1 = pillar
    # Slab test against the pillar box.
    tmin, tmax = -math.inf, math.inf
    for lo, hi, o, d in ((px0, px1, ox, dx), (py0, py1, oy, dy)):
        if abs(d) < 1e-12:
            if not lo <= o <= hi:
                return min(t, 5.0)
            continue
        a, b = (lo - o) / d, (hi - o) / d
        tmin, tmax = max(tmin, min(a, b)), min(tmax, max(a, b))
    if tmin <= tmax and tmin > 0:
        t = min(t, tmin)
    return min(t, 5.0)


@pytest.mark.parametrize("name", sorted(PILLARS))
def test_env_reads_each_format_like_its_geometry(name: str) -> None:
    world = sonarq.World.load(DATA / name)
    assert world.segments.shape[1] == 4
    env = sonarq.Env(
        DATA / name, env={"robot": {"preset": "disc"}, "sonar": {"rays": 1, "reduction": "single"}}
    )
    for x, y in ((1.0, 2.0), (3.0, 1.0), (2.5, 3.0)):
        ranges = env.set_pose(x, y, 0.0)
        for (mx, my, heading), r in zip(env.sonar_poses(), ranges, strict=True):
            want = exit_or_hit(x + mx, y + my, math.cos(heading), math.sin(heading), PILLARS[name])
            assert r == pytest.approx(want, abs=1e-4), (name, x, y, heading)


def test_grid_without_start_gets_a_seeded_free_pose() -> None:
    world = sonarq.World.load(str(DATA / "room.yaml"))
    assert world.start is None
    np.testing.assert_allclose(world.bounds, [-0.5, -0.5, 6.5, 4.5])
    a = sonarq.Env(world, seed=5)
    b = sonarq.Env(world, seed=5)
    np.testing.assert_array_equal(a.reset(), b.reset())
    x, y, _ = a.pose
    assert 0 < x < 6 and 0 < y < 4


def test_bad_map_raises_value_error_naming_file_and_line(tmp_path) -> None:
    bad = tmp_path / "bad.map"
    bad.write_text("2D-Map\nLINES\n0 0 10\n")
    with pytest.raises(ValueError, match=r"bad\.map:3:"):
        sonarq.Env(bad)
