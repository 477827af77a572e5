"""Read an OpenGL 1.x program, as `lightlab code` writes it or written by hand in the same subset,
back into a scene.

The subset: arrays and numbers (`GLfloat pos[] = {1, 2, 3, 1};`), glLightfv / glLightf,
glMaterialfv / glMaterialf, glColor*, glEnable / glDisable, glShadeModel, glFrontFace,
glCullFace, glLightModel*, glColorMaterial, glClearColor, glViewport, glMatrixMode,
glLoadIdentity, gluLookAt, gluPerspective, glOrtho, glTranslate* / glRotate* / glScale*,
glPushMatrix / glPopMatrix, and the lab's shapes (`lab_sphere`, `lab_cube`, `lab_plane`,
`lab_torus`, `lab_mesh`, `lab_hide`). Anything else gets an error naming its line and what the
reader takes instead.

The reader follows the modelview as OpenGL would: a glLightfv(GL_POSITION) with the modelview at
the identity is an `eye` light, right after gluLookAt a `world` light, after gluLookAt and a
transform a `model` light with that transform; a shape takes the transform, material and color
current when it is drawn. The function bodies are read in the order they are written, except the
lab's own helpers, `main` and `frame` (which set up the window or the offscreen buffer: a call in
them that would change the scene is refused); with no function at all, the text is read as one body.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from .program import NO_WORKAROUND

SUBSET = ("glLightfv, glLightf, glMaterialfv, glMaterialf, glColor*, glEnable, glDisable, glShadeModel, glFrontFace, "
          "glCullFace, glLightModelfv, glLightModeli, glColorMaterial, glClearColor, glViewport, glMatrixMode, "
          "glLoadIdentity, gluLookAt, gluPerspective, glOrtho, glTranslate*, glRotate*, glScale*, glPushMatrix, "
          "glPopMatrix and the lab's shapes lab_sphere, lab_cube, lab_plane, lab_torus, lab_mesh, lab_hide")


class CodeError(ValueError):
    """What the reader cannot take, and on which line (1-based; 0: the program as a whole)."""

    def __init__(self, line: int, message: str) -> None:
        super().__init__(f"line {line}: {message}" if line else message)
        self.line = line
        self.detail = message


# ---------------------------------------------------------------- tokens

@dataclass(frozen=True)
class Token:
    kind: str  # "num", "str", "id", "op"
    text: str
    line: int
    value: Any = None


_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<newline>\n)
  | (?P<comment>/\*.*?\*/|//[^\n]*)
  | (?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fFlLuU]*)
  | (?P<str>"(?:[^"\\\n]|\\.)*")
  | (?P<char>'(?:[^'\\\n]|\\.)+')
  | (?P<id>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>[{}()\[\];,=*/+\-&!<>.?:%|^~])
""", re.VERBOSE | re.DOTALL)

_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "?": "?", "a": "\a",
            "b": "\b", "f": "\f", "v": "\v"}


def _unescape(body: str, line: int) -> str:
    """The text of a C string literal's body: its escapes (\\n, \\", octal \\177, ...) undone."""
    out = []
    i = 0
    while i < len(body):
        ch = body[i]
        if ch != "\\":
            out.append(ch)
            i += 1
            continue
        octal = re.match(r"[0-7]{1,3}", body[i + 1:])
        if octal is not None:
            out.append(chr(int(octal.group(), 8)))
            i += 1 + len(octal.group())
        elif body[i + 1] in _ESCAPES:
            out.append(_ESCAPES[body[i + 1]])
            i += 2
        else:
            raise CodeError(line, f"the escape \\{body[i + 1]} is not one the reader knows")
    return "".join(out)


def _number(text: str, line: int) -> float | int:
    core = text.rstrip("fFlLuU")
    if re.fullmatch(r"\d+", core):
        return int(core)
    try:
        return float(core)
    except ValueError:
        raise CodeError(line, f"{text} is not a number") from None


def tokenize(text: str) -> list[Token]:
    """The tokens of C text whose preprocessor lines are already taken out (see `preprocess`)."""
    tokens: list[Token] = []
    pos, line = 0, 1
    while pos < len(text):
        if text.startswith("/*", pos) and text.find("*/", pos + 2) < 0:
            raise CodeError(line, "this /* comment is never closed with */")
        m = _TOKEN.match(text, pos)
        if m is None:
            if text[pos] in "\"'":
                raise CodeError(line, f"this {text[pos]} is never closed on its line")
            raise CodeError(line, f"{text[pos]!r} is not C the reader can take")
        kind = m.lastgroup
        chunk = m.group()
        if kind == "num":
            tokens.append(Token("num", chunk, line, _number(chunk, line)))
        elif kind == "str":
            tokens.append(Token("str", chunk, line, _unescape(chunk[1:-1], line)))
        elif kind == "char":
            tokens.append(Token("num", chunk, line, ord(_unescape(chunk[1:-1], line)[0])))
        elif kind in ("id", "op"):
            tokens.append(Token(kind, chunk, line))
        line += chunk.count("\n")
        pos = m.end()
    return tokens


