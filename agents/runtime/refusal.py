"""Why a client could not open its session: probe the router's endpoint the way zenoh would.

Zenoh reports every failed client start as "Unable to connect to any of [...]. Timeout!". The
causes a person can fix differ: nothing listens there; the router speaks TLS and we dialled
plain TCP (or the reverse); the router's certificate is not signed by our CA or not issued for
the name we dialled; or the link is fine and the router refused our user name and password.
Each probe is one TCP connection and at most one TLS handshake, bounded by ``timeout_s``.
"""
from __future__ import annotations

import socket
import ssl
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class ClientSettings:
    """What of a client's zenoh config the probe needs."""

    endpoints: tuple[str, ...]
    ca_certificate: str | None = None  # transport/link/tls/root_ca_certificate
    verify_name: bool = True  # transport/link/tls/verify_name_on_connect
    user: str | None = None  # transport/auth/usrpwd/user


def _address(endpoint: str) -> tuple[str, str, int] | None:
    proto, _, rest = endpoint.partition("/")
    rest = rest.split("#", 1)[0].split("?", 1)[0]
    host, _, port = rest.rpartition(":")
    if proto not in ("tcp", "tls") or not port.isdigit():
        return None
    return proto, host.strip("[]"), int(port)


def _speaks_tls(host: str, port: int, timeout_s: float) -> bool:
    """Does the listener answer a TLS ClientHello with a TLS handshake (any certificate)?"""
    ctx = ssl.create_default_context()
    ctx.check_hostname = False
    ctx.verify_mode = ssl.CERT_NONE
    try:
        with socket.create_connection((host, port), timeout=timeout_s) as raw:
            with ctx.wrap_socket(raw, server_hostname=host):
                return True
    except (ssl.SSLError, OSError):
        return False


def explain_endpoint(endpoint: str, s: ClientSettings, timeout_s: float = 1.5) -> str:
    """One sentence: why a session to ``endpoint`` failed, as far as a probe can tell."""
    addr = _address(endpoint)
    if addr is None:
        return f"{endpoint}: could not connect (no probe for this transport)"
    proto, host, port = addr
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as exc:
        return f"{endpoint}: nothing accepts connections at {host}:{port} ({exc.strerror or exc}); is the router running?"
    if proto == "tcp":
        if _speaks_tls(host, port, timeout_s):
            return (f"{endpoint}: the router there requires TLS; dial tls/{host}:{port} with the deployment's "
                    f"CA certificate and login (the secured operator config)")
        return f"{endpoint}: the router accepted the TCP connection but refused the session (is it a zenoh router?)"
    if not _speaks_tls(host, port, timeout_s):
        return f"{endpoint}: the listener at {host}:{port} does not speak TLS; dial tcp/{host}:{port} instead"
    if not s.ca_certificate:
        return f"{endpoint}: no CA certificate configured (transport/link/tls/root_ca_certificate)"
    try:
        ctx = ssl.create_default_context(cafile=s.ca_certificate)
    except (OSError, ssl.SSLError) as exc:
        return f"{endpoint}: the CA certificate {s.ca_certificate} cannot be read ({exc})"
    ctx.check_hostname = s.verify_name
    try:
        with socket.create_connection((host, port), timeout=timeout_s) as raw:
            with ctx.wrap_socket(raw, server_hostname=host):
                pass
    except ssl.SSLCertVerificationError as exc:
        reason = exc.verify_message or str(exc)
        if "hostname" in reason.lower() or "match" in reason.lower():
            return f"{endpoint}: the router's certificate is not issued for {host!r} ({reason})"
        return f"{endpoint}: bad certificate: the router's certificate is not signed by {s.ca_certificate} ({reason})"
    except (ssl.SSLError, OSError) as exc:
        return f"{endpoint}: the TLS handshake failed ({exc})"
    if s.user:
        return (f"{endpoint}: TLS is fine but the router refused the login of user {s.user!r} "
                f"(wrong user name or password)")
    return f"{endpoint}: TLS is fine but the router refused the session: it needs a user name and password"


def explain(s: ClientSettings, timeout_s: float = 1.5) -> str:
    """Why none of the endpoints could be reached (one clause per endpoint)."""
    if not s.endpoints:
        return "no endpoint to connect to"
    return "; ".join(explain_endpoint(ep, s, timeout_s) for ep in s.endpoints)


def settings_from(get_json, endpoints: Sequence[str] | None = None) -> ClientSettings:
    """``ClientSettings`` from a config's ``get_json(key)`` (zenoh.Config), tolerating absent keys."""
    import json

    def get(key: str, default=None):
        try:
            value = json.loads(get_json(key))
        except Exception:  # an absent key or one this zenoh does not know
            return default
        return default if value is None else value

    eps = list(endpoints) if endpoints else get("connect/endpoints", [])
    if isinstance(eps, dict):  # per-mode endpoints
        eps = [e for v in eps.values() for e in v]
    return ClientSettings(tuple(eps), get("transport/link/tls/root_ca_certificate"),
                          bool(get("transport/link/tls/verify_name_on_connect", True)),
                          get("transport/auth/usrpwd/user"))
