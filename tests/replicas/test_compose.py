"""docker-compose.yml, the Dockerfile and deploy/haproxy.cfg, checked without Docker (containers cannot pull
images here): every lab setting they give is one the lab reads, with a value it takes; only the load balancer
publishes a port; the balancer's health check is a route of the app and its backend port is the port the image's
command listens on; every service that can be checked has a health check; the lab does not run as root; the
replicas trust X-Forwarded-For from the balancer's address; HAProxy itself accepts the configuration, both as
docker-compose mounts it and as scripts/topology.py fills it for loopback, and both keep the same checks."""

from __future__ import annotations

import ipaddress
import json
import re
import shlex
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml  # type: ignore[import-untyped]  # PyYAML ships no types; only safe_load is used
from pydantic import AliasChoices
from topology import HAPROXY_TEMPLATE, loopback_config

from lightlab.api import create_app
from lightlab.api.config import Settings

from .conftest import ROOT, haproxy

COMPOSE_FILE = ROOT / "docker-compose.yml"
DOCKERFILE = ROOT / "Dockerfile"
SAMPLE_TOKEN = "compose-test-token-0123456789abcdef"  # stands for ${LIGHTLAB_INSTRUCTOR_TOKEN:?...}


def compose() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(COMPOSE_FILE.read_text())
    return data


def services() -> dict[str, dict[str, Any]]:
    found: dict[str, dict[str, Any]] = compose()["services"]
    return found


def environment(service: dict[str, Any]) -> dict[str, str]:
    """A service's environment, in either of compose's forms (a mapping or a list of NAME=value)."""
    env = service.get("environment") or {}
    if isinstance(env, list):
        env = dict(item.split("=", 1) if "=" in item else (item, "") for item in env)
    return {str(k): "" if v is None else str(v) for k, v in env.items()}


def interpolate(value: str) -> str:
    """Compose's `${NAME}`, `${NAME:-default}` and `${NAME:?error}`, with the one variable the file needs from
    the shell standing for a sample token."""

    def one(match: re.Match[str]) -> str:
        name, op, rest = match.group(1), match.group(2), match.group(3)
        if name == "LIGHTLAB_INSTRUCTOR_TOKEN":
            return SAMPLE_TOKEN
        if op in (":-", "-"):
            return rest or ""
        raise AssertionError(f"docker-compose.yml: ${{{name}}} has no default and is not the instructor token: "
                             "say in the file's header where it comes from and add it to this test")

    return re.sub(r"\$\{(\w+)(?:(:?[-?])([^}]*))?\}", one, value)


def setting_variables() -> dict[str, str]:
    """Every environment variable the lab's Settings read -> its field."""
    names: dict[str, str] = {}
    for name, field in Settings.model_fields.items():
        alias = field.validation_alias
        if isinstance(alias, AliasChoices):
            names.update({str(choice).upper(): name for choice in alias.choices if isinstance(choice, str)})
        elif isinstance(alias, str):
            names[alias.upper()] = name
        else:
            names[f"LIGHTLAB_{name.upper()}"] = name
    return names


def dockerfile_stage() -> list[tuple[str, str]]:
    """The final stage of the Dockerfile as (INSTRUCTION, arguments), continuation lines joined."""
    text = re.sub(r"\\\n", " ", DOCKERFILE.read_text())
    instructions = [(line.split(None, 1)[0].upper(), line.split(None, 1)[1] if " " in line.strip() else "")
                    for line in (raw.strip() for raw in text.splitlines()) if line and not line.startswith("#")]
    last_from = max(i for i, (op, _) in enumerate(instructions) if op == "FROM")
    return instructions[last_from:]


def dockerfile(op: str) -> list[str]:
    return [args for name, args in dockerfile_stage() if name == op]


def dockerfile_env() -> dict[str, str]:
    env: dict[str, str] = {}
    for args in dockerfile("ENV"):
        for item in shlex.split(args):
            name, _, value = item.partition("=")
            env[name] = value
    return env


def haproxy_config() -> str:
    return HAPROXY_TEMPLATE.read_text()


def app_paths(tmp_path: Path) -> set[str]:
    app = create_app(Settings(data_dir=tmp_path / "data", instructor_token=SAMPLE_TOKEN, render_prestart=False,
                              frontend_dir=tmp_path / "no-frontend"))
    return set(app.openapi()["paths"])


