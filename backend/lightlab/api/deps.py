"""What routes depend on, as `Annotated` dependencies so that their signatures stay short."""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy import Engine
from sqlalchemy.orm import Session, sessionmaker

from ..presets import LessonSet
from .cache import RenderCache
from .config import Settings
from .errors import ApiError
from .meshstore import MeshStore
from .render_pool import RenderPool


@dataclass
class AppState:
    """Everything one app holds (one per `create_app`)."""

    settings: Settings
    instructor_token: str
    engine: Engine
    sessions: sessionmaker[Session]
    database_revision: str | None
    lessons: LessonSet
    pool: RenderPool
    cache: RenderCache
    meshes: MeshStore
    token_generated: bool = False  # no token was given: `instructor_token` was made for this run


def get_state(request: Request) -> AppState:
    state = request.app.state.lightlab
    assert isinstance(state, AppState)
    return state


StateDep = Annotated[AppState, Depends(get_state)]


def get_db(state: StateDep) -> Iterator[Session]:
    with state.sessions() as session:
        yield session


SessionDep = Annotated[Session, Depends(get_db)]

bearer = HTTPBearer(auto_error=False, scheme_name="InstructorToken",
                    description="The instructor token the lab was started with (`lightlab serve --token`)")


def require_instructor(state: StateDep,
                       credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)]) -> None:
    """401 without a bearer token, 403 with a wrong one; compared in constant time."""
    if credentials is None or not credentials.credentials:
        raise ApiError(401, "this needs the instructor token: send the header Authorization: Bearer <token>",
                       headers={"WWW-Authenticate": "Bearer"})
    given = credentials.credentials.encode("utf-8", "surrogateescape")
    if not hmac.compare_digest(given, state.instructor_token.encode("utf-8")):
        raise ApiError(403, "the instructor token is wrong",
                       headers={"WWW-Authenticate": 'Bearer error="invalid_token"'})


InstructorDep = Annotated[None, Depends(require_instructor)]
