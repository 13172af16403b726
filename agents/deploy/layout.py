"""Process layouts: which agents run in which OS process on which host (``deploy/layouts/*.toml``).

A layout is TOML::

    [layout]
    name = "single-host"
    home = "home1"                      # default home namespace (``hearth up --home`` overrides)

    [bus]
    mode = "client"                     # "client": one router process, every other process its client
                                        # "peer":   no router; peers listen and gossip (never a star
                                        #           with gossip off — it delivers nothing, ecosystem §2)
    listen = ["tcp/127.0.0.1:7447"]     # where the router listens (client mode); another interface
                                        # without TLS needs insecure_public = true
    connect = ["tcp/127.0.0.1:7447"]    # where the other processes dial
    router_config = "../zenoh/router.json5"   # optional JSON5 files, relative to the layout file
    client_config = "../zenoh/client.json5"
    insecure_public = false             # true: allow plain tcp on all interfaces (a trusted lab only)

    [supervisor]                        # optional; these are the defaults
    backoff_initial_s = 0.5
    backoff_max_s = 30.0
    stable_after_s = 10.0               # a process up this long gets its backoff reset
    liveliness_grace_s = 5.0            # an agent's token gone this long while its process runs → restart
    stop_timeout_s = 3.0                # SIGTERM, then SIGKILL after this long
    stall_timeout_s = 15.0              # an agent's queue undrained, or its system/status silent, this long → restart

    [[process]]
    name = "router"
    router = true
    agents = []                         # a router may host agents too

    [[process]]
    name = "robot-body"
    host = "robot"                      # ``hearth up --host robot`` starts only this host's processes
    agents = ["world", "action"]
    speed = 1.0                         # clock speed factor
    config = { world = { map = "maps/home.toml" } }   # per-agent configuration (JSON-able)

Every problem is reported as a ``LayoutError`` naming the file and the entry.
"""
from __future__ import annotations

import json
import re
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from agents.registry import AGENTS, UnknownAgent, agent_class

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
ENDPOINT_RE = re.compile(r"^(tcp|tls|udp|quic|ws|unixsock-stream)/\S+$")


class LayoutError(ValueError):
    """A layout file that cannot be used; the message names the file and the entry."""


@dataclass(frozen=True)
class SupervisorSettings:
    backoff_initial_s: float = 0.5
    backoff_max_s: float = 30.0
    stable_after_s: float = 10.0
    liveliness_grace_s: float = 5.0
    stop_timeout_s: float = 3.0
    stall_timeout_s: float = 15.0  # an agent whose input queue went undrained (or whose status
                                   # reports stopped) this long is hung: its process is restarted


@dataclass(frozen=True)
class ProcessSpec:
    name: str
    agents: tuple[str, ...]
    router: bool = False
    host: str = "local"
    speed: float = 1.0
    listen: tuple[str, ...] = ()
    config: dict = field(default_factory=dict, hash=False, compare=False)


@dataclass(frozen=True)
class Layout:
    path: Path
    name: str
    home: str
    mode: str  # "client" | "peer"
    listen: tuple[str, ...]
    connect: tuple[str, ...]
    router_config: Path | None
    client_config: Path | None
    supervisor: SupervisorSettings
    processes: tuple[ProcessSpec, ...]
    insecure_public: bool = False

    def selected(self, host: str | None) -> tuple[ProcessSpec, ...]:
        """The processes to start on ``host`` (all of them when ``host`` is None)."""
        if host is None:
            return self.processes
        return tuple(p for p in self.processes if p.host == host)

    @property
    def router(self) -> ProcessSpec | None:
        return next((p for p in self.processes if p.router), None)

    def unavailable_agents(self) -> dict[str, str]:
        """Agent name → why it cannot be imported in this build, for every agent the layout uses."""
        missing = {}
        for proc in self.processes:
            for name in proc.agents:
                try:
                    agent_class(name)
                except UnknownAgent as exc:
                    missing[name] = str(exc)
        return missing

    def command(self, proc: ProcessSpec, *, home: str | None = None, python: str = sys.executable,
                log_level: str = "warning") -> list[str]:
        """The command line that runs one process of this layout."""
        home = home or self.home
        if proc.router and not proc.agents:
            cmd = [python, "-m", "agents.deploy.router", "--log-level", log_level]
        else:
            cmd = [python, "-m", "agents", "--log-level", log_level, "agent", "run", *proc.agents]
        cmd += ["--home", home]
        if proc.router:
            cmd += ["--mode", "router"]
            for ep in proc.listen or self.listen:
                cmd += ["--listen", ep]
            if self.router_config:
                cmd += ["--zenoh-config", str(self.router_config)]
            if self.insecure_public:
                cmd += ["--insecure-public"]
        else:
            cmd += ["--mode", "client" if self.mode == "client" else "peer"]
            if self.mode == "peer":
                for ep in proc.listen:
                    cmd += ["--listen", ep]
                if self.insecure_public:
                    cmd += ["--insecure-public"]
            for ep in self.connect:
                if ep not in proc.listen:  # a peer hub does not dial itself
                    cmd += ["--connect", ep]
            if self.client_config:
                cmd += ["--zenoh-config", str(self.client_config)]
        if proc.agents and proc.speed != 1.0:
            cmd += ["--speed", repr(proc.speed)]
        for agent, cfg in sorted(proc.config.items()):
            cmd += ["--config", f"{agent}={json.dumps(cfg)}"]
        return cmd


