"""Shared test fixtures; the conformance suite's per-scene summary at the end of the run."""

from __future__ import annotations

from dataclasses import asdict, dataclass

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
    depth_differing: int | None = None  # pixels whose stored 24-bit depth differs (None: no depth test)


CONFORMANCE_ROWS = pytest.StashKey[list[ConformanceRow]]()
_PROPERTY = "conformance_row"


@dataclass(frozen=True)
class Recorder:
    """Records rows on the test's report, so they reach the controller under pytest-xdist too."""

    node: pytest.Item

    def append(self, row: ConformanceRow) -> None:
        self.node.user_properties.append((_PROPERTY, asdict(row)))


@pytest.fixture
def conformance_report(request: pytest.FixtureRequest) -> Recorder:
    """Rows for the summary printed by `pytest_terminal_summary`."""
    assert isinstance(request.node, pytest.Item)
    return Recorder(request.node)


_rows: list[ConformanceRow] = []  # this process's collected rows (the controller's, under xdist)


def pytest_configure(config: pytest.Config) -> None:
    _rows.clear()
    _reports.clear()
    config.stash[CONFORMANCE_ROWS] = _rows


_reports: list[str] = []  # where the cross-check wrote its HTML report


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Collect rows from every test report (xdist forwards the workers' reports here)."""
    if report.when == "call":
        _rows.extend(ConformanceRow(**value) for name, value in report.user_properties
                     if name == _PROPERTY and isinstance(value, dict))
        _reports.extend(str(value) for name, value in report.user_properties if name == "crosscheck_report")


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, exitstatus: int,
                            config: pytest.Config) -> None:
    for path in _reports:
        terminalreporter.section("cross-check")
        terminalreporter.write_line(f"cross-check report (browser and Mesa vs reference): {path}")
    rows = config.stash.get(CONFORMANCE_ROWS, [])
    if not rows:
        return
    terminalreporter.section("conformance: reference vs opengl (goal: 0 non-matching)")
    width = max(len(r.scene) for r in rows)
    for r in sorted(rows, key=lambda r: r.scene):
        verdict = ("" if r.agree else "  DISAGREE") + (f" ({r.note})" if r.note else "")
        depth = "" if r.depth_differing is None else f", depth values differing {r.depth_differing}"
        terminalreporter.write_line(f"{r.scene:<{width}}: non-matching {r.non_matching} "
                                    f"(inside {r.non_matching_inside}), max diff {r.max_difference}{depth}{verdict}")
    total = sum(r.non_matching for r in rows)
    agreeing = sum(r.agree for r in rows)
    depths = sum(r.depth_differing or 0 for r in rows)
    terminalreporter.write_line(f"{len(rows)} scenes, {agreeing} agree, {total} non-matching pixels in all, "
                                f"{depths} depth values differing in all")
