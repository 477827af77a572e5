"""Find the running lab, or start one for the duration of a cross-check and stop it after."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..loopback import free_port


def lab_is_up(base_url: str) -> bool:
    try:
        with urllib.request.urlopen(f"{base_url}/api/presets", timeout=2) as response:
            return bool(response.status == 200)
    except (urllib.error.URLError, OSError, ValueError):
        return False


@contextmanager
def running_lab(base_url: str | None, start_timeout_s: float = 60.0) -> Iterator[str]:
    """The base URL of a running lab: `base_url` when one answers there, else one started here."""
    if base_url and lab_is_up(base_url):
        yield base_url.rstrip("/")
        return
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory(prefix="lightlab-crosscheck-") as data_dir:
        token = os.environ.get("LIGHTLAB_INSTRUCTOR_TOKEN", "crosscheck-token-0123456789")
        env = {**os.environ, "LIGHTLAB_INSTRUCTOR_TOKEN": token}
        env.pop("DATABASE_URL", None)  # a throwaway SQLite database in data_dir
        log_path = Path(data_dir) / "lab.log"
        # The lab's output goes to a file: a pipe nobody reads would fill up and block the lab.
        with log_path.open("w", encoding="utf-8") as log:
            proc = subprocess.Popen(
                [sys.executable, "-m", "lightlab.cli", "serve", "--port", str(port), "--data-dir", data_dir,
                 "--log-level", "warning"],
                env=env, stdout=log, stderr=subprocess.STDOUT,
            )
        try:
            deadline = time.monotonic() + start_timeout_s
            while not lab_is_up(url):
                if proc.poll() is not None:
                    tail = log_path.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-5:]
                    raise RuntimeError(f"the lab exited while starting (code {proc.returncode}): {' / '.join(tail)}")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the lab did not answer at {url} within {start_timeout_s:.0f} s")
                time.sleep(0.2)
            yield url
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