def preprocess(text: str) -> tuple[str, dict[str, Token]]:
    """Blank the preprocessor's lines and what its conditionals leave out (line numbers kept), and
    gather the `#define NAME number` constants. The reader reads the program as compiled with
    LIGHTLAB_NO_MESA_WORKAROUND defined (OpenGL's own calls, not Mesa's workarounds)."""
    defined: set[str] = {NO_WORKAROUND}
    constants: dict[str, Token] = {}
    out: list[str] = []
    active: list[bool] = []  # one per open conditional: whether its current branch is read
    for number, line in enumerate(text.split("\n"), start=1):
        stripped = line.strip()
        if not stripped.startswith("#"):
            out.append(line if all(active) else "")
            continue
        out.append("")
        words = stripped[1:].split(None, 2)
        directive = words[0] if words else ""
        if directive in ("ifdef", "ifndef"):
            name = words[1] if len(words) > 1 else ""
            active.append((name in defined) == (directive == "ifdef"))
        elif directive == "if":
            cond = words[1] if len(words) > 1 else ""
            active.append(cond in defined or (cond.isdigit() and int(cond) != 0))
        elif directive == "else":
            if not active:
                raise CodeError(number, "#else without #if")
            active[-1] = not active[-1]
        elif directive == "endif":
            if not active:
                raise CodeError(number, "#endif without #if")
            active.pop()
        elif not all(active):
            continue
        elif directive == "define":
            if len(words) < 2:
                raise CodeError(number, "#define without a name")
            defined.add(words[1])
            value = words[2].split("/*")[0].strip() if len(words) > 2 else ""
            if re.fullmatch(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fF]?", value):
                constants[words[1]] = Token("num", value, number, _number(value.lstrip("+"), number))
        elif directive not in ("include", "undef", "pragma"):
            raise CodeError(number, f"#{directive} is not a preprocessor line the reader takes")
    if active:
        raise CodeError(0, "an #if without its #endif")
    return "\n".join(out), constants


# ---------------------------------------------------------------- a small C parser

_TYPES = {"GLfloat", "GLdouble", "GLint", "GLuint", "GLubyte", "GLboolean", "GLenum", "float", "double", "int",
          "unsigned", "char", "void", "static", "const", "OSMesaContext", "FILE", "GLsizei"}


@dataclass
class Function:
    name: str
    body: list[Token]
    line: int


@dataclass
class Parsed:
    functions: list[Function] = field(default_factory=list)
    variables: dict[str, Any] = field(default_factory=dict)
    loose: list[Token] = field(default_factory=list)  # statements outside any function (a snippet)


class _Cursor:
    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens
        self.i = 0

    def peek(self, k: int = 0) -> Token | None:
        j = self.i + k
        return self.tokens[j] if j < len(self.tokens) else None

    def next(self) -> Token:
        tok = self.peek()
        if tok is None:
            last = self.tokens[-1].line if self.tokens else 0
            raise CodeError(last, "the program ends in the middle of a statement")
        self.i += 1
        return tok

    def expect(self, text: str) -> Token:
        tok = self.next()
        if tok.text != text:
            raise CodeError(tok.line, f"expected {text!r}, found {tok.text!r}")
        return tok

    def at(self, text: str) -> bool:
        tok = self.peek()
        return tok is not None and tok.text == text


def _block(cur: _Cursor) -> list[Token]:
    """The tokens between a `{` (already read) and its `}`."""
    depth = 1
    out: list[Token] = []
    while True:
        tok = cur.next()
        if tok.text == "{":
            depth += 1
        elif tok.text == "}":
            depth -= 1
            if depth == 0:
                return out
        out.append(tok)


def _is_declaration(cur: _Cursor) -> bool:
    tok = cur.peek()
    return tok is not None and tok.kind == "id" and tok.text in _TYPES


