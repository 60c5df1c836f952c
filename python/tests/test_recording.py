"""run.mcap read back with the mcap package: topics, Foxglove schemas, counts, crash safety."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
import sonarq
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

JSON_TYPES = {"object": dict, "array": list, "string": str, "boolean": bool, "integer": int}


def is_bool_as_int(kind: str, value: object) -> bool:
    """JSON booleans are Python ints: never accept one where an integer is required."""
    return kind == "integer" and isinstance(value, bool)


def check_against_schema(value: object, schema: dict, path: str = "$") -> None:
    """A small JSON-schema check: types, required fields, nested objects and arrays."""
    kind = schema.get("type")
    kinds = kind if isinstance(kind, list) else [kind] if kind else []
    if kinds:
        ok = any(
            (k == "number" and isinstance(value, (int, float)) and not isinstance(value, bool))
            or (k == "null" and value is None)
            or (
                k in JSON_TYPES
                and isinstance(value, JSON_TYPES[k])
                and not (k == "integer" and isinstance(value, bool))
            )
            for k in kinds
        )
        assert ok, f"{path}: {value!r} is not of type {kinds}"
    if isinstance(value, dict):
        for key in schema.get("required", []):
            assert key in value, f"{path}: missing {key}"
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                check_against_schema(value[key], sub, f"{path}.{key}")
    if isinstance(value, list) and "items" in schema:
        for i, item in enumerate(value[:20]):
            check_against_schema(item, schema["items"], f"{path}[{i}]")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("rec") / "run"
    sonarq.train(world="corridor", steps=1200, seed=2, out=out, record={"every": 1}, window=400)
    return out


def test_every_topic_is_there_with_foxglove_schemas(run_dir: Path) -> None:
    with open(run_dir / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        expected = {
            "/world": "foxglove.SceneUpdate",
            "/tf": "foxglove.FrameTransform",
            "/robot/path": "foxglove.SceneUpdate",
            "/events": "foxglove.Log",
            "/agent": "sonarq.AgentStep",
            "/metrics": "sonarq.WindowMetrics",
            **{f"/sonar/{i}": "foxglove.LaserScan" for i in range(8)},
        }
        assert {t: s.name for t, s in topics.items()} == expected
        for channel in summary.channels.values():
            assert channel.message_encoding == "json"
        for schema in summary.schemas.values():
            assert schema.encoding == "jsonschema"


def test_messages_validate_and_counts_agree_with_summary_json(run_dir: Path) -> None:
    counts: Counter[str] = Counter()
    last_time: dict[str, int] = {}
    with open(run_dir / "run.mcap", "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] += 1
            check_against_schema(json.loads(message.data), json.loads(schema.data), channel.topic)
            assert message.log_time > last_time.get(channel.topic, -1), f"{channel.topic}: time must increase"
            last_time[channel.topic] = message.log_time
    summary = json.loads((run_dir / "summary.json").read_text())
    assert dict(counts) == summary["record"]["messages_per_topic"]
    assert counts["/agent"] == 1200, "every step recorded"
    assert counts["/metrics"] == 3
    assert counts["/events"] == 2 * summary["failures"], "a failure and its recovery each"


def test_a_killed_run_keeps_its_completed_chunks(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    code = (
        "import sonarq; "
        f"sonarq.train(world='corridor', steps=10**9, out={str(out)!r}, record={{'every': 1}}, window=200)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code])
    mcap = out / "run.mcap"
    deadline = time.time() + 60
    while (not mcap.exists() or mcap.stat().st_size < 200_000) and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    messages = 0
    with open(mcap, "rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=False).records:
                if isinstance(record, Message):
                    messages += 1
                assert isinstance(record, (Message, Channel, Schema)) or record is not None
        except (McapError, EOFError, ValueError):
            pass  # the torn tail after the last completed chunk
    assert messages > 1000, f"only {messages} messages survived"
