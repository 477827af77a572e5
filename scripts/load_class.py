"""What a class costs: N students on one lab, as open-loop load on loopback, with latency per kind of request.

    .venv/bin/python scripts/load_class.py --url http://127.0.0.1:8000 --students 30,100 --duration 60
    LIGHTLAB_POSTGRES=1 source scripts/postgres.sh    # --topology needs a PostgreSQL server
    .venv/bin/python scripts/load_class.py --topology 2 --students 30,100 --duration 60 --markdown

Each simulated student opens a lesson as the page does (the document and its script and style, then
`GET /api/meshes`, `/api/course`, `/api/presets/{slug}` and the shipped meshes the scene names), then
reads about once a second: the lesson again, the server's render of a lesson scene (`POST /api/render`,
cached: the class is on a few lessons) or a gallery thumbnail; and every 10 s it asks for a comparison
that no cache can answer (`POST /api/compare` with the lesson's scene, one material value changed
per request, and a PNG of the viewport's size: the server's render of the unchanged scene, which
need not agree, only be valid).

Arrivals are open-loop: every request has a time on the student's own clock (Poisson, or periodic
with jitter) and is sent at that time whether or not the earlier ones have answered, and its latency
is counted from that scheduled time, so that a server that falls behind shows its queue instead of
slowing the clients down (coordinated omission). The run is bounded by `--duration` and by
`--max-requests` (the schedule is cut at whichever comes first), and what has not answered
`--grace` seconds after the last send is cancelled and counted as unfinished.

Each student sends its own `X-Forwarded-For` address (10.77.x.y): the lab counts its per-client limits
against that address only when the peer is a trusted proxy (`LIGHTLAB_TRUSTED_PROXIES=127.0.0.1`, as
in the loopback topology, where the load balancer appends the peer). This is a loopback artefact: on
a real network each student's browser has its own address. `--no-forwarded-for` sends none, and the
whole class is then one client to the lab.

Answers: 2xx and 304 are ok; 503 and 429 with Retry-After are the lab refusing work past saturation
(counted apart); any other status, a 503 or 429 without Retry-After, a connection error or a timeout
is an error. Latency percentiles are of the ok answers; throughput is ok answers per second of the
schedule. Only loopback addresses are ever contacted.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import copy
import ipaddress
import json
import math
import os
import platform
import random
import re
import socket
import sys
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import quote, urlsplit

import httpx

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_LESSONS = ("term-diffuse", "term-specular", "flat-vs-smooth")
KINDS = ("page", "lesson", "preset", "render", "thumbnail", "compare")
CACHED_KINDS = ("page", "lesson", "preset", "render", "thumbnail")
READ_MIX = (("preset", 0.45), ("render", 0.45), ("thumbnail", 0.10))
OWN_LESSON_SHARE = 0.9  # the rest of a student's reads are of another of the class's lessons


def loopback_url(url: str) -> str:
    """`url` without a trailing slash, if every address its host names is a loopback address; else SystemExit."""
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise SystemExit(f"load_class: --url {url!r}: must be http://HOST:PORT with a loopback HOST "
                         f"(127.0.0.1, ::1 or localhost)")
    host = parts.hostname
    try:
        addresses = {ipaddress.ip_address(host)}
    except ValueError:
        try:
            infos = socket.getaddrinfo(host, parts.port or 80, proto=socket.IPPROTO_TCP)
        except socket.gaierror as exc:
            raise SystemExit(f"load_class: --url {url!r}: host {host!r} does not resolve ({exc})") from None
        addresses = {ipaddress.ip_address(str(info[4][0]).split("%")[0]) for info in infos}
    outside = sorted(str(a) for a in addresses if not a.is_loopback)
    if outside:
        raise SystemExit(f"load_class: --url {url!r}: host {host!r} is {', '.join(outside)}, not a loopback "
                         f"address; this script only loads a lab on this machine (127.0.0.0/8 or ::1)")
    return url.rstrip("/")


@dataclass
class Lesson:
    slug: str
    version: int
    scene: dict[str, Any]
    png: bytes  # the server's render of the scene: a PNG of the viewport's size
    assets: list[str]  # the shipped meshes the scene names


@dataclass
class Site:
    """What a student's browser asks for: the page's own files and the class's lessons."""
    page_paths: list[str]
    lessons: list[Lesson]


@dataclass(order=True)
class Planned:
    at: float  # seconds after the start
    student: int = field(compare=False)
    kind: str = field(compare=False)
    method: str = field(compare=False)
    path: str = field(compare=False)
    json_body: Any = field(default=None, compare=False)
    form: dict[str, str] | None = field(default=None, compare=False)
    image: bytes | None = field(default=None, compare=False)


