"""``/api/v1/users`` and ``/api/v1/api-clients``: admins manage their clinic's accounts — create, list,
deactivate and reactivate users, reset a user's TOTP, revoke EHR clients (:mod:`gaitlab.users.service`)."""

from __future__ import annotations

import uuid

from fastapi import APIRouter, status

from gaitlab.auth.dependencies import AdminDep
from gaitlab.errors import ErrorOut
from gaitlab.users import service
from gaitlab.users.schemas import (
    ApiClientCreated,
    ApiClientIn,
    ApiClientList,
    ApiClientOut,
    UserIn,
    UserList,
    UserOut,
    api_client_out,
    user_out,
)
from gaitlab.web import Responses, SessionDep

router = APIRouter(tags=["administration"])


@router.post(
    "/users",
    response_model=UserOut,
    status_code=status.HTTP_201_CREATED,
    summary="Create a user of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}, 409: {"model": ErrorOut}},
)
def create_user(body: UserIn, session: SessionDep, admin: AdminDep) -> UserOut:
    return user_out(service.create_user(session, admin, body))


@router.get(
    "/users",
    response_model=UserList,
    summary="Users of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_users(session: SessionDep, admin: AdminDep) -> UserList:
    return UserList(items=[user_out(u) for u in service.list_users(session, admin)])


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
    client, secret = service.create_api_client(session, admin, body)
    return ApiClientCreated(**api_client_out(client).model_dump(), client_secret=secret)


@router.get(
    "/api-clients",
    response_model=ApiClientList,
    summary="EHR API clients of your clinic (admin)",
    responses={403: {"model": ErrorOut, "description": "Not an admin"}},
)
def list_api_clients(session: SessionDep, admin: AdminDep) -> ApiClientList:
    return ApiClientList(items=[api_client_out(c) for c in service.list_api_clients(session, admin)])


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
    return user_out(service.deactivate_user(session, admin, user_id))


@router.post(
    "/users/{user_id}/reactivate",
    response_model=UserOut,
    summary="Reactivate a deactivated user (admin)",
    description="The user may sign in again (with the same password and TOTP factor).",
    responses=_CHANGE,
)
def reactivate_user(user_id: uuid.UUID, session: SessionDep, admin: AdminDep) -> UserOut:
    return user_out(service.reactivate_user(session, admin, user_id))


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
    return user_out(service.reset_totp(session, admin, user_id))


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
    return api_client_out(service.revoke_api_client(session, admin, api_client_id))
