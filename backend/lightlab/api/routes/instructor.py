"""`GET /api/instructor/check`: whether a token is the instructor token, before a page keeps it.

The page asks once when an instructor signs in, so that a mistyped token is refused then, with the
service's own 401/403 message, instead of at the first save.
"""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel, Field

from ..deps import InstructorDep
from ..errors import responses

router = APIRouter(prefix="/instructor", tags=["instructor"])


class InstructorCheck(BaseModel):
    ok: bool = Field(description="always true: a wrong or missing token gets 403 or 401 instead")


@router.get("/check", summary="Check the instructor token", response_model=InstructorCheck,
            responses=responses(401, 403, 429, 503))
def check(_: InstructorDep) -> InstructorCheck:
    """200 with the right `Authorization: Bearer <token>`; writes nothing."""
    return InstructorCheck(ok=True)