def parse(tokens: list[Token], constants: dict[str, Token]) -> Parsed:
    """Top-level functions and declarations; anything else at the top is a loose statement."""
    cur = _Cursor(tokens)
    parsed = Parsed()
    while cur.peek() is not None:
        start = cur.i
        if _is_declaration(cur):
            while _is_declaration(cur) or cur.at("*"):
                cur.next()
            name_tok = cur.next()
            if name_tok.kind != "id":
                raise CodeError(name_tok.line, f"expected a name, found {name_tok.text!r}")
            if cur.at("("):  # a function
                depth = 0
                while True:
                    tok = cur.next()
                    depth += tok.text == "("
                    depth -= tok.text == ")"
                    if depth == 0:
                        break
                if cur.at(";"):  # a prototype
                    cur.next()
                    continue
                cur.expect("{")
                parsed.functions.append(Function(name_tok.text, _block(cur), name_tok.line))
                continue
            cur.i = start
            _declaration(cur, parsed.variables, constants)
            continue
        # a statement outside any function: a snippet of calls
        depth = 0
        while True:
            tok = cur.next()
            parsed.loose.append(tok)
            depth += tok.text in "({"
            depth -= tok.text in ")}"
            if tok.text == ";" and depth == 0:
                break
    return parsed


def _declaration(cur: _Cursor, variables: dict[str, Any], constants: dict[str, Token]) -> None:
    """`static const GLfloat name[][3] = {...};` or `int n = 3;`: the value goes into `variables`."""
    while _is_declaration(cur) or cur.at("*"):
        cur.next()
    name = cur.next()
    if name.kind != "id":
        raise CodeError(name.line, f"expected a name, found {name.text!r}")
    while cur.at("["):
        cur.next()
        while not cur.at("]"):
            cur.next()
        cur.expect("]")
    value: Any = None
    if cur.at("="):
        cur.next()
        value = _Expr(cur, variables, constants).value()
    cur.expect(";")
    variables[name.text] = value


class _Expr:
    """Expressions of the subset: numbers, strings, names (GL constants, #defines, variables),
    `{...}` and `(GLfloat[]){...}` lists, casts, unary signs, and + - * / of numbers."""

    MAX_DEPTH = 64  # parentheses and braces within one value: far more than any program needs

    def __init__(self, cur: _Cursor, variables: dict[str, Any], constants: dict[str, Token]) -> None:
        self.cur = cur
        self.variables = variables
        self.constants = constants
        self.depth = 0

    def value(self) -> Any:
        left = self.sum()
        while self.cur.at("|"):  # GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT
            op = self.cur.next()
            right = self.sum()
            if not isinstance(left, _Enum) or not isinstance(right, _Enum):
                raise CodeError(op.line, "| of something that is not a GL constant")
            left = _Enum(f"{left.name}|{right.name}")
        return left

    def sum(self) -> Any:
        left = self.product()
        while self.cur.at("+") or self.cur.at("-"):
            op = self.cur.next()
            right = self.product()
            left = self._arith(op, left, right)
        return left

    def product(self) -> Any:
        left = self.unary()
        while self.cur.at("*") or self.cur.at("/"):
            op = self.cur.next()
            right = self.unary()
            left = self._arith(op, left, right)
        return left

    @staticmethod
    def _arith(op: Token, a: Any, b: Any) -> Any:
        if not isinstance(a, (int, float)) or not isinstance(b, (int, float)) or isinstance(a, bool):
            raise CodeError(op.line, f"{op.text} of something that is not a number")
        if op.text == "+":
            return a + b
        if op.text == "-":
            return a - b
        if op.text == "*":
            return a * b
        if b == 0:
            raise CodeError(op.line, "a division by zero")
        return a / b if isinstance(a, float) or isinstance(b, float) else a // b

    def unary(self) -> Any:
        signs: list[Token] = []
        while self.cur.at("-") or self.cur.at("+"):
            signs.append(self.cur.next())
        v = self.primary()
        for op in reversed(signs):
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise CodeError(op.line, f"{op.text} before something that is not a number")
            v = -v if op.text == "-" else v
        return v

    def primary(self) -> Any:
        tok = self.cur.next()
        if tok.kind in ("num", "str"):
            return tok.value
        if tok.text in ("{", "("):
            self.depth += 1
            if self.depth > self.MAX_DEPTH:
                raise CodeError(tok.line, f"a value nested more than {self.MAX_DEPTH} deep")
            try:
                return self._nested(tok)
            finally:
                self.depth -= 1
        return self._name(tok)

    def _nested(self, tok: Token) -> Any:
        if tok.text == "{":
            items: list[Any] = []
            while not self.cur.at("}"):
                items.append(self.value())
                if not self.cur.at("}"):
                    self.cur.expect(",")
            self.cur.expect("}")
            return items
        if tok.text == "(":
            nxt = self.cur.peek()
            if nxt is not None and nxt.kind == "id" and nxt.text in _TYPES:  # a cast or a compound literal
                words = []
                while not self.cur.at(")"):
                    words.append(self.cur.next().text)
                self.cur.expect(")")
                if self.cur.at("{"):
                    return self.primary()
                v = self.unary()
                floating = {"double", "float", "GLdouble", "GLfloat"} & set(words)
                if isinstance(v, int) and not isinstance(v, bool) and floating:
                    return float(v)  # (double)WIDTH / HEIGHT divides as doubles
                return v
            v = self.value()
            self.cur.expect(")")
            return v
        raise AssertionError(tok.text)

    def _name(self, tok: Token) -> Any:
        if tok.kind == "id":
            if tok.text == "NULL":
                return None
            if tok.text in self.constants:
                return self.constants[tok.text].value
            if tok.text in self.variables:
                return self.variables[tok.text]
            if tok.text in ("GL_TRUE", "GL_FALSE"):
                return tok.text == "GL_TRUE"
            if tok.text.startswith(("GL_", "GLUT_")):
                return _Enum(tok.text)
            raise CodeError(tok.line, f"{tok.text} is not known here (no such variable or #define)")
        raise CodeError(tok.line, f"{tok.text!r} cannot start a value")


