"""The hostile corpus's figures (per database: cases, answered as owed, worst time, memory over idle) printed at the
end of the run, from the reports' `user_properties`, so that they reach the terminal under pytest-xdist too."""

from __future__ import annotations

import pytest

from support import reported_rows

FIGURES_KEY = "hostile_figures"


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    rows = reported_rows(terminalreporter, FIGURES_KEY)
    if not rows:
        return
    terminalreporter.section("hostile corpus")
    for row in sorted(rows, key=lambda r: r["database"]):
        terminalreporter.write_line(
            f"{row['database']:<10} {row['cases']} cases, {row['owed']} answered as owed, worst {row['worst_s']:.2f} s "
            f"({row['worst']}), {row['seconds']:.0f} s in all; the server's process tree {row['idle_mib']:.0f} MiB "
            f"idle, peak {row['over_idle_mib']:+.0f} MiB over it (bound +{row['bound_mib']:.0f} MiB)")
