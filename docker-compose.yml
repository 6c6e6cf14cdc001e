# GaitLab with docker compose: `cp .env.example .env` (set a password), then `docker compose up -d`.
# db: PostgreSQL 16 with a named volume; api: migrations then the web server; worker: the analysis worker
# (scale it with `docker compose up -d --scale worker=3`; workers elsewhere need only the same DATABASE_URL —
# the raw files are in the database, so api and worker share no volume).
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

  api:
    build: .
    restart: unless-stopped
    env_file: .env
    environment:
      DATABASE_URL: ${DATABASE_URL:?set DATABASE_URL in .env}
    command: ["sh", "-c", "alembic upgrade head && exec uvicorn gaitlab.app:create_app --factory --host 0.0.0.0 --port 8000"]
    ports:
      - "8000:8000"
    depends_on:
      db:
        condition: service_healthy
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
    command: ["python", "-m", "gaitlab.analyses.worker"]
    depends_on:
      db:
        condition: service_healthy
      api:
        condition: service_healthy  # the api service applies the migrations (the queue's tables among them)

volumes:
  pgdata:
