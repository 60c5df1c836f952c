"""The wheel's console scripts: the same commands, flags and exit codes as the cargo binaries."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(list(args), capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("command", [[str(BIN / "sonarq"), "train"], [str(BIN / "sonarq-train")]])
def test_train_from_the_wheel_writes_a_run(command: list[str], tmp_path) -> None:
    out = tmp_path / "run"
    o = run(*command, "--steps", "400", "--quiet", "--record", "off", "--out", str(out))
    assert o.returncode == 0, o.stderr
    assert json.loads((out / "summary.json").read_text())["steps"] == 400


def test_exit_codes_match_the_binaries(tmp_path) -> None:
    assert run(str(BIN / "sonarq"), "train", "--steps", "many").returncode == 2
    assert run(str(BIN / "sonarq"), "train", "--steps", "0").returncode == 1
    assert run(str(BIN / "sonarq"), "frobnicate").returncode == 2
    o = run(str(BIN / "sonarq"), "train", "--help")
    assert o.returncode == 0 and "--set" in o.stdout and "sonarq train" in o.stdout
    o = run(
        sys.executable,
        "-m",
        "sonarq",
        "eval",
        "--untrained",
        "--steps",
        "100",
        "--quiet",
        "--out",
        str(tmp_path / "e"),
    )
    assert o.returncode == 0, o.stderr
    world = tmp_path / "w.toml"
    o = run(
        str(BIN / "sonarq-convert"),
        str(Path(__file__).parents[2] / "worlds" / "ring.toml"),
        str(world),
        "--quiet",
    )
    assert o.returncode == 0 and world.exists(), o.stderr
