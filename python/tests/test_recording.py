"""run.mcap read back with the mcap package: topics, schemas, decoded messages, counts, crash safety.

The Foxglove channels carry the Foxglove SDK's protobuf messages (decoded here with
mcap-protobuf-support from the FileDescriptorSet in the file); sonarq's own two are JSON with
a JSON Schema.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import sonarq
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory

JSON_TYPES = {"object": dict, "array": list, "string": str, "boolean": bool, "integer": int}
STEPS = 1200
EXPECTED_SCHEMAS = {
    "/world": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransform",
    "/robot/path": "foxglove.SceneUpdate",
    "/sonar/cones": "foxglove.SceneUpdate",
    "/events": "foxglove.Log",
    "/agent": "sonarq.AgentStep",
    "/metrics": "sonarq.WindowMetrics",
    **{f"/sonar/{i}": "foxglove.LaserScan" for i in range(8)},
}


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


def decoded_messages(path: Path) -> list[tuple[str, int, Any]]:
    """(topic, log time, message) for every message: protobuf decoded, JSON parsed and checked."""
    factory = DecoderFactory()
    out = []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            assert schema is not None, f"{channel.topic} has a schema"
            if channel.message_encoding == "protobuf":
                decode = factory.decoder_for(channel.message_encoding, schema)
                assert decode is not None, f"{channel.topic}: no decoder for {schema.name}"
                value = decode(message.data)
            else:
                value = json.loads(message.data)
                check_against_schema(value, json.loads(schema.data), channel.topic)
            out.append((channel.topic, message.log_time, value))
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("rec") / "run"
    sonarq.train(world="corridor", steps=STEPS, seed=2, out=out, record={"every": 1}, window=400)
    return out


@pytest.fixture(scope="module")
def messages(run_dir: Path) -> list[tuple[str, int, Any]]:
    return decoded_messages(run_dir / "run.mcap")


def test_every_topic_is_there_with_sdk_and_json_schemas(run_dir: Path) -> None:
    with open(run_dir / "run.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    topics = {c.topic: (summary.schemas[c.schema_id], c) for c in summary.channels.values()}
    assert {t: s.name for t, (s, _) in topics.items()} == EXPECTED_SCHEMAS
    for topic, (schema, channel) in topics.items():
        if schema.name.startswith("foxglove."):
            assert (schema.encoding, channel.message_encoding) == ("protobuf", "protobuf"), topic
        else:
            assert (schema.encoding, channel.message_encoding) == ("jsonschema", "json"), topic


def test_messages_decode_and_counts_agree_with_summary_json(
    run_dir: Path, messages: list[tuple[str, int, Any]]
) -> None:
    counts: Counter[str] = Counter()
    last_time: dict[str, int] = {}
    for topic, log_time, _ in messages:
        counts[topic] += 1
        assert log_time > last_time.get(topic, -1), f"{topic}: time must increase"
        last_time[topic] = log_time
    summary = json.loads((run_dir / "summary.json").read_text())
    stated = {t: n for t, n in summary["record"]["messages_per_topic"].items() if n > 0}
    assert dict(counts) == stated
    failures = summary["failures"]
    assert counts["/agent"] == STEPS, "every step recorded"
    assert counts["/sonar/cones"] == STEPS, "a cone update every step"
    assert counts["/metrics"] == 3
    assert counts["/events"] == 2 * failures, "a failure and its recovery each"
    assert counts["/tf"] >= STEPS + failures, "a pose every step and after every recovery"


def test_no_echo_is_nan_and_never_a_phantom_wall_at_max_range(messages: list[tuple[str, int, Any]]) -> None:
    ranges = [
        r for topic, _, m in messages if topic.startswith("/sonar/") and topic[7:].isdigit() for r in m.ranges
    ]
    assert len(ranges) == STEPS * 8 * 5, "5 rays per sonar per step"
    no_echo = sum(math.isnan(r) for r in ranges)
    assert no_echo > 0, "the corridor's long straights leave rays with no echo"
    assert all(math.isnan(r) or 0.0 <= r < 5.0 for r in ranges), "no range at the 5 m maximum"


def test_cones_frames_and_recovery_poses(messages: list[tuple[str, int, Any]]) -> None:
    cones = [m for topic, _, m in messages if topic == "/sonar/cones"]
    for update in cones[:50]:
        assert [e.frame_id for e in update.entities] == [f"sonar_{i}" for i in range(8)]
        for e in update.entities:
            (tri,) = e.triangles
            assert len(tri.points) % 3 == 0 and 0.0 < tri.color.a < 1.0, "translucent triangles"
    step_ns = 100_000_000
    robot = [t for topic, t, m in messages if topic == "/tf" and m.child_frame_id == "robot"]
    between = [t for t in robot if t % step_ns != 0]
    assert between, "recovery poses between steps"


def test_agent_carries_its_readings_and_coded_input(messages: list[tuple[str, int, Any]]) -> None:
    agent = [m for topic, _, m in messages if topic == "/agent"]
    assert [m["step"] for m in agent] == list(range(STEPS))
    for m in agent[:100]:
        assert len(m["readings_m"]) == 8 and len(m["x"]) == 8, "one reading and one input per sonar"
        assert all(0.0 <= r <= 5.0 for r in m["readings_m"]), "readings in metres"
    events = [m for topic, _, m in messages if topic == "/events"]
    assert events, "the run failed at least once"
    for log in events:
        assert log.message.startswith("step ") and log.message.count("step") == 1, (
            f"the step once: {log.message}"
        )
        assert log.message.count(log.name.split("_")[0]) <= 1, f"the kind once: {log.message}"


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


def test_the_log_shows_what_the_agent_sensed_under_dropouts(tmp_path: Path) -> None:
    out = tmp_path / "deaf"
    sonarq.train(
        world="corridor", steps=200, out=out, record={"every": 1}, env={"sonar": {"dropout_prob": 1.0}}
    )
    messages = decoded_messages(out / "run.mcap")
    ranges = [
        r for topic, _, m in messages if topic.startswith("/sonar/") and topic[7:].isdigit() for r in m.ranges
    ]
    assert ranges and all(math.isnan(r) for r in ranges), "every sonar dropped out: no echo on any ray"
    readings = [r for topic, _, m in messages if topic == "/agent" for r in m["readings_m"]]
    assert readings and all(r == 5.0 for r in readings), "and the agent read max range on every sonar"