def _check_keys(where: str, table: dict, allowed: set[str]) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise LayoutError(f"{where}: unknown key(s) {', '.join(extra)}; expected {', '.join(sorted(allowed))}")


def _endpoints(where: str, value) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise LayoutError(f"{where}: expected a list of endpoints like \"tcp/127.0.0.1:7447\"")
    for ep in value:
        if not ENDPOINT_RE.match(ep):
            raise LayoutError(f"{where}: {ep!r} is not an endpoint like \"tcp/127.0.0.1:7447\"")
    return tuple(value)


def _number(where: str, value, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (positive and value <= 0):
        raise LayoutError(f"{where}: expected a positive number, got {value!r}")
    return float(value)


def _file(base: Path, where: str, value) -> Path | None:
    if value is None:
        return None
    if not isinstance(value, str) or not value:
        raise LayoutError(f"{where}: expected a file path")
    path = (base / value).resolve() if not Path(value).is_absolute() else Path(value)
    return path


def parse_layout(data: dict, path: Path, *, check_files: bool = True) -> Layout:
    src = str(path)
    _check_keys(src, data, {"layout", "bus", "supervisor", "process"})
    meta = data.get("layout", {})
    _check_keys(f"{src} [layout]", meta, {"name", "home", "description"})
    name = meta.get("name", path.stem)
    home = meta.get("home", "home1")
    if not isinstance(home, str) or not NAME_RE.match(home) or "*" in home:
        raise LayoutError(f"{src} [layout] home: {home!r} must be one key chunk (letters, digits, _ . -)")

    bus = data.get("bus", {})
    _check_keys(f"{src} [bus]", bus, {"mode", "listen", "connect", "router_config", "client_config",
                                      "insecure_public"})
    insecure_public = bus.get("insecure_public", False)
    if not isinstance(insecure_public, bool):
        raise LayoutError(f"{src} [bus] insecure_public: must be true or false")
    mode = bus.get("mode", "client")
    if mode not in ("client", "peer"):
        raise LayoutError(f"{src} [bus] mode: {mode!r} must be \"client\" (router + clients) or \"peer\" (gossip)")
    listen = _endpoints(f"{src} [bus] listen", bus.get("listen", []))
    connect = _endpoints(f"{src} [bus] connect", bus.get("connect", []))
    base = path.parent
    router_cfg = _file(base, f"{src} [bus] router_config", bus.get("router_config"))
    client_cfg = _file(base, f"{src} [bus] client_config", bus.get("client_config"))
    if check_files:
        for key, f in (("router_config", router_cfg), ("client_config", client_cfg)):
            if f is not None and not f.is_file():
                raise LayoutError(f"{src} [bus] {key}: {f} does not exist")

    sup = data.get("supervisor", {})
    fields = SupervisorSettings.__dataclass_fields__
    _check_keys(f"{src} [supervisor]", sup, set(fields))
    settings = SupervisorSettings(**{k: _number(f"{src} [supervisor] {k}", v) for k, v in sup.items()})

    raw = data.get("process", [])
    if not isinstance(raw, list) or not raw:
        raise LayoutError(f"{src}: no [[process]] entries")
    procs: list[ProcessSpec] = []
    seen_agents: dict[str, str] = {}
    for i, entry in enumerate(raw):
        where = f"{src} [[process]] #{i + 1}"
        if not isinstance(entry, dict):
            raise LayoutError(f"{where}: expected a table")
        _check_keys(where, entry, {"name", "agents", "router", "host", "speed", "listen", "config"})
        pname = entry.get("name")
        if not isinstance(pname, str) or not NAME_RE.match(pname):
            raise LayoutError(f"{where}: name {pname!r} must be letters, digits, _ . - (it names a service unit)")
        where = f"{src} process {pname!r}"
        if any(p.name == pname for p in procs):
            raise LayoutError(f"{where}: a process of that name already exists")
        agents = entry.get("agents", [])
        if not isinstance(agents, list) or not all(isinstance(a, str) for a in agents):
            raise LayoutError(f"{where}: agents must be a list of agent names")
        for a in agents:
            if a not in AGENTS:
                raise LayoutError(f"{where}: unknown agent {a!r}; known: {', '.join(sorted(AGENTS))}")
            if a in seen_agents:
                raise LayoutError(f"{where}: agent {a!r} already runs in process {seen_agents[a]!r} "
                                  "(one instance per home: liveliness and keys would collide)")
            seen_agents[a] = pname
        router = entry.get("router", False)
        if not isinstance(router, bool):
            raise LayoutError(f"{where}: router must be true or false")
        if not agents and not router:
            raise LayoutError(f"{where}: a process that is not the router needs at least one agent")
        host = entry.get("host", "local")
        if not isinstance(host, str) or not NAME_RE.match(host):
            raise LayoutError(f"{where}: host {host!r} must be a simple name")
        config = entry.get("config", {})
        if not isinstance(config, dict) or not all(isinstance(v, dict) for v in config.values()):
            raise LayoutError(f"{where}: config must map agent names to tables")
        for a in config:
            if a not in agents:
                raise LayoutError(f"{where}: config for {a!r}, which this process does not run")
        procs.append(ProcessSpec(pname, tuple(agents), router, host,
                                 _number(f"{where} speed", entry.get("speed", 1.0)),
                                 _endpoints(f"{where} listen", entry.get("listen", [])), config))

    routers = [p for p in procs if p.router]
    if mode == "client":
        if len(routers) != 1:
            raise LayoutError(f"{src}: bus mode \"client\" needs exactly one process with router = true, "
                              f"found {len(routers)}")
        if not (routers[0].listen or listen):
            raise LayoutError(f"{src}: the router needs [bus] listen endpoints")
        if not connect:
            raise LayoutError(f"{src}: [bus] connect must name the router endpoint the clients dial")
    elif routers:
        raise LayoutError(f"{src}: bus mode \"peer\" has no router; remove router = true from "
                          f"{routers[0].name!r} or use mode \"client\"")
    elif not connect:
        raise LayoutError(f"{src}: bus mode \"peer\" needs [bus] connect (a peer every other peer dials; "
                          "gossip then introduces them to each other)")
    from agents.runtime.launch import public_plaintext

    exposed = public_plaintext([*listen, *(ep for p in procs for ep in p.listen)])
    if exposed and not insecure_public:
        raise LayoutError(f"{src}: {', '.join(exposed)} would listen without TLS on every interface; listen on "
                          "127.0.0.1, use TLS (the secured layout), or set [bus] insecure_public = true")
    return Layout(path, name, home, mode, listen, connect, router_cfg, client_cfg, settings, tuple(procs),
                  insecure_public)


def load_layout(path: str | Path, *, check_files: bool = True) -> Layout:
    """Read and validate a layout file; raises ``LayoutError`` naming what is wrong."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise LayoutError(f"{p}: no such layout file") from None
    except tomllib.TOMLDecodeError as exc:
        raise LayoutError(f"{p}: not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise LayoutError(f"{p}: cannot read: {exc}") from None
    return parse_layout(data, p.resolve(), check_files=check_files)
