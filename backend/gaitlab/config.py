"""Application settings, read from the environment (and ``.env``); see ``.env.example``."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parents[2]


class Settings(BaseSettings):
    """Runtime configuration. Every field can be set by an environment variable of the same name."""

    model_config = SettingsConfigDict(env_file=".env", extra="ignore", case_sensitive=False)

    database_url: str | None = Field(
        default=None,
        description="SQLAlchemy URL (postgresql+psycopg://...). Unset: `gaitlab run` starts an embedded cluster.",
    )
    host: str = Field(default="127.0.0.1", description="Address the web server binds to.")
    port: int = Field(default=8000, ge=1, le=65535, description="Port the web server binds to.")
    var_dir: Path = Field(default=REPO_ROOT / "var", description="Local state: embedded database, raw files.")
    frontend_dist: Path = Field(
        default=REPO_ROOT / "frontend" / "dist", description="Built front end served at /."
    )
    embedded_pg_port: int = Field(default=54329, ge=1, le=65535, description="Port of the embedded cluster.")
    log_level: str = Field(default="info")

    @property
    def raw_store_dir(self) -> Path:
        """Where uploaded raw recordings are stored (content-addressed)."""
        return self.var_dir / "raw"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """Return the process-wide settings (read once)."""
    return Settings()
