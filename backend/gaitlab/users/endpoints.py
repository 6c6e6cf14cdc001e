"""``/api/v1/users`` and ``/api/v1/api-clients``: admins manage their clinic's accounts."""

from __future__ import annotations

import secrets
import uuid
from datetime import datetime
from typing import Literal

from fastapi import APIRouter, status
from pydantic import BaseModel, ConfigDict, Field
from sqlalchemy import select

from gaitlab.auth.dependencies import AdminDep
from gaitlab.auth.service import hash_password
from gaitlab.auth.tokens import KNOWN_SCOPES, READ_SCOPE
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.models import ApiClient, User
from gaitlab.web import SessionDep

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
    if session.scalars(select(User.id).where(User.email == email)).first() is not None:
        raise ApiError(409, "conflict", f"a user with the e-mail {email} already exists")
    user = User(
        clinic_id=admin.clinic_id,
        email=email,
        display_name=body.display_name,
        password_hash=hash_password(body.password),
        role=body.role,
    )
    session.add(user)
    session.flush()
    session.refresh(user)
    return _user_out(user)


@router.get(
    "/users",
    response_model=UserList,
    summary="Users of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_users(session: SessionDep, admin: AdminDep) -> UserList:
    rows = session.scalars(select(User).where(User.clinic_id == admin.clinic_id).order_by(User.email)).all()
    return UserList(items=[_user_out(u) for u in rows])


class ApiClientIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=200, examples=["Hospital EHR (Epic)"])
    scopes: list[str] = Field(default=[READ_SCOPE], min_length=1, max_length=10, examples=[[READ_SCOPE]])


class ApiClientOut(BaseModel):
    id: uuid.UUID
    client_id: str
    name: str
    scopes: list[str]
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
    session.add(client)
    session.flush()
    session.refresh(client)
    return ApiClientCreated(**_client_out(client).model_dump(), client_secret=secret)


@router.get(
    "/api-clients",
    response_model=ApiClientList,
    summary="EHR API clients of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_api_clients(session: SessionDep, admin: AdminDep) -> ApiClientList:
    rows = session.scalars(
        select(ApiClient).where(ApiClient.clinic_id == admin.clinic_id).order_by(ApiClient.created_at)
    ).all()
    return ApiClientList(items=[_client_out(c) for c in rows])
