"""The hostile corpus (tests/hostile/corpus.py) against a real `lightlab serve` on loopback, on SQLite and on
PostgreSQL (a fresh database on LIGHTLAB_TEST_POSTGRES_URL's server, dropped after; skipped when it is unset).

The corpus runs once per database, one request at a time as a single client, with the per-client limits raised
(harness.UNTHROTTLED) so that none of it is throttled. Then, for each case: the status is one the contract
allows (never 500), an error is the service's JSON shape with words naming the problem, and the answer is
complete within the case's time (10 s unless it says otherwise: generous, for a slow shared machine). For the
whole run: the resident memory of the server's process tree (the server and its render workers: the sum of
their RSS from /proc, sampled every 50 ms in a thread) stays within MEMORY_BOUND over its idle size, taken
after a warm-up render and comparison; afterwards /api/health is ok and a render, a comparison and a preset
write succeed; and the server logged no unexpected error.

The 429s of the per-client limits at their defaults are a small group of their own, on a server left at the
defaults (SQLite only: the limits are kept in the server's memory, whatever the database).

    timeout 900 .venv/bin/python -m pytest -p no:cacheprovider -q tests/hostile
    LIGHTLAB_POSTGRES=1 source scripts/postgres.sh  # first, for the PostgreSQL run
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import pytest

from .conftest import FIGURES_KEY
from .corpus import Case, burst_cases, corpus, wrong_token_cases
from .harness import UNTHROTTLED, Answer, Server, postgres_database, serve
from .runner import Result, Run, everyday_work, incidents, judge, run_corpus, send

MiB = 1024 * 1024
# The server's process tree may grow by at most this much over its idle size while the corpus runs. Measured
# with tests/hostile/measure.py (docs/limits.md): +103 to +351 MiB over runs on this machine, the heaviest case
# (a 900 KB string read as a C program, in a worker) setting it; the bound leaves room for which worker gets it.
MEMORY_BOUND = 512 * MiB
POSTGRES_URL = os.environ.get("LIGHTLAB_TEST_POSTGRES_URL")


@dataclass
class Outcome:
    database: str
    run: Run
    after: list[str]
    logged: list[str]


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def outcome(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Outcome]:
    """The whole corpus, sent once per database to a fresh server."""
    tmp = tmp_path_factory.mktemp(f"hostile-{request.param}")
    with contextlib_database(request.param) as url, serve(tmp, database_url=url, env=UNTHROTTLED) as server:
        run = run_corpus(server, corpus(server.limits))
        after = everyday_work(server)
        yield Outcome(request.param, run, after, incidents(server))


def contextlib_database(kind: str) -> contextlib.AbstractContextManager[str | None]:
    if kind == "sqlite":
        return contextlib.nullcontext(None)
    if not POSTGRES_URL:
        pytest.skip("PostgreSQL: set LIGHTLAB_TEST_POSTGRES_URL (LIGHTLAB_POSTGRES=1 source scripts/postgres.sh)")
    return postgres_database(POSTGRES_URL)


def report(results: list[Result], what: str) -> str:
    return f"{len(results)} {what}:\n" + "\n".join(r.line() for r in results)


def test_every_case_is_answered_as_the_contract_says(outcome: Outcome) -> None:
    failures = outcome.run.failures()
    if failures:
        pytest.fail(report(failures, f"of {len(outcome.run.results)} cases not answered as owed ({outcome.database})"),
                    pytrace=False)


def test_no_case_gets_a_500(outcome: Outcome) -> None:
    errors = [r for r in outcome.run.results if r.answer.status == 500]
    if errors:
        pytest.fail(report(errors, f"cases answered 500 ({outcome.database})"), pytrace=False)


def test_the_server_logs_no_unexpected_error(outcome: Outcome) -> None:
    if outcome.logged:
        pytest.fail(f"{len(outcome.logged)} lines of the server's log ({outcome.database}):\n"
                    + "\n".join(outcome.logged[:40]), pytrace=False)


def test_memory_stays_within_the_bound(outcome: Outcome, request: pytest.FixtureRequest) -> None:
    run = outcome.run
    worst = max(run.results, key=lambda r: r.answer.seconds)
    figures = {"database": outcome.database, "cases": len(run.results),
               "owed": sum(not r.problems for r in run.results), "worst_s": worst.answer.seconds,
               "worst": worst.case.id, "seconds": run.seconds, "idle_mib": run.idle / MiB,
               "over_idle_mib": run.over_idle / MiB, "bound_mib": MEMORY_BOUND / MiB}
    request.node.user_properties.append((FIGURES_KEY, json.dumps(figures)))
    by_group = ", ".join(f"{group} {(peak - run.idle) / MiB:+.0f} MiB" for group, peak in run.group_peaks.items())
    heaviest = ", ".join(f"{case} {over / MiB:+.0f} MiB" for case, over in run.heaviest())
    if run.over_idle > MEMORY_BOUND:
        pytest.fail(f"the server's process tree reached {run.peak / MiB:.0f} MiB, {run.over_idle / MiB:.0f} MiB over "
                    f"its idle {run.idle / MiB:.0f} MiB (bound: +{MEMORY_BOUND / MiB:.0f} MiB); peaks by group: "
                    f"{by_group}; the heaviest cases: {heaviest}", pytrace=False)


def test_the_service_does_its_everyday_work_afterwards(outcome: Outcome) -> None:
    if outcome.after:
        pytest.fail("\n".join(outcome.after), pytrace=False)


# --------------------------------------------------------------------------- the per-client limits, at the defaults


@pytest.fixture(scope="module")
def default_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with serve(tmp_path_factory.mktemp("hostile-defaults"), workers=1) as server:
        yield server


def test_wrong_tokens_are_slowed_with_429_and_retry_after(default_server: Server) -> None:
    allowed = int(default_server.limits.get("auth_failures_allowed", 5))
    results = []
    for case in wrong_token_cases(allowed + 3):
        answer = send(default_server, case)
        results.append(Result(case, answer, judge(case, answer)))
    statuses = [r.answer.status for r in results]
    lines = report(results, "wrong-token writes").splitlines()
    assert all(s in (401, 403) for s in statuses[:allowed]), "\n".join(lines)
    assert all(s == 429 for s in statuses[allowed + 1:]), "\n".join(lines)
    assert not [r for r in results if r.problems], "\n".join(lines)


def test_a_burst_of_renders_from_one_client_gets_429_with_retry_after(default_server: Server) -> None:
    burst = int(default_server.limits.get("client_burst", 30))
    concurrent = int(default_server.limits.get("client_concurrent_jobs", 4))
    cases = burst_cases(burst + 10)
    with ThreadPoolExecutor(max_workers=2 * concurrent) as pool:
        answers = list(pool.map(lambda case: send(default_server, case), cases))
    results = [Result(case, answer, judge(case, answer)) for case, answer in zip(cases, answers, strict=True)]
    text = report(results, "renders sent at once")
    assert not [r for r in results if r.problems], text
    assert any(r.answer.status == 429 for r in results), text
    assert any(r.answer.status == 200 for r in results), text


def test_the_client_is_served_again_once_it_waits(default_server: Server) -> None:
    """After the burst, a cached render is free: the client is not locked out of what costs nothing."""
    case = burst_cases(1)[0]
    answer = send(default_server, case)
    assert answer.status == 200, Result(case, answer, judge(case, answer)).line()


def test_the_corpus_has_every_group_and_unique_names() -> None:
    cases = corpus()
    assert {case.group for case in cases} == {"json", "http", "scenes", "meshes", "png", "multipart"}
    ids = [case.id for case in cases]
    assert len(ids) == len(set(ids)), "case names must be unique"
    assert all(500 not in case.statuses for case in cases)


def test_the_judge_finds_what_is_wrong_with_an_answer() -> None:
    """The corpus's verdicts can fail: a 500, the wrong status, a message without the words, a body that is
    not the error shape, a slow answer and a 429 without Retry-After are each found."""
    case = Case("json", "example", "POST", "/api/render", lambda: b"", frozenset({400, 429}), ("nested|deep",))

    def answer(status: int, message: str, seconds: float = 0.1, retry_after: bool = False) -> Answer:
        body = json.dumps({"error": {"status": status, "message": message}}).encode()
        headers = {"content-type": "application/json"} | ({"retry-after": "3"} if retry_after else {})
        return Answer(status, headers, body, seconds)

    assert judge(case, answer(400, "not valid JSON: nested 1000 levels deep")) == []
    assert judge(case, answer(429, "too many deep jobs", retry_after=True)) == []
    assert judge(case, answer(500, "internal error")) == ["500", "status"]
    assert judge(case, answer(422, "viewport: too large")) == ["status"]
    assert judge(case, answer(400, "not valid JSON")) == ["message lacks 'nested|deep'"]
    assert judge(case, answer(400, "nested too deeply", seconds=11)) == ["too slow"]
    assert judge(case, answer(429, "too many nested jobs")) == ["no Retry-After"]
    plain = Answer(400, {"content-type": "text/plain"}, b"Invalid HTTP request received.", 0.1)
    assert judge(case, plain) == ["not the JSON error shape"]
