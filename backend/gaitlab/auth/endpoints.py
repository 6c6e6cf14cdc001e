"""``/api/v1/auth``: sign in (rate-limited, TOTP), sign out, who am I, TOTP enrolment."""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime, timedelta
from typing import Annotated, TypeVar

from fastapi import APIRouter, Depends, Request, Response, status
from pydantic import ValidationError
from sqlalchemy.orm import Session

from gaitlab.audit import service as audit
from gaitlab.audit.dependencies import record_anonymous
from gaitlab.auth import service, throttle
from gaitlab.auth.backoff import back_off
from gaitlab.auth.dependencies import CSRF_COOKIE, SESSION_COOKIE, UserDep, client_ip, refuse_cross_site
from gaitlab.auth.schemas import LoginIn, MeOut, TotpConfirmIn, TotpEnrolIn, TotpEnrolmentOut
from gaitlab.auth.service import CurrentUser
from gaitlab.config import Settings
from gaitlab.db import UnitOfWork, get_units, record_after_rollback
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.web import SessionDep, SettingsDep

router = APIRouter(prefix="/auth", tags=["auth"])
T = TypeVar("T")
UnitsDep = Annotated[UnitOfWork, Depends(get_units)]


async def _login_back_off(request: Request, settings: SettingsDep, units: UnitsDep) -> None:
    try:  # the body FastAPI has already read (its own validation answers a malformed one)
        body = LoginIn.model_validate(await request.json())
    except (ValidationError, ValueError):
        return
    await back_off(request, body.email, settings, units)


async def _user_back_off(request: Request, settings: SettingsDep, units: UnitsDep, user: UserDep) -> None:
    await back_off(request, user.email, settings, units)


LoginBackOff = Annotated[None, Depends(_login_back_off)]
UserBackOff = Annotated[None, Depends(_user_back_off)]


def _me(user: CurrentUser) -> MeOut:
    return MeOut(
        id=user.id,
        clinic_id=user.clinic_id,
        email=user.email,
        display_name=user.display_name,
        role=user.role,
        mfa=user.mfa,
    )


def _secure(request: Request, settings: Settings) -> bool:
    return settings.cookie_secure or request.url.scheme == "https"


@router.post(
    "/login",
    response_model=MeOut,
    summary="Sign in",
    description="Checks the e-mail, password and (accounts with TOTP) the code, and sets the HttpOnly, "
    "SameSite=Lax session cookie `gaitlab_session` plus the readable `gaitlab_csrf` cookie, whose value "
    "must be sent as the `X-CSRF-Token` header of every POST/PUT/PATCH/DELETE. Repeated failures from one "
    "address are refused for a growing time (429); the account itself is never locked.",
    responses={
        401: {
            "model": ErrorOut,
            "description": "`invalid_credentials`: wrong e-mail or password, or no code for an account that "
            "needs one (one answer); `invalid_totp`: the code sent is wrong or used (judged before the password)",
        },
        429: {"model": ErrorOut, "description": "Too many failed sign-ins from this address"},
    },
)
def login(
    body: LoginIn,
    request: Request,
    response: Response,
    session: SessionDep,
    settings: SettingsDep,
    units: UnitsDep,
    _back_off: LoginBackOff,
) -> MeOut:
    ip = client_ip(request)
    now = datetime.now(UTC)
    ttl = timedelta(hours=settings.session_ttl_hours)
    try:
        signed_in = service.login(session, body.email, body.password, body.totp, ttl, now)
    except ApiError as exc:
        with record_after_rollback(session, units) as own:
            if exc.status_code == 401:  # a wrong password or code (not a 429 of the back-off)
                throttle.failed(own, body.email, ip, now, throttle.limits(settings))
            # In the clinic of the account tried (its admin sees it), within the one anonymous-entry limit.
            record_anonymous(
                own,
                settings,
                clinic_id=service.clinic_of_account(own, body.email),
                actor_label=body.email.strip().lower()[:320],
                action="login",
                resource="POST /api/v1/auth/login",
                outcome="failure",
                status_code=exc.status_code,
                source_ip=ip,
            )
        raise
    throttle.succeeded(session, body.email, ip)
    user = signed_in.user
    audit.record(
        session,
        actor=user,
        action="login",
        resource="POST /api/v1/auth/login",
        outcome="success",
        status_code=200,
        source_ip=ip,
    )
    secure = _secure(request, settings)
    max_age = int(ttl.total_seconds())
    response.set_cookie(
        SESSION_COOKIE,
        signed_in.token,
        max_age=max_age,
        httponly=True,
        samesite="lax",
        secure=secure,
        path="/",
    )
    response.set_cookie(
        CSRF_COOKIE,
        service.csrf_token(signed_in.token),
        max_age=max_age,
        httponly=False,  # the page reads it and echoes it in X-CSRF-Token
        samesite="strict",
        secure=secure,
        path="/",
    )
    return _me(user)