@dataclass(frozen=True)
class _Enum:
    name: str


def _shown(v: Any) -> str:
    """A value as the program wrote it, for a message: a GL constant by its name."""
    return v.name if isinstance(v, _Enum) else repr(v)


# ---------------------------------------------------------------- OpenGL, as the subset sees it

_HELPERS = re.compile(r"^(lab_.*|main|frame)$")  # the lab's own functions: not read
_LIGHT = re.compile(r"^GL_LIGHT([0-7])$")
_FACES = {"GL_FRONT": "front", "GL_BACK": "back", "GL_FRONT_AND_BACK": "front_and_back"}
_MODES = {"GL_EMISSION": "emission", "GL_AMBIENT": "ambient", "GL_DIFFUSE": "diffuse", "GL_SPECULAR": "specular",
          "GL_AMBIENT_AND_DIFFUSE": "ambient_and_diffuse"}
_MATERIAL = {"GL_AMBIENT": "ambient", "GL_DIFFUSE": "diffuse", "GL_SPECULAR": "specular", "GL_EMISSION": "emission",
             "GL_SHININESS": "shininess"}
_LIGHT_VECTORS = {"GL_AMBIENT": "ambient", "GL_DIFFUSE": "diffuse", "GL_SPECULAR": "specular",
                  "GL_POSITION": "position", "GL_SPOT_DIRECTION": "spot_direction"}
_LIGHT_SCALARS = {"GL_SPOT_EXPONENT": "spot_exponent", "GL_SPOT_CUTOFF": "spot_cutoff",
                  "GL_CONSTANT_ATTENUATION": "constant_attenuation", "GL_LINEAR_ATTENUATION": "linear_attenuation",
                  "GL_QUADRATIC_ATTENUATION": "quadratic_attenuation"}
_CAPS = {"GL_DEPTH_TEST": "depth_test", "GL_LIGHTING": "lighting", "GL_NORMALIZE": "normalize",
         "GL_RESCALE_NORMAL": "rescale_normal", "GL_CULL_FACE": "cull", "GL_COLOR_MATERIAL": "color_material"}
_IGNORED = {"glClear", "glFlush", "glFinish", "glutSwapBuffers", "glutPostRedisplay"}
_SHAPES = {"lab_sphere": ("sphere", ("radius", "slices", "stacks")), "lab_cube": ("cube", ("size",)),
           "lab_plane": ("plane", ("width", "depth", "nx", "nz")),
           "lab_torus": ("torus", ("major_radius", "minor_radius", "sides", "rings"))}
_INTEGERS = {"slices", "stacks", "nx", "nz", "sides", "rings"}
_GL_MATERIAL_DEFAULT = {"ambient": [0.2, 0.2, 0.2, 1.0], "diffuse": [0.8, 0.8, 0.8, 1.0],
                        "specular": [0.0, 0.0, 0.0, 1.0], "emission": [0.0, 0.0, 0.0, 1.0], "shininess": 0.0}


def _whole(v: Any) -> Any:
    """A number written 32.0 where a count is meant: 32."""
    return int(v) if isinstance(v, float) and v.is_integer() else v


@dataclass
class _Modelview:
    """Where the modelview is: before or after gluLookAt, and the ops applied since (nested pushes included)."""

    viewed: bool = False
    ops: list[dict[str, list[float]]] = field(default_factory=list)


