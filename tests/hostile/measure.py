"""The hostile corpus once against a fresh `lightlab serve` (SQLite), as a table for the docs: per case group,
the cases, how many were answered as the contract says, the worst time, and the peak resident memory of the
server's process tree (the server and its render workers) over its idle size.

    .venv/bin/python tests/hostile/measure.py            # every group
    .venv/bin/python tests/hostile/measure.py --failures # and each case that was not answered as owed
    .venv/bin/python tests/hostile/measure.py --postgres URL  # on a PostgreSQL database (it must exist)
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

if __package__ in (None, ""):  # run as a script: import the package from the tests folder
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    __package__ = "hostile"

from hostile.corpus import GROUPS, corpus
from hostile.harness import UNTHROTTLED, serve
from hostile.runner import Run, everyday_work, incidents, run_corpus

MiB = 1024 * 1024


def table(run: Run) -> str:
    rows = [("group", "cases", "as owed", "worst time", "peak memory over idle")]
    for group in GROUPS:
        results = [r for r in run.results if r.case.group == group]
        if not results:
            continue
        worst = max(results, key=lambda r: r.answer.seconds)
        peak = run.group_peaks.get(group, run.idle) - run.idle
        rows.append((group, str(len(results)), str(sum(not r.problems for r in results)),
                     f"{worst.answer.seconds:.2f} s ({worst.case.name})", f"{peak / MiB:+.0f} MiB"))
    rows.append(("all", str(len(run.results)), str(sum(not r.problems for r in run.results)),
                 f"{max(r.answer.seconds for r in run.results):.2f} s", f"{run.over_idle / MiB:+.0f} MiB"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--failures", action="store_true", help="list each case not answered as the contract says")
    parser.add_argument("--postgres", metavar="URL", help="run on this PostgreSQL database instead of SQLite")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="lightlab-hostile-") as tmp, \
            serve(Path(tmp), database_url=args.postgres, env=UNTHROTTLED) as server:
        run = run_corpus(server, corpus(server.limits))
        after = everyday_work(server)
        logged = incidents(server)
    print(f"hostile corpus: {len(run.results)} cases in {run.seconds:.1f} s; idle {run.idle / MiB:.0f} MiB, "
          f"peak {run.peak / MiB:.0f} MiB (the server's process tree, resident)")
    print(table(run))
    print("after the corpus: " + ("health, a render, a comparison and a preset write all fine" if not after
                                  else "; ".join(after)))
    print("heaviest cases: " + ", ".join(f"{case} {over / MiB:+.0f} MiB" for case, over in run.heaviest()))
    if logged:
        print(f"the server logged {len(logged)} unexpected errors, the first: {logged[0]}")
    failures = run.failures()
    if args.failures and failures:
        print(f"\n{len(failures)} cases not answered as owed:")
        for result in failures:
            print("  " + result.line())
    return 0 if not failures and not after else 1


if __name__ == "__main__":
    sys.exit(main())
