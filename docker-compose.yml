# The lab as a service: HAProxy in front of the lab's replicas, all on one PostgreSQL database.
#   docker compose up --scale lab=3      then http://127.0.0.1:8000 (the load balancer, the only published port)
# The instructor token (at least 16 characters) comes from the shell or from a `.env` file beside this one,
# and every replica must have the same one; to make one that no shell history keeps:
#   export LIGHTLAB_INSTRUCTOR_TOKEN=$(python3 -c 'import secrets; print(secrets.token_urlsafe(32))')
# README.md, "Beyond one machine", says what the replicas share and what each keeps for itself.
services:
  lb:
    image: haproxy:2.6
    # HAProxy finds the replicas by Docker's DNS (deploy/haproxy.cfg: server-template lab ... lab:8000),
    # checks each on /api/health and sends requests only to those that answer.
    volumes:
      - ./deploy/haproxy.cfg:/usr/local/etc/haproxy/haproxy.cfg:ro
    ports:
      - "127.0.0.1:8000:8000"
    networks:
      lab:
        ipv4_address: 172.30.80.10  # fixed: the replicas trust X-Forwarded-For from this address only
    depends_on:
      - lab
    restart: unless-stopped

  lab:
    build: .
    # No published port: `--scale lab=N` starts N of these, reached through the load balancer only.
    expose:
      - "8000"
    environment:
      DATABASE_URL: postgresql://lightlab:lightlab@db:5432/lightlab
      LIGHTLAB_INSTRUCTOR_TOKEN: ${LIGHTLAB_INSTRUCTOR_TOKEN:?set LIGHTLAB_INSTRUCTOR_TOKEN (at least 16 characters)}
      LIGHTLAB_TRUSTED_PROXIES: 172.30.80.10
    # /data (the image's volume, one per container) holds only this replica's caches: what a
    # request needs is in the database.
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"]
      interval: 10s
      timeout: 5s
      start_period: 30s
      retries: 3
    networks:
      - lab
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
    networks:
      - lab
    restart: unless-stopped

networks:
  lab:
    ipam:
      config:
        - subnet: 172.30.80.0/24

volumes:
  db-data:
