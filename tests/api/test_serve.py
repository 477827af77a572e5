"""`lightlab serve` for real: uvicorn on a free loopback port, the lessons listed, Ctrl-C stops it cleanly."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

from .conftest import small_scene


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def test_serve_lists_the_lessons_and_stops_on_sigint(tmp_path: Path) -> None:
    port = free_port()
    env = {k: v for k, v in os.environ.items() if k not in ("LIGHTLAB_INSTRUCTOR_TOKEN", "DATABASE_URL")}
    server = subprocess.Popen(
        [sys.executable, "-m", "lightlab.cli", "serve", "--port", str(port), "--data-dir", str(tmp_path / "data"),
         "--render-workers", "1", "--log-level", "warning"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    try:
        assert server.stdout is not None
        output = ""
        token = None
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and "serving at" not in output:
            line = server.stdout.readline()
            if not line:
                break
            output += line
            found = re.search(r"instructor token .*: (\S+)$", line.strip())
            if found:
                token = found.group(1)
        assert f"serving at http://127.0.0.1:{port}" in output, output
        assert token, output
        assert output.count(token) == 1, output  # printed once, never logged

        base = f"http://127.0.0.1:{port}"
        presets = None
        while time.monotonic() < deadline:
            try:
                presets = httpx.get(f"{base}/api/presets", timeout=5)
                break
            except httpx.TransportError:
                time.sleep(0.1)
        assert presets is not None and presets.status_code == 200
        slugs = {p["slug"] for p in presets.json()["data"] if p["source"] == "lesson"}
        assert {"flat-vs-smooth", "utah-teapot"} <= slugs

        render = httpx.post(f"{base}/api/render", json=small_scene(), timeout=60)
        assert render.status_code == 200 and render.headers["content-type"] == "image/png"
        created = httpx.post(f"{base}/api/presets", headers={"Authorization": f"Bearer {token}"}, timeout=10,
                             json={"slug": "served", "title": "Served", "scene": small_scene()})
        assert created.status_code == 201, created.text
        assert (tmp_path / "data" / "lightlab.db").is_file()
    finally:
        server.send_signal(signal.SIGINT)
        try:
            code = server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            raise
    assert code == 0, output + (server.stdout.read() if server.stdout else "")


def test_serve_refuses_a_short_token(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "lightlab.cli", "serve", "--token", "short", "--data-dir", str(tmp_path)],
        capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert "instructor_token" in result.stderr and "Traceback" not in result.stderr