@dataclass
class Outcome:
    kind: str
    latency_s: float  # from the scheduled send time to the whole answer
    status: int | None
    verdict: str  # "ok", "503", "429" (both with Retry-After), or what went wrong


def asset_names(scene: Any) -> list[str]:
    """The shipped meshes a scene names (`"mesh": {"asset": name}`), each once."""
    found: list[str] = []

    def walk(value: Any) -> None:
        if isinstance(value, dict):
            mesh = value.get("mesh")
            if isinstance(mesh, dict) and isinstance(mesh.get("asset"), str) and mesh["asset"] not in found:
                found.append(mesh["asset"])
            for item in value.values():
                walk(item)
        elif isinstance(value, list):
            for item in value:
                walk(item)

    walk(scene)
    return found


async def discover(client: httpx.AsyncClient, slugs: list[str]) -> Site:
    """The page's files and each lesson's scene, render and thumbnail, fetched once (which also fills the
    lab's caches, so that the class's reads are the cached reads they are in a lesson after its first minute)."""
    index = await client.get("/")
    index.raise_for_status()
    # the script and style the document names (vite writes them as ./assets/..., relative to the page at /)
    named = re.findall(r'(?:src|href)="\.?/(assets/[^"]+)"', index.text)
    page_paths = ["/", *sorted({"/" + path for path in named})]
    lessons = []
    for slug in slugs:
        got = await client.get(f"/api/presets/{quote(slug)}")
        if got.status_code != 200:
            raise SystemExit(f"load_class: --lessons: GET /api/presets/{slug} answered {got.status_code}: "
                             f"{got.text[:200]}")
        preset = got.json()
        scene = preset["scene"]
        render = await client.post("/api/render", json=scene, timeout=120)
        render.raise_for_status()
        thumbnail = await client.get(f"/api/presets/{quote(slug)}/thumbnail", params={"v": preset["version"]},
                                     timeout=120)
        thumbnail.raise_for_status()
        assets = asset_names(scene)
        for name in assets:
            (await client.get(f"/api/meshes/{quote(name)}", timeout=120)).raise_for_status()
        lessons.append(Lesson(slug, int(preset["version"]), scene, render.content, assets))
    return Site(page_paths, lessons)


def gaps(rng: random.Random, mean_s: float, arrivals: str) -> Iterator[float]:
    """The times between a student's requests: exponential (Poisson arrivals) or the period +-20%."""
    while True:
        yield rng.expovariate(1 / mean_s) if arrivals == "poisson" else mean_s * rng.uniform(0.8, 1.2)


def varied_scene(scene: dict[str, Any], value: float) -> dict[str, Any]:
    """`scene` with the first object's diffuse red set to `value` (0..1): another scene to the lab's caches."""
    changed = copy.deepcopy(scene)
    objects = changed.get("objects") or []
    if objects:
        material = objects[0].setdefault("material", {})
        diffuse = list(material.get("diffuse", [0.8, 0.8, 0.8, 1.0]))
        diffuse[0] = value
        material["diffuse"] = diffuse
    return changed


def plan(site: Site, students: int, *, duration_s: float, max_requests: int, arrivals: str, read_every_s: float,
         compare_every_s: float, ramp_s: float, seed: int) -> list[Planned]:
    """Every request of the run, in the order of its scheduled time, cut at `duration_s` and at `max_requests`."""
    rng = random.Random(seed)
    variants = random.Random(os.urandom(16))  # never the same comparison twice, even across runs on one lab
    lessons = site.lessons
    planned: list[Planned] = []
    for student in range(students):
        own = lessons[student % len(lessons)]
        opened = rng.uniform(0, ramp_s)  # a class opens the lesson within the first seconds
        for path in site.page_paths:
            planned.append(Planned(opened, student, "page", "GET", path if path != "/" else f"/?preset={own.slug}"))
        api = ["/api/meshes", "/api/course", f"/api/presets/{quote(own.slug)}"]
        api += [f"/api/meshes/{quote(name)}" for name in own.assets]
        planned += [Planned(opened, student, "lesson", "GET", path) for path in api]
        at = opened
        for gap in gaps(rng, read_every_s, arrivals):
            at += gap
            if at >= duration_s:
                break
            lesson = own if rng.random() < OWN_LESSON_SHARE or len(lessons) == 1 else rng.choice(lessons)
            kind = rng.choices([k for k, _ in READ_MIX], [w for _, w in READ_MIX])[0]
            if kind == "preset":
                planned.append(Planned(at, student, kind, "GET", f"/api/presets/{quote(lesson.slug)}"))
            elif kind == "render":
                planned.append(Planned(at, student, kind, "POST", "/api/render", json_body=lesson.scene))
            else:
                planned.append(Planned(at, student, kind, "GET",
                                       f"/api/presets/{quote(lesson.slug)}/thumbnail?v={lesson.version}"))
        at = opened + rng.uniform(0, compare_every_s)  # the students' comparisons are not in step
        while at < duration_s:
            scene = varied_scene(own.scene, round(variants.uniform(0.05, 0.95), 9))
            planned.append(Planned(at, student, "compare", "POST", "/api/compare",
                                   form={"scene": json.dumps(scene), "renderer": "reference"}, image=own.png))
            at += next(gaps(rng, compare_every_s, arrivals))
    planned.sort()
    return planned[:max_requests]


