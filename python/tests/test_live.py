"""``sonarq.train(live=...)`` and ``sonarq.evaluate(live=...)`` against a real WebSocket viewer.

The viewer is a small client on the standard library's sockets, written from RFC 6455 and the
Foxglove WebSocket protocol (subprotocol ``foxglove.sdk.v1``): it handshakes, reads the
``advertise`` of every channel, subscribes to each, and decodes the message data frames — the
protobuf ones with mcap-protobuf-support from the advertised FileDescriptorSet.
"""

from __future__ import annotations

import base64
import json
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest
import sonarq
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

SUBPROTOCOL = "foxglove.sdk.v1"
TIMEOUT_S = 30.0


class Viewer:
    """A Foxglove WebSocket viewer: every advertised channel subscribed, every message kept."""

    def __init__(self, port: int) -> None:
        deadline = time.monotonic() + TIMEOUT_S
        while True:
            try:
                self.sock = socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S)
                break
            except ConnectionRefusedError:
                assert time.monotonic() < deadline, f"nothing listens on port {port}"
                time.sleep(0.05)
        key = base64.b64encode(os.urandom(16)).decode()
        request = (
            f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
            f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n"
        )
        self.sock.sendall(request.encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self.buf += self._recv()
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        assert head.startswith(b"HTTP/1.1 101"), head
        assert f"sec-websocket-protocol: {SUBPROTOCOL}".encode() in head.lower(), head
        self.channels: dict[int, dict[str, Any]] = {}
        self.received: list[tuple[str, int, bytes]] = []
        self.closed = False

    def close(self) -> None:
        """Closes the connection's socket."""
        self.sock.close()

    def _recv(self) -> bytes:
        data = self.sock.recv(65536)
        if not data:
            raise ConnectionError("closed")
        return data

    def _read_exact(self, n: int) -> bytes:
        while len(self.buf) < n:
            self.buf += self._recv()
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _frame(self) -> tuple[int, bytes]:
        b0, b1 = self._read_exact(2)
        length = b1 & 0x7F
        if length == 126:
            (length,) = struct.unpack(">H", self._read_exact(2))
        elif length == 127:
            (length,) = struct.unpack(">Q", self._read_exact(8))
        assert not b1 & 0x80, "a server frame is never masked"
        assert b0 & 0x80, "the server sends whole messages (no fragments)"
        return b0 & 0x0F, self._read_exact(length)

    def _send_text(self, text: str) -> None:
        payload = text.encode()
        mask = os.urandom(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        n = len(payload)
        length = bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack(">H", n)
        self.sock.sendall(bytes([0x81]) + length + mask + masked)

    def read_until(self, done: Any) -> bool:
        """Reads frames until ``done(self)``, the server closes, or the timeout; ``done(self)``."""
        deadline = time.monotonic() + TIMEOUT_S
        while not done(self) and not self.closed and time.monotonic() < deadline:
            try:
                opcode, payload = self._frame()
            except (ConnectionError, OSError):
                self.closed = True
                break
            if opcode == 0x1:
                self._on_text(json.loads(payload))
            elif opcode == 0x2 and payload[:1] == b"\x01":
                sub, log_time = struct.unpack("<IQ", payload[1:13])
                self.received.append((self.channels[sub]["topic"], log_time, payload[13:]))
            elif opcode == 0x8:
                self.closed = True
        return bool(done(self))

    def _on_text(self, msg: dict[str, Any]) -> None:
        if msg.get("op") != "advertise":
            return
        for c in msg["channels"]:
            self.channels[c["id"]] = c
        subs = [{"id": c["id"], "channelId": c["id"]} for c in msg["channels"]]
        self._send_text(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def on(self, topic: str) -> list[bytes]:
        """The payloads received on ``topic``."""
        return [data for t, _, data in self.received if t == topic]

    def decode(self, topic: str, data: bytes) -> Any:
        """``data`` of ``topic`` decoded by its advertised schema."""
        c = next(c for c in self.channels.values() if c["topic"] == topic)
        if c["encoding"] == "json":
            return json.loads(data)
        schema = Schema(
            id=1,
            name=c["schemaName"],
            encoding=c["schemaEncoding"],
            data=base64.b64decode(c["schema"]),
        )
        decoder = DecoderFactory().decoder_for(c["encoding"], schema)
        assert decoder is not None, topic
        return decoder(data)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def watch(run: Any, port: int) -> tuple[Viewer, dict[str, Any]]:
    """Runs ``run()`` on a thread while a viewer watches it to its end (the server closes)."""
    result: dict[str, Any] = {}
    worker = threading.Thread(target=lambda: result.update(run()))
    worker.start()
    try:
        viewer = Viewer(port)
        try:
            viewer.read_until(lambda v: v.closed)
        finally:
            viewer.close()
    finally:
        worker.join(timeout=120)
    assert not worker.is_alive(), "the run ended"
    return viewer, result


def test_train_live_serves_the_scene_scans_and_poses_and_changes_no_number() -> None:
    port = free_port()
    live = {"enabled": True, "address": "127.0.0.1", "port": port, "rate": 30}
    viewer, summary = watch(lambda: sonarq.train(world="corridor", steps=60, seed=0, live=live), port)
    assert viewer.closed, "the run's end closes the connection"
    topics = {c["topic"] for c in viewer.channels.values()}
    assert {"/world", "/tf", "/sonar/0", "/sonar/7", "/agent", "/robot/path"} <= topics
    world = viewer.decode("/world", viewer.on("/world")[0])
    assert any(len(e.cubes) > 0 for e in world.entities), "the corridor's walls"
    scans = [viewer.decode("/sonar/0", d) for d in viewer.on("/sonar/0")]
    assert scans and all(s.frame_id == "sonar_0" and len(s.ranges) == 5 for s in scans)
    poses = [viewer.decode("/tf", d) for d in viewer.on("/tf")]
    assert any(p.child_frame_id == "robot" for p in poses), "the robot's pose"
    steps = [viewer.decode("/agent", d) for d in viewer.on("/agent")]
    assert steps and all(len(s["readings_m"]) == 8 for s in steps)
    plain = sonarq.train(world="corridor", steps=60, seed=0)
    for key in ("failures", "collisions", "distance_m"):
        assert summary[key] == plain[key], key


def test_ctrl_c_stops_a_live_run_writes_its_files_and_raises_keyboard_interrupt(tmp_path: Path) -> None:
    out = tmp_path / "run"
    # Python's own SIGINT handler, whatever the test runner's disposition the child inherits.
    code = (
        "import signal, sonarq\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "try:\n"
        f"    sonarq.train(world='corridor', steps=100_000, live='127.0.0.1:0', out={str(out)!r})\n"
        "except KeyboardInterrupt:\n"
        "    print('KeyboardInterrupt')\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert child.stderr is not None
    line = child.stderr.readline()
    assert line.startswith("live view: ws://127.0.0.1:"), line
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=TIMEOUT_S)
    assert child.returncode == 0 and stdout.strip() == "KeyboardInterrupt", stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["steps"] < 100_000, summary


def test_evaluate_live_takes_a_host_and_port_string(tmp_path: Any) -> None:
    sonarq.train(world="corridor", steps=200, seed=0, out=tmp_path / "run")
    port = free_port()
    viewer, summary = watch(
        lambda: sonarq.evaluate(
            world="corridor",
            agent=tmp_path / "run" / "agent.json",
            steps=100,
            live=f"127.0.0.1:{port}",
            record={"every": 0},
        ),
        port,
    )
    assert summary["steps"] == 100
    assert viewer.on("/world"), "the latched scene reaches the viewer"


def test_live_keyword_short_forms_are_the_live_table() -> None:
    assert sonarq.config()["live"]["enabled"] is False
    on = sonarq.config(live=True)["live"]
    assert (on["enabled"], on["address"], on["port"], on["rate"]) == (True, "127.0.0.1", 8765, "realtime")
    there = sonarq.config(live="0.0.0.0:9000")["live"]
    assert (there["enabled"], there["address"], there["port"]) == (True, "0.0.0.0", 9000)
    assert sonarq.config(live="[::1]:0")["live"]["address"] == "::1"
    table = sonarq.config(live={"rate": "max"})["live"]
    assert (table["enabled"], table["rate"]) == (False, "max"), "a dict is the table, as in a file"
    assert sonarq.config(live=False)["live"]["enabled"] is False


@pytest.mark.parametrize(
    ("live", "error", "names"),
    [
        ("localhost:99999", ValueError, "99999"),
        ("no host:80", ValueError, "live"),
        (3, TypeError, "live"),
        ({"enabled": True, "rate": "fast"}, ValueError, "fast"),
        ({"enabled": True, "rate": 0}, ValueError, "live.rate"),
    ],
)
def test_bad_live_values_raise_naming_them(live: Any, error: type[Exception], names: str) -> None:
    with pytest.raises(error, match=names):
        sonarq.train(world="corridor", steps=5, live=live)


def test_a_taken_live_port_is_an_oserror_naming_the_address() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(OSError, match=f"127.0.0.1:{port}"):
            sonarq.train(world="corridor", steps=5, live=f"127.0.0.1:{port}")
