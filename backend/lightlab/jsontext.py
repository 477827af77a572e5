"""JSON text from outside, decoded in bounded time and memory, with a sentence for each way it is refused.

Python's `json` decoder recurses once per nesting level (a deeply nested text raises
`RecursionError`, or exhausts the C stack) and refuses integers of more than 4,300 digits with a
`ValueError` (`sys.int_max_str_digits`, which bounds the quadratic int conversion). A scene nests
about six levels deep, so the depth is measured before anything is decoded, with numpy over the
bytes, and the decoder's own refusals are turned into `JsonTextError`s that say what is wrong.
"""

from __future__ import annotations

import json
import re
import sys
from typing import Any

import numpy as np

MAX_DEPTH = 64  # a scene nests 6 levels, a preset 7; this leaves room and stays far from the recursion limit
_ESCAPE = re.compile(rb"\\.", re.DOTALL)  # an escape sequence (\" among them), two bytes


class JsonTextError(ValueError):
    """Text that is not JSON the lab decodes; `reason` completes "not valid JSON: ..."."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"not valid JSON: {reason}")
        self.reason = reason


def nesting_depth(text: bytes) -> int:
    """The deepest nesting of arrays and objects in `text` (brackets inside strings do not count).

    Vectorized: escape sequences are blanked (same length, so positions stay), the bytes inside
    strings are masked by the parity of the quotes before them, and the depth is the running sum
    of opening minus closing brackets. Unbalanced text gives a depth all the same; the decoder
    refuses it afterwards.
    """
    if not text:
        return 0
    if b"\\" in text:
        text = _ESCAPE.sub(b"__", text)
    data = np.frombuffer(text, dtype=np.uint8)
    quotes = data == ord('"')
    outside = (np.cumsum(quotes, dtype=np.int64) & 1) == 0  # a closing quote itself counts as outside: harmless
    step = np.zeros(len(data), dtype=np.int32)
    step[((data == ord("[")) | (data == ord("{"))) & outside] = 1
    step[((data == ord("]")) | (data == ord("}"))) & outside] = -1
    if not step.any():
        return 0
    return int(np.cumsum(step, dtype=np.int64).max(initial=0))


def check_depth(text: str | bytes, max_depth: int = MAX_DEPTH) -> None:
    """Raises `JsonTextError` when `text` nests deeper than `max_depth`."""
    raw = text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
    depth = nesting_depth(raw)
    if depth > max_depth:
        raise JsonTextError(f"arrays and objects are nested {depth} levels deep; at most {max_depth} are allowed")


def decoder_refusal(exc: BaseException) -> JsonTextError | None:
    """The `JsonTextError` for an exception Python's JSON decoder raised on hostile input, or None."""
    if isinstance(exc, RecursionError):
        return JsonTextError(f"arrays and objects are nested too deeply (at most {MAX_DEPTH} levels are allowed)")
    if isinstance(exc, ValueError) and "integer string conversion" in str(exc):
        limit = sys.get_int_max_str_digits()
        return JsonTextError(f"a number has more than {limit} digits")
    return None


def loads(text: str | bytes, *, max_depth: int = MAX_DEPTH, **kwargs: Any) -> Any:
    """`json.loads` after the depth check; hostile input raises `JsonTextError`, broken JSON
    `json.JSONDecodeError` as usual."""
    check_depth(text, max_depth)
    try:
        return json.loads(text, **kwargs)
    except json.JSONDecodeError:
        raise
    except (RecursionError, ValueError) as exc:
        refusal = decoder_refusal(exc)
        if refusal is None:
            raise
        raise refusal from None
