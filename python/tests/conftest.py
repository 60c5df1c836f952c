"""Shared fixtures for the sonarq test suite."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def repo() -> Path:
    """The repository root (shipped worlds live in ``worlds/``)."""
    return REPO
