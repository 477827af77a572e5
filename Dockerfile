# Lighting Lab: the service (`lightlab serve`) with the built browser app.
#   docker build -t lightlab .
#   docker run -p 8000:8000 -e LIGHTLAB_INSTRUCTOR_TOKEN -v lightlab-data:/data lightlab
#   (the token from your environment; without one: docker exec <container> cat /data/instructor-token)
# See docker-compose.yml for replicas of the lab behind HAProxy, on a PostgreSQL service.

# ---- the browser app (Vite: frontend/ -> frontend/dist)
FROM node:20-bookworm-slim AS frontend
WORKDIR /src
COPY package.json package-lock.json ./
RUN npm ci --no-audit --no-fund --loglevel=error
COPY tsconfig.json vite.config.ts ./
COPY frontend/ frontend/
RUN npm run build

# ---- the service
FROM python:3.11-slim-bookworm
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libosmesa6 \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /app
COPY pyproject.toml requirements.lock README.md ./
COPY backend/ backend/
RUN pip install --no-cache-dir --disable-pip-version-check -c requirements.lock . \
 && useradd --system --uid 10001 --user-group --create-home --home-dir /home/lab lab \
 && mkdir -p /data && chown lab:lab /data
COPY --from=frontend /src/frontend/dist /app/frontend/dist

# Not root; numeric, so that a runtime that refuses root images (Kubernetes' runAsNonRoot) can tell.
USER 10001:10001
ENV LIGHTLAB_FRONTEND_DIR=/app/frontend/dist \
    LIGHTLAB_DATA_DIR=/data \
    PYTHONUNBUFFERED=1
VOLUME /data
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s \
  CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"
CMD ["lightlab", "serve", "--host", "0.0.0.0", "--port", "8000"]
