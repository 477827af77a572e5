"""What every preset says about itself: its slug, title, description, author and tags, declared once
for the lesson files (presets/lessons/*.json), the service's bodies (api/schemas.py) and the database's
columns (db/models.py). Exercises share the slug, title, description and author."""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, Field

# Lowercase letters, digits and single hyphens; a lesson's slug and an instructor preset's share one
# namespace (each at most once).
SLUG_PATTERN = r"^[a-z0-9]+(?:-[a-z0-9]+)*$"
SLUG_MAX = 64
TITLE_MAX = 200
DESCRIPTION_MAX = 4000
AUTHOR_MAX = 200
TAG_PATTERN = SLUG_PATTERN
TAG_MAX = 40
TAGS_MAX = 20


def _no_nul(value: str) -> str:
    """PostgreSQL's text columns cannot hold NUL: refuse it here (422) instead of failing in the database."""
    if "\x00" in value:
        raise ValueError("must not contain the NUL character (\\u0000)")
    return value


def listed_once(kind: str) -> AfterValidator:
    """A list's validator: each value at most once, else "<kind> 'x' is listed twice (item i)"."""

    def check(values: list[str]) -> list[str]:
        seen: set[str] = set()
        for i, value in enumerate(values):
            if value in seen:
                raise ValueError(f"{kind} {value!r} is listed twice (item {i})")
            seen.add(value)
        return values

    return AfterValidator(check)


NoNul = AfterValidator(_no_nul)
Slug = Annotated[str, Field(pattern=SLUG_PATTERN, min_length=1, max_length=SLUG_MAX,
                            description="lowercase letters, digits and single hyphens: `spot-cutoff`",
                            examples=["my-spotlight"])]
Title = Annotated[str, Field(min_length=1, max_length=TITLE_MAX), NoNul]
Description = Annotated[str, Field(max_length=DESCRIPTION_MAX), NoNul]
Author = Annotated[str, Field(max_length=AUTHOR_MAX), NoNul]
Tag = Annotated[str, Field(pattern=TAG_PATTERN, min_length=1, max_length=TAG_MAX)]
Tags = Annotated[list[Tag], Field(max_length=TAGS_MAX), listed_once("tag")]
