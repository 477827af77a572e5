#!/usr/bin/env bash
# A throw-away PostgreSQL server on loopback for the service's persistence tests.
#
# Sourced by scripts/test.sh. Does something only when CI=true or LIGHTLAB_POSTGRES=1 (and
# LIGHTLAB_TEST_POSTGRES_URL is not already set): installs Debian's postgresql if it is missing,
# initializes a cluster in a temporary folder owned by the postgres user, starts it on 127.0.0.1
# on a free port, creates a database and exports LIGHTLAB_TEST_POSTGRES_URL. The server is
# stopped and its folder removed when the sourcing shell exits (trap on EXIT). Safe to source
# twice: a second time finds the URL already set.
#
#   CI=true bash -c 'source scripts/postgres.sh; .venv/bin/python -m pytest tests/api -q'

_lightlab_pg_main() {
  if [ -n "${LIGHTLAB_TEST_POSTGRES_URL:-}" ]; then
    echo "postgres: using LIGHTLAB_TEST_POSTGRES_URL from the environment"
    return 0
  fi
  if [ "${CI:-}" != "true" ] && [ "${LIGHTLAB_POSTGRES:-}" != "1" ]; then
    return 0
  fi

  local bindir
  bindir=$(_lightlab_pg_bindir)
  if [ -z "$bindir" ]; then
    echo "postgres: installing Debian's postgresql"
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    # The package's own cluster is not wanted: this script makes its own.
    $sudo mkdir -p /etc/postgresql-common/createcluster.d
    echo "create_main_cluster = false" | $sudo tee /etc/postgresql-common/createcluster.d/lightlab.conf >/dev/null
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends postgresql >/dev/null
    bindir=$(_lightlab_pg_bindir)
  fi
  if [ -z "$bindir" ]; then
    echo "postgres: no pg_ctl after installing postgresql" >&2
    return 1
  fi

  # Run the server as the postgres user (initdb refuses root); as anyone else, as that user.
  local -a as_pg=()
  if [ "$(id -u)" -eq 0 ]; then
    id postgres >/dev/null 2>&1 || useradd --system --home-dir /var/lib/postgresql --shell /bin/bash postgres
    as_pg=(runuser -u postgres --)
  fi

  local dir port
  dir=$(mktemp -d -t lightlab-pg.XXXXXX)
  chmod 755 "$dir"
  if [ "$(id -u)" -eq 0 ]; then chown postgres: "$dir"; fi
  _LIGHTLAB_PG_DIR="$dir"
  _LIGHTLAB_PG_BINDIR="$bindir"
  _LIGHTLAB_PG_AS=("${as_pg[@]}")
  trap _lightlab_pg_stop EXIT
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')

  "${as_pg[@]}" "$bindir/initdb" -D "$dir/data" -U postgres --auth=trust --encoding=UTF8 --locale=C.UTF-8 \
    >"$dir/initdb.log" 2>&1 || { cat "$dir/initdb.log" >&2; return 1; }
  # Tests only: durability is the database's business in production, speed is ours here.
  "${as_pg[@]}" "$bindir/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
    -o "-c listen_addresses=127.0.0.1 -p $port -k $dir -c fsync=off -c synchronous_commit=off -c full_page_writes=off -c max_connections=200" \
    start >/dev/null || { cat "$dir/server.log" >&2; return 1; }

  "${as_pg[@]}" "$bindir/createdb" -h 127.0.0.1 -p "$port" -U postgres lightlab_test
  export LIGHTLAB_TEST_POSTGRES_URL="postgresql://postgres@127.0.0.1:$port/lightlab_test"
  echo "postgres: PostgreSQL $("$bindir/postgres" --version | awk '{print $3}') at $LIGHTLAB_TEST_POSTGRES_URL"
}

_lightlab_pg_bindir() {
  # The newest installed server's bin folder, or nothing.
  local d found=""
  for d in $(printf '%s\n' /usr/lib/postgresql/*/bin | sort -V); do
    if [ -x "$d/pg_ctl" ] && [ -x "$d/initdb" ]; then found="$d"; fi
  done
  echo "$found"
}

_lightlab_pg_stop() {
  if [ -n "${_LIGHTLAB_PG_DIR:-}" ] && [ -d "$_LIGHTLAB_PG_DIR" ]; then
    "${_LIGHTLAB_PG_AS[@]}" "$_LIGHTLAB_PG_BINDIR/pg_ctl" -D "$_LIGHTLAB_PG_DIR/data" -m fast -w stop >/dev/null 2>&1 || true
    rm -rf "$_LIGHTLAB_PG_DIR"
  fi
}

_lightlab_pg_main
