"""``/api/v1/users`` and ``/api/v1/api-clients``: admins manage their clinic's accounts — create, list,
deactivate and reactivate users, reset a user's TOTP, revoke EHR clients (:mod:`gaitlab.users.service`)."""

from __future__ import annotations

import secrets
import uuid
from datetime import datetime
from typing import Literal

from fastapi import APIRouter, status
from pydantic import BaseModel, ConfigDict, Field

from gaitlab.auth.dependencies import AdminDep
from gaitlab.auth.service import hash_password
from gaitlab.auth.tokens import KNOWN_SCOPES, READ_SCOPE
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.models import ApiClient, User
from gaitlab.users import repository, service
from gaitlab.web import Responses, SessionDep

router = APIRouter(tags=["administration"])
Role = Literal["admin", "clinician", "viewer"]


class UserIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    email: str = Field(
        min_length=3, max_length=320, pattern=r"^[^@\s]+@[^@\s]+$", examples=["ana@clinic.example"]
    )
    display_name: str = Field(min_length=1, max_length=200, examples=["Dr Ana Example"])
    password: str = Field(min_length=12, max_length=500, description="At least 12 characters")
    role: Role = Field(default="clinician", description="admin (users and settings), clinician, viewer")


class UserOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: uuid.UUID
    email: str
    display_name: str
    role: str
    totp_enabled: bool = Field(description="The user signs in with a TOTP code")
    active: bool = Field(description="The user may sign in (false: deactivated by an admin)")
    deactivated_at: datetime | None = Field(description="When an admin deactivated the user")
    created_at: datetime


class UserList(BaseModel):
    items: list[UserOut]


def _user_out(user: User) -> UserOut:
    return UserOut(
        id=user.id,
        email=user.email,
        display_name=user.display_name,
        role=user.role,
        totp_enabled=user.totp_confirmed_at is not None,
        active=user.deactivated_at is None,
        deactivated_at=user.deactivated_at,
        created_at=user.created_at,
    )


@router.post(
    "/users",
    response_model=UserOut,
    status_code=status.HTTP_201_CREATED,
    summary="Create a user of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}, 409: {"model": ErrorOut}},
)
def create_user(body: UserIn, session: SessionDep, admin: AdminDep) -> UserOut:
    email = body.email.strip().lower()
    if repository.email_taken(session, email):
        raise ApiError(409, "conflict", f"a user with the e-mail {email} already exists")
    user = User(
        clinic_id=admin.clinic_id,
        email=email,
        display_name=body.display_name,
        password_hash=hash_password(body.password),
        role=body.role,
    )
    return _user_out(repository.add_user(session, user))


@router.get(
    "/users",
    response_model=UserList,
    summary="Users of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_users(session: SessionDep, admin: AdminDep) -> UserList:
    return UserList(items=[_user_out(u) for u in repository.users(session, admin.clinic_id)])


class ApiClientIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=200, examples=["Hospital EHR (Epic)"])
    scopes: list[str] = Field(default=[READ_SCOPE], min_length=1, max_length=10, examples=[[READ_SCOPE]])


class ApiClientOut(BaseModel):
    id: uuid.UUID
    client_id: str
    name: str
    scopes: list[str]
    active: bool = Field(description="The client may get tokens and its tokens are accepted")
    revoked_at: datetime | None = Field(description="When an admin revoked the client")
    created_at: datetime


class ApiClientCreated(ApiClientOut):
    client_secret: str = Field(description="Shown once; only its argon2id hash is stored")


class ApiClientList(BaseModel):
    items: list[ApiClientOut]


def _client_out(client: ApiClient) -> ApiClientOut:
    return ApiClientOut(
        id=client.id,
        client_id=client.client_id,
        name=client.name,
        scopes=client.scopes.split(),
        active=client.revoked_at is None,
        revoked_at=client.revoked_at,
        created_at=client.created_at,
    )