def verdict_of(response: httpx.Response) -> str:
    if response.is_success or response.status_code == 304:
        return "ok"
    if response.status_code in (503, 429) and response.headers.get("retry-after"):
        return str(response.status_code)
    return f"HTTP {response.status_code}" + ("" if response.status_code not in (503, 429) else " without Retry-After")


@dataclass
class Run:
    students: int
    duration_s: float
    outcomes: list[Outcome]
    unfinished: Counter[str]
    max_send_lag_s: float
    load_before: tuple[float, float, float]
    load_after: tuple[float, float, float]
    sender_cpu_s: float
    health_after: list[dict[str, Any]]  # /api/health of each replica (or of the one lab --url answers for)


async def run_class(base: str, site: Site, planned: list[Planned], *, students: int, duration_s: float,
                    timeout_s: float, grace_s: float, forwarded_for: bool, health_urls: list[str]) -> Run:
    """Send every planned request at its time (never waiting for earlier answers) and time each answer."""
    outcomes: list[Outcome] = []
    load_before, cpu_before = os.getloadavg(), time.process_time()
    async with contextlib.AsyncExitStack() as stack:
        # a connection pool per student, of 6 as a browser keeps per host: one shared pool of hundreds
        # costs the sender CPU per request that grows with the connections (httpcore scans them all)
        browsers = [await stack.enter_async_context(httpx.AsyncClient(
            base_url=base, limits=httpx.Limits(max_connections=6, max_keepalive_connections=6), timeout=timeout_s,
            trust_env=False)) for _ in range(students)]
        loop = asyncio.get_running_loop()
        start = loop.time() + 0.5
        max_lag = 0.0

        async def send(p: Planned) -> None:
            scheduled = start + p.at
            headers = {"X-Forwarded-For": f"10.77.{p.student // 250}.{p.student % 250 + 1}"} if forwarded_for else {}
            client = browsers[p.student]
            try:
                if p.form is not None:
                    assert p.image is not None
                    response = await client.post(p.path, data=p.form, headers=headers,
                                                 files={"image": ("canvas.png", p.image, "image/png")})
                elif p.json_body is not None:
                    response = await client.request(p.method, p.path, json=p.json_body, headers=headers)
                else:
                    response = await client.request(p.method, p.path, headers=headers)
                outcomes.append(Outcome(p.kind, loop.time() - scheduled, response.status_code, verdict_of(response)))
            except httpx.HTTPError as exc:
                outcomes.append(Outcome(p.kind, loop.time() - scheduled, None, type(exc).__name__))

        tasks: dict[asyncio.Task[None], str] = {}
        for p in planned:
            delay = start + p.at - loop.time()
            if delay > 0:
                await asyncio.sleep(delay)
            max_lag = max(max_lag, loop.time() - (start + p.at))
            task = asyncio.create_task(send(p))
            tasks[task] = p.kind
            task.add_done_callback(lambda t: tasks.pop(t, None))
        pending = set(tasks)
        if pending:
            _, pending = await asyncio.wait(pending, timeout=grace_s)
        unfinished = Counter(tasks.get(t, "?") for t in pending)
        for task in pending:
            task.cancel()
        await asyncio.gather(*pending, return_exceptions=True)
        sender_cpu_s = time.process_time() - cpu_before
        health: list[dict[str, Any]] = []
        for url in health_urls:
            with contextlib.suppress(httpx.HTTPError, ValueError):
                health.append((await browsers[0].get(f"{url}/api/health")).json())
    return Run(students, duration_s, outcomes, unfinished, max_lag, load_before, os.getloadavg(), sender_cpu_s,
               health)