class _GL:
    """OpenGL's state as far as the scene format can say it, changed call by call."""

    def __init__(self) -> None:
        self.scene: dict[str, Any] = {"format": "lightlab-scene/1"}
        self.enabled: dict[str, bool] = {"depth_test": False, "lighting": False, "normalize": False,
                                         "rescale_normal": False, "cull": False, "color_material": False}
        self.cull_mode = "back"
        self.color_material = {"face": "front_and_back", "mode": "ambient_and_diffuse"}
        self.lights: dict[int, dict[str, Any]] = {}
        self.light_on: dict[int, bool] = {}
        self.placed: dict[int, dict[str, Any]] = {}  # light -> {"frame", "transform", "line"} of its GL_POSITION
        self.mode = "modelview"
        self.mv = _Modelview()
        self.stack: list[_Modelview] = []
        self.front: dict[str, Any] = {k: (list(v) if isinstance(v, list) else v)
                                      for k, v in _GL_MATERIAL_DEFAULT.items()}
        self.back: dict[str, Any] = {}  # GL_BACK's own values (set since GL_FRONT_AND_BACK last set the field)
        self.color: list[float] = [1.0, 1.0, 1.0, 1.0]
        self.hide_next = False
        self.objects: list[dict[str, Any]] = []
        self.color_material_at_draws: list[tuple[Any, int]] = []

    # -- helpers
    @staticmethod
    def _vector(v: Any, n: int, line: int, what: str) -> list[float]:
        if not isinstance(v, list) or len(v) < n or not all(isinstance(x, (int, float)) for x in v[:n]):
            raise CodeError(line, f"{what} takes {n} numbers")
        return [float(x) for x in v[:n]]

    @staticmethod
    def _scalar(v: Any, line: int, what: str) -> float:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise CodeError(line, f"{what} takes a number")
        return float(v)

    @staticmethod
    def _enum(v: Any, line: int, what: str, allowed: dict[str, Any] | set[str]) -> str:
        if not isinstance(v, _Enum) or v.name not in allowed:
            raise CodeError(line, f"{what}: {_shown(v)} is not one of {', '.join(sorted(allowed))}")
        return v.name

    def _light(self, v: Any, line: int) -> int:
        m = _LIGHT.match(v.name) if isinstance(v, _Enum) else None
        if m is None:
            raise CodeError(line, f"{_shown(v)} is not a light (GL_LIGHT0 to GL_LIGHT7)")
        i = int(m.group(1))
        self.lights.setdefault(i, {})
        return i

    def _op(self, line: int, op: dict[str, list[float]]) -> None:
        if self.mode != "modelview":
            raise CodeError(line, "a transform on the projection matrix: the scene format takes gluPerspective or "
                                  "glOrtho there")
        self.mv.ops.append(op)

    # -- the calls
    def call(self, name: str, args: list[Any], line: int) -> None:
        """Do what call `name(args)` at `line` does to the state (one branch per call of the subset)."""
        n = len(args)

        def need(count: int) -> None:
            if n != count:
                raise CodeError(line, f"{name} takes {count} argument{'s' if count != 1 else ''} (got {n})")

        if name in _IGNORED:
            return
        if name in ("glEnable", "glDisable"):
            need(1)
            cap = args[0].name if isinstance(args[0], _Enum) else ""
            m = _LIGHT.match(cap)
            if m is not None:
                i = int(m.group(1))
                self.lights.setdefault(i, {})
                self.light_on[i] = name == "glEnable"
            elif cap in _CAPS:
                self.enabled[_CAPS[cap]] = name == "glEnable"
            else:
                raise CodeError(line, f"{name}({_shown(args[0])}): the scene format has GL_DEPTH_TEST, GL_LIGHTING, "
                                      "GL_NORMALIZE, GL_RESCALE_NORMAL, GL_CULL_FACE, GL_COLOR_MATERIAL, GL_LIGHT0..7")
        elif name == "glDepthFunc":
            need(1)
            self._enum(args[0], line, "glDepthFunc", {"GL_LESS"})
        elif name == "glClearDepth":
            need(1)
            if self._scalar(args[0], line, name) != 1.0:
                raise CodeError(line, "glClearDepth: the scene format clears the depth buffer to 1")
        elif name == "glShadeModel":
            need(1)
            self.scene["shade_model"] = {"GL_SMOOTH": "smooth", "GL_FLAT": "flat"}[
                self._enum(args[0], line, name, {"GL_SMOOTH", "GL_FLAT"})]
        elif name == "glFrontFace":
            need(1)
            winding = self._enum(args[0], line, name, {"GL_CCW", "GL_CW"})
            self.scene["front_face"] = {"GL_CCW": "ccw", "GL_CW": "cw"}[winding]
        elif name == "glCullFace":
            need(1)
            self.cull_mode = _FACES[self._enum(args[0], line, name, _FACES)]
        elif name == "glClearColor":
            need(4)
            self.scene["clear_color"] = self._vector(list(args), 4, line, name)
        elif name == "glViewport":
            need(4)
            x, y, w, h = (_whole(a) for a in args)
            if x != 0 or y != 0:
                raise CodeError(line, "glViewport: the scene's image starts at (0, 0)")
            self.scene["viewport"] = {"width": w, "height": h}
        elif name in ("glLightModelfv", "glLightModeli", "glLightModelf"):
            need(2)
            pname = self._enum(args[0], line, name, {"GL_LIGHT_MODEL_AMBIENT", "GL_LIGHT_MODEL_LOCAL_VIEWER",
                                                      "GL_LIGHT_MODEL_TWO_SIDE", "GL_LIGHT_MODEL_COLOR_CONTROL"})
            lm = self.scene.setdefault("light_model", {})
            if pname == "GL_LIGHT_MODEL_AMBIENT":
                lm["ambient"] = self._vector(args[1], 4, line, pname)
            elif pname == "GL_LIGHT_MODEL_COLOR_CONTROL":
                lm["color_control"] = {"GL_SINGLE_COLOR": "single_color", "GL_SEPARATE_SPECULAR_COLOR":
                                       "separate_specular_color"}[
                    self._enum(args[1], line, pname, {"GL_SINGLE_COLOR", "GL_SEPARATE_SPECULAR_COLOR"})]
            else:
                v = args[1]
                lm["local_viewer" if pname == "GL_LIGHT_MODEL_LOCAL_VIEWER" else "two_side"] = bool(v)
        elif name == "glColorMaterial":
            need(2)
            self.color_material = {"face": _FACES[self._enum(args[0], line, name, _FACES)],
                                   "mode": _MODES[self._enum(args[1], line, name, _MODES)]}
        elif name in ("glLightfv", "glLightf", "glLighti"):
            need(3)
            i = self._light(args[0], line)
            pnames = _LIGHT_VECTORS if name == "glLightfv" else _LIGHT_SCALARS
            if name == "glLightfv" and isinstance(args[1], _Enum) and args[1].name in _LIGHT_SCALARS:
                pnames = {**_LIGHT_VECTORS, **_LIGHT_SCALARS}
            pname = self._enum(args[1], line, name, pnames)
            if pname in _LIGHT_SCALARS:
                v = args[2][0] if isinstance(args[2], list) and args[2] else args[2]
                self.lights[i][_LIGHT_SCALARS[pname]] = self._scalar(v, line, pname)
            else:
                key = _LIGHT_VECTORS[pname]
                self.lights[i][key] = self._vector(args[2], 3 if key == "spot_direction" else 4, line, pname)
                if key in ("position", "spot_direction"):
                    self._place(i, key, line)
        elif name in ("glMaterialfv", "glMaterialf", "glMateriali"):
            need(3)
            face = _FACES[self._enum(args[0], line, name, _FACES)]
            pname = self._enum(args[1], line, name, _MATERIAL)
            key = _MATERIAL[pname]
            if key == "shininess":
                v = args[2][0] if isinstance(args[2], list) and args[2] else args[2]
                value: Any = self._scalar(v, line, pname)
            else:
                value = self._vector(args[2], 4, line, pname)
            if face == "front_and_back":
                self.front[key] = value
                self.back.pop(key, None)
            elif face == "back":
                self.back[key] = value
            else:  # GL_FRONT alone: the back keeps what it had
                self.back.setdefault(key, self.front[key])
                self.front[key] = value
        elif name.startswith("glColor") and re.fullmatch(r"glColor[34][fd]v?", name):
            size = int(name[7])
            values = args[0] if name.endswith("v") else list(args)
            need(1 if name.endswith("v") else size)
            color = self._vector(values, size, line, name)
            self.color = color + ([1.0] if size == 3 else [])
        elif name == "glMatrixMode":
            need(1)
            self.mode = "projection" if self._enum(args[0], line, name, {"GL_PROJECTION", "GL_MODELVIEW"}) \
                == "GL_PROJECTION" else "modelview"
        elif name == "glLoadIdentity":
            need(0)
            if self.mode == "modelview":
                self.mv = _Modelview()
        elif name == "gluPerspective":
            need(4)
            if self.mode != "projection":
                raise CodeError(line, "gluPerspective on the modelview: call glMatrixMode(GL_PROJECTION) first")
            fovy, aspect, near, far = (self._scalar(a, line, name) for a in args)
            self.scene["camera"] = {**self.scene.get("camera", {}), "projection": "perspective", "fovy": fovy,
                                    "near": near, "far": far}
            self.scene["_aspect"] = (aspect, line)
        elif name == "glOrtho":
            need(6)
            if self.mode != "projection":
                raise CodeError(line, "glOrtho on the modelview: call glMatrixMode(GL_PROJECTION) first")
            left, right, bottom, top, near, far = (self._scalar(a, line, name) for a in args)
            self.scene["camera"] = {**self.scene.get("camera", {}), "projection": "ortho", "left": left,
                                    "right": right, "bottom": bottom, "top": top, "near": near, "far": far}
        elif name == "gluLookAt":
            need(9)
            if self.mode != "modelview":
                raise CodeError(line, "gluLookAt on the projection matrix: call glMatrixMode(GL_MODELVIEW) first")
            if self.mv.viewed or self.mv.ops:
                raise CodeError(line, "gluLookAt must come first on the modelview (after glLoadIdentity): the scene "
                                      "format's camera is the view matrix")
            v = [self._scalar(a, line, name) for a in args]
            self.scene["camera"] = {**self.scene.get("camera", {}), "eye": v[0:3], "center": v[3:6], "up": v[6:9]}
            self.mv.viewed = True
        elif name == "glPushMatrix":
            need(0)
            self.stack.append(_Modelview(self.mv.viewed, list(self.mv.ops)))
        elif name == "glPopMatrix":
            need(0)
            if not self.stack:
                raise CodeError(line, "glPopMatrix with no glPushMatrix before it")
            self.mv = self.stack.pop()
        elif re.fullmatch(r"glTranslate[fd]", name):
            need(3)
            self._op(line, {"translate": [self._scalar(a, line, name) for a in args]})
        elif re.fullmatch(r"glRotate[fd]", name):
            need(4)
            self._op(line, {"rotate": [self._scalar(a, line, name) for a in args]})
        elif re.fullmatch(r"glScale[fd]", name):
            need(3)
            self._op(line, {"scale": [self._scalar(a, line, name) for a in args]})
        elif name == "lab_hide":
            need(0)
            self.hide_next = True
        elif name in _SHAPES or name == "lab_mesh":
            self._draw(name, args, line)
        else:
            raise CodeError(line, f"{name} is not in the subset the reader takes; it takes {SUBSET}")

    def _place(self, i: int, key: str, line: int) -> None:
        if self.mode != "modelview":
            raise CodeError(line, f"GL_LIGHT{i}'s {key} with the projection matrix current")
        if not self.mv.viewed:
            if self.mv.ops:
                raise CodeError(line, f"GL_LIGHT{i} is placed with a transform before gluLookAt: the scene format's "
                                      "eye frame has none")
            where: dict[str, Any] = {"frame": "eye", "transform": []}
        elif not self.stack and not self.mv.ops:
            where = {"frame": "world", "transform": []}
        else:
            where = {"frame": "model", "transform": [dict(op) for op in self.mv.ops]}
        other = self.placed.get(i)
        if other is not None and other["key"] != key and (other["frame"], other["transform"]) != (
                where["frame"], where["transform"]):
            raise CodeError(line, f"GL_LIGHT{i}'s {key} is set with another modelview than its {other['key']} "
                                  f"(line {other['line']}): the scene format places both with one")
        self.placed[i] = {**where, "key": key, "line": line}

    def _draw(self, name: str, args: list[Any], line: int) -> None:
        label = ""
        if args and isinstance(args[0], str):
            label = args[0]
            args = args[1:]
        if name == "lab_mesh":
            if len(args) != 6:
                raise CodeError(line, "lab_mesh takes (name, asset, positions, normals, colors, triangles, count)")
            asset, positions, normals, colors, triangles, count = args
            if isinstance(asset, str):
                mesh: dict[str, Any] = {"asset": asset}
            else:
                if not isinstance(triangles, list) or _whole(count) != len(triangles):
                    raise CodeError(line, f"lab_mesh: the count ({count}) is not the number of triangles given")
                mesh = {"positions": positions, "normals": normals, "indices": triangles, "colors": colors}
        else:
            primitive, params = _SHAPES[name]
            if len(args) != len(params):
                raise CodeError(line, f"{name} takes (name, {', '.join(params)})")
            mesh = {"primitive": primitive}
            for key, value in zip(params, args, strict=True):
                mesh[key] = _whole(value) if key in _INTEGERS else value
        back = {k: v for k, v in self.back.items()}
        obj: dict[str, Any] = {
            "name": label, "mesh": mesh, "transform": [dict(op) for op in self.mv.ops] if self.mv.viewed else [],
            "material": {**{k: (list(v) if isinstance(v, list) else v) for k, v in self.front.items()},
                         "back": back or None},
            "color": list(self.color), "visible": not self.hide_next,
        }
        if not self.mv.viewed:
            raise CodeError(line, f"{name} before gluLookAt: the scene format draws every object after the view")
        self.hide_next = False
        self.objects.append(obj)
        state = dict(self.color_material) if self.enabled["color_material"] else None
        self.color_material_at_draws.append((state, line))

    def result(self) -> dict[str, Any]:
        scene = self.scene
        aspect = scene.pop("_aspect", None)
        viewport = scene.get("viewport", {"width": 512, "height": 512})
        if aspect is not None and abs(aspect[0] - viewport["width"] / viewport["height"]) > 1e-9 * abs(aspect[0]):
            raise CodeError(aspect[1], f"gluPerspective's aspect ({aspect[0]}) must be the viewport's width / height "
                                       f"({viewport['width']} / {viewport['height']})")
        for key in ("depth_test", "lighting", "normalize", "rescale_normal"):
            scene[key] = self.enabled[key]
        scene["cull_face"] = self.cull_mode if self.enabled["cull"] else "none"
        states = {str(s) for s, _ in self.color_material_at_draws}
        if len(states) > 1:
            line = self.color_material_at_draws[-1][1]
            raise CodeError(line, "GL_COLOR_MATERIAL is not the same for every object: the scene format has one "
                                  "glColorMaterial for the whole scene")
        if self.color_material_at_draws:
            scene["color_material"] = self.color_material_at_draws[0][0]
        else:
            scene["color_material"] = dict(self.color_material) if self.enabled["color_material"] else None
        if self.lights:
            lights = []
            for i in range(max(self.lights) + 1):
                light = dict(self.lights.get(i, {}))
                light["enabled"] = self.light_on.get(i, False)
                place = self.placed.get(i)
                if place is not None:
                    light["frame"] = place["frame"]
                    if place["frame"] == "model":
                        light["transform"] = place["transform"]
                lights.append(light)
            scene["lights"] = lights
        scene["objects"] = self.objects
        return scene