@router.post(
    "/api-clients",
    response_model=ApiClientCreated,
    status_code=status.HTTP_201_CREATED,
    summary="Register an EHR API client (admin)",
    description="Returns the client id and secret for the OAuth 2 client-credentials grant "
    "(`POST /api/v1/oauth/token`). The secret is shown only here.",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}, 422: {"model": ErrorOut}},
)
def create_api_client(body: ApiClientIn, session: SessionDep, admin: AdminDep) -> ApiClientCreated:
    unknown = sorted(set(body.scopes) - KNOWN_SCOPES)
    if unknown:
        raise ApiError(422, "validation_error", f"unknown scopes {unknown}; known: {sorted(KNOWN_SCOPES)}")
    secret = secrets.token_urlsafe(32)
    client = ApiClient(
        clinic_id=admin.clinic_id,
        client_id=f"gl_{secrets.token_hex(12)}",
        name=body.name,
        secret_hash=hash_password(secret),
        scopes=" ".join(sorted(set(body.scopes))),
    )
    client = repository.add_api_client(session, client)
    return ApiClientCreated(**_client_out(client).model_dump(), client_secret=secret)


@router.get(
    "/api-clients",
    response_model=ApiClientList,
    summary="EHR API clients of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_api_clients(session: SessionDep, admin: AdminDep) -> ApiClientList:
    return ApiClientList(items=[_client_out(c) for c in repository.api_clients(session, admin.clinic_id)])


# ---------------------------------------------------------------- removing access


_CHANGE: Responses = {
    403: {"model": ErrorOut, "description": "Not an admin"},
    404: {"model": ErrorOut, "description": "No such user in your clinic"},
    409: {"model": ErrorOut, "description": "Your own account (ask another admin)"},
}


@router.post(
    "/users/{user_id}/deactivate",
    response_model=UserOut,
    summary="Deactivate a user of your clinic (admin)",
    description="The user is signed out everywhere at once and cannot sign in until reactivated; the account "
    "and its audit entries stay. Deactivating a deactivated user changes nothing.",
    responses=_CHANGE,
)
def deactivate_user(user_id: uuid.UUID, session: SessionDep, admin: AdminDep) -> UserOut:
    return _user_out(service.deactivate_user(session, admin, user_id))


@router.post(
    "/users/{user_id}/reactivate",
    response_model=UserOut,
    summary="Reactivate a deactivated user (admin)",
    description="The user may sign in again (with the same password and TOTP factor).",
    responses=_CHANGE,
)
def reactivate_user(user_id: uuid.UUID, session: SessionDep, admin: AdminDep) -> UserOut:
    return _user_out(service.reactivate_user(session, admin, user_id))


@router.post(
    "/users/{user_id}/totp-reset",
    response_model=UserOut,
    summary="Reset a user's TOTP (admin)",
    description="For a lost or stolen authenticator: the factor and any enrolment in progress are removed and "
    "the user is signed out everywhere. They sign in with the password and enrol again (an admin has no admin "
    "rights until then).",
    responses=_CHANGE,
)
def reset_user_totp(user_id: uuid.UUID, session: SessionDep, admin: AdminDep) -> UserOut:
    return _user_out(service.reset_totp(session, admin, user_id))


@router.post(
    "/api-clients/{api_client_id}/revoke",
    response_model=ApiClientOut,
    summary="Revoke an EHR API client and all its tokens (admin)",
    description="From now on its secret gets no token and every token it holds is refused (401), also those "
    "not yet expired. The client stays listed (and in the audit trail); revoking it again changes nothing.",
    responses={
        403: {"model": ErrorOut, "description": "Not an admin"},
        404: {"model": ErrorOut, "description": "No such client in your clinic"},
    },
)
def revoke_api_client(api_client_id: uuid.UUID, session: SessionDep, admin: AdminDep) -> ApiClientOut:
    return _client_out(service.revoke_api_client(session, admin, api_client_id))
