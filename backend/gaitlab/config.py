"""Application settings, read from the environment (and ``.env``); see ``.env.example``."""

from __future__ import annotations

import ipaddress
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import urlsplit

from pydantic import Field, ValidationInfo, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict
from sqlalchemy.engine import make_url
from sqlalchemy.exc import ArgumentError

if TYPE_CHECKING:
    from gaitlab.importers.sources import ImportLimits

REPO_ROOT = Path(__file__).resolve().parents[2]
LOG_LEVELS = ("critical", "error", "warning", "info", "debug", "trace")
PLACEHOLDER_BASE_URL = "https://gaitlab.example"
"""PUBLIC_BASE_URL's default: a placeholder (a warning is logged at start while it is in use)."""


class Settings(BaseSettings):
    """Runtime configuration. Every field can be set by an environment variable of the same name."""

    # hide_input_in_errors: a refused value is not echoed at start (a DATABASE_URL's password, a JWT_SECRET)
    model_config = SettingsConfigDict(
        env_file=".env", extra="ignore", case_sensitive=False, hide_input_in_errors=True
    )

    database_url: str | None = Field(
        default=None,
        description="SQLAlchemy URL (postgresql+psycopg://...). Unset: `gaitlab run` starts an embedded cluster.",
    )
    database_migration_url: str | None = Field(
        default=None,
        description="URL of the role that owns the schema and runs the migrations (`gaitlab run`, "
        "`python -m gaitlab.platform.dbsetup`); the role of DATABASE_URL then gets row access only. Unset: "
        "DATABASE_URL's role migrates (a warning is logged when it could change the audit trail).",
    )
    host: str = Field(default="127.0.0.1", description="Address the web server binds to.")
    port: int = Field(default=8000, ge=1, le=65535, description="Port the web server binds to.")
    var_dir: Path = Field(
        default=REPO_ROOT / "var",
        description="Local state: the embedded database (raw files are in the database).",
    )
    frontend_dist: Path = Field(
        default=REPO_ROOT / "frontend" / "dist", description="Built front end served at /."
    )
    embedded_pg_port: int = Field(default=54329, ge=1, le=65535, description="Port of the embedded cluster.")
    log_level: str = Field(
        default="info", description="critical, error, warning, info, debug or trace (uvicorn's levels)."
    )

    @field_validator("database_url", "database_migration_url")
    @classmethod
    def _postgresql_url(cls, value: str | None, info: ValidationInfo) -> str | None:
        """A PostgreSQL SQLAlchemy/libpq URL (checked at start rather than at the first request)."""
        if value is None or not value.strip():
            return None
        name = (info.field_name or "").upper()
        try:
            url = make_url(value)
        except ArgumentError:
            raise ValueError(
                f"{name} is not a database URL; expected postgresql+psycopg://user:password@host:5432/dbname"
            ) from None
        if url.get_backend_name() not in ("postgresql", "postgres"):
            raise ValueError(
                f"{name} names the {url.get_backend_name()!r} database; GaitLab needs PostgreSQL "
                "(postgresql+psycopg://user:password@host:5432/dbname)"
            )
        return value

    @field_validator("log_level")
    @classmethod
    def _known_log_level(cls, value: str) -> str:
        level = value.strip().lower()
        if level not in LOG_LEVELS:
            raise ValueError(f"LOG_LEVEL must be one of {', '.join(LOG_LEVELS)}")
        return level

    session_ttl_hours: float = Field(
        default=12.0, gt=0, description="Absolute timeout of a sign-in session, hours (however active)."
    )
    session_idle_minutes: float = Field(
        default=30.0, gt=0, description="Idle timeout: a session unused this long ends, minutes."
    )
    cookie_secure: bool = Field(
        default=False,
        description="Always mark the cookies Secure (set it behind a TLS-terminating proxy); they are "
        "Secure anyway on https requests.",
    )
    trusted_proxies: str = Field(
        default="",
        description="Comma-separated addresses or networks (CIDR) of the reverse proxies whose "
        "X-Forwarded-For / X-Forwarded-Proto are believed (the client's address then comes from them). "
        "Empty (default): none — the peer's own address is used, whatever the headers say.",
    )

    @field_validator("trusted_proxies")
    @classmethod
    def _named_proxies_only(cls, value: str) -> str:
        """Each entry an address or network: ``*`` would believe any client's X-Forwarded-For."""
        for entry in (e.strip() for e in value.split(",")):
            if not entry:
                continue
            try:
                ipaddress.ip_network(entry, strict=False)
            except ValueError:
                raise ValueError(
                    f"TRUSTED_PROXIES: {entry!r} is not an address or network (CIDR); name the proxies, never '*'"
                ) from None
        return value

    allowed_origins: str = Field(
        default="",
        description="Comma-separated origins (scheme://host[:port]) besides this server's own and "
        "PUBLIC_BASE_URL's whose pages may send signed-in state-changing requests (e.g. a dev server).",
    )
    login_max_failures_pair: int = Field(
        default=5, ge=1, description="Failed sign-ins per (e-mail, IP) before exponential back-off."
    )
    login_max_failures_ip: int = Field(
        default=50, ge=1, description="Failed sign-ins per IP (any e-mail) before exponential back-off."
    )
    login_max_failures_email: int = Field(
        default=20,
        ge=1,
        description="Failed sign-ins per e-mail (any IP) after which answers are slowed (never refused).",
    )
    audit_denied_per_ip: int = Field(
        default=20,
        ge=1,
        description="Denied anonymous requests (no or expired session, bad token) itemised in the audit trail "
        "per address (IPv6: per /64) and window; further ones are counted in one summary entry.",
    )
    audit_denied_overall: int = Field(
        default=1000,
        ge=1,
        description="Denied anonymous requests itemised per window from all addresses together.",
    )
    audit_denied_window_minutes: float = Field(
        default=10.0, gt=0, description="Window of the two limits above, minutes."
    )
    jwt_secret: str | None = Field(
        default=None,
        min_length=32,
        description="HS256 key of the OAuth access tokens (unset: a random key per process — tokens do "
        "not survive a restart and are not shared between server processes).",
    )
    jwt_issuer: str = Field(default="gaitlab", description="`iss` of the access tokens.")
    jwt_audience: str = Field(default="gaitlab-api", description="`aud` the access tokens must carry.")
    access_token_minutes: float = Field(default=5.0, gt=0, le=60, description="Access token lifetime.")
    public_base_url: str = Field(
        default=PLACEHOLDER_BASE_URL,
        description="This deployment's public URL (https://host[:port][/path]): roots the FHIR code and "
        "identifier systems and download links. Set it before the first FHIR export: the EHR matches "
        "resources on these systems.",
    )
    ehr_fhir_base_url: str | None = Field(
        default=None, description="The EHR's FHIR base URL that `POST …/fhir/push` sends to."
    )

    @field_validator("public_base_url", "ehr_fhir_base_url")
    @classmethod
    def _absolute_http_url(cls, value: str | None, info: ValidationInfo) -> str | None:
        """An absolute http(s) URL with a host and no query or fragment; a trailing ``/`` is dropped."""
        if value is None or (info.field_name == "ehr_fhir_base_url" and not value.strip()):
            return None
        name = (info.field_name or "").upper()
        parts = urlsplit(value.strip())
        if parts.scheme not in ("https", "http") or not parts.hostname:
            example = (
                "https://fhir.hospital.example/r4"
                if name == "EHR_FHIR_BASE_URL"
                else "https://gaitlab.clinic.example"
            )
            raise ValueError(f"{name} must be an absolute http(s) URL such as {example}")
        if parts.query or parts.fragment:
            raise ValueError(f"{name} must not have a query (?…) or a fragment (#…)")
        return value.strip().rstrip("/")

    ehr_fhir_token: str | None = Field(
        default=None, description="Bearer token sent with FHIR pushes (https only)."
    )
    max_upload_bytes: int = Field(
        default=200 * 1024 * 1024, gt=0, description="Largest recording upload accepted, bytes (413 above)."
    )
    max_decompressed_bytes: int = Field(
        default=200 * 1024 * 1024,
        gt=0,
        description="Largest content of a compressed recording once decompressed (a .gz file, a zip's "
        "files together, an HDF5 file's datasets as read), bytes; the same at upload and in the analysis "
        "worker (422 above; files expanding more than 100-fold are refused too).",
    )
    max_samples_per_sensor: int = Field(
        default=10_000_000,
        gt=0,
        description="Most samples per sensor an HDF5 (.h5) recording may declare (422 above).",
    )
    max_body_bytes: int = Field(
        default=1024 * 1024,
        gt=0,
        description="Largest request body of every route but the recording upload, bytes (413 above; "
        "counted before the body is parsed).",
    )
    max_header_bytes: int = Field(
        default=64 * 1024,
        gt=0,
        description="Largest request line plus headers of any request, bytes: an unfinished block over it "
        "is refused while it arrives (uvicorn's h11 limit: 400, connection closed), a complete one with 431.",
    )
    password_hash_concurrency: int = Field(
        default=1,
        ge=1,
        description="Sign-ins (argon2 password checks) handled at once; more wait (see the queue below).",
    )
    password_hash_queue: int = Field(
        default=32,
        ge=0,
        description="Sign-ins that may wait for a turn; further ones are answered 503 with Retry-After.",
    )
    report_concurrency: int = Field(
        default=1, ge=1, description="Printable reports (report.html) rendered at once; more wait."
    )
    report_queue: int = Field(
        default=8,
        ge=0,
        description="Reports that may wait for a turn; further ones are answered 503 with Retry-After.",
    )
    trace_rate_hz: float = Field(default=20.0, gt=0, description="Rate of the stored chart traces, Hz.")
    worker_concurrency: int = Field(default=1, ge=1, description="Analyses one worker process runs at once.")
    worker_heartbeat_s: float = Field(default=10.0, gt=0, description="Worker heartbeat interval, s.")
    worker_stalled_after_s: float = Field(
        default=30.0,
        gt=0,
        description="A worker silent this long is dead: its running jobs are retried by the other workers.",
    )
    analysis_step_delay_s: float = Field(
        default=0.0, ge=0, description="Testing only: sleep between the analysis job's progress steps."
    )

    def import_limits(self) -> ImportLimits:
        """The limits every import of a recording uses (upload and worker alike)."""
        from gaitlab.importers.sources import ImportLimits

        return ImportLimits(
            max_bytes=self.max_upload_bytes,
            max_decompressed_bytes=self.max_decompressed_bytes,
            max_samples=self.max_samples_per_sensor,
        )


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """Return the process-wide settings (read once)."""
    return Settings()