@router.post(
    "/logout",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Sign out",
    description="Ends the server-side session and clears the cookies (also fine without a session). With a "
    "session cookie it needs the `X-CSRF-Token` header, like every state-changing request.",
    responses={403: {"model": ErrorOut, "description": "Missing or wrong X-CSRF-Token"}},
)
def logout(request: Request, session: SessionDep, settings: SettingsDep) -> Response:
    token = request.cookies.get(SESSION_COOKIE)
    if token:
        refuse_cross_site(request, settings)
    if token and not service.csrf_ok(token, request.headers.get("X-CSRF-Token")):
        raise ApiError(403, "csrf_failed", "missing or wrong X-CSRF-Token header")
    service.logout(session, token)
    response = Response(status_code=status.HTTP_204_NO_CONTENT)
    secure = _secure(request, settings)
    response.delete_cookie(SESSION_COOKIE, path="/", httponly=True, samesite="lax", secure=secure)
    response.delete_cookie(CSRF_COOKIE, path="/", samesite="strict", secure=secure)
    return response


@router.get(
    "/me",
    response_model=MeOut,
    summary="The signed-in user",
    responses={401: {"model": ErrorOut, "description": "Not signed in"}},
)
def me(user: UserDep) -> MeOut:
    return _me(user)


def _totp_attempt(
    request: Request,
    session: Session,
    settings: Settings,
    units: UnitOfWork,
    user: CurrentUser,
    action: str,
    call: Callable[[], T],
    success_status: int = 200,
) -> T:
    """Run a TOTP enrolment step under the sign-in back-off of (e-mail, address) (checked and waited by the
    route's :data:`UserBackOff`): a wrong password or code counts as a failed sign-in (so a session cannot
    be used to guess them); audited either way (a refusal in a transaction of its own, after the request's
    work is rolled back)."""
    ip = client_ip(request)
    now = datetime.now(UTC)
    resource = f"POST {request.url.path}"
    try:
        result = call()
    except ApiError as exc:
        with record_after_rollback(session, units) as own:
            if exc.status_code in (403, 422):
                throttle.failed(own, user.email, ip, now, throttle.limits(settings))
            audit.record(
                own,
                actor=user,
                action=action,
                resource=resource,
                outcome="failure",
                status_code=exc.status_code,
                source_ip=ip,
            )
        raise
    audit.record(
        session,
        actor=user,
        action=action,
        resource=resource,
        outcome="success",
        status_code=success_status,
        source_ip=ip,
    )
    return result


@router.post(
    "/totp",
    response_model=TotpEnrolmentOut,
    summary="Start TOTP enrolment",
    description="Creates a new pending TOTP secret for the signed-in user and returns its provisioning URI. "
    "Needs the password and, when the account already has a confirmed authenticator, a current code of it. "
    "The authenticator in use stays valid until the new one is confirmed with "
    "`POST /api/v1/auth/totp/confirm`; starting again replaces the pending secret. Wrong passwords or codes "
    "count as failed sign-ins (back-off, 429).",
    responses={
        403: {"model": ErrorOut, "description": "Wrong or missing password or current code"},
        429: {"model": ErrorOut, "description": "Too many failed attempts from this address"},
    },
)
def enrol_totp(
    body: TotpEnrolIn,
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    units: UnitsDep,
    user: UserDep,
    _back_off: UserBackOff,
) -> TotpEnrolmentOut:
    account = service.account(session, user)

    def start() -> TotpEnrolmentOut:
        uri = service.start_totp_enrolment(account, body.password, body.code)
        return TotpEnrolmentOut(provisioning_uri=uri, secret=account.totp_pending_secret or "")

    return _totp_attempt(request, session, settings, units, user, "totp_enrol", start)


@router.post(
    "/totp/confirm",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Confirm TOTP enrolment",
    description="Makes the pending secret the account's authenticator once a code of it matches (ASCII "
    "digits). Wrong codes count as failed sign-ins (back-off, 429).",
    responses={
        409: {"model": ErrorOut, "description": "No TOTP enrolment in progress"},
        422: {"model": ErrorOut, "description": "The code does not match"},
        429: {"model": ErrorOut, "description": "Too many failed attempts from this address"},
    },
)
def confirm_totp(
    body: TotpConfirmIn,
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    units: UnitsDep,
    user: UserDep,
    _back_off: UserBackOff,
) -> Response:
    account = service.account(session, user)

    def confirm() -> None:
        service.confirm_totp_enrolment(account, body.code)

    _totp_attempt(request, session, settings, units, user, "totp_confirm", confirm, success_status=204)
    return Response(status_code=status.HTTP_204_NO_CONTENT)
