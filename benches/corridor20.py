"""The 20-wall staircase corridor that ``compare.py`` and ``irsimx_batch.py`` both measure on.

One description: a centreline of 9 straight legs with right-angle bends, 1.5 m wide, closed at
both ends, giving 20 wall segments; the robot's start pose, the world's size, the robot's radius
and the lidar's range. ``irsim_yaml`` writes it as an IR-SIM world: the list form IR-SIM 2.12
reads, or the single-robot mapping irsim-x's ``BatchEnvBase`` parses (which loads only the robot
and its lidar from the YAML: the walls go in with ``add_obstacle``, see ``irsimx_batch.py``).
Imports NumPy only, so it runs in either benchmark venv.
"""

from __future__ import annotations

import numpy as np

# The corridor: its centreline (metres, right-angle bends) and half-width.
CENTRELINE = [(1, 1), (6, 1), (6, 5), (11, 5), (11, 9), (16, 9), (16, 13), (21, 13), (21, 17), (26, 17)]
HALF_WIDTH_M = 0.75
START = (3.0, 0.8, 0.0)  # x, y, theta (rad)
WORLD_SIZE = (27.0, 18.0)  # width, height
ROBOT_RADIUS_M = 0.25
MAX_RANGE_M = 5.0
LIDAR_BEAMS = 8
LIDAR_ANGLE_RANGE_RAD = float(np.pi)
# The fixed command: v = 0.2 m/s, w = 1 rad/s, a circle of radius 0.2 m clear of the walls.
COMMAND = (0.2, 1.0)

Segment = tuple[tuple[float, float], tuple[float, float]]


def corridor_segments() -> list[Segment]:
    """The corridor's outline as 20 wall segments: both sides' offset polylines and the end caps."""
    c = np.array(CENTRELINE, dtype=float)
    d = np.diff(c, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)  # left normals of the legs
    # At a right-angle bend the offset corner is the centre point plus the sum of both normals.
    offsets = np.concatenate([n[:1], n[:-1] + n[1:], n[-1:]])
    left = c + HALF_WIDTH_M * offsets
    right = c - HALF_WIDTH_M * offsets
    outline = [tuple(p) for p in np.concatenate([left, right[::-1]]).round(6).tolist()]
    segments = [(outline[i], outline[(i + 1) % len(outline)]) for i in range(len(outline))]
    assert len(segments) == 20, len(segments)
    return segments


def irsim_yaml(batch: bool = False) -> str:
    """The corridor as IR-SIM YAML text, for IR-SIM 2.12 or (``batch``) irsim-x's batch build.

    IR-SIM takes a list of robots, 2-element velocity limits and the sensor's ``type``; irsim-x's
    ``BatchEnvBase`` reads one robot mapping, 3-element limits (``vx, vy, omega``) and the
    sensor's ``name``. The walls are written either way (``BatchEnvBase`` ignores them).
    """
    limit = "2, 2, 2" if batch else "2, 2"
    robot = f"""  kinematics: {{name: 'diff'}}
  shape: {{name: 'circle', radius: {ROBOT_RADIUS_M}}}
  state: [{START[0]}, {START[1]}, {START[2]}]
  goal: [25, 17, 0]
  vel_min: [-{limit.replace(", ", ", -")}]
  vel_max: [{limit}]
  sensors:
    - {"name" if batch else "type"}: 'lidar2d'
      range_min: 0
      range_max: {MAX_RANGE_M}
      angle_range: {LIDAR_ANGLE_RANGE_RAD}
      number: {LIDAR_BEAMS}
      noise: False
"""
    if not batch:  # a one-element list: indent the mapping under "  - "
        robot = "  - " + robot[2:].replace("\n  ", "\n    ")
    yaml = f"""world:
  width: {WORLD_SIZE[0]}
  height: {WORLD_SIZE[1]}
  step_time: 0.1
  sample_time: 0.1
  collision_mode: 'stop'
  control_mode: 'auto'
robot:
{robot}obstacle:
"""
    for a, b in corridor_segments():
        yaml += f"  - shape: {{name: 'linestring', vertices: [[{a[0]}, {a[1]}], [{b[0]}, {b[1]}]]}}\n"
        yaml += "    state: [0, 0, 0]\n"
    return yaml
