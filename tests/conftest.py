"""Shared test fixtures; the conformance suite's per-scene summary at the end of the run."""

from __future__ import annotations

from dataclasses import dataclass

import pytest


@dataclass(frozen=True)
class ConformanceRow:
    """One scene's comparison of the reference and opengl renderers."""

    scene: str
    non_matching: int
    non_matching_inside: int
    max_difference: int
    agree: bool
    note: str = ""


CONFORMANCE_ROWS = pytest.StashKey[list[ConformanceRow]]()


@pytest.fixture(scope="session")
def conformance_report(request: pytest.FixtureRequest) -> list[ConformanceRow]:
    """Rows collected by tests/test_conformance.py, printed by `pytest_terminal_summary`."""
    return request.config.stash.setdefault(CONFORMANCE_ROWS, [])


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, exitstatus: int,
                            config: pytest.Config) -> None:
    rows = config.stash.get(CONFORMANCE_ROWS, [])
    if not rows:
        return
    terminalreporter.section("conformance: reference vs opengl (goal: 0 non-matching)")
    width = max(len(r.scene) for r in rows)
    for r in sorted(rows, key=lambda r: r.scene):
        verdict = ("" if r.agree else "  DISAGREE") + (f" ({r.note})" if r.note else "")
        terminalreporter.write_line(f"{r.scene:<{width}}: non-matching {r.non_matching} "
                                    f"(inside {r.non_matching_inside}), max diff {r.max_difference}{verdict}")
    total = sum(r.non_matching for r in rows)
    agreeing = sum(r.agree for r in rows)
    terminalreporter.write_line(f"{len(rows)} scenes, {agreeing} agree, {total} non-matching pixels in all")
