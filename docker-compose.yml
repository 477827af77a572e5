# The lab and its database: `docker compose up`, then http://127.0.0.1:8000. The instructor token (at least
# 16 characters) comes from the shell or from a `.env` file beside this one; to make one that no shell
# history keeps: export LIGHTLAB_INSTRUCTOR_TOKEN=$(python3 -c 'import secrets; print(secrets.token_urlsafe(32))')
services:
  lab:
    build: .
    ports:
      - "127.0.0.1:8000:8000"
    environment:
      DATABASE_URL: postgresql://lightlab:lightlab@db:5432/lightlab
      LIGHTLAB_INSTRUCTOR_TOKEN: ${LIGHTLAB_INSTRUCTOR_TOKEN:?set LIGHTLAB_INSTRUCTOR_TOKEN (at least 16 characters)}
    volumes:
      - lab-data:/data  # uploaded meshes
    depends_on:
      db:
        condition: service_healthy
    restart: unless-stopped

  db:
    image: postgres:16-bookworm
    environment:
      POSTGRES_USER: lightlab
      POSTGRES_PASSWORD: lightlab
      POSTGRES_DB: lightlab
    volumes:
      - db-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U lightlab -d lightlab"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

volumes:
  lab-data:
  db-data:
