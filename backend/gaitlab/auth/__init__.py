"""Minimal real sign-in: argon2 password check, server-side sessions in ``user_session``, an HttpOnly cookie.

Every ``/api/v1`` route depends on :func:`gaitlab.auth.dependencies.current_user` and scopes its queries by the
user's clinic. Roles, CSRF, TOTP, OAuth clients and the audit log arrive with the auth issue.
"""
