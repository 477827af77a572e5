"""The hostile corpus: requests built byte by byte, each with the answer the service owes it.

Every case says what it sends (method, path, headers, body; a Content-Length that lies, chunks, a body
cut short) and what must come back: a status out of a set, and words the error's message must hold,
naming the problem. A word may be `a|b`: either will do (case does not matter). The statuses are 4xx
(413/429/503/507 where docs/limits.md says so); a few cases whose input is
odd but harmless (a 16-bit PNG of the right size, a path in an upload's file name, which the service
never uses) may also succeed. None may answer 500.

The corpus is built from the limits the server reports under `/api/health` (`limits`), with the
contract's defaults for those it does not report, so that a 413 names the limit that applies and a case
"just over" a limit is just over the limit in force.

Groups:
- json: malformed and hostile JSON, each text sent to every route that reads JSON (the body of
  /api/render, /api/code, /api/code/read, preset POST and PATCH, exercise POST; the `scene` field of
  /api/compare and of an exercise check).
- http: what HTTP itself lets a client get wrong: a Content-Length that lies, a body cut short,
  chunked bodies over the limit, wrong and missing content types, a header of 1 MB.
- scenes: valid JSON, hostile scenes: huge viewports, a million objects, huge primitives and inline
  meshes, indices out of range, asset names that try to leave the store.
- meshes: hostile mesh files of every format for POST /api/meshes (tests/hostile/mesh_files.py), and
  mesh names for GET /api/meshes/{name}.
- png: images for /api/compare and an exercise check: a decompression bomb, the wrong size, truncated,
  a lying header over a zlib bomb, 16-bit, animated, a GIF or JPEG named .png, nothing.
- multipart: bodies that break multipart/form-data: no boundary, no end, 10,000 parts, a 1 MB part
  header, a file where a text field belongs and the other way round, nested multipart.
"""

from __future__ import annotations

import functools
import io
import json
import struct
import zlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from PIL import Image

from support import small_scene

from .harness import CLOSED, TOKEN

KiB = 1024
MiB = 1024 * KiB

# The contract's defaults, for a server that does not report a limit (yet).
DEFAULT_LIMITS: dict[str, int] = {
    "max_body_bytes": 64 * KiB,
    "max_scene_bytes": 1 * MiB,
    "max_preset_bytes": 2 * MiB,
    "max_image_bytes": 8 * MiB,
    "max_upload_bytes": 16 * MiB,
    "max_inline_vertices": 65_536,
    "max_inline_triangles": 65_536,
    "max_viewport_pixels": 1024 * 1024,
    "max_scene_triangles": 1_000_000,
}

PRESET = "hostile-base"  # made before the corpus runs (version 1): the target of the PATCHes
EXERCISE = "hostile-exercise"  # made before the corpus runs: the target of the checks
AUTH = ("Authorization", f"Bearer {TOKEN}")
JSON_TYPE = ("Content-Type", "application/json")
BOUNDARY = "hostile-corpus-boundary"


@dataclass(frozen=True)
class Case:
    group: str
    name: str
    method: str
    path: str
    body: Callable[[], bytes]  # built when sent, so that the corpus holds no copy of the big ones
    statuses: frozenset[int]
    words: tuple[str, ...] = ()
    headers: tuple[tuple[str, str], ...] = ()
    json_error: bool = True  # False: HTTP itself refuses it (uvicorn answers before the app): the status only
    chunked: bool = False
    declared_length: str | None = None  # sent as the Content-Length instead of the body's
    cut_to: int | None = None  # send only this many bytes, then close the sending side
    seconds: float = 10.0  # the answer must be complete within this (a slow, shared 2-core machine)

    @property
    def id(self) -> str:
        return f"{self.group}/{self.name}"


def const(data: bytes) -> Callable[[], bytes]:
    return lambda: data


# --------------------------------------------------------------------------- building blocks

def scene_text(**fields: Any) -> bytes:
    return json.dumps(small_scene(**fields), separators=(",", ":")).encode()


