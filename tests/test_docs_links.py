"""The docs stay inside the repository: no file points the reader at a path outside it (such as the
scene format's old home in a sibling `shared/` folder), and every relative link of the docs and the
README leads to a file that exists."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# What points outside the repository: the old spec folder, and absolute paths of the machine the lab
# was written on. The patterns are assembled so that this file does not match itself.
OUTSIDE = [
    re.compile("shared" + r"/spec"),
    re.compile(r"\.\./" + "shared"),
    re.compile("/work" + r"/(?:notes|shared)\b"),
]
# Files that are data, not text a reader follows (a lock file's URLs, the committed vectors).
NOT_PROSE = {"package-lock.json", "requirements.lock"}

# [text](target) and [text]: target, the forms the docs use.
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|^\[[^\]]+\]:\s*(\S+)", re.MULTILINE)


def tracked_files() -> list[Path]:
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    return [ROOT / name for name in listed.decode().split("\0") if name]


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_no_file_points_outside_the_repository() -> None:
    found = []
    for path in tracked_files():
        if path.name in NOT_PROSE or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # a binary file
        for number, line in enumerate(text.splitlines(), 1):
            if any(p.search(line) for p in OUTSIDE):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()[:120]}")
    assert not found, "these lines point outside the repository (point to docs/ instead):\n" + "\n".join(found)


def relative_links(path: Path) -> list[str]:
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"```.*?```", "", text, flags=re.DOTALL)  # code blocks hold code, not links
    targets = [a or b for a, b in LINK.findall(text)]
    return [t for t in targets if not re.match(r"[a-z][a-z0-9+.-]*:", t) and not t.startswith("#")]


@pytest.mark.parametrize("doc", doc_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(doc: Path) -> None:
    broken = []
    for target in relative_links(doc):
        file = target.split("#", 1)[0]
        resolved = (doc.parent / file).resolve()
        if not resolved.exists():
            broken.append(target)
        elif not resolved.is_relative_to(ROOT):
            broken.append(f"{target} (outside the repository)")
    assert not broken, f"{doc.relative_to(ROOT)} links to what does not exist: {', '.join(broken)}"


def test_the_docs_index_lists_every_doc() -> None:
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    listed = {t.split("#", 1)[0] for t in relative_links(ROOT / "docs" / "README.md")}
    missing = [p.name for p in sorted((ROOT / "docs").glob("*.md")) if p.name != "README.md" and p.name not in listed]
    assert not missing, f"docs/README.md does not list {', '.join(missing)}"
    assert "](../README.md)" in index


def test_the_readme_links_the_docs_index() -> None:
    assert "](docs/README.md)" in (ROOT / "README.md").read_text(encoding="utf-8")
