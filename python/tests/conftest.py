"""Shared fixtures for the sonarq test suite."""

from __future__ import annotations

from pathlib import Path

import pytest
import sonarq

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def repo() -> Path:
    """The repository root (shipped worlds live in ``worlds/``)."""
    return REPO


BOX = """
name = "box"
[start]
x = 2.0
y = 1.5
theta_deg = 0
[[wall]]
points = [[0, 0], [4, 0], [4, 3], [0, 3]]
closed = true
"""


@pytest.fixture
def box() -> sonarq.World:
    """A 4 m x 3 m box room with the robot's start at its centre, facing +x."""
    return sonarq.World.from_toml(BOX, source="box.toml")
