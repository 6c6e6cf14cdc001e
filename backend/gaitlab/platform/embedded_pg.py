"""An embedded PostgreSQL cluster for `make run` and for the test suite.

Uses the machine's PostgreSQL binaries (``initdb``/``pg_ctl`` on PATH or under ``/usr/lib/postgresql/*/bin``)
and falls back to the ``pgserver`` wheel (which ships PostgreSQL) when there are none. The cluster listens on
127.0.0.1 only, with password (SCRAM) authentication; the generated password is kept next to the data
directory with mode 0600. PostgreSQL refuses to run as root, so when we are root the server runs as the
``postgres`` system user (``runuser``), which owns the data directory.

Roles (:meth:`EmbeddedPostgres.ensure_roles`, on every start): the cluster's superuser ``gaitlab`` only
administers; ``gaitlab_owner`` owns the database and every object in it and runs the migrations;
``gaitlab_app`` — what the server and the workers connect as — owns nothing and gets row access only
(:mod:`gaitlab.platform.db_roles`). Their passwords are kept next to the superuser's, mode 0600.
"""

from __future__ import annotations

import contextlib
import os
import pwd
import secrets
import shutil
import socket
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from sqlalchemy.engine import make_url

from gaitlab.platform.db_roles import APP_ROLE, OWNER_ROLE, libpq_kwargs

SUPERUSER = "gaitlab"
DATABASE = "gaitlab"


_OWN_EVERYTHING = """
DO $$
DECLARE
  owner_name text := {owner};
  r record;
BEGIN
  -- Objects a cluster made before the owner role existed belong to the superuser: hand them over. Tables
  -- first (their serial sequences follow), then the other sequences, views, routines and standalone types.
  FOR r IN SELECT c.oid::regclass AS name, c.relkind FROM pg_class c
            WHERE c.relnamespace = 'public'::regnamespace AND c.relkind IN ('r', 'p', 'v', 'm', 'f')
              AND c.relowner = (SELECT oid FROM pg_roles WHERE rolname = current_user) LOOP
    EXECUTE format(
      CASE r.relkind WHEN 'v' THEN 'ALTER VIEW %s OWNER TO %I' WHEN 'm' THEN 'ALTER MATERIALIZED VIEW %s OWNER TO %I'
                     WHEN 'f' THEN 'ALTER FOREIGN TABLE %s OWNER TO %I' ELSE 'ALTER TABLE %s OWNER TO %I' END,
      r.name, owner_name);
  END LOOP;
  FOR r IN SELECT c.oid::regclass AS name FROM pg_class c
            WHERE c.relnamespace = 'public'::regnamespace AND c.relkind = 'S'
              AND c.relowner = (SELECT oid FROM pg_roles WHERE rolname = current_user) LOOP
    EXECUTE format('ALTER SEQUENCE %s OWNER TO %I', r.name, owner_name);
  END LOOP;
  FOR r IN SELECT p.oid::regprocedure AS name, p.prokind FROM pg_proc p
            WHERE p.pronamespace = 'public'::regnamespace
              AND p.proowner = (SELECT oid FROM pg_roles WHERE rolname = current_user) LOOP
    EXECUTE format(CASE r.prokind WHEN 'a' THEN 'ALTER AGGREGATE %s OWNER TO %I' ELSE 'ALTER ROUTINE %s OWNER TO %I' END,
                   r.name, owner_name);
  END LOOP;
  FOR r IN SELECT t.oid::regtype AS name, t.typtype FROM pg_type t
            WHERE t.typnamespace = 'public'::regnamespace AND t.typtype IN ('e', 'd', 'r', 'c')
              AND (t.typrelid = 0 OR (SELECT relkind FROM pg_class WHERE oid = t.typrelid) = 'c')
              AND t.typowner = (SELECT oid FROM pg_roles WHERE rolname = current_user) LOOP
    EXECUTE format(CASE r.typtype WHEN 'd' THEN 'ALTER DOMAIN %s OWNER TO %I' ELSE 'ALTER TYPE %s OWNER TO %I' END,
                   r.name, owner_name);
  END LOOP;
END $$
"""


@dataclass(frozen=True)
class RoleUrls:
    """URLs of the embedded database as its owner (migrations) and as the application role (server, workers)."""

    owner: str
    app: str


class EmbeddedPostgresError(RuntimeError):
    """The embedded cluster could not be created, started or stopped (the message says why)."""


def find_pg_bindir() -> Path | None:
    """Return the directory holding ``initdb`` and ``pg_ctl``, or None when the machine has none."""
    initdb = shutil.which("initdb")
    if initdb and shutil.which("pg_ctl"):
        return Path(initdb).resolve().parent
    candidates = sorted(Path("/usr/lib/postgresql").glob("*/bin"), reverse=True)
    for candidate in candidates:
        if (candidate / "initdb").exists() and (candidate / "pg_ctl").exists():
            return candidate
    return None


