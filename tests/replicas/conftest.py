"""Fixtures of the replica tests: the lab as N `lightlab serve` behind HAProxy on loopback (scripts/topology.py).

The live tests need PostgreSQL (the replicas share one database, as on separate machines): they are skipped
only when LIGHTLAB_TEST_POSTGRES_URL is unset (`LIGHTLAB_POSTGRES=1 source scripts/postgres.sh` sets it; CI
does). HAProxy is not optional: scripts/setup.sh installs it, and a test that needs it fails without it.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

from topology import Topology  # noqa: E402

POSTGRES_URL = os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")


def haproxy() -> str:
    path = shutil.which("haproxy")
    if path is None:
        pytest.fail("haproxy is not installed: scripts/setup.sh installs Debian's haproxy (apt-get install haproxy)")
    return path


@pytest.fixture(scope="module")
def lab() -> Iterator[Topology]:
    """Two replicas, each with its own data folder and one render worker, on a fresh PostgreSQL database."""
    if not POSTGRES_URL:
        pytest.skip("PostgreSQL: set LIGHTLAB_TEST_POSTGRES_URL (`LIGHTLAB_POSTGRES=1 source scripts/postgres.sh`)")
    haproxy()
    with Topology(2, admin_url=POSTGRES_URL, render_workers=1) as topology:
        yield topology
