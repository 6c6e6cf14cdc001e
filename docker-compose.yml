# GaitLab with docker compose: `cp .env.example .env` (set the passwords), then `docker compose up -d`.
# db: PostgreSQL 16 with a named volume; migrate (one-shot): as the owner (DATABASE_MIGRATION_URL, the db
# service's superuser) creates the application role of DATABASE_URL when missing, applies the migrations and
# grants that role row access only (no UPDATE/DELETE/TRUNCATE on the audit trail, owns nothing); api: the web
# server; worker: the analysis worker — both connect as the application role and never see the owner's
# credentials (scale workers with `docker compose up -d --scale worker=3`; workers elsewhere need only the same
# DATABASE_URL — the raw files are in the database, so api and worker share no volume).
name: gaitlab

services:
  db:
    image: postgres:16
    restart: unless-stopped
    env_file: .env
    environment:
      POSTGRES_USER: ${POSTGRES_USER:?set POSTGRES_USER in .env}
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}
      POSTGRES_DB: ${POSTGRES_DB:?set POSTGRES_DB in .env}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U \"$${POSTGRES_USER}\" -d \"$${POSTGRES_DB}\""]
      interval: 5s
      timeout: 5s
      retries: 12

  migrate:
    build: .
    restart: "no"
    env_file: .env
    environment:
      DATABASE_URL: ${DATABASE_URL:?set DATABASE_URL in .env}
      DATABASE_MIGRATION_URL: ${DATABASE_MIGRATION_URL:?set DATABASE_MIGRATION_URL in .env}
    command: ["python", "-m", "gaitlab.platform.dbsetup"]
    depends_on:
      db:
        condition: service_healthy

  api:
    build: .
    restart: unless-stopped
    env_file: .env
    environment:
      DATABASE_URL: ${DATABASE_URL:?set DATABASE_URL in .env}
      DATABASE_MIGRATION_URL: ""  # the owner's credentials stay out of the serving containers
      POSTGRES_PASSWORD: ""
    command: ["gaitlab", "serve", "--host", "0.0.0.0", "--port", "8000"]
    ports:
      - "8000:8000"
    depends_on:
      db:
        condition: service_healthy
      migrate:
        condition: service_completed_successfully
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request, sys; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=5).status == 200 else 1)"]
      interval: 10s
      timeout: 6s
      retries: 6
      start_period: 20s

  worker:
    build: .
    restart: unless-stopped
    env_file: .env
    environment:
      DATABASE_URL: ${DATABASE_URL:?set DATABASE_URL in .env}
      DATABASE_MIGRATION_URL: ""
      POSTGRES_PASSWORD: ""
    command: ["python", "-m", "gaitlab.analyses.worker"]
    depends_on:
      db:
        condition: service_healthy
      migrate:
        condition: service_completed_successfully  # the queue's tables come from the migrations

volumes:
  pgdata:
