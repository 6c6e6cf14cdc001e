"""``/api/v1/auth``: sign in, sign out, who am I."""

from __future__ import annotations

from datetime import timedelta

from fastapi import APIRouter, Request, Response, status

from gaitlab.auth import service
from gaitlab.auth.dependencies import SESSION_COOKIE, UserDep
from gaitlab.auth.schemas import LoginIn, MeOut
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ErrorOut
from gaitlab.web import SessionDep, SettingsDep

router = APIRouter(prefix="/auth", tags=["auth"])


def _me(user: CurrentUser) -> MeOut:
    return MeOut(
        id=user.id, clinic_id=user.clinic_id, email=user.email, display_name=user.display_name, role=user.role
    )


@router.post(
    "/login",
    response_model=MeOut,
    summary="Sign in",
    description="Checks the e-mail and password and sets the HttpOnly session cookie `gaitlab_session`.",
    responses={401: {"model": ErrorOut, "description": "Wrong e-mail or password"}},
)
def login(
    body: LoginIn, request: Request, response: Response, session: SessionDep, settings: SettingsDep
) -> MeOut:
    ttl = timedelta(hours=settings.session_ttl_hours)
    signed_in = service.login(session, body.email, body.password, ttl)
    response.set_cookie(
        SESSION_COOKIE,
        signed_in.token,
        max_age=int(ttl.total_seconds()),
        httponly=True,
        samesite="lax",
        secure=request.url.scheme == "https",
        path="/",
    )
    return _me(signed_in.user)


@router.post(
    "/logout",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Sign out",
    description="Ends the server-side session and clears the cookie (also fine without a session).",
)
def logout(request: Request, session: SessionDep) -> Response:
    service.logout(session, request.cookies.get(SESSION_COOKIE))
    response = Response(status_code=status.HTTP_204_NO_CONTENT)
    response.delete_cookie(SESSION_COOKIE, path="/", httponly=True, samesite="lax")
    return response


@router.get(
    "/me",
    response_model=MeOut,
    summary="The signed-in user",
    responses={401: {"model": ErrorOut, "description": "Not signed in"}},
)
def me(user: UserDep) -> MeOut:
    return _me(user)
