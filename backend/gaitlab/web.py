"""Dependencies shared by every endpoint module: the request's session and the application's settings."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from gaitlab.config import Settings, get_settings
from gaitlab.db import get_session


def get_app_settings(request: Request) -> Settings:
    """The settings the application was created with (``create_app(settings)``)."""
    settings = getattr(request.app.state, "settings", None)
    return settings if isinstance(settings, Settings) else get_settings()


SessionDep = Annotated[Session, Depends(get_session, scope="function")]
"""The request's session. ``scope="function"``: it commits when the endpoint returns, *before* the response is
sent — a client never sees a 201 for a row that is not committed yet (nor one whose commit then failed)."""
SettingsDep = Annotated[Settings, Depends(get_app_settings)]

Responses = dict[int | str, dict[str, Any]]
"""Type of the ``responses=`` argument of a route (extra documented responses)."""
