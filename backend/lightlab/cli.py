"""`lightlab`: render, validate and compare scenes, print the schema, serve the lab.

Errors are one line on stderr (`lightlab: objects[0].mesh.radius: must be > 0 (got 0)`) with exit
code 1, and no output file is written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .compare import compare_maps, heatmap, png_bytes, read_png
from .meshes import DEFAULT_LIBRARY
from .renderers import PBR_RENDERERS, RENDERERS, RendererUnavailable, render_image
from .renderers.allocator import keep_freed_memory
from .scene import SceneError, load_scene
from .scene.schema import schema_text


class CliError(Exception):
    pass


def _write(path: Path, data: bytes) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".partial")
        tmp.write_bytes(data)
        tmp.replace(path)
    except OSError as exc:
        raise CliError(f"cannot write {path}: {exc.strerror}") from None


def _render(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    image = render_image(scene, args.renderer)
    _write(args.output, png_bytes(image))
    print(f"{args.output}: {scene.viewport.width}x{scene.viewport.height}, renderer {args.renderer}")
    return 0


def _validate(args: argparse.Namespace) -> int:
    from .meshes import build_mesh

    scene = load_scene(args.scene)
    triangles = sum(build_mesh(o.mesh, DEFAULT_LIBRARY, f"objects[{k}].mesh").triangle_count
                    for k, o in enumerate(scene.objects))
    print(f"{args.scene}: valid ({len(scene.lights)} lights, {len(scene.objects)} objects, {triangles} triangles)")
    return 0


def _schema(args: argparse.Namespace) -> int:
    if args.output:
        _write(args.output, schema_text().encode())
    else:
        sys.stdout.write(schema_text())
    return 0


def _read_image(path: Path) -> np.ndarray:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CliError(f"cannot read {path}: {exc.strerror or exc}") from None
    try:
        return read_png(data)
    except Exception:  # PIL's many decode errors
        raise CliError(f"{path}: not a readable image (PNG expected)") from None


def _compare(args: argparse.Namespace) -> int:
    a, b = _read_image(args.a), _read_image(args.b)
    coverage = None
    if args.scene is not None:
        from .renderers import render

        coverage = render(load_scene(args.scene)).coverage
        assert coverage is not None  # the reference's frame always has it
        if coverage.shape != a.shape[:2]:
            raise CliError(f"{args.scene}: its viewport is {coverage.shape[1]}x{coverage.shape[0]}, "
                           f"the images are {a.shape[1]}x{a.shape[0]}")
    try:
        result, maps = compare_maps(a, b, coverage)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    if args.heatmap is not None:
        _write(args.heatmap, png_bytes(heatmap(a, maps)))
    print(json.dumps(result.to_dict(), indent=2) if args.json else result.summary())
    return 0 if result.agree else 1


def _code(args: argparse.Namespace) -> int:
    from .code import CodeError, read_program, write_program
    from .scene import parse_scene

    if args.read:
        try:
            text = args.source.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CliError(f"cannot read {args.source}: {getattr(exc, 'strerror', None) or exc}") from None
        try:
            scene = parse_scene(read_program(text))
        except CodeError as exc:
            raise CliError(f"{args.source}: {exc}") from None
        out = json.dumps(scene.model_dump(mode="json"), indent=2, ensure_ascii=False) + "\n"
    else:
        out = write_program(load_scene(args.source), DEFAULT_LIBRARY).text
    if args.output is None:
        sys.stdout.write(out)
    else:
        _write(args.output, out.encode())
        what = "the scene of" if args.read else "the OpenGL program of"
        print(f"{args.output}: {what} {args.source}", file=sys.stderr)
    return 0


def _serve(args: argparse.Namespace) -> int:
    import logging

    import uvicorn
    from pydantic import ValidationError

    from .api import create_app
    from .api.config import Settings
    from .api.tokens import TokenError, check_token, read_token_file

    if args.token is not None:  # the value is never echoed: it may be the real token
        raise CliError("--token is refused: a command line shows in `ps` to every user of this machine and stays "
                       "in shell history; give the token with --token-file PATH (a file only you can read) or "
                       "the variable LIGHTLAB_INSTRUCTOR_TOKEN instead")
    overrides: dict[str, object] = {}
    for option, field in (("data_dir", "data_dir"), ("frontend_dir", "frontend_dir"), ("cors_origin", "cors_origins"),
                          ("render_workers", "render_workers")):
        if getattr(args, option) is not None:
            overrides[field] = getattr(args, option)
    try:
        if args.token_file is not None:
            overrides["instructor_token"] = read_token_file(args.token_file)
        settings = Settings(**overrides)  # type: ignore[arg-type]
        if args.token_file is None and settings.instructor_token is not None:
            check_token(settings.instructor_token, "LIGHTLAB_INSTRUCTOR_TOKEN")
    except TokenError as exc:
        raise CliError(str(exc)) from None
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        name = ".".join(str(p) for p in err["loc"])
        if name == "instructor_token" and isinstance(err.get("input"), str):
            try:  # the same message as for a token file: what is allowed, and how to make such a token
                check_token(err["input"], "LIGHTLAB_INSTRUCTOR_TOKEN")
            except TokenError as token_error:
                raise CliError(str(token_error)) from None
        raise CliError(f"{name}: {err['msg']}") from None
    level = args.log_level.upper()
    logging.basicConfig(level=level, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    logging.getLogger("alembic").setLevel(max(logging.WARNING, logging.getLevelName(level)))
    try:
        app = create_app(settings)
    except TokenError as exc:  # the kept token file is bad: its message says what to do, no traceback needed
        raise CliError(f"cannot start: {exc}") from None
    except Exception as exc:  # the database cannot be reached or migrated, the data folder is not writable
        logging.getLogger("lightlab").exception("cannot start")
        raise CliError(f"cannot start: {exc}") from None
    token_file = app.state.lightlab.token_file
    if token_file is not None:  # the path, never the token: what is printed stays in container and service logs
        print(f"lightlab: no instructor token was given, so the one kept in {token_file} is used (generated at "
              "the first start, readable by its owner only); give one with --token-file PATH or "
              "LIGHTLAB_INSTRUCTOR_TOKEN", flush=True)
    host = f"[{args.host}]" if ":" in args.host else args.host
    print(f"lightlab: serving at http://{host}:{args.port} (the API's documentation at /docs)", flush=True)
    uvicorn.run(app, host=args.host, port=args.port, log_level=args.log_level, proxy_headers=False)
    return 0


def _crosscheck(args: argparse.Namespace) -> int:
    from .crosscheck import CrossResult, CrossScene, crosscheck
    from .crosscheck.browser import BrowserError

    scenes = []
    for path in args.scenes:
        try:
            scenes.append(CrossScene(name=path.stem, scene=json.loads(path.read_text(encoding="utf-8"))))
        except (OSError, ValueError) as exc:
            raise CliError(f"cannot read {path}: {exc}") from None
    if not scenes and not args.presets:
        raise CliError("name scene files, or --presets for the lab's presets")

    def progress(r: CrossResult) -> None:
        figures = r.error or "; ".join(f"{k}: {c.summary()}" for k, c in r.comparisons.items())
        print(f"{'ok  ' if r.agree else 'FAIL'} {r.name}: {figures}", flush=True)

    try:
        results = crosscheck(scenes, args.out, base_url=args.url, include_presets=args.presets,
                             with_opengl=not args.no_opengl, step_timeout_s=args.timeout, progress=progress)
    except (BrowserError, RuntimeError, OSError) as exc:
        raise CliError(f"crosscheck: {exc}") from None
    failed = [r for r in results if not r.agree]
    print(f"crosscheck: {len(results) - len(failed)} of {len(results)} scenes agree; report: {args.out / 'index.html'}")
    return 1 if failed else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="lightlab", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("render", help="draw a scene to a PNG")
    p.add_argument("scene", type=Path)
    p.add_argument("-o", "--output", type=Path, required=True)
    p.add_argument("--renderer", choices=RENDERERS + PBR_RENDERERS, default="reference",
                   help="reference (numpy), opengl (Mesa's fixed function) or pyrender (physically based)")
    p.set_defaults(run=_render)

    p = sub.add_parser("validate", help="check a scene; exit 1 with the path of the first bad value")
    p.add_argument("scene", type=Path)
    p.set_defaults(run=_validate)

    p = sub.add_parser("schema", help="print the scene format's JSON Schema")
    p.add_argument("-o", "--output", type=Path)
    p.set_defaults(run=_schema)

    p = sub.add_parser("compare", help="compare two PNGs under the lab's rule (docs/rasterization.md); "
                                       "exit 1 when they disagree")
    p.add_argument("a", type=Path, help="the reference image")
    p.add_argument("b", type=Path)
    p.add_argument("--scene", type=Path, help="the scene, for the reference's triangle-id buffer (the edge rule); "
                   "without it every non-matching pixel counts as inside a triangle")
    p.add_argument("--heatmap", type=Path, help="write the diff heatmap PNG here")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(run=_compare)

    p = sub.add_parser("code", help="write the C program (OpenGL 1.x, GLU, GLUT or OSMesa) that draws a scene; "
                       "with --read, read such a program back into a scene")
    p.add_argument("source", type=Path, help="a scene file (or, with --read, a C program)")
    p.add_argument("-o", "--output", type=Path, help="write here (default: standard output)")
    p.add_argument("--read", action="store_true", help="read a program in the lab's subset of C into a scene")
    p.set_defaults(run=_code)

    p = sub.add_parser("serve", help="run the lab's web service (the API and the browser app)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port to listen on (default 8000)")
    p.add_argument("--token-file", type=Path, metavar="PATH",
                   help="read the instructors' bearer token (at least 16 characters) from this file; default: "
                   "$LIGHTLAB_INSTRUCTOR_TOKEN, else the token kept in <data-dir>/instructor-token (generated at "
                   "the first start, mode 0600)")
    # Kept so that it is refused with the reason, not as an unknown option.
    p.add_argument("--token", metavar="TOKEN", help="refused: a command line shows in `ps` and shell history; "
                   "use --token-file or $LIGHTLAB_INSTRUCTOR_TOKEN")
    p.add_argument("--data-dir", type=Path, help="where the SQLite database and uploaded meshes live "
                   "(default ./data; $DATABASE_URL selects PostgreSQL instead)")
    p.add_argument("--frontend-dir", type=Path, metavar="DIR", help="the built browser app served at / "
                   "($LIGHTLAB_FRONTEND_DIR; default: the one the installed package carries, else ./frontend/dist, "
                   "where `npm run build` writes it in the repository)")
    p.add_argument("--cors-origin", action="append", metavar="ORIGIN",
                   help="allow this origin by CORS (repeatable; default: CORS off)")
    p.add_argument("--render-workers", type=int, help="render worker processes (default 2)")
    p.add_argument("--log-level", default="info", choices=["debug", "info", "warning", "error"])
    p.set_defaults(run=_serve)

    p = sub.add_parser("crosscheck", help="draw scenes in headless Chromium and by the renderers, compare, "
                       "write an HTML report; exit 1 when any disagrees")
    p.add_argument("scenes", type=Path, nargs="*", help="scene files")
    p.add_argument("--presets", action="store_true", help="also every preset the lab lists")
    p.add_argument("--url", default="http://127.0.0.1:8000",
                   help="the running lab (default http://127.0.0.1:8000); one is started when none answers")
    p.add_argument("--out", type=Path, default=Path("artifacts/crosscheck"), help="report folder")
    p.add_argument("--no-opengl", action="store_true", help="skip Mesa's renderer")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds allowed for each browser step")
    p.set_defaults(run=_crosscheck)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    keep_freed_memory()
    try:
        code: int = args.run(args)
    except (SceneError, RendererUnavailable, CliError) as exc:
        print(f"lightlab: {exc}", file=sys.stderr)
        return 1
    return code


if __name__ == "__main__":
    sys.exit(main())