def percentile(sorted_values: list[float], q: float) -> float:
    """The nearest-rank q-th percentile (NaN for none)."""
    if not sorted_values:
        return math.nan
    return sorted_values[min(len(sorted_values) - 1, max(0, math.ceil(q / 100 * len(sorted_values)) - 1))]


@dataclass
class Row:
    kind: str
    sent: int
    ok: int
    per_s: float
    p50_ms: float
    p95_ms: float
    p99_ms: float
    refused_503: int
    refused_429: int
    errors: Counter[str]


def rows_of(run: Run) -> list[Row]:
    rows = []
    groups = [(kind, (kind,)) for kind in KINDS] + [("cached reads", CACHED_KINDS), ("all", KINDS)]
    for name, kinds in groups:
        mine = [o for o in run.outcomes if o.kind in kinds]
        unfinished = sum(n for k, n in run.unfinished.items() if k in kinds)
        if not mine and not unfinished:
            continue
        ok = sorted(o.latency_s * 1000 for o in mine if o.verdict == "ok")
        errors = Counter(o.verdict for o in mine if o.verdict not in ("ok", "503", "429"))
        if unfinished:
            errors["unfinished"] += unfinished
        rows.append(Row(name, len(mine) + unfinished, len(ok), len(ok) / run.duration_s, percentile(ok, 50),
                        percentile(ok, 95), percentile(ok, 99), sum(o.verdict == "503" for o in mine),
                        sum(o.verdict == "429" for o in mine), errors))
    return rows


def error_text(errors: Counter[str]) -> str:
    return ", ".join(f"{n} {what}" for what, n in errors.most_common()) or "0"


def print_table(target: str, runs: list[Run], markdown: bool) -> None:
    header = ["target", "students", "kind", "sent", "ok", "ok/s", "p50 ms", "p95 ms", "p99 ms", "503", "429",
              "errors"]
    lines = []
    for run in runs:
        for row in rows_of(run):
            lines.append([target, str(run.students), row.kind, str(row.sent), str(row.ok), f"{row.per_s:.1f}",
                          f"{row.p50_ms:.0f}", f"{row.p95_ms:.0f}", f"{row.p99_ms:.0f}", str(row.refused_503),
                          str(row.refused_429), error_text(row.errors)])
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|---|---:|---|" + "---:|" * 8 + "---|")
        for line in lines:
            print("| " + " | ".join(line) + " |")
        return
    widths = [max(len(h), *(len(line[i]) for line in lines)) for i, h in enumerate(header)]
    for line in [header, *lines]:
        print("  ".join(cell.ljust(w) if i in (0, 2, 11) else cell.rjust(w) for i, (cell, w) in
                        enumerate(zip(line, widths, strict=True))).rstrip())


def describe(run: Run) -> str:
    labs = []
    for health in run.health_after:
        pool, cache = health.get("render_pool", {}), health.get("render_cache", {})
        labs.append(f"{pool.get('completed', '?')} pool jobs done ({pool.get('failed', '?')} failed, "
                    f"{pool.get('crashed', '?')} workers lost), render cache {cache.get('hits', '?')} hits / "
                    f"{cache.get('misses', '?')} misses, {health.get('clients', {}).get('refused', '?')} jobs refused "
                    f"by the per-client limits")
    return (f"{run.students} students: load average {run.load_before[0]:.2f} before, {run.load_after[0]:.2f} after; "
            f"the sender used {run.sender_cpu_s:.1f} s of CPU and was at most {run.max_send_lag_s * 1000:.0f} ms "
            f"late; since its start, each replica: " + ("; ".join(labs) or "(no /api/health answer)"))


async def measure(base: str, args: argparse.Namespace, health_urls: list[str]) -> tuple[Site, list[Run]]:
    async with httpx.AsyncClient(base_url=base, timeout=60, trust_env=False) as client:
        site = await discover(client, args.lessons)
    for url in health_urls:  # each replica's own caches too: the class's reads are cached reads on every one
        if url != base:
            async with httpx.AsyncClient(base_url=url, timeout=60, trust_env=False) as client:
                await discover(client, args.lessons)
    runs = []
    for students in args.students:
        planned = plan(site, students, duration_s=args.duration, max_requests=args.max_requests,
                       arrivals=args.arrivals, read_every_s=args.read_every, compare_every_s=args.compare_every,
                       ramp_s=args.ramp, seed=args.seed)
        duration = args.duration if len(planned) < args.max_requests else max(planned[-1].at, 1e-3)
        print(f"load_class: {students} students, {len(planned)} requests over {duration:.0f} s ...", file=sys.stderr)
        runs.append(await run_class(base, site, planned, students=students, duration_s=duration,
                                    timeout_s=args.timeout, grace_s=args.grace, forwarded_for=args.forwarded_for,
                                    health_urls=health_urls))
        if students != args.students[-1]:
            await asyncio.sleep(args.pause)  # let the last run's queue drain before the next
    return site, runs


