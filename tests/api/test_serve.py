"""`lightlab serve` for real: uvicorn on a free loopback port, the lessons listed, Ctrl-C stops it cleanly;
the instructor token from a file or the environment (never the command line), or kept in the data folder."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx

from lightlab.loopback import free_port
from support import small_scene

GOOD = "served-token-0123456789"


def clean_env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("LIGHTLAB_INSTRUCTOR_TOKEN", "DATABASE_URL")}
    return {**env, **extra}


@dataclass
class Served:
    base: str
    output: str  # what it printed up to "serving at"


@contextmanager
def serving(data: Path, *options: str, env: dict[str, str] | None = None) -> Iterator[Served]:
    """`lightlab serve` answering on a free port while the block runs; stopped with SIGINT, which must exit 0."""
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "lightlab.cli", "serve", "--port", str(port), "--data-dir", str(data),
         "--render-workers", "1", "--log-level", "warning", *options],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env or clean_env())
    output = ""
    try:
        assert server.stdout is not None
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and "serving at" not in output:
            line = server.stdout.readline()
            if not line:
                break
            output += line
        assert f"serving at http://127.0.0.1:{port}" in output, output
        base = f"http://127.0.0.1:{port}"
        while True:
            try:
                httpx.get(f"{base}/api/health", timeout=5)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline, output
                time.sleep(0.1)
        yield Served(base, output)
    finally:
        server.send_signal(signal.SIGINT)
        try:
            code = server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            raise
    assert code == 0, output + (server.stdout.read() if server.stdout else "")


def create_preset(base: str, token: str, slug: str) -> httpx.Response:
    return httpx.post(f"{base}/api/presets", headers={"Authorization": f"Bearer {token}"}, timeout=10,
                      json={"slug": slug, "title": slug.title(), "scene": small_scene()})


def refused(*options: str, env: dict[str, str] | None = None) -> str:
    """`lightlab serve` that must refuse to start: its standard error."""
    # A port of its own: should it start after all, it must not take anyone's usual one.
    result = subprocess.run([sys.executable, "-m", "lightlab.cli", "serve", "--port", str(free_port()), *options],
                            capture_output=True, text=True, timeout=30, env=env or clean_env())
    assert result.returncode == 1, result.stdout + result.stderr
    assert "Traceback" not in result.stderr and "serving at" not in result.stdout
    return result.stderr


def test_serve_lists_the_lessons_and_stops_on_sigint(tmp_path: Path) -> None:
    with serving(tmp_path / "data", env=clean_env(LIGHTLAB_INSTRUCTOR_TOKEN=GOOD)) as lab:
        presets = httpx.get(f"{lab.base}/api/presets", timeout=5)
        assert presets.status_code == 200
        slugs = {p["slug"] for p in presets.json()["data"] if p["source"] == "lesson"}
        assert {"flat-vs-smooth", "utah-teapot"} <= slugs

        render = httpx.post(f"{lab.base}/api/render", json=small_scene(), timeout=60)
        assert render.status_code == 200 and render.headers["content-type"] == "image/png"
        created = create_preset(lab.base, GOOD, "served")
        assert created.status_code == 201, created.text
        assert (tmp_path / "data" / "lightlab.db").is_file()
    assert GOOD not in lab.output
    assert not (tmp_path / "data" / "instructor-token").exists()  # a token was given: no file is made


def test_a_generated_token_is_kept_private_in_the_data_folder_not_printed_and_reused(tmp_path: Path) -> None:
    data = tmp_path / "data"
    kept = (data / "instructor-token").absolute()
    with serving(data) as lab:
        assert kept.is_file(), lab.output
        assert stat.S_IMODE(kept.stat().st_mode) == 0o600
        token = kept.read_text().rstrip("\n")
        assert len(token) >= 40
        assert token not in lab.output  # container logs keep what is printed
        said = f"lightlab: no instructor token was given, so the one kept in {kept} is used"
        assert lab.output.count(said) == 1, lab.output  # where it is kept, said once
        assert "--token-file" in lab.output and "LIGHTLAB_INSTRUCTOR_TOKEN" in lab.output
        assert create_preset(lab.base, token, "first-run").status_code == 201
        assert create_preset(lab.base, "not-the-token-0123456789", "wrong").status_code == 403

    with serving(data) as lab:  # a restart: the same token, still accepted
        assert kept.read_text().rstrip("\n") == token
        assert token not in lab.output and str(kept) in lab.output
        assert create_preset(lab.base, token, "second-run").status_code == 201


def test_token_file(tmp_path: Path) -> None:
    token_file = tmp_path / "token"
    token_file.write_text(GOOD + "\n")  # as `echo` writes it
    with serving(tmp_path / "data", "--token-file", str(token_file),
                 env=clean_env(LIGHTLAB_INSTRUCTOR_TOKEN="the-environment-loses-0123")) as lab:
        assert create_preset(lab.base, GOOD, "from-a-file").status_code == 201
        assert create_preset(lab.base, "the-environment-loses-0123", "env").status_code == 403
    assert GOOD not in lab.output
    assert not (tmp_path / "data" / "instructor-token").exists()


def test_token_on_the_command_line_is_refused_saying_why_and_what_instead(tmp_path: Path) -> None:
    for options in (["--token", GOOD], [f"--token={GOOD}"]):
        stderr = refused(*options, "--data-dir", str(tmp_path))
        assert "--token is refused" in stderr and "`ps`" in stderr and "shell history" in stderr, stderr
        assert "--token-file" in stderr and "LIGHTLAB_INSTRUCTOR_TOKEN" in stderr
        assert GOOD not in stderr
    assert list(tmp_path.iterdir()) == []  # refused before anything was made


def test_a_short_token_is_refused(tmp_path: Path) -> None:
    stderr = refused("--data-dir", str(tmp_path / "data"), env=clean_env(LIGHTLAB_INSTRUCTOR_TOKEN="short-secret"))
    assert stderr.startswith("lightlab: LIGHTLAB_INSTRUCTOR_TOKEN: the instructor token has 12 characters"), stderr
    assert "16 to 4096 visible ASCII characters" in stderr and "short-secret" not in stderr

    token_file = tmp_path / "token"
    token_file.write_text("fifteen-chars!!\n")
    stderr = refused("--token-file", str(token_file), "--data-dir", str(tmp_path / "data"))
    assert stderr.startswith(f"lightlab: {token_file}: the instructor token has 15 characters"), stderr
    assert "fifteen" not in stderr

    stderr = refused("--token-file", str(tmp_path / "missing"), "--data-dir", str(tmp_path / "data"))
    assert f"cannot read the instructor token from {tmp_path / 'missing'}" in stderr
    assert not (tmp_path / "data").exists()


def test_a_short_kept_token_is_refused(tmp_path: Path) -> None:
    (tmp_path / "instructor-token").write_text("too-short\n")
    stderr = refused("--data-dir", str(tmp_path), "--render-workers", "1")
    assert f"{(tmp_path / 'instructor-token').absolute()}: the instructor token has 9 characters" in stderr, stderr
    assert "delete it" in stderr and "too-short" not in stderr
