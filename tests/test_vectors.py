"""The shared vectors (tests/vectors/*.json, frontend/src/scene/field-order.gen.json,
frontend/src/app/comparison-rule.gen.json) are what scripts/gen_vectors.py makes from the Python reference
now: a change to the validator's messages, the defaults, the primitives, the lighting equation or the
comparison's rule must be carried to the browser."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from support import script

ROOT = Path(__file__).resolve().parents[1]


def _gen_vectors() -> ModuleType:
    return script("gen_vectors")


def test_vector_files_are_fresh() -> None:
    gen = _gen_vectors()
    stale = [str(p.relative_to(ROOT)) for p in gen.stale_files()]
    assert not stale, f"stale: {', '.join(stale)}; run `.venv/bin/python scripts/gen_vectors.py`"


def test_every_bad_scene_is_bad_and_every_good_scene_is_good() -> None:
    gen = _gen_vectors()
    assert len(gen.bad_scene_vectors()) == len(gen.BAD_SCENES)
    assert len(gen.default_vectors()) == len(gen.GOOD_SCENES)


def test_freshness_allows_last_place_differences_only() -> None:
    gen = _gen_vectors()
    assert gen._same({"a": [0.1 + 0.2, 1]}, {"a": [0.3, 1]})  # 1 unit in the last place apart
    assert not gen._same({"a": [0.3, 1]}, {"a": [0.3000001, 1]})
    assert not gen._same({"a": [0.3, 1]}, {"a": [0.3, 1.0]})  # an int is not a float
    assert not gen._same({"a": 1}, {"a": 1, "b": 2})
    assert not gen._same([1.0, 2.0], [1.0])
