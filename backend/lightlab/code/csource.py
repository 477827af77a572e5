"""C source text for the OpenGL programs: literals written so that they read back exactly, and the
lines of a program with the scene path of each number on them (for a listing whose numbers can
be edited).
"""

from __future__ import annotations

from dataclasses import dataclass, field


def c_number(x: float | int) -> str:
    """A C literal of `x` that reads back as the same double: shortest round-trip digits, `.0` for whole numbers."""
    if isinstance(x, bool):
        raise TypeError("a bool is not a number here")
    if isinstance(x, int):
        return str(x)
    text = repr(float(x))
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"{text} has no C literal (the scene format allows finite numbers only)")
    return text if ("e" in text or "." in text) else f"{text}.0"


def c_string(text: str) -> str:
    """A C string literal of `text` (UTF-8, with escapes for quotes, backslashes and control characters)."""
    out = ['"']
    for ch in text:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "?":
            out.append("\\?")  # no trigraphs
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\{ord(ch):03o}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


@dataclass(frozen=True)
class Num:
    """A number written into the program, and the scene path it stands for (None: none)."""

    value: float | int
    path: str | None = None


@dataclass(frozen=True)
class NumberSpan:
    """Where a number of a scene field is in the program: line (from 1), columns [start, end)."""

    line: int
    start: int
    end: int
    path: str


@dataclass(frozen=True)
class Fold:
    """Lines [first, last] (from 1) a listing may fold away, such as a mesh's arrays."""

    first: int
    last: int
    label: str


@dataclass
class Source:
    """The program's lines as they are written, with its numbers' scene paths and its folds."""

    lines: list[str] = field(default_factory=list)
    numbers: list[NumberSpan] = field(default_factory=list)
    folds: list[Fold] = field(default_factory=list)

    def add(self, *parts: str | Num, indent: int = 0) -> None:
        """One line from text and numbers; each number with a path is recorded where it lands."""
        text = "  " * indent
        for part in parts:
            if isinstance(part, Num):
                literal = c_number(part.value)
                if part.path is not None:
                    self.numbers.append(NumberSpan(len(self.lines) + 1, len(text), len(text) + len(literal), part.path))
                text += literal
            else:
                text += part
        self.lines.append(text)

    def blank(self) -> None:
        self.lines.append("")

    def fold(self, first: int, label: str) -> None:
        """The lines from `first` to the last one written fold away under `label`."""
        self.folds.append(Fold(first, len(self.lines), label))

    @property
    def next_line(self) -> int:
        return len(self.lines) + 1

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def nums(values: tuple[float, ...] | list[float], path: str | None) -> list[str | Num]:
    """`a, b, c` with each number pointing at `path.i`."""
    parts: list[str | Num] = []
    for i, v in enumerate(values):
        if i > 0:
            parts.append(", ")
        parts.append(Num(v, None if path is None else f"{path}.{i}"))
    return parts


def vector(values: tuple[float, ...] | list[float], path: str | None) -> list[str | Num]:
    """`(GLfloat[]){a, b, c, d}`: a C99 compound literal, what glLightfv and glMaterialfv take."""
    return ["(GLfloat[]){", *nums(values, path), "}"]