def lab_port() -> int:
    """The port the lab listens on in the image: its CMD's --port, unless the compose service runs another command."""
    command = services()["lab"].get("command")
    if command is None:
        [cmd] = dockerfile("CMD")
        command = json.loads(cmd)
    words = shlex.split(command) if isinstance(command, str) else [str(w) for w in command]
    assert "--port" in words, f"the lab's command {words} names no --port (the default is 8000, say it)"
    return int(words[words.index("--port") + 1])


def health_url(test: str | list[str], where: str) -> tuple[int, str]:
    text = test if isinstance(test, str) else " ".join(test)
    match = re.search(r"http://(?:127\.0\.0\.1|localhost):(\d+)(/[\w/]*)", text)
    assert match, f"{where}: the health check {text!r} asks no http://127.0.0.1:PORT/PATH"
    return int(match.group(1)), match.group(2)


# --------------------------------------------------------------------------- settings


def test_every_lab_variable_is_a_setting_of_the_lab() -> None:
    known = setting_variables()
    given = {**dockerfile_env(), **environment(services()["lab"])}
    unknown = [name for name in given if (name.startswith("LIGHTLAB_") or name == "DATABASE_URL") and name not in known]
    assert not unknown, (f"docker-compose.yml / Dockerfile set {unknown}, which lightlab.api.config.Settings does not "
                         f"read (it reads {sorted(known)})")
    for service_name, service in services().items():
        if service_name != "lab":
            assert not [n for n in environment(service) if n.startswith("LIGHTLAB_")], \
                f"service {service_name} is given LIGHTLAB_ variables: only the lab reads them"