def port_is_free(port: int, host: str = "127.0.0.1") -> bool:
    """True when nothing listens on ``host:port``."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError:
            return False
    return True


def free_port() -> int:
    """Return a TCP port on 127.0.0.1 that is free right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@dataclass
class EmbeddedPostgres:
    """A PostgreSQL cluster in ``data_dir`` listening on ``127.0.0.1:port``.

    ``start()`` creates the cluster on first use and reuses it afterwards (data survives restarts);
    ``stop()`` shuts it down cleanly (``pg_ctl stop -m fast``).
    """

    data_dir: Path
    port: int
    _superuser_url: str | None = field(default=None, init=False, repr=False)

    @property
    def _password_file(self) -> Path:
        return self.data_dir.parent / f"{self.data_dir.name}.password"

    def _role_password_file(self, role: str) -> Path:
        return self.data_dir.parent / f"{self.data_dir.name}.{role}.password"

    @property
    def _log_file(self) -> Path:
        return self.data_dir.parent / f"{self.data_dir.name}.log"

    @property
    def url(self) -> str:
        """SQLAlchemy URL of the cluster's ``gaitlab`` database."""
        password = self._password_file.read_text().strip()
        return f"postgresql+psycopg://{SUPERUSER}:{password}@127.0.0.1:{self.port}/{DATABASE}"

    # -- process helpers -------------------------------------------------------------------------------
    def _as_server_user(self, argv: list[str]) -> list[str]:
        if os.geteuid() != 0:
            return argv
        try:
            pwd.getpwnam("postgres")
        except KeyError as exc:
            raise EmbeddedPostgresError(
                "running as root, but there is no 'postgres' system user to run the database server as"
            ) from exc
        return ["runuser", "-u", "postgres", "--", *argv]

    def _run(self, argv: list[str], what: str) -> None:
        proc = subprocess.run(self._as_server_user(argv), capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise EmbeddedPostgresError(f"{what} failed: {(proc.stderr or proc.stdout).strip()[-2000:]}")

    def _prepare_dirs(self) -> None:
        self.data_dir.parent.mkdir(parents=True, exist_ok=True)
        if os.geteuid() == 0:
            entry = pwd.getpwnam("postgres")
            self.data_dir.mkdir(mode=0o700, exist_ok=True)
            os.chown(self.data_dir, entry.pw_uid, entry.pw_gid)
            # The server user must be able to reach the data directory and write its log.
            for parent in self.data_dir.parents:
                if not os.access(parent, os.X_OK) or (parent.stat().st_mode & 0o001) == 0:
                    raise EmbeddedPostgresError(
                        f"{parent} is not traversable by the 'postgres' user; put the repository somewhere "
                        "world-readable (e.g. under /work or /srv) or set DATABASE_URL"
                    )
                if parent == Path("/"):
                    break
            self._log_file.touch(exist_ok=True)
            os.chown(self._log_file, entry.pw_uid, entry.pw_gid)

    # -- lifecycle -------------------------------------------------------------------------------------
    def is_initialised(self) -> bool:
        """True when ``data_dir`` already holds a cluster."""
        return (self.data_dir / "PG_VERSION").exists()

    def initialise(self, bindir: Path) -> None:
        """Create the cluster (``initdb``) with a random superuser password."""
        self._prepare_dirs()
        password = secrets.token_urlsafe(24)
        pwfile = self.data_dir.parent / f".{self.data_dir.name}.pwfile"
        pwfile.write_text(password + "\n")
        pwfile.chmod(0o600)
        if os.geteuid() == 0:
            entry = pwd.getpwnam("postgres")
            os.chown(pwfile, entry.pw_uid, entry.pw_gid)
        try:
            self._run(
                [
                    str(bindir / "initdb"),
                    "-D",
                    str(self.data_dir),
                    "-U",
                    SUPERUSER,
                    "--pwfile",
                    str(pwfile),
                    "--auth=scram-sha-256",
                    "--encoding=UTF8",
                    "--locale=C",
                ],
                "initdb",
            )
        finally:
            pwfile.unlink(missing_ok=True)
        self._password_file.write_text(password + "\n")
        self._password_file.chmod(0o600)

    def is_running(self, bindir: Path) -> bool:
        """True when the cluster's postmaster is up."""
        proc = subprocess.run(
            self._as_server_user([str(bindir / "pg_ctl"), "status", "-D", str(self.data_dir)]),
            capture_output=True,
            check=False,
        )
        return proc.returncode == 0

    def start(self) -> str:
        """Create (first time) and start the cluster; create the database; return its URL."""
        bindir = find_pg_bindir()
        if bindir is None:
            return self._start_with_pgserver()
        if not self.is_initialised():
            self.initialise(bindir)
        else:
            self._prepare_dirs()
        if not self.is_running(bindir):
            if not port_is_free(self.port):
                raise EmbeddedPostgresError(
                    f"port {self.port} is already in use; set EMBEDDED_PG_PORT to another port or DATABASE_URL"
                )
            options = f"-c listen_addresses=127.0.0.1 -p {self.port} -c unix_socket_directories=''"
            self._run(
                [
                    str(bindir / "pg_ctl"),
                    "start",
                    "-w",
                    "-t",
                    "60",
                    "-D",
                    str(self.data_dir),
                    "-l",
                    str(self._log_file),
                    "-o",
                    options,
                ],
                "pg_ctl start",
            )
        self._ensure_database()
        self._superuser_url = self.url
        return self.url

    def stop(self) -> None:
        """Stop the cluster cleanly (no-op when it is not running)."""
        bindir = find_pg_bindir()
        if bindir is None:
            return
        if self.is_initialised() and self.is_running(bindir):
            self._run(
                [str(bindir / "pg_ctl"), "stop", "-w", "-m", "fast", "-D", str(self.data_dir)], "pg_ctl stop"
            )

    def _ensure_database(self) -> None:
        import psycopg

        password = self._password_file.read_text().strip()
        deadline = time.monotonic() + 30
        while True:
            try:
                with psycopg.connect(
                    host="127.0.0.1",
                    port=self.port,
                    user=SUPERUSER,
                    password=password,
                    dbname="postgres",
                    autocommit=True,
                ) as conn:
                    exists = conn.execute(
                        "SELECT 1 FROM pg_database WHERE datname = %s", (DATABASE,)
                    ).fetchone()
                    if not exists:
                        conn.execute(f'CREATE DATABASE "{DATABASE}"')
                return
            except psycopg.OperationalError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def _start_with_pgserver(self) -> str:
        try:
            import pgserver
        except ImportError as exc:
            raise EmbeddedPostgresError(
                "no PostgreSQL binaries (initdb, pg_ctl) on this machine and the 'pgserver' wheel is not "
                "installed: `pip install pgserver` or set DATABASE_URL"
            ) from exc
        self.data_dir.parent.mkdir(parents=True, exist_ok=True)
        server = pgserver.get_server(str(self.data_dir), cleanup_mode=None)
        with contextlib.suppress(Exception):
            server.psql(f'CREATE DATABASE "{DATABASE}";')
        uri = str(server.get_uri(DATABASE))
        self._superuser_url = uri.replace("postgresql://", "postgresql+psycopg://", 1)
        return self._superuser_url

    # -- roles -----------------------------------------------------------------------------------------
    def _role_password(self, role: str) -> str:
        path = self._role_password_file(role)
        if path.exists():
            return path.read_text().strip()
        password = secrets.token_urlsafe(24)
        path.write_text(password + "\n")
        path.chmod(0o600)
        return password

    def ensure_roles(self) -> RoleUrls:
        """Create or repair (idempotent; every start) the owner and application roles; return their URLs.

        As the superuser: both roles exist with their stored passwords and no special attributes; the owner
        owns the database and every object in it (a cluster from before the roles existed is handed over);
        nobody but the owner may create objects in ``public``. The application role's row grants are made
        after the migrations, by the owner (:func:`gaitlab.platform.db_roles.grant_app_privileges`).
        """
        import psycopg
        from psycopg import sql

        if self._superuser_url is None:
            raise EmbeddedPostgresError("start the cluster before creating its roles")
        passwords = {OWNER_ROLE: self._role_password(OWNER_ROLE), APP_ROLE: self._role_password(APP_ROLE)}
        with psycopg.connect(**libpq_kwargs(self._superuser_url), autocommit=True) as conn:  # type: ignore[arg-type]
            for role, password in passwords.items():
                exists = conn.execute("SELECT 1 FROM pg_roles WHERE rolname = %s", (role,)).fetchone()
                verb = "ALTER" if exists else "CREATE"
                conn.execute(
                    sql.SQL(
                        "{} ROLE {} LOGIN NOSUPERUSER NOCREATEDB NOCREATEROLE NOREPLICATION NOBYPASSRLS "
                        "PASSWORD {}"
                    ).format(sql.SQL(verb), sql.Identifier(role), sql.Literal(password))
                )
            owner = sql.Identifier(OWNER_ROLE)
            conn.execute(sql.SQL("ALTER DATABASE {} OWNER TO {}").format(sql.Identifier(DATABASE), owner))
            conn.execute(sql.SQL("REVOKE CREATE ON SCHEMA public FROM PUBLIC"))
            conn.execute(sql.SQL("GRANT USAGE, CREATE ON SCHEMA public TO {}").format(owner))
            conn.execute(sql.SQL(_OWN_EVERYTHING).format(owner=sql.Literal(OWNER_ROLE)))
        base = make_url(self._superuser_url)
        return RoleUrls(
            owner=base.set(username=OWNER_ROLE, password=passwords[OWNER_ROLE]).render_as_string(
                hide_password=False
            ),
            app=base.set(username=APP_ROLE, password=passwords[APP_ROLE]).render_as_string(
                hide_password=False
            ),
        )
