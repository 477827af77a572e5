"""What routes depend on, as `Annotated` dependencies so that their signatures stay short."""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy import Engine
from sqlalchemy.orm import Session, sessionmaker

from ..presets import LessonSet
from .cache import RenderCache
from .config import Settings
from .errors import ApiError
from .jobs import Jobs, client_of
from .limits import ClientAddresses
from .meshstore import MeshStore
from .render_pool import RenderPool
from .tokens import AuthFailures, retry_after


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
    jobs: Jobs
    auth_failures: AuthFailures
    unavailable_renderers: dict[str, str]  # name -> why it cannot run here (Mesa missing)
    clients: ClientAddresses  # who a request's client is, behind the trusted load balancers
    token_file: Path | None = None  # where the generated token is kept; None when one was given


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
                    description="The instructor token the lab was started with (`lightlab serve --token-file PATH`, "
                                "`LIGHTLAB_INSTRUCTOR_TOKEN`, or the file `<data-dir>/instructor-token`)")


def require_instructor(request: Request, state: StateDep,
                       credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)]) -> None:
    """401 without a bearer token, 403 with a wrong one (compared in constant time), 429 for a client
    that sent too many wrong ones lately: guessing costs time."""
    if credentials is None or not credentials.credentials:
        raise ApiError(401, "this needs the instructor token: send the header Authorization: Bearer <token>",
                       headers={"WWW-Authenticate": "Bearer"})
    client = client_of(request)
    wait = state.auth_failures.check(client)
    if wait is not None:
        raise ApiError(429, f"too many wrong instructor tokens from this client; try again in "
                            f"{retry_after(wait)} s", headers={"Retry-After": retry_after(wait)})
    given = credentials.credentials.encode("utf-8", "surrogateescape")
    if not hmac.compare_digest(given, state.instructor_token.encode("utf-8")):
        state.auth_failures.failed(client)
        raise ApiError(403, "the instructor token is wrong",
                       headers={"WWW-Authenticate": 'Bearer error="invalid_token"'})
    state.auth_failures.succeeded(client)


InstructorDep = Annotated[None, Depends(require_instructor)]
