"""Request and response bodies of the auth endpoints (sign-in, TOTP, the OAuth token)."""

from __future__ import annotations

import uuid

from pydantic import BaseModel, Field

from gaitlab.auth.tokens import READ_SCOPE


class LoginIn(BaseModel):
    email: str = Field(
        min_length=3, max_length=320, description="The user's e-mail address", examples=["demo@gaitlab.local"]
    )
    password: str = Field(min_length=1, max_length=500, description="The password", examples=["gaitlab-demo"])
    totp: str | None = Field(
        default=None,
        max_length=10,
        description="The 6-digit code (ASCII digits) of the authenticator app (accounts with TOTP; admins "
        "must have it)",
        examples=["123456"],
    )


class MeOut(BaseModel):
    id: uuid.UUID = Field(description="User id", examples=["0b5f9c5e-8a43-4d3a-9a57-0d4f9e6c1a11"])
    clinic_id: uuid.UUID = Field(
        description="The clinic the user belongs to (scopes every query)",
        examples=["6a1f3b0e-2f6d-4a57-8b38-5a3c0f0e7d21"],
    )
    email: str = Field(description="E-mail address", examples=["demo@gaitlab.local"])
    display_name: str = Field(description="Name shown in the page", examples=["Demo Clinician"])
    role: str = Field(description="Role (admin, clinician, viewer)", examples=["clinician"])
    mfa: bool = Field(default=False, description="This session was opened with a TOTP code")


class TotpEnrolmentOut(BaseModel):
    provisioning_uri: str = Field(
        description="otpauth:// URI for the authenticator app (show it as a QR code)",
        examples=["otpauth://totp/GaitLab:admin%40clinic.example?secret=JBSWY3DPEHPK3PXP&issuer=GaitLab"],
    )
    secret: str = Field(
        description="The same secret in base32, for manual entry", examples=["JBSWY3DPEHPK3PXP"]
    )


class TotpEnrolIn(BaseModel):
    password: str = Field(
        min_length=1, max_length=500, description="The account's password (re-authentication)"
    )
    code: str | None = Field(
        default=None,
        max_length=10,
        description="A current code of the authenticator in use (needed when the account has one)",
        examples=["123456"],
    )


class TotpConfirmIn(BaseModel):
    code: str = Field(
        min_length=6,
        max_length=10,
        description="A current code of the app (ASCII digits)",
        examples=["123456"],
    )


class TokenOut(BaseModel):
    access_token: str = Field(description="A signed JWT (HS256)")
    token_type: str = Field(default="Bearer", examples=["Bearer"])
    expires_in: int = Field(description="Lifetime, s", examples=[300])
    scope: str = Field(description="Granted scopes, space-separated", examples=[READ_SCOPE])
