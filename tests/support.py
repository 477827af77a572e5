"""What tests of several folders share (importable as `support`: pytest puts tests/ on the path)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def script(name: str) -> ModuleType:
    """The module of scripts/<name>.py (the generators the tests check for freshness), imported once."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def small_scene(**fields: Any) -> dict[str, Any]:
    """A quick scene (64 x 48): one lit sphere."""
    scene: dict[str, Any] = {
        "format": "lightlab-scene/1",
        "viewport": {"width": 64, "height": 48},
        "lights": [{"position": [1, 2, 3, 0]}],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 16, "stacks": 8},
                     "material": {"diffuse": [0.2, 0.5, 0.9, 1]}}],
    }
    scene.update(fields)
    return scene


def reported_rows(terminalreporter: pytest.TerminalReporter, key: str) -> list[dict[str, Any]]:
    """The JSON figures the tests attached to their call reports under `key` (`user_properties`, which
    reach the terminal under pytest-xdist too), for a `pytest_terminal_summary`."""
    return [json.loads(value) for reports in terminalreporter.stats.values() for report in reports
            if getattr(report, "when", "") == "call"
            for name, value in getattr(report, "user_properties", []) if name == key]
