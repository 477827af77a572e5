"""The instructor token's rules and file (`lightlab.api.tokens`), and the record of wrong guesses."""

from __future__ import annotations

import os
import re
import stat
import threading
from pathlib import Path

import pytest

from lightlab.api.tokens import (
    MAX_TOKEN_LENGTH,
    MIN_TOKEN_LENGTH,
    TOKEN_FILE_NAME,
    AuthFailures,
    TokenError,
    check_token,
    read_token_file,
    resolve_instructor_token,
    retry_after,
)

GOOD = "a-token-of-20-chars!"


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


# ---------------------------------------------------------------- the token's rules

def test_a_token_of_at_least_16_visible_characters_is_accepted() -> None:
    assert MIN_TOKEN_LENGTH == 16
    assert check_token("x" * 16, "here") == "x" * 16
    assert check_token(GOOD, "here") == GOOD
    assert check_token("~" * MAX_TOKEN_LENGTH, "here") == "~" * MAX_TOKEN_LENGTH


@pytest.mark.parametrize(("token", "says"), [
    ("", "has 0 characters"),
    ("x" * 15, "has 15 characters"),
    ("x" * (MAX_TOKEN_LENGTH + 1), f"has {MAX_TOKEN_LENGTH + 1} characters"),
    ("sixteen chars ok", "contains ' ' at position 7"),
    ("a-token-of-20-chär!!", "contains 'ä' at position 16"),
    ("a-token-of-20-char\t!", "contains '\\t' at position 18"),
])
def test_a_bad_token_is_refused_with_where_and_what_is_allowed(token: str, says: str) -> None:
    with pytest.raises(TokenError) as caught:
        check_token(token, "SOMEWHERE")
    message = str(caught.value)
    assert message.startswith("SOMEWHERE: ") and says in message
    assert "16 to 4096 visible ASCII characters" in message
    assert isinstance(caught.value, ValueError)


def test_a_short_token_is_not_echoed() -> None:
    with pytest.raises(TokenError) as caught:
        check_token("hunter2-secret", "here")
    assert "hunter2" not in str(caught.value)


# ---------------------------------------------------------------- --token-file

@pytest.mark.parametrize("written", [GOOD, GOOD + "\n", GOOD + "\r\n"])
def test_a_token_file_loses_one_trailing_newline(tmp_path: Path, written: str) -> None:
    path = tmp_path / "token"
    path.write_bytes(written.encode())
    assert read_token_file(path) == GOOD


@pytest.mark.parametrize(("content", "says"), [
    (b"", "the file is empty"),
    (b"\n", "the file is empty"),
    (b"short\n", "has 5 characters"),
    (GOOD.encode() + b"\n\n", "contains '\\n'"),  # only one newline is taken off
    (b" " + GOOD.encode(), "contains ' ' at position 0"),
    (GOOD.encode("latin-1") + b"\xe9", "bytes beyond ASCII"),
    (b"x" * 10_000_000, f"has {MAX_TOKEN_LENGTH + 3} characters"),  # read no further than that
])
def test_a_bad_token_file_is_refused_naming_it(tmp_path: Path, content: bytes, says: str) -> None:
    path = tmp_path / "token"
    path.write_bytes(content)
    with pytest.raises(TokenError) as caught:
        read_token_file(path)
    assert str(path) in str(caught.value) and says in str(caught.value)


def test_a_missing_token_file_is_refused_naming_it(tmp_path: Path) -> None:
    with pytest.raises(TokenError, match=re.escape(f"cannot read the instructor token from {tmp_path / 'nope'}: ")):
        read_token_file(tmp_path / "nope")
    with pytest.raises(TokenError, match=re.escape(f"from {tmp_path}: ")):
        read_token_file(tmp_path)  # a folder


# ---------------------------------------------------------------- resolve_instructor_token

def test_a_given_token_is_used_and_no_file_is_made(tmp_path: Path) -> None:
    assert resolve_instructor_token(GOOD, tmp_path / "data") == (GOOD, None)
    assert not (tmp_path / "data").exists()


def test_a_given_short_token_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"LIGHTLAB_INSTRUCTOR_TOKEN or --token-file.*has 8 characters.*16 to 4096"):
        resolve_instructor_token("12345678", tmp_path)
    with pytest.raises(ValueError, match="has 0 characters"):
        resolve_instructor_token("", tmp_path)


def test_without_a_token_one_is_generated_into_a_private_file_and_kept(tmp_path: Path) -> None:
    data = tmp_path / "data" / "deeper"
    old_umask = os.umask(0)  # even a permissive umask does not widen the mode
    try:
        token, path = resolve_instructor_token(None, data)
    finally:
        os.umask(old_umask)
    assert path == (data / TOKEN_FILE_NAME).absolute() and path.is_absolute()
    assert path.read_text() == token + "\n"
    assert mode(path) == 0o600
    assert len(token) >= 40 and check_token(token, "generated") == token
    assert sorted(p.name for p in data.iterdir()) == [TOKEN_FILE_NAME]  # no temporary file left

    assert resolve_instructor_token(None, data) == (token, path)  # a restart: the same token
    other, _ = resolve_instructor_token(None, tmp_path / "elsewhere")
    assert other != token


def test_a_kept_file_is_read_as_it_is(tmp_path: Path) -> None:
    (tmp_path / TOKEN_FILE_NAME).write_text(GOOD + "\n")
    assert resolve_instructor_token(None, tmp_path) == (GOOD, (tmp_path / TOKEN_FILE_NAME).absolute())


def test_a_kept_file_with_a_short_token_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / TOKEN_FILE_NAME
    path.write_text("too-short\n")
    with pytest.raises(TokenError) as caught:
        resolve_instructor_token(None, tmp_path)
    message = str(caught.value)
    assert str(path) in message and "has 9 characters" in message and "delete it" in message
    assert "too-short" not in message
    assert path.read_text() == "too-short\n"  # never replaced behind the instructors' backs


def test_an_unreadable_kept_file_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / TOKEN_FILE_NAME).mkdir()
    kept = tmp_path / TOKEN_FILE_NAME
    with pytest.raises(TokenError, match=re.escape(f"cannot read the instructor token from {kept}")):
        resolve_instructor_token(None, tmp_path)


def test_a_data_folder_that_cannot_be_made_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("")
    with pytest.raises(TokenError, match=re.escape(f"cannot write the generated instructor token to {tmp_path}/a-f")):
        resolve_instructor_token(None, tmp_path / "a-file")


def test_labs_started_together_agree_on_one_token(tmp_path: Path) -> None:
    results: list[tuple[str, Path | None]] = []
    barrier = threading.Barrier(8)

    def start() -> None:
        barrier.wait()
        results.append(resolve_instructor_token(None, tmp_path))

    threads = [threading.Thread(target=start) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 8 and len(set(results)) == 1
    assert results[0][0] == (tmp_path / TOKEN_FILE_NAME).read_text().strip()
    assert [p.name for p in tmp_path.iterdir()] == [TOKEN_FILE_NAME]


# ---------------------------------------------------------------- AuthFailures

def test_five_wrong_tokens_a_minute_then_a_wait() -> None:
    clock = Clock()
    failures = AuthFailures(clock=clock)
    assert (failures.allowed, failures.window_s, failures.max_clients, failures.max_wait_s) == (5, 60, 10_000, 900)
    for _ in range(4):
        assert failures.check("10.0.0.1") is None
        failures.failed("10.0.0.1")
        clock.now += 1
    assert failures.check("10.0.0.1") is None
    failures.failed("10.0.0.1")  # the fifth
    assert failures.check("10.0.0.1") == 60.0
    assert failures.check("10.0.0.2") is None  # per client
    clock.now += 59.5
    assert failures.check("10.0.0.1") == pytest.approx(0.5)
    clock.now += 0.5
    assert failures.check("10.0.0.1") is None


def test_failures_older_than_the_window_do_not_count() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=3, window_s=10, clock=clock)
    for _ in range(10):  # one every 5 s: never 3 within 10 s
        failures.failed("a")
        assert failures.check("a") is None
        clock.now += 5
    failures.failed("a")
    clock.now += 1
    failures.failed("a")
    assert failures.check("a") == 10.0  # three within 10 s: the last two and the one at -5 s


def test_repeated_bursts_double_the_wait_up_to_the_cap() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=2, window_s=10, max_wait_s=50, clock=clock)
    waits = []
    for _ in range(6):
        failures.failed("a")
        failures.failed("a")
        wait = failures.check("a")
        assert wait is not None
        waits.append(wait)
        clock.now += wait
        assert failures.check("a") is None
    assert waits == [10, 20, 40, 50, 50, 50]


def test_the_wait_is_not_made_longer_by_guesses_during_it() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=2, window_s=10, clock=clock)
    failures.failed("a")
    failures.failed("a")
    for _ in range(20):  # requests that were already past check() when the wait began
        failures.failed("a")
    assert failures.check("a") == 10.0


def test_a_quiet_client_is_forgiven_and_forgotten() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=2, window_s=10, max_wait_s=100, clock=clock)
    failures.failed("a")
    failures.failed("a")
    clock.now += 10
    failures.failed("a")
    failures.failed("a")
    assert failures.check("a") == 20.0  # the second burst
    clock.now += 20 + 100  # the wait, then quiet for max_wait_s
    assert failures.check("a") is None and len(failures) == 0
    failures.failed("a")
    failures.failed("a")
    assert failures.check("a") == 10.0  # a first burst again


def test_a_client_with_failures_only_outside_the_window_is_dropped() -> None:
    clock = Clock()
    failures = AuthFailures(clock=clock)
    failures.failed("a")
    assert len(failures) == 1
    clock.now += 60
    assert failures.check("a") is None and len(failures) == 0


def test_the_right_token_forgets_the_failures() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=3, clock=clock)
    failures.failed("a")
    failures.failed("a")
    failures.succeeded("a")
    failures.succeeded("never-seen")
    assert len(failures) == 0
    failures.failed("a")
    failures.failed("a")
    assert failures.check("a") is None  # two of three again, not four


def test_checking_remembers_nothing() -> None:
    failures = AuthFailures()
    for n in range(1000):
        assert failures.check(f"10.0.{n // 256}.{n % 256}") is None
    assert len(failures) == 0


def test_memory_is_bounded_by_dropping_the_least_recently_failing() -> None:
    clock = Clock()
    failures = AuthFailures(allowed=1, window_s=60, max_clients=100, clock=clock)
    failures.failed("first")
    for n in range(10_000):
        if n % 50 == 0:
            failures.failed("first")  # failing again now and then: kept
        failures.failed(f"flood-{n}")
    assert len(failures) == 100
    assert failures.check("first") is not None
    assert failures.check("flood-9999") is not None and failures.check("flood-0") is None


def test_failures_from_many_threads_are_all_counted() -> None:
    failures = AuthFailures(allowed=4000, window_s=3600)
    barrier = threading.Barrier(8)

    def guess() -> None:
        barrier.wait()
        for _ in range(500):
            failures.failed("a")
            failures.check("a")

    threads = [threading.Thread(target=guess) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures.check("a") == pytest.approx(3600, abs=5)  # exactly the 4000th started the wait


@pytest.mark.parametrize(("kwargs", "says"), [
    ({"allowed": 0}, "allowed: must be at least 1"),
    ({"window_s": 0}, "window_s: must be > 0"),
    ({"max_clients": 0}, "max_clients: must be at least 1"),
    ({"window_s": 60, "max_wait_s": 30}, "max_wait_s: must be at least window_s"),
])
def test_bad_settings_are_refused(kwargs: dict[str, float], says: str) -> None:
    with pytest.raises(ValueError, match=says):
        AuthFailures(**kwargs)  # type: ignore[arg-type]


def test_retry_after_is_whole_seconds_and_at_least_one() -> None:
    assert [retry_after(s) for s in (0.0, 0.2, 1.0, 1.01, 59.5, 60.0)] == ["1", "1", "1", "2", "60", "60"]