def _statements(tokens: list[Token], variables: dict[str, Any], constants: dict[str, Token], gl: _GL) -> None:
    cur = _Cursor(tokens)
    while cur.peek() is not None:
        tok = cur.peek()
        assert tok is not None
        if tok.text in (";", "{", "}"):
            cur.next()
            continue
        if _is_declaration(cur):
            _declaration(cur, variables, constants)
            continue
        if tok.kind != "id":
            raise CodeError(tok.line, f"{tok.text!r} starts no statement the reader takes")
        if tok.text in ("if", "for", "while", "do", "switch", "return", "goto"):
            raise CodeError(tok.line, f"`{tok.text}`: the reader takes a straight list of calls, without control flow")
        cur.next()
        if not cur.at("("):
            raise CodeError(tok.line, f"{tok.text} is not a call (the reader takes calls and declarations)")
        cur.next()
        args: list[Any] = []
        expr = _Expr(cur, variables, constants)
        while not cur.at(")"):
            args.append(expr.value())
            if not cur.at(")"):
                cur.expect(",")
        cur.expect(")")
        cur.expect(";")
        gl.call(tok.text, args, tok.line)


def read_program(text: str) -> dict[str, Any]:
    """The scene (as JSON data, not yet validated: see `parse_scene`) that `text` draws.

    Raises CodeError naming the line of what it cannot take.
    """
    body, constants = preprocess(text)
    parsed = parse(tokenize(body), constants)
    variables = dict(parsed.variables)
    gl = _GL()
    for name, key in (("lab_title", "title"), ("lab_description", "description")):
        if isinstance(variables.get(name), str):
            gl.scene[key] = variables[name]
    if variables.get("lab_per_fragment_lighting"):
        gl.scene["per_fragment_lighting"] = True
    if parsed.loose:
        _statements(parsed.loose, variables, constants, gl)
    for fn in parsed.functions:
        if not _HELPERS.match(fn.name):
            _statements(fn.body, dict(variables), constants, gl)
        elif not fn.name.startswith("lab_"):
            _nothing_drawn_in(fn)
    return gl.result()


_GL_CALL = re.compile(r"^glu?[A-Z]")  # gl* and glu* calls; glut* and OSMesa* set up the window or buffer
_OUTSIDE_THE_SCENE = _IGNORED | {"glReadPixels", "glPixelStorei", "glGetError", "glGetString"}


def _nothing_drawn_in(fn: Function) -> None:
    """`main` and `frame` are not read: a call in them that would change the scene is refused, not dropped."""
    for tok, after in zip(fn.body, fn.body[1:], strict=False):
        if tok.kind == "id" and _GL_CALL.match(tok.text) and after.text == "(" and tok.text not in _OUTSIDE_THE_SCENE:
            raise CodeError(tok.line, f"{tok.text} is in {fn.name}(), which the reader does not read (it sets up the "
                                      "window or the offscreen buffer): call it from init() or display() instead")