def test_the_lab_takes_the_values_it_is_given(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """The settings are built from the image's and the service's environment, as a replica builds them."""
    import os

    for name in list(os.environ):
        if name.startswith("LIGHTLAB_") or name == "DATABASE_URL":
            monkeypatch.delenv(name)
    given = {**dockerfile_env(), **environment(services()["lab"])}
    for name, value in given.items():
        monkeypatch.setenv(name, interpolate(value))
    settings = Settings()
    assert settings.instructor_token == SAMPLE_TOKEN, "every replica must be given the same instructor token"
    assert settings.database_url and settings.database_url.startswith("postgresql://"), \
        "the replicas must share a PostgreSQL database (DATABASE_URL)"
    assert settings.trusted_proxies, "LIGHTLAB_TRUSTED_PROXIES must name the load balancer"


# --------------------------------------------------------------------------- ports


def test_only_the_load_balancer_publishes_a_port() -> None:
    published: dict[str, list[Any]] = {name: service["ports"] for name, service in services().items()
                                       if service.get("ports")}
    assert set(published) == {"lb"}, f"published ports: {published}; a replica publishing one collides on --scale"
    assert [str(p) for p in published["lb"]] == ["127.0.0.1:8000:8000"]


def test_the_balancer_reaches_the_port_the_lab_listens_on() -> None:
    config = haproxy_config()
    templates = re.findall(r"^\s*server-template\s+\S+\s+\d+\s+(\S+):(\d+)\s", config, re.MULTILINE)
    assert len(templates) == 1, f"{HAPROXY_TEMPLATE}: one server-template line expected, found {templates}"
    [(host, port)] = templates
    assert host in services(), f"{HAPROXY_TEMPLATE}: the servers are looked up as {host!r}, not a compose service"
    assert host == "lab"
    assert int(port) == lab_port(), f"HAProxy sends to port {port}, the lab listens on {lab_port()}"
    assert str(lab_port()) in [str(p) for p in services()["lab"].get("expose", [])]
    assert any(str(lab_port()) in args.split() for args in dockerfile("EXPOSE"))
    # The balancer listens on the container port that compose publishes.
    [bind] = re.findall(r"^\s*bind\s+(\S+)", config, re.MULTILINE)
    published_container_port = str(services()["lb"]["ports"][0]).rsplit(":", 1)[1]
    assert bind.rsplit(":", 1)[1] == published_container_port
    mounted = [str(v).split(":") for v in services()["lb"].get("volumes", [])]
    assert [Path(src).name for src, *_ in mounted if (ROOT / src).resolve() == HAPROXY_TEMPLATE] == ["haproxy.cfg"], \
        f"the lb service mounts {mounted}, not {HAPROXY_TEMPLATE} (the file scripts/topology.py runs)"


# --------------------------------------------------------------------------- health checks


def test_the_health_checks_ask_a_route_of_the_app(tmp_path: Path) -> None:
    paths = app_paths(tmp_path)
    [check] = re.findall(r"^\s*option\s+httpchk\s+GET\s+(\S+)", haproxy_config(), re.MULTILINE)
    assert check in paths, f"{HAPROXY_TEMPLATE} checks {check}, which is not a route of the app ({sorted(paths)})"
    assert re.search(r"^\s*http-check\s+expect\s+status\s+200\s*$", haproxy_config(), re.MULTILINE)
    assert re.search(r"^\s*default-server\s.*\bcheck\b", haproxy_config(), re.MULTILINE), \
        "the servers must be health-checked (`check` on default-server)"

    lab_check = services()["lab"].get("healthcheck", {}).get("test")
    assert lab_check, "the lab service has no health check"
    port, path = health_url(lab_check, "docker-compose.yml lab")
    assert (port, path) == (lab_port(), check)
    [image_check] = dockerfile("HEALTHCHECK")
    assert health_url(image_check, "Dockerfile HEALTHCHECK") == (lab_port(), check)

    db = services()["db"]
    assert "pg_isready" in str(db.get("healthcheck", {}).get("test")), "the database has no health check"
    assert services()["lab"]["depends_on"]["db"]["condition"] == "service_healthy"


# --------------------------------------------------------------------------- who runs it, who is trusted


def test_the_lab_does_not_run_as_root() -> None:
    users = dockerfile("USER")
    assert users, "the image's final stage has no USER: it would run as root"
    user = users[-1].split(":")[0]
    assert user not in ("root", "0"), f"the image runs as {users[-1]}"
    compose_user = services()["lab"].get("user")
    assert compose_user is None or str(compose_user).split(":")[0] not in ("root", "0")
    runs = " ".join(dockerfile("RUN"))
    assert "chown" in runs and "/data" in runs, "the data folder must be writable by the image's user"


def test_the_replicas_trust_the_balancer_and_only_it() -> None:
    networks = compose()["networks"]
    [(network_name, lb_network)] = services()["lb"]["networks"].items()
    address = ipaddress.ip_address(lb_network["ipv4_address"])
    [subnet] = [ipaddress.ip_network(c["subnet"]) for c in networks[network_name]["ipam"]["config"]]
    assert address in subnet
    assert network_name in services()["lab"]["networks"]
    trusted = [ipaddress.ip_network(item.strip(), strict=False)
               for item in environment(services()["lab"])["LIGHTLAB_TRUSTED_PROXIES"].split(",")]
    assert any(address in net for net in trusted), f"the balancer at {address} is not among the trusted {trusted}"
    assert all(net.num_addresses == 1 for net in trusted), \
        f"trust the balancer's address alone, not a network ({trusted}): any container on it could claim an address"
    assert re.search(r"^\s*option\s+forwardfor\b", haproxy_config(), re.MULTILINE), \
        "the balancer must append the client to X-Forwarded-For"


# --------------------------------------------------------------------------- HAProxy accepts both forms


def haproxy_accepts(config: str, tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    path.write_text(config)
    check = subprocess.run([haproxy(), "-c", "-f", str(path)], capture_output=True, text=True, timeout=60,
                           cwd=tmp_path)
    assert check.returncode == 0, f"haproxy -c refuses {name}:\n{check.stdout}{check.stderr}"


def test_haproxy_accepts_the_compose_configuration(tmp_path: Path) -> None:
    haproxy_accepts(haproxy_config(), tmp_path, "compose-haproxy.cfg")


def test_the_loopback_configuration_keeps_the_checks_timeouts_and_headers(tmp_path: Path) -> None:
    rendered = loopback_config(haproxy_config(), 18000, [18001, 18002], tmp_path / "admin.sock")
    haproxy_accepts(rendered, tmp_path, "loopback-haproxy.cfg")

    def kept(text: str) -> list[str]:
        keys = ("option", "timeout", "retries", "retry-on", "http-check", "http-request", "default-server", "balance",
                "mode", "log", "maxconn", "frontend", "backend", "default_backend")
        return [line.strip() for line in text.splitlines() if line.strip().split(" ", 1)[0] in keys]

    assert kept(rendered) == kept(haproxy_config())
    assert re.findall(r"^\s*server\s+(\S+)\s+(\S+)\s*$", rendered, re.MULTILINE) == [
        ("lab1", "127.0.0.1:18001"), ("lab2", "127.0.0.1:18002")]
    settings = [line for line in rendered.splitlines() if not line.strip().startswith("#")]
    assert not [line for line in settings if "resolvers" in line or "server-template" in line]
    assert re.search(r"^\s*bind\s+127\.0\.0\.1:18000\s*$", rendered, re.MULTILINE)
