"""``current_user``: the dependency every ``/api/v1`` route uses (401 without a live session).

The session check runs in a short transaction of its own, not in the request's session: the request's
database connection is only taken when the endpoint needs it (an upload streams its body first).
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from gaitlab.auth.service import CurrentUser, authenticate
from gaitlab.db import UnitOfWork, get_units

SESSION_COOKIE = "gaitlab_session"


def current_user(request: Request, units: Annotated[UnitOfWork, Depends(get_units)]) -> CurrentUser:
    """The signed-in user of the request (from the ``gaitlab_session`` cookie)."""
    with units() as session:
        return authenticate(session, request.cookies.get(SESSION_COOKIE))


UserDep = Annotated[CurrentUser, Depends(current_user)]
