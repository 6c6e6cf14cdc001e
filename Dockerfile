# GaitLab image: the API server and the analysis worker run from the same image (different commands).
FROM node:20-bookworm-slim AS frontend
WORKDIR /src/frontend
COPY frontend/package.json frontend/package-lock.json ./
RUN npm ci
COPY frontend/ ./
RUN npm run build

FROM python:3.11-slim-bookworm
ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1
WORKDIR /app
COPY pyproject.toml alembic.ini ./
COPY backend/ backend/
COPY migrations/ migrations/
RUN pip install --no-cache-dir . && useradd --system --create-home gaitlab && mkdir -p /app/var && chown gaitlab /app/var
COPY --from=frontend /src/frontend/dist /app/frontend/dist
ENV FRONTEND_DIST=/app/frontend/dist VAR_DIR=/app/var
USER gaitlab
EXPOSE 8000
CMD ["gaitlab", "serve", "--host", "0.0.0.0", "--port", "8000"]
