"""Running the corpus against a served lab: each case sent, its answer judged, the memory watched; then
whether the service still does its everyday work. Shared by test_corpus.py and measure.py."""

from __future__ import annotations

import base64
import json
import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from .corpus import AUTH, FORM_TYPE, JSON_TYPE, VALID_PNG, Case, form_part, multipart, scene_text, setup_requests
from .harness import CLOSED, Answer, MemorySampler, Server, exchange, tree_rss

MiB = 1024 * 1024


@dataclass
class Result:
    case: Case
    answer: Answer
    problems: list[str]
    started: float = 0.0  # the wall-clock time it was sent (time.time())

    def line(self) -> str:
        """One line for a person: what came back, what was owed, and the message."""
        a, c = self.answer, self.case
        got = "closed without an answer" if a.status == CLOSED else str(a.status)
        wanted = "/".join("closed" if s == CLOSED else str(s) for s in sorted(c.statuses))
        words = f" with {' & '.join(repr(w) for w in c.words)}" if c.words else ""
        message = " ".join(a.message().split())[:240]
        return (f"{c.id}: got {got} in {a.seconds:.2f}s, wanted {wanted}{words} within {c.seconds:.0f}s: "
                f"{'; '.join(self.problems)} | {message!r}" + (f" [{a.note}]" if a.note else ""))


def judge(case: Case, answer: Answer) -> list[str]:
    """What is wrong with `answer` to `case` (nothing: it is as the contract says)."""
    problems = []
    if answer.status == 500:
        problems.append("500")
    if answer.status not in case.statuses:
        problems.append("status")
    if answer.timed_out or answer.seconds > case.seconds:
        problems.append("too slow")
    if answer.status >= 400 and answer.status != CLOSED and case.json_error:
        error = answer.error()
        content_type = answer.headers.get("content-type", "")
        if error is None or not content_type.startswith("application/json"):
            problems.append("not the JSON error shape")
        else:
            message = error.get("message")
            if error.get("status") != answer.status:
                problems.append("error.status differs")
            if not isinstance(message, str) or not message:
                problems.append("no message")
            elif "Traceback" in message:
                problems.append("a traceback in the message")
            elif answer.status in case.statuses:
                lowered = message.lower()
                missing = [w for w in case.words if not any(a.lower() in lowered for a in w.split("|"))]
                if missing:
                    problems.append(f"message lacks {' & '.join(repr(w) for w in missing)}")
    if answer.status in (429, 503) and "retry-after" not in answer.headers:
        problems.append("no Retry-After")
    return problems


def send(server: Server, case: Case) -> Answer:
    # the client waits past the case's time, so that a slow answer is measured, not cut off
    return exchange(server.port, case.method, case.path, headers=case.headers, body=case.body(),
                    declared_length=case.declared_length, chunked=case.chunked, cut_to=case.cut_to,
                    timeout=max(30.0, 2 * case.seconds))


def prepare(server: Server) -> None:
    """The preset and exercise the corpus aims at."""
    for method, path, body in setup_requests():
        answer = exchange(server.port, method, path, headers=(JSON_TYPE, AUTH), body=body, timeout=60)
        if answer.status != 201:
            raise RuntimeError(f"setting up the corpus: {method} {path} answered {answer.status}: {answer.message()}")


def _compare(server: Server, image: bytes) -> Answer:
    body = multipart(form_part("scene", scene_text(), content_type="application/json"),
                     form_part("image", image, filename="image.png", content_type="image/png"))
    return exchange(server.port, "POST", "/api/compare", body=body, headers=(FORM_TYPE,), timeout=60)


def warm_up(server: Server) -> None:
    """A render and a comparison, so that the workers have started and imported what they use before the
    idle size is taken."""
    render = exchange(server.port, "POST", "/api/render", headers=(JSON_TYPE,), body=scene_text(), timeout=60)
    if render.status != 200:
        raise RuntimeError(f"warming up: a render answered {render.status}: {render.message()}")
    compare = _compare(server, render.body)
    if compare.status != 200:
        raise RuntimeError(f"warming up: a comparison answered {compare.status}: {compare.message()}")


def idle_rss(server: Server, samples: int = 5) -> int:
    """The tree's resident memory at rest: the median of a few samples a little apart."""
    values = []
    for _ in range(samples):
        values.append(tree_rss(server.process.pid))
        time.sleep(0.1)
    return sorted(values)[len(values) // 2]


@dataclass
class Run:
    results: list[Result]
    idle: int  # bytes, before the corpus
    peak: int  # bytes, the largest the tree was during it
    case_peaks: dict[str, int] = field(default_factory=dict)  # by case id: the largest the tree was while it ran
    seconds: float = 0.0

    @property
    def group_peaks(self) -> dict[str, int]:
        peaks: dict[str, int] = {}
        for result in self.results:
            group = result.case.group
            peaks[group] = max(peaks.get(group, 0), self.case_peaks.get(result.case.id, 0))
        return peaks

    def heaviest(self, count: int = 5) -> list[tuple[str, int]]:
        """The cases during which the tree was largest: (case id, bytes over idle)."""
        ranked = sorted(self.case_peaks.items(), key=lambda kv: -kv[1])[:count]
        return [(case, peak - self.idle) for case, peak in ranked]

    @property
    def over_idle(self) -> int:
        return self.peak - self.idle

    def failures(self) -> list[Result]:
        return [r for r in self.results if r.problems]


def run_corpus(server: Server, cases: Iterable[Case]) -> Run:
    """Each case in turn (one client, as an attacker on one connection at a time), the memory sampled throughout."""
    prepare(server)
    warm_up(server)
    idle = idle_rss(server)
    results: list[Result] = []
    started = time.monotonic()
    with MemorySampler(server.process.pid) as sampler:
        for case in cases:
            with sampler.stretch(case.id):
                sent_at = time.time()
                try:
                    answer = send(server, case)
                except OSError as exc:  # refused outright: the server is down
                    answer = Answer(CLOSED, {}, b"", 0.0, note=f"could not connect: {exc}")
            results.append(Result(case, answer, judge(case, answer), sent_at))
    return Run(results, idle, sampler.peak, dict(sampler.marks), time.monotonic() - started)


def everyday_work(server: Server) -> list[str]:
    """What is wrong with the service after the corpus: health, a render, a comparison, a preset write."""
    problems = []
    health = exchange(server.port, "GET", "/api/health", timeout=30)
    if health.status != 200 or health.json().get("status") != "ok":
        problems.append(f"/api/health answered {health.status}: {health.body[:300]!r}")
    scene = scene_text(lights=[{"position": [2, 1, 3, 0]}])  # not drawn before: the pool must draw it
    render = exchange(server.port, "POST", "/api/render", headers=(JSON_TYPE,), body=scene, timeout=60)
    if render.status != 200 or not render.body.startswith(b"\x89PNG"):
        problems.append(f"a normal render answered {render.status}: {render.message()}")
    compare = _compare(server, VALID_PNG)
    if compare.status != 200 or "matching_fraction" not in compare.json():
        problems.append(f"a normal comparison answered {compare.status}: {compare.message()}")
    elif not base64.b64decode(compare.json()["heatmap_png_base64"]).startswith(b"\x89PNG"):
        problems.append("a normal comparison's heatmap is not a PNG")
    preset = json.dumps({"slug": "after-the-corpus", "title": "After", "scene": json.loads(scene)}).encode()
    write = exchange(server.port, "POST", "/api/presets", headers=(JSON_TYPE, AUTH), body=preset, timeout=30)
    if write.status != 201:
        problems.append(f"a preset write answered {write.status}: {write.message()}")
    else:
        read = exchange(server.port, "GET", "/api/presets/after-the-corpus", timeout=30)
        if read.status != 200 or read.json().get("scene") != json.loads(scene):
            problems.append(f"the preset written after the corpus reads back as {read.status}: {read.body[:200]!r}")
    return problems


def incidents(server: Server) -> list[str]:
    """The unexpected errors in the server's log, one line each: the log line that announced it (an incident's
    500, or an error after the client went) and the exception it ended in."""
    lines = server.log().splitlines()
    found = []
    header = ""
    k = 0
    while k < len(lines):
        line = lines[k]
        if "incident" in line:
            header = line.strip()
        elif line.startswith("Traceback"):
            k += 1
            while k < len(lines) and (lines[k].startswith((" ", "Traceback", "During handling", "The above"))
                                      or not lines[k].strip()):
                k += 1
            exception = lines[k].strip() if k < len(lines) else "(the log ends inside the traceback)"
            found.append(f"{header or 'a traceback'} -> {exception}")
            header = ""
        k += 1
    if header:
        found.append(header)
    return found

