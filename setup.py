"""setuptools' hook for what pyproject.toml cannot say: the wheel carries the built browser app.

`npm run build` writes the app to frontend/dist, outside the Python package (the checkout serves it from
there). A wheel built after it gets a copy as the package data `lightlab/web`, which `lightlab serve`
serves by default; a wheel built before it has none, and the service says how to point at one. An
editable install copies nothing: it serves the checkout's frontend/dist.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

FRONTEND_DIST = Path(__file__).resolve().parent / "frontend" / "dist"
PACKAGED = ("lightlab", "web")  # api/config.py's PACKAGED_FRONTEND, inside the package


class BuildPyWithFrontend(build_py):
    def run(self) -> None:
        super().run()
        if self.editable_mode:
            return
        target = Path(self.build_lib).joinpath(*PACKAGED)
        shutil.rmtree(target, ignore_errors=True)  # a build/ left from an earlier build must not keep an old app
        if (FRONTEND_DIST / "index.html").is_file():
            shutil.copytree(FRONTEND_DIST, target)


setup(cmdclass={"build_py": BuildPyWithFrontend})