def student_counts(text: str) -> list[int]:
    try:
        counts = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        counts = []
    if not counts or any(n < 1 or n > 5000 for n in counts):
        raise argparse.ArgumentTypeError(f"{text!r}: a comma-separated list of class sizes, each 1 to 5000")
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    target = parser.add_mutually_exclusive_group(required=True)
    target.add_argument("--url", help="a lab that is already running on loopback (a replica or the load balancer)")
    target.add_argument("--topology", type=int, metavar="N",
                        help="start N replicas behind the load balancer on PostgreSQL (scripts/topology.py)")
    parser.add_argument("--render-workers", type=int, metavar="W",
                        help="with --topology: render workers per replica (default: the lab's, 2)")
    parser.add_argument("--students", type=student_counts, default=[30], help="class sizes, e.g. 30,100")
    parser.add_argument("--duration", type=float, default=60.0, help="seconds of arrivals per class size")
    parser.add_argument("--max-requests", type=int, default=50_000, help="at most this many requests per class size")
    parser.add_argument("--arrivals", choices=("poisson", "periodic"), default="poisson",
                        help="each student's clock: Poisson, or periodic with +-20%% jitter")
    parser.add_argument("--read-every", type=float, default=1.0, help="mean seconds between a student's reads")
    parser.add_argument("--compare-every", type=float, default=10.0, help="mean seconds between comparisons")
    parser.add_argument("--ramp", type=float, default=5.0, help="the students open the lesson within these seconds")
    parser.add_argument("--lessons", type=lambda s: [x for x in s.split(",") if x], default=list(DEFAULT_LESSONS),
                        help="the class's lessons (slugs, comma-separated); students are spread over them")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds one request may take")
    parser.add_argument("--grace", type=float, default=30.0, help="seconds to wait for answers after the last send")
    parser.add_argument("--pause", type=float, default=5.0, help="seconds between class sizes")
    parser.add_argument("--seed", type=int, default=1, help="seed of the arrival schedule")
    parser.add_argument("--no-forwarded-for", dest="forwarded_for", action="store_false",
                        help="send no X-Forwarded-For: the whole class is one client to the lab")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown rows")
    args = parser.parse_args(argv)
    if args.duration <= 0 or args.max_requests < 1:
        parser.error("--duration must be positive and --max-requests at least 1")
    if args.render_workers is not None and (args.topology is None or args.render_workers < 1):
        parser.error("--render-workers: at least 1, and only with --topology (a lab at --url has its own)")

    if args.url is not None:
        base = loopback_url(args.url)
        site, runs = asyncio.run(measure(base, args, [base]))
        target_name = f"{base}"
    else:
        if args.topology < 1:
            parser.error("--topology: at least 1 replica")
        sys.path.insert(0, str(ROOT / "scripts"))
        from topology import Topology, TopologyError  # scripts/topology.py: replicas, HAProxy, PostgreSQL

        print(f"load_class: starting {args.topology} replica(s) behind HAProxy on PostgreSQL ...", file=sys.stderr)
        try:
            # warning: no access log line per request, as a busy lab would be run
            with Topology(replicas=args.topology, log_level="warning", render_workers=args.render_workers) as topology:
                base = loopback_url(topology.url)
                replicas = [loopback_url(replica.url) for replica in topology.replicas]
                site, runs = asyncio.run(measure(base, args, replicas))
        except TopologyError as exc:
            print(f"load_class: --topology {args.topology}: {exc}", file=sys.stderr)
            return 1
        target_name = f"{args.topology} replica{'s' if args.topology > 1 else ''} via HAProxy"
        if args.render_workers is not None:
            target_name += f", {args.render_workers} render worker{'s' if args.render_workers > 1 else ''} each"

    print(f"load_class: {target_name}; lessons {', '.join(lesson.slug for lesson in site.lessons)}; "
          f"{args.arrivals} arrivals, reads every {args.read_every:g} s, a comparison every {args.compare_every:g} s; "
          f"{'each student its own X-Forwarded-For (10.77.x.y)' if args.forwarded_for else 'no X-Forwarded-For'}; "
          f"{os.cpu_count()} cores, {platform.machine()}; {time.strftime('%Y-%m-%d %H:%M')}")
    for run in runs:
        print("  " + describe(run))
    print()
    print_table(target_name, runs, args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
