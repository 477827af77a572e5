"""Where the package's own data lies (the mesh assets, the lesson presets, the migrations, a packaged
browser app): inside the package, found through importlib.resources, so that an installed lightlab
finds it wherever it is installed, and nothing is looked for outside the package."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def package_path(*parts: str) -> Path:
    """`parts` under the installed package, as a file-system path (trimesh, Alembic and the static file
    server read them by name). pip and setuptools always install the package as plain files."""
    root = files(__package__ or "lightlab")
    if not isinstance(root, Path):
        raise RuntimeError(f"lightlab is installed as {root!r}, not as plain files; its data ({'/'.join(parts)}) "
                           "is read by file name: install it with pip (not as a zip archive)")
    return root.joinpath(*parts)
