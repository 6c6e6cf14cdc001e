"""Request and response bodies of the administration endpoints: the clinic's users and EHR API clients."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gaitlab.auth.tokens import READ_SCOPE
from gaitlab.models import ApiClient, User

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


def user_out(user: User) -> UserOut:
    """The answer for an account row (``totp_enabled`` and ``active`` from its timestamps)."""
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


def api_client_out(client: ApiClient) -> ApiClientOut:
    """The answer for an API client row (its space-separated scopes as a list)."""
    return ApiClientOut(
        id=client.id,
        client_id=client.client_id,
        name=client.name,
        scopes=client.scopes.split(),
        active=client.revoked_at is None,
        revoked_at=client.revoked_at,
        created_at=client.created_at,
    )