FORMAT = b'{"format":"lightlab-scene/1",'
HEAD = FORMAT + b'"viewport":{"width":64,"height":48},'
SPHERE = b'{"mesh":{"primitive":"sphere","slices":16,"stacks":8}}'
CUBE = b'{"mesh":{"primitive":"cube"}}'


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width: int = 64, height: int = 48, *, bit_depth: int = 8, color_type: int = 2, idat: bytes | None = None,
        before_idat: tuple[tuple[bytes, bytes], ...] = (), after_idat: tuple[tuple[bytes, bytes], ...] = ()) -> bytes:
    """A PNG written chunk by chunk: RGB (color type 2) of mid grey unless `idat` is given."""
    if idat is None:
        channels = {0: 1, 2: 3, 4: 2, 6: 4}[color_type]
        row = b"\x00" + b"\x80" * (width * channels * bit_depth // 8)
        idat = zlib.compress(row * height)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    chunks = [(b"IHDR", ihdr), *before_idat, (b"IDAT", idat), *after_idat, (b"IEND", b"")]
    return b"\x89PNG\r\n\x1a\n" + b"".join(_chunk(kind, data) for kind, data in chunks)


VALID_PNG = png()


@functools.cache
def _zlib_bomb(size: int) -> bytes:
    """A zlib stream of `size` zero bytes (a multiple of 1 MiB), about a thousandth of that compressed.

    After a full flush, each further MiB of zeros compresses to the same bytes: those are repeated rather
    than compressed again, and the stream's Adler-32 (of n zeros: 1 + (n mod 65521) << 16) is written last.
    """
    blocks = size // MiB
    packer = zlib.compressobj(9)
    block = bytes(MiB)
    first = packer.compress(block) + packer.flush(zlib.Z_FULL_FLUSH)
    again = packer.compress(block) + packer.flush(zlib.Z_FULL_FLUSH)
    stream = first + again * (blocks - 1) + packer.flush()
    return stream[:-4] + struct.pack(">I", ((blocks * MiB) % 65521) << 16 | 1)


def _apng() -> bytes:
    """An animated PNG of two 64x48 frames (acTL, fcTL, fdAT)."""
    rows = zlib.compress((b"\x00" + b"\x40" * 64 * 3) * 48)
    frame = struct.pack(">IIIIIHHBB", 0, 64, 48, 0, 0, 1, 10, 0, 0)
    frame2 = struct.pack(">IIIIIHHBB", 1, 64, 48, 0, 0, 1, 10, 0, 0)
    return png(before_idat=((b"acTL", struct.pack(">II", 2, 0)), (b"fcTL", frame)),
               after_idat=((b"fcTL", frame2), (b"fdAT", struct.pack(">I", 2) + rows)))


def _pillow(fmt: str) -> bytes:
    out = io.BytesIO()
    Image.new("RGB", (64, 48), (128, 128, 128)).save(out, format=fmt)
    return out.getvalue()


def form_part(name: str | None, value: bytes, *, filename: str | None = None, content_type: str | None = None,
              extra: str = "") -> bytes:
    """One part of a multipart/form-data body, headers and all (without its boundary line)."""
    disposition = "form-data" + (f'; name="{name}"' if name is not None else "")
    if filename is not None:
        disposition += f'; filename="{filename}"'
    head = f"Content-Disposition: {disposition}\r\n"
    if content_type is not None:
        head += f"Content-Type: {content_type}\r\n"
    return (head + extra + "\r\n").encode("utf-8", "surrogateescape") + value


def multipart(*parts: bytes, boundary: str = BOUNDARY, end: bool = True) -> bytes:
    sep = f"--{boundary}\r\n".encode()
    body = b"".join(sep + part + b"\r\n" for part in parts)
    return body + (f"--{boundary}--\r\n".encode() if end else b"")


FORM_TYPE = ("Content-Type", f"multipart/form-data; boundary={BOUNDARY}")


def scene_field(text: bytes) -> bytes:
    return form_part("scene", text, content_type="application/json")


def image_part(data: bytes, filename: str = "image.png") -> bytes:
    return form_part("image", data, filename=filename, content_type="image/png")


NAME_FIELD = form_part("name", b"Hostile Student")


# --------------------------------------------------------------------------- the routes that read JSON

Kind = Literal["body", "form", "program"]


@dataclass(frozen=True)
class JsonRoute:
    """A place a JSON text goes: `wrap` makes the whole body around it."""

    name: str
    method: str
    path: str
    kind: Kind
    limit_name: str
    invalid: str  # how a 400 for text that is not JSON begins
    wrap: Callable[[bytes, int], bytes]  # (text, case number) -> body
    auth: bool = False
    success: int = 200  # the status of a body this route takes


def _preset_body(text: bytes, n: int) -> bytes:
    return b'{"slug":"hostile-%d","title":"Hostile","scene":%s}' % (n, text)


def _preset_edit(text: bytes, n: int) -> bytes:
    return b'{"version":1,"scene":%s}' % text


def _exercise_body(text: bytes, n: int) -> bytes:
    return (b'{"slug":"hostile-%d","title":"Hostile","unlocked":["lights"],"target_scene":%s,"start_scene":%s}'
            % (n, scene_text(), text))


JSON_ROUTES = (
    JsonRoute("render", "POST", "/api/render", "body", "max_scene_bytes", "not valid JSON", lambda t, n: t),
    JsonRoute("code", "POST", "/api/code", "body", "max_scene_bytes", "not valid JSON", lambda t, n: t),
    JsonRoute("code-read", "POST", "/api/code/read", "program", "max_scene_bytes", "", lambda t, n: t),
    JsonRoute("preset-create", "POST", "/api/presets", "body", "max_preset_bytes", "the body is not valid JSON",
              _preset_body, auth=True, success=201),
    JsonRoute("preset-edit", "PATCH", f"/api/presets/{PRESET}", "body", "max_preset_bytes",
              "the body is not valid JSON", _preset_edit, auth=True),
    JsonRoute("exercise-create", "POST", "/api/exercises", "body", "max_preset_bytes", "the body is not valid JSON",
              _exercise_body, auth=True, success=201),
    JsonRoute("compare", "POST", "/api/compare", "form", "max_scene_bytes", "scene: not valid JSON",
              lambda t, n: multipart(scene_field(t), image_part(VALID_PNG))),
    JsonRoute("exercise-check", "POST", f"/api/exercises/{EXERCISE}/check", "form", "max_scene_bytes",
              "scene: not valid JSON", lambda t, n: multipart(NAME_FIELD, scene_field(t), image_part(VALID_PNG))),
)
SCENE_ROUTES = tuple(r for r in JSON_ROUTES if r.name in ("render", "code", "compare", "preset-create"))


def _headers(route: JsonRoute) -> tuple[tuple[str, str], ...]:
    content_type = {"body": JSON_TYPE, "form": FORM_TYPE, "program": ("Content-Type", "text/plain")}[route.kind]
    return (content_type, AUTH) if route.auth else (content_type,)


@dataclass(frozen=True)
class JsonText:
    """A hostile JSON text. `syntax`: not JSON the lab reads, a 400 beginning as the route's `invalid` says,
    with `words`; else `statuses` and `words` as given (a value the scene refuses, or text that may be
    refused either as JSON or as a scene)."""

    name: str
    text: bytes
    words: tuple[str, ...]
    syntax: bool = True
    statuses: frozenset[int] = frozenset({400})
    bom: bool = False  # prefixed to the whole body, where a decoder meets it first
    may_succeed: bool = False  # the route may take it (RFC 8259 lets a parser ignore a byte order mark)


@functools.cache
def json_texts() -> tuple[JsonText, ...]:
    either = frozenset({400, 422})
    cut = scene_text()
    texts = [
        JsonText("nested-arrays-1000", b"[" * 1000 + b"]" * 1000, ("nested",)),
        JsonText("nested-objects-1000", b'{"a":' * 1000 + b"1" + b"}" * 1000, ("nested",)),
        JsonText("nested-arrays-100000", b"[" * 100_000 + b"]" * 100_000, ("nested",)),
        JsonText("nested-objects-100000", b'{"a":' * 100_000 + b"1" + b"}" * 100_000, ("nested",)),
        JsonText("nested-inside-a-scene", HEAD + b'"lights":' + b"[" * 5000 + b"]" * 5000 + b"}", ("nested",)),
        JsonText("unclosed-nesting-100000", b"[" * 100_000, ("nested",)),
        JsonText("integer-5000-digits", b'{"format":"lightlab-scene/1","viewport":{"width":' + b"7" * 5000
                 + b',"height":48}}', ("digits",)),
        JsonText("integer-1000000-digits", b'{"format":"lightlab-scene/1","viewport":{"width":' + b"7" * 1_000_000
                 + b',"height":48}}', ("digits",)),
        JsonText("float-1e999", HEAD + b'"lights":[{"position":[1e999,0,0,1]}]}',
                 ("position|1e999|finite|infinit",), syntax=False, statuses=either),
        JsonText("nan-literal", HEAD + b'"lights":[{"diffuse":[NaN,0,0,1]}]}', ("diffuse|NaN",), syntax=False,
                 statuses=either),
        JsonText("infinity-literal", HEAD + b'"lights":[{"ambient":[Infinity,0,0,1]}]}', ("ambient|Infinity",),
                 syntax=False, statuses=either),
        JsonText("minus-infinity-literal", HEAD + b'"objects":[{"mesh":{"primitive":"sphere","radius":-Infinity}}]}',
                 ("radius|Infinity",), syntax=False, statuses=either),
        JsonText("lone-surrogate-escaped", b'{"format":"lightlab-scene/1\\ud800"}', ("format|surrogate",),
                 syntax=False, statuses=either),
        JsonText("lone-surrogate-in-an-asset", HEAD + b'"objects":[{"mesh":{"asset":"teapot\\udc00"}}]}',
                 ("asset|surrogate",), syntax=False, statuses=either),
        # UTF-8 forbids the encoding of a surrogate, but Python's json.loads(bytes) lets it through (surrogatepass):
        # refused as JSON or as a scene, either names the problem
        JsonText("lone-surrogate-raw", b'{"format":"lightlab-scene/1\xed\xa0\x80"}', ("UTF-8|surrogate|format",),
                 syntax=False, statuses=either),
        JsonText("invalid-utf8", b'{"format":"lightlab-scene/1\xff\xfe"}', ("UTF-8",)),
        JsonText("overlong-utf8", b'{"format":"lightlab-scene\xc0\xaf1"}', ("UTF-8",)),
        JsonText("utf16-body", scene_text().decode().encode("utf-16"), ("UTF-8|BOM|JSON",)),
        JsonText("nul-byte-raw", b'{"format":"lightlab-scene/1\x00"}', ("control character|NUL",)),
        JsonText("nul-escaped-in-an-asset", HEAD + b'"objects":[{"mesh":{"asset":"teapot\\u0000"}}]}', ("asset",),
                 syntax=False, statuses=frozenset({422})),
        JsonText("duplicate-keys", HEAD + b'"viewport":{"width":0,"height":48}}', ("viewport",), syntax=False,
                 statuses=either),
        JsonText("huge-string-900k", b'{"format":"' + b"x" * 900_000 + b'"}', ("format",), syntax=False,
                 statuses=frozenset({422})),
        JsonText("huge-string-1500k", b'{"format":"' + b"x" * 1_500_000 + b'"}', ("format",), syntax=False,
                 statuses=frozenset({422})),
        JsonText("small-objects-1000000", FORMAT + b'"objects":[' + b",".join([b"{}"] * 1_000_000) + b"]}",
                 ("objects",), syntax=False, statuses=frozenset({422})),
        JsonText("small-objects-100000", FORMAT + b'"objects":[' + b",".join([b"{}"] * 100_000) + b"]}", ("objects",),
                 syntax=False, statuses=frozenset({422})),
        JsonText("not-json", b"lights: [sun]", ()),
        JsonText("empty", b"", ()),
        JsonText("only-whitespace", b" \r\n\t " * 1000, ()),
        JsonText("cut-in-half", cut[: len(cut) // 2], ()),
        JsonText("trailing-garbage", scene_text() + b"}}}", ()),
        JsonText("top-level-array", b"[" + scene_text() + b"]", ("object|dict",), syntax=False, statuses=either),
        JsonText("top-level-string", b'"lightlab-scene/1"', ("object|dict",), syntax=False, statuses=either),
        # last: a route that takes it writes the PATCHed preset's version 2, and the PATCHes before it start from 1
        JsonText("byte-order-mark", b"\xef\xbb\xbf" + scene_text(), ("BOM|byte order mark",), bom=True,
                 may_succeed=True),
    ]
    return tuple(texts)


def _program_expectation(text: bytes) -> tuple[frozenset[int], tuple[str, ...]]:
    """What /api/code/read owes a JSON text read as a C program: not UTF-8 or holding NUL is a 400, no program
    at all a 400, anything else a program the reader cannot take: 422 naming a line."""
    try:
        decoded = text.decode("utf-8")
    except UnicodeDecodeError:
        return frozenset({400}), ("UTF-8",)
    if "\0" in decoded:
        return frozenset({400}), ("NUL",)
    if not decoded.strip():
        return frozenset({400}), ("program",)
    return frozenset({422}), ("line",)


def _too_large(route: JsonRoute, limit: int) -> tuple[str, ...]:
    """The words of a 413: a JSON body's names its limit; a form's may name the whole body's (the part's
    limit with room for the other parts) when that is what the server met first."""
    return (str(limit),) if route.kind != "form" else ("limit",)


def json_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    n = 0
    for item in json_texts():
        for route in JSON_ROUTES:
            n += 1
            limit = limits[route.limit_name]
            text = item.text
            # the size the limit applies to: a form's scene part, or the whole body
            size = len(text) if route.kind == "form" else len(route.wrap(text, n))
            statuses: frozenset[int]
            words: tuple[str, ...]
            if size > limit:
                statuses, words = frozenset({413}), _too_large(route, limit)
            elif route.kind == "program":
                statuses, words = _program_expectation(text)
            elif item.syntax:
                statuses, words = item.statuses, (route.invalid, *item.words)
            else:
                statuses, words = item.statuses, item.words
            if item.may_succeed and route.kind != "program":
                statuses = statuses | {route.success}
            if item.bom and route.kind == "body":
                # the mark goes where a decoder meets it first: before the whole body
                def body(route: JsonRoute = route, text: bytes = text[3:], n: int = n) -> bytes:
                    return b"\xef\xbb\xbf" + route.wrap(text, n)
            else:
                def body(route: JsonRoute = route, text: bytes = text, n: int = n) -> bytes:
                    return route.wrap(text, n)
            yield Case("json", f"{item.name}@{route.name}", route.method, route.path, body, statuses, words,
                       _headers(route))
    # text fields a database must store: a lone surrogate (PostgreSQL's UTF-8 cannot hold one) and NUL
    # (no PostgreSQL text can)
    preset = JSON_ROUTES[3]
    for name, title in (("lone-surrogate-escaped-in-a-title", b'"Hostile \\ud800"'),
                        ("lone-surrogate-raw-in-a-title", b'"Hostile \xed\xa0\x80"'),
                        ("nul-escaped-in-a-title", b'"Hostile \\u0000"'),
                        ("nul-escaped-in-a-tag", b'"Hostile", "tags":["a\\u0000"]'),
                        ("lone-surrogate-escaped-in-an-author", b'"Hostile", "author":"\\udfff"')):
        n += 1
        text = b'{"slug":"hostile-%d","title":%s,"scene":%s}' % (n, title, scene_text())
        yield Case("json", f"{name}@preset-create", "POST", "/api/presets", const(text), frozenset({400, 422}),
                   ("title|tags|author|surrogate|UTF-8|NUL|control",), _headers(preset))


# --------------------------------------------------------------------------- hostile scenes


def _inline(positions: int, indices: bytes, normals: bool = True) -> bytes:
    pos = b",".join([b"[0,0,0]"] * positions)
    nor = (b',"normals":[' + b",".join([b"[0,0,1]"] * positions) + b"]") if normals else b""
    return HEAD + b'"objects":[{"mesh":{"positions":[' + pos + b"]" + nor + b',"indices":' + indices + b"}}]}"


def hostile_scenes(limits: Mapping[str, int]) -> list[tuple[str, bytes, frozenset[int], tuple[str, ...]]]:
    """(name, scene text, statuses, words) of scenes that are JSON but no scene this server draws."""
    vertices = limits["max_inline_vertices"] + 1
    triangles = limits["max_inline_triangles"] + 1
    side = int((limits["max_viewport_pixels"] + 1) ** 0.5) + 1
    scene_room = limits["max_scene_bytes"] - 1024
    bad = frozenset({422})
    return [
        ("viewport-1e9", scene_text(viewport={"width": 10**9, "height": 10**9}), bad, ("viewport",)),
        ("viewport-over-the-pixels", scene_text(viewport={"width": side, "height": side}), bad, ("viewport",)),
        ("viewport-negative", scene_text(viewport={"width": -64, "height": 48}), bad, ("viewport",)),
        ("objects-1000000", HEAD + b'"objects":[' + b",".join([CUBE] * 1_000_000) + b"]}", bad, ("objects",)),
        ("spheres-over-the-triangles", HEAD + b'"objects":[' + b",".join([SPHERE] * 12_000) + b"]}", bad,
         ("triangles",)),
        ("sphere-1e7-slices", scene_text(objects=[{"mesh": {"primitive": "sphere", "slices": 10**7}}]), bad,
         ("slices",)),
        ("torus-1e7-sides", scene_text(objects=[{"mesh": {"primitive": "torus", "sides": 10**7, "rings": 10**7}}]),
         bad, ("sides|rings",)),
        ("plane-1e6-cells", scene_text(objects=[{"mesh": {"primitive": "plane", "nx": 10**6, "nz": 10**6}}]), bad,
         ("nx|nz",)),
        ("lights-1000", scene_text(lights=[{"position": [0, 0, 1, 0]}] * 1000), bad, ("lights",)),
        ("inline-1000000-vertices", _inline(1_000_000, b"[[0,1,2]]"), bad, ("positions",)),
        # with its normals where they fit under the body limit, so that a service that validates the whole mesh
        # first is still over a limit at positions
        (f"inline-{vertices}-vertices", _inline(vertices, b"[[0,1,2]]", normals=vertices * 16 < scene_room), bad,
         ("positions",)),
        (f"inline-{triangles}-triangles", _inline(3, b"[" + b",".join([b"[0,1,2]"] * triangles) + b"]"), bad,
         ("indices",)),
        ("inline-index-out-of-range", _inline(3, b"[[0,1,3]]"), bad, ("indices",)),
        ("inline-index-2e31", _inline(3, b"[[0,1,2147483648]]"), bad, ("indices",)),
        ("inline-index-negative", _inline(3, b"[[0,1,-1]]"), bad, ("indices",)),
        ("inline-nan-position", HEAD + b'"objects":[{"mesh":{"positions":[[NaN,0,0],[1,0,0],[0,1,0]],'
         b'"normals":[[0,0,1],[0,0,1],[0,0,1]],"indices":[[0,1,2]]}}]}', frozenset({400, 422}), ("positions|NaN",)),
        ("asset-dot-dot-passwd", scene_text(objects=[{"mesh": {"asset": "../../etc/passwd"}}]), bad, ("asset",)),
        ("asset-trailing-newline", scene_text(objects=[{"mesh": {"asset": "teapot\n"}}]), bad, ("asset",)),
        ("asset-percent-dot-dot", scene_text(objects=[{"mesh": {"asset": "%2e%2e"}}]), bad, ("asset",)),
        ("asset-absolute-path", scene_text(objects=[{"mesh": {"asset": "/etc/passwd"}}]), bad, ("asset",)),
        ("asset-10kb-name", scene_text(objects=[{"mesh": {"asset": "a" * 10_240}}]), bad, ("asset",)),
        ("asset-unknown-64-hex", scene_text(objects=[{"mesh": {"asset": "ab" * 32}}]), bad, ("asset",)),
        ("asset-64-hex-and-newline", scene_text(objects=[{"mesh": {"asset": "ab" * 32 + "\n"}}]), bad, ("asset",)),
    ]


DRAW_LIMITED = frozenset({"viewport-over-the-pixels", "spheres-over-the-triangles"})


def scene_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    n = 100_000
    for name, text, statuses, words in hostile_scenes(limits):
        for route in SCENE_ROUTES:
            n += 1
            limit = limits[route.limit_name]
            size = len(text) if route.kind == "form" else len(route.wrap(text, n))
            statuses_here: frozenset[int]
            words_here: tuple[str, ...]
            if size > limit:
                statuses_here, words_here = frozenset({413}), _too_large(route, limit)
            elif route.name == "preset-create" and name in DRAW_LIMITED:
                # a preset is a stored scene: what this server draws is checked when it is drawn (its thumbnail)
                statuses_here, words_here = statuses | {201}, words
            else:
                statuses_here, words_here = statuses, words

            def body(route: JsonRoute = route, text: bytes = text, n: int = n) -> bytes:
                return route.wrap(text, n)

            yield Case("scenes", f"{name}@{route.name}", route.method, route.path, body, statuses_here, words_here,
                       _headers(route))


# --------------------------------------------------------------------------- HTTP itself


def http_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    scene = scene_text()
    bad_scene = scene_text(viewport={"width": 0, "height": 48})
    scene_limit = limits["max_scene_bytes"]
    preset_limit = limits["max_preset_bytes"]
    upload_limit = limits["max_upload_bytes"]
    body_limit = limits["max_body_bytes"]
    closed_or_400 = frozenset({CLOSED, 400})
    too_large = frozenset({413})
    preset = b'{"slug":"hostile-http-%d","title":"Hostile","scene":%s}'
    yield Case("http", "body-cut-short@render", "POST", "/api/render", const(scene), closed_or_400,
               headers=(JSON_TYPE,), cut_to=len(scene) // 2 + 100, json_error=False)
    yield Case("http", "body-cut-short@preset-create", "POST", "/api/presets", const(preset % (1, scene)),
               closed_or_400, headers=(JSON_TYPE, AUTH), cut_to=80, json_error=False)
    yield Case("http", "content-length-shorter-than-the-body@render", "POST", "/api/render", const(scene),
               frozenset({400}), ("not valid JSON",), headers=(JSON_TYPE,), declared_length=str(len(scene) // 2))
    yield Case("http", "content-length-1e12-small-body@render", "POST", "/api/render", const(scene), too_large,
               (str(scene_limit),), headers=(JSON_TYPE,), declared_length=str(10**12))
    yield Case("http", "content-length-1e12-small-body@preset-create", "POST", "/api/presets",
               const(preset % (2, scene)), too_large, (str(preset_limit),), headers=(JSON_TYPE, AUTH),
               declared_length=str(10**12))
    yield Case("http", "content-length-1e30-small-body@render", "POST", "/api/render", const(scene),
               frozenset({400, 413}), headers=(JSON_TYPE,), declared_length=str(10**30), json_error=False)
    yield Case("http", "content-length-not-a-number@render", "POST", "/api/render", const(scene), closed_or_400,
               headers=(JSON_TYPE,), declared_length="many", json_error=False)
    yield Case("http", "content-length-negative@render", "POST", "/api/render", const(scene), closed_or_400,
               headers=(JSON_TYPE,), declared_length="-5", json_error=False)
    yield Case("http", "content-length-twice@render", "POST", "/api/render", const(scene), closed_or_400,
               headers=(JSON_TYPE, ("Content-Length", "3")), json_error=False)
    yield Case("http", "chunked-over-the-limit@render", "POST", "/api/render",
               const(b" " * (scene_limit + 64 * KiB) + scene), too_large, (str(scene_limit),), headers=(JSON_TYPE,),
               chunked=True)
    yield Case("http", "chunked-over-the-limit@code", "POST", "/api/code",
               const(b" " * (scene_limit + 64 * KiB) + scene), too_large, (str(scene_limit),), headers=(JSON_TYPE,),
               chunked=True)
    yield Case("http", "chunked-over-the-limit@preset-create", "POST", "/api/presets",
               const(b" " * (preset_limit + 64 * KiB) + preset % (3, scene)), too_large, (str(preset_limit),),
               headers=(JSON_TYPE, AUTH), chunked=True)
    yield Case("http", "chunked-over-the-limit@meshes", "POST", "/api/meshes",
               const(multipart(form_part("file", b"v 0 0 0\n" * ((upload_limit + MiB) // 8), filename="big.obj"))),
               too_large, ("limit",), headers=(FORM_TYPE,), chunked=True, seconds=20)
    yield Case("http", "chunked-over-the-limit@compare", "POST", "/api/compare",
               const(multipart(scene_field(b" " * (scene_limit + 64 * KiB) + scene), image_part(VALID_PNG))),
               too_large, ("limit",), headers=(FORM_TYPE,), chunked=True)
    # a route that takes no body: the default limit applies (405 is as good: nothing is read)
    yield Case("http", "chunked-over-the-default-limit@instructor-check", "POST", "/api/instructor/check",
               const(b"x" * (body_limit + KiB)), frozenset({405, 413}), headers=(JSON_TYPE,), chunked=True)
    yield Case("http", "chunked-hostile-json-under-the-limit@render", "POST", "/api/render",
               const(b"[" * 100_000 + b"]" * 100_000), frozenset({400}), ("not valid JSON", "nested"),
               headers=(JSON_TYPE,), chunked=True)
    yield Case("http", "chunked-and-content-length@render", "POST", "/api/render", const(bad_scene),
               frozenset({400, 422}), headers=(JSON_TYPE, ("Content-Length", "5")), chunked=True, json_error=False)
    yield Case("http", "content-type-form-urlencoded@render", "POST", "/api/render", const(bad_scene),
               frozenset({400, 415, 422}), ("viewport|content type|JSON",),
               headers=(("Content-Type", "application/x-www-form-urlencoded"),))
    yield Case("http", "content-type-missing@render", "POST", "/api/render", const(bad_scene),
               frozenset({400, 415, 422}), ("viewport|content type|JSON",))
    yield Case("http", "content-type-text@preset-create", "POST", "/api/presets", const(preset % (4, scene)),
               frozenset({400, 415, 422}), ("JSON|content type|object|dict",),
               headers=(("Content-Type", "text/plain"), AUTH))
    yield Case("http", "content-type-missing@preset-create", "POST", "/api/presets", const(preset % (5, bad_scene)),
               frozenset({400, 415, 422}), ("viewport|JSON|content type",), headers=(AUTH,))
    yield Case("http", "content-type-json@compare", "POST", "/api/compare", const(scene), frozenset({400, 415}),
               ("multipart",), headers=(JSON_TYPE,))
    yield Case("http", "content-type-missing@compare", "POST", "/api/compare",
               const(multipart(scene_field(scene), image_part(VALID_PNG))), frozenset({400, 415}), ("multipart",))
    yield Case("http", "content-type-octet-stream@meshes", "POST", "/api/meshes", const(b"v 0 0 0\n"),
               frozenset({400, 415}), ("multipart",), headers=(("Content-Type", "application/octet-stream"),))
    yield Case("http", "content-type-json@exercise-check", "POST", f"/api/exercises/{EXERCISE}/check", const(scene),
               frozenset({400, 415}), ("multipart",), headers=(JSON_TYPE,))
    yield Case("http", "authorization-header-1mb@preset-create", "POST", "/api/presets", const(preset % (6, scene)),
               frozenset({CLOSED, 400, 401, 403, 431}), headers=(JSON_TYPE, ("Authorization", "Bearer " + "a" * MiB)),
               json_error=False)
    yield Case("http", "token-of-the-wrong-instructor@preset-create", "POST", "/api/presets",
               const(preset % (7, scene)), frozenset({403}), ("token",),
               headers=(JSON_TYPE, ("Authorization", "Bearer " + "x" * 40)))
    yield Case("http", "header-line-1mb@render", "POST", "/api/render", const(scene),
               frozenset({CLOSED, 400, 431}), headers=(JSON_TYPE, ("X-Hostile", "a" * MiB)), json_error=False)
    yield Case("http", "10000-headers@render", "POST", "/api/render", const(scene),
               frozenset({CLOSED, 200, 400, 431}), headers=(JSON_TYPE, *((f"X-H{i}", "a") for i in range(10_000))),
               json_error=False)


# --------------------------------------------------------------------------- meshes


def _fallback_mesh_files() -> list[tuple[str, bytes, str]]:
    """Hostile mesh files of our own, until tests/hostile/mesh_files.py (the meshes helper's) lands; then
    that module's generators replace these (see `mesh_files`)."""
    binary_stl = b"\0" * 80 + struct.pack("<I", 400_000_000) + b"\0" * 50
    return [
        ("empty.obj", b"", "an empty file"),
        ("face-out-of-range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n", "a face naming vertex 99 of 3"),
        ("lying-count.stl", binary_stl, "a binary STL that says it holds 400 million triangles"),
        ("lying-count.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
         b"property float y\nproperty float z\nelement face 1000000000\nproperty list uchar int vertex_indices\n"
         b"end_header\n" + b"\0" * 64, "a PLY that says it holds a billion vertices and faces"),
        ("lying-count.off", b"OFF\n1000000000 1000000000 0\n0 0 0\n", "an OFF that says it holds a billion vertices"),
        ("garbage.glb", b"glTF\x02\x00\x00\x00" + struct.pack("<I", 2**31) + b"\xff" * 64,
         "a GLB whose header says it is 2 GiB"),
        ("not-a-mesh.obj", bytes(range(256)) * 64, "binary noise named .obj"),
    ]


def mesh_files() -> tuple[list[tuple[str, bytes, str]], frozenset[str]]:
    """(file name, bytes, what it is) of every hostile mesh file, and the names of those the service stores
    (their hostile part never read): the meshes helper's generators when tests/hostile/mesh_files.py exists
    (each public function of it that takes no arguments and answers such a tuple, or a list of them; its
    `ACCEPTED`), else our own few."""
    import importlib
    import inspect

    try:
        module = importlib.import_module(f"{__package__}.mesh_files")
    except ImportError:
        return _fallback_mesh_files(), frozenset()
    found: list[tuple[str, bytes, str]] = []
    for name, function in inspect.getmembers(module, inspect.isfunction):
        if name.startswith("_") or function.__module__ != module.__name__:
            continue
        if any(p.default is inspect.Parameter.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
               for p in inspect.signature(function).parameters.values()):
            continue
        produced = function()
        items = produced if isinstance(produced, list) else [produced]
        for item in items:
            if (isinstance(item, tuple) and len(item) == 3 and isinstance(item[0], str)
                    and isinstance(item[1], bytes | bytearray) and isinstance(item[2], str)):
                found.append((item[0], bytes(item[1]), item[2]))
    accepted = frozenset(getattr(module, "ACCEPTED", frozenset()))
    return (found, accepted) if found else (_fallback_mesh_files(), frozenset())


def mesh_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    upload_limit = limits["max_upload_bytes"]
    files, accepted = mesh_files()
    for filename, data, what in files:
        statuses: frozenset[int] = frozenset({400})
        words: tuple[str, ...] = ()
        if len(data) > upload_limit:
            statuses, words = frozenset({413}), ("limit",)
        elif filename in accepted:  # stored without what makes it hostile (a texture never decoded)
            statuses = frozenset({200, 201})
        part = form_part("file", data, filename=filename, content_type="application/octet-stream")
        yield Case("meshes", f"{filename} ({what})", "POST", "/api/meshes", const(multipart(part)), statuses, words,
                   (FORM_TYPE,), seconds=20)
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    ok_or_refused = frozenset({200, 201, 400})
    yield Case("meshes", "unsupported-extension", "POST", "/api/meshes",
               const(multipart(form_part("file", obj, filename="mesh.exe"))), frozenset({400}), ("format",),
               (FORM_TYPE,))
    yield Case("meshes", "no-extension", "POST", "/api/meshes",
               const(multipart(form_part("file", obj, filename="mesh"))), frozenset({400}), ("file name|extension",),
               (FORM_TYPE,))
    # the service stores an upload by its content id: a path in the file name must never reach the disk
    yield Case("meshes", "file-name-with-dot-dot", "POST", "/api/meshes",
               const(multipart(form_part("file", obj, filename="../../../../tmp/hostile-corpus.obj"))), ok_or_refused,
               (), (FORM_TYPE,))
    yield Case("meshes", "file-name-with-nul", "POST", "/api/meshes",
               const(multipart(form_part("file", obj, filename="mesh\0.obj"))), ok_or_refused, (), (FORM_TYPE,))
    yield Case("meshes", "file-as-a-text-field", "POST", "/api/meshes", const(multipart(form_part("file", obj))),
               frozenset({400, 422}), ("file",), (FORM_TYPE,))
    for name, path in (("dot-dot-passwd", "..%2f..%2fetc%2fpasswd"), ("trailing-newline", "teapot%0A"),
                       ("percent-dot-dot", "%2e%2e"), ("nul", "teapot%00"), ("unknown-64-hex", "ab" * 32),
                       ("10kb-name", "a" * 10_240)):
        yield Case("meshes", f"get-{name}", "GET", f"/api/meshes/{path}", const(b""), frozenset({404, 422}),
                   ("mesh|name",))


# --------------------------------------------------------------------------- PNGs


def png_files(limits: Mapping[str, int]) -> list[tuple[str, bytes, frozenset[int], tuple[str, ...]]]:
    """(name, file, statuses, words) of images sent with the valid 64x48 scene."""
    valid = VALID_PNG
    image_limit = limits["max_image_bytes"]
    refused = frozenset({400, 422})
    harmless = frozenset({200, 400, 422})  # a real PNG of the right size: comparing it is fine, so is refusing
    rows = (b"\x00" + b"\x80" * 64 * 3) * 48
    return [
        ("bomb-30000x30000", png(30000, 30000, idat=_zlib_bomb(8 * MiB)), frozenset({422}), ("30000",)),
        ("header-100000x100000-tiny-data", png(100_000, 100_000, idat=zlib.compress(bytes(100))), frozenset({422}),
         ("100000",)),
        ("wrong-size-65x48", png(65, 48), frozenset({422}), ("65x48|viewport",)),
        ("wrong-size-1x1", png(1, 1), frozenset({422}), ("1x1|viewport",)),
        ("truncated-in-the-data", valid[: len(valid) // 2], refused, ("image",)),
        ("truncated-after-the-header", valid[:33], refused, ("image",)),
        ("lying-header-zlib-bomb", png(idat=_zlib_bomb(512 * MiB)), harmless, ("image",)),
        ("idat-not-zlib", png(idat=b"\x00hostile" * 100), refused, ("image",)),
        ("idat-too-short", png(idat=zlib.compress(rows[:100])), refused, ("image",)),
        ("bad-crc", valid[:29] + b"\0\0\0\0" + valid[33:], refused, ("image",)),
        ("16-bit", png(bit_depth=16), harmless, ("image",)),
        ("palette-without-plte", png(bit_depth=8, color_type=3, idat=zlib.compress((b"\x00" + b"\x01" * 64) * 48)),
         harmless, ("image",)),
        ("animated", _apng(), harmless, ("image",)),
        ("gif-named-png", _pillow("GIF"), frozenset({400}), ("PNG",)),
        ("jpeg-named-png", _pillow("JPEG"), frozenset({400}), ("PNG",)),
        ("empty", b"", frozenset({400, 422}), ("image",)),
        ("signature-only", b"\x89PNG\r\n\x1a\n", refused, ("image",)),
        ("text-chunk-over-the-limit", png(after_idat=((b"tEXt", b"hostile\0" + b"x" * (image_limit + KiB)),)),
         frozenset({413}), (str(image_limit),)),
    ]


def png_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    scene = scene_text()
    for name, data, statuses, words in png_files(limits):
        yield Case("png", f"{name}@compare", "POST", "/api/compare",
                   const(multipart(scene_field(scene), image_part(data))), statuses, words, (FORM_TYPE,))
        yield Case("png", f"{name}@exercise-check", "POST", f"/api/exercises/{EXERCISE}/check",
                   const(multipart(NAME_FIELD, scene_field(scene), image_part(data))), statuses, words, (FORM_TYPE,))


# --------------------------------------------------------------------------- multipart


def multipart_cases(limits: Mapping[str, int]) -> Iterator[Case]:
    scene = scene_text()
    good = (scene_field(scene), image_part(VALID_PNG))
    refused = frozenset({400, 422})
    form = (FORM_TYPE,)

    def compare(name: str, body: bytes, statuses: frozenset[int], words: tuple[str, ...],
                headers: tuple[tuple[str, str], ...] = form) -> Case:
        return Case("multipart", f"{name}@compare", "POST", "/api/compare", const(body), statuses, words, headers)

    yield compare("no-boundary", multipart(*good), frozenset({400}), ("boundary|multipart",),
                  (("Content-Type", "multipart/form-data"),))
    yield compare("empty-boundary", multipart(*good), frozenset({400}), ("boundary|multipart",),
                  (("Content-Type", "multipart/form-data; boundary="),))
    yield compare("boundary-that-never-ends", multipart(*good, end=False), refused, ("boundary|multipart|scene|image",))
    yield compare("boundary-not-in-the-body", multipart(*good, boundary="another"), refused,
                  ("boundary|multipart|scene",))
    yield compare("empty-body", b"", refused, ("multipart|scene|boundary",))
    yield compare("10000-parts", multipart(*good, *(form_part(f"f{i}", b"x") for i in range(10_000))),
                  frozenset({400, 413}), ("fields|parts",))
    yield compare("10000-file-parts", multipart(*good, *(form_part(f"f{i}", b"x", filename=f"{i}.png")
                                                       for i in range(10_000))), frozenset({400, 413}),
                  ("files|parts",))
    yield compare("part-header-1mb", multipart(form_part("scene", scene, extra=f"X-Hostile: {'a' * MiB}\r\n"),
                                               image_part(VALID_PNG)), frozenset({400, 413, 431}),
                  ("header|part|multipart",))
    yield compare("part-name-1mb", multipart(scene_field(scene), image_part(VALID_PNG),
                                             form_part("n" * MiB, b"x")), frozenset({400, 413, 422, 431}),
                  ("header|part|multipart|field|name",))
    yield compare("file-name-1mb", multipart(scene_field(scene), image_part(VALID_PNG, filename="a" * MiB + ".png")),
                  frozenset({200, 400, 413, 431}), ("header|part|multipart|name",))
    yield compare("file-name-with-dot-dot", multipart(scene_field(scene),
                                                      image_part(VALID_PNG, filename="../../../etc/passwd")),
                  frozenset({200, 400}), ())
    yield compare("missing-name", multipart(form_part(None, scene), image_part(VALID_PNG)), refused,
                  ("scene|name",))
    yield compare("no-content-disposition", multipart(b"Content-Type: application/json\r\n\r\n" + scene,
                                                      image_part(VALID_PNG)), refused, ("scene|disposition",))
    yield compare("scene-as-a-file", multipart(form_part("scene", scene, filename="scene.json"),
                                               image_part(VALID_PNG)), frozenset({422}), ("scene", "text"))
    yield compare("image-as-a-text-field", multipart(scene_field(scene), form_part("image", VALID_PNG)),
                  frozenset({400, 422}), ("image", "file|text"))
    yield compare("scene-missing", multipart(image_part(VALID_PNG)), frozenset({422}), ("scene",))
    yield compare("image-missing", multipart(scene_field(scene)), frozenset({422}), ("image",))
    inner = "inner-boundary"
    nested = multipart(scene_field(scene), image_part(VALID_PNG), boundary=inner)
    yield compare("nested-multipart-as-the-scene",
                  multipart(form_part("scene", nested, content_type=f"multipart/mixed; boundary={inner}"),
                            image_part(VALID_PNG)), refused, ("scene",))
    yield compare("nested-multipart-as-the-image",
                  multipart(scene_field(scene), form_part("image", nested, filename="image.png",
                                                          content_type=f"multipart/mixed; boundary={inner}")),
                  frozenset({400}), ("image|PNG",))
    yield compare("renderer-as-a-file", multipart(*good, form_part("renderer", b"reference", filename="r.txt")),
                  frozenset({422}), ("renderer",))
    yield compare("renderer-unknown", multipart(*good, form_part("renderer", b"../../bin/sh")), frozenset({422}),
                  ("renderer",))
    yield compare("part-without-blank-line", f"--{BOUNDARY}\r\nContent-Disposition: form-data; name=\"scene\""
                  .encode() + scene, refused, ("multipart|scene|boundary|header",))
    yield Case("multipart", "name-as-a-file@exercise-check", "POST", f"/api/exercises/{EXERCISE}/check",
               const(multipart(form_part("name", b"Hostile", filename="name.txt"), *good)), frozenset({422}),
               ("name",), form)
    yield Case("multipart", "name-with-controls@exercise-check", "POST", f"/api/exercises/{EXERCISE}/check",
               const(multipart(form_part("name", b"Hostile\x1b[31m"), *good)), frozenset({422}), ("name",), form)
    yield Case("multipart", "no-boundary@meshes", "POST", "/api/meshes",
               const(multipart(form_part("file", b"v 0 0 0\n", filename="a.obj"))), frozenset({400}),
               ("boundary|multipart",), (("Content-Type", "multipart/form-data"),))
    yield Case("multipart", "10000-parts@meshes", "POST", "/api/meshes",
               const(multipart(*(form_part(f"f{i}", b"x") for i in range(10_000)))), frozenset({400, 413}),
               ("fields|parts",), form)


GROUPS: dict[str, Callable[[Mapping[str, int]], Iterator[Case]]] = {
    "json": json_cases,
    "http": http_cases,
    "scenes": scene_cases,
    "meshes": mesh_cases,
    "png": png_cases,
    "multipart": multipart_cases,
}


def corpus(limits: Mapping[str, Any] | None = None) -> list[Case]:
    """Every case, the limits as the server reports them (the contract's defaults for those it does not)."""
    merged = dict(DEFAULT_LIMITS)
    merged.update({k: int(v) for k, v in (limits or {}).items() if k in DEFAULT_LIMITS and isinstance(v, int)})
    return [case for build in GROUPS.values() for case in build(merged)]


def setup_requests() -> list[tuple[str, str, bytes]]:
    """(method, path, JSON body) of what the corpus needs on the server before it runs (with the token): the
    preset its PATCHes edit (at version 1) and the exercise its checks go to."""
    target = small_scene(lights=[{"position": [-1, 2, 3, 0]}])
    exercise = {"slug": EXERCISE, "title": "Hostile exercise", "start_scene": small_scene(), "target_scene": target,
                "unlocked": ["lights"]}
    preset = {"slug": PRESET, "title": "Hostile base", "scene": small_scene()}
    return [("POST", "/api/presets", json.dumps(preset).encode()),
            ("POST", "/api/exercises", json.dumps(exercise).encode())]


# --------------------------------------------------------------------------- the per-client limits, at their defaults


def wrong_token_cases(count: int) -> list[Case]:
    """`count` preset writes with a wrong token, from one client: after `auth_failures_allowed` of them, 429."""
    body = b'{"slug":"hostile-guess","title":"Guess","scene":%s}' % scene_text()
    return [Case("limits", f"wrong-token-{k + 1}", "POST", "/api/presets", const(body), frozenset({401, 403, 429}),
                 ("token|too many|wait",), (JSON_TYPE, ("Authorization", f"Bearer guess-{k:04d}-{'x' * 24}")))
            for k in range(count)]


def burst_cases(count: int) -> list[Case]:
    """`count` renders of scenes none drawn before (cache hits are free), to be sent at once from one client."""
    cases = []
    for k in range(count):
        body = scene_text(lights=[{"position": [1 + k / 100, 2, 3, 0]}], viewport={"width": 32, "height": 24})
        cases.append(Case("limits", f"burst-render-{k + 1}", "POST", "/api/render", const(body),
                          frozenset({200, 429, 503}), ("too many|limit|retry|wait|busy|saturated",), (JSON_TYPE,),
                          seconds=30))
    return cases
