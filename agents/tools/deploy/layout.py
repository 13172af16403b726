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
from typing import Annotated, Literal

import msgspec

from agents.systems.registry import AGENTS, UnknownAgent, agent_class

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"
ENDPOINT_PATTERN = r"^(tcp|tls|udp|quic|ws|unixsock-stream)/\S+$"
NAME_RE = re.compile(NAME_PATTERN)


class LayoutError(ValueError):
    """A layout file that cannot be used; the message names the file and the entry."""


# -- the file's shape, checked by msgspec (types, ranges, patterns, unknown keys) -------------------
Name = Annotated[str, msgspec.Meta(pattern=NAME_PATTERN)]
Endpoint = Annotated[str, msgspec.Meta(pattern=ENDPOINT_PATTERN)]
Positive = Annotated[float, msgspec.Meta(gt=0)]

# what a value that breaks its pattern should look like, by field name (for the error message)
_SHAPES = {"name": "letters, digits, _ . - (it names a service unit)", "host": "a simple name",
           "home": "one key chunk (letters, digits, _ . -)", "listen": 'an endpoint like "tcp/127.0.0.1:7447"',
           "connect": 'an endpoint like "tcp/127.0.0.1:7447"',
           "mode": '"client" (router + clients) or "peer" (gossip)'}


class SupervisorSettings(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    backoff_initial_s: Positive = 0.5
    backoff_max_s: Positive = 30.0
    stable_after_s: Positive = 10.0
    liveliness_grace_s: Positive = 5.0
    stop_timeout_s: Positive = 3.0
    stall_timeout_s: Positive = 15.0  # an agent whose input queue went undrained (or whose status
                                      # reports stopped) this long is hung: its process is restarted


class _LayoutTable(msgspec.Struct, forbid_unknown_fields=True):
    name: str | None = None
    home: Annotated[str, msgspec.Meta(pattern=NAME_PATTERN)] = "home1"
    description: str = ""


class _BusTable(msgspec.Struct, forbid_unknown_fields=True):
    mode: Literal["client", "peer"] = "client"
    listen: list[Endpoint] | Endpoint = msgspec.field(default_factory=list)
    connect: list[Endpoint] | Endpoint = msgspec.field(default_factory=list)
    router_config: Annotated[str, msgspec.Meta(min_length=1)] | None = None
    client_config: Annotated[str, msgspec.Meta(min_length=1)] | None = None
    insecure_public: bool = False


class _ProcessTable(msgspec.Struct, forbid_unknown_fields=True):
    name: Name
    agents: list[str] = msgspec.field(default_factory=list)
    router: bool = False
    host: Name = "local"
    speed: Positive = 1.0
    listen: list[Endpoint] = msgspec.field(default_factory=list)
    config: dict[str, dict] = msgspec.field(default_factory=dict)


class _LayoutFile(msgspec.Struct, forbid_unknown_fields=True):
    layout: _LayoutTable = msgspec.field(default_factory=_LayoutTable)
    bus: _BusTable = msgspec.field(default_factory=_BusTable)
    supervisor: SupervisorSettings = msgspec.field(default_factory=SupervisorSettings)
    process: list[_ProcessTable] = msgspec.field(default_factory=list)


def _shape_error(src: str, data: dict, exc: msgspec.ValidationError) -> LayoutError:
    """msgspec's "Expected … - at `$.process[1].speed`" as "FILE [[process]] #2 speed: expected …"."""
    text = str(exc)
    what, _, at = text.rpartition(" - at `")
    if not at:
        return LayoutError(f"{src}: {text}")
    steps = re.findall(r"\.(\w+)|\[(\d+)\]", at.rstrip("`").removeprefix("$"))
    where, value, last = [], data, ""
    for key, index in steps:
        if key:
            where.append(f"[{key}]" if not where and key in ("layout", "bus", "supervisor") else key)
            value, last = (value.get(key) if isinstance(value, dict) else None), key
        else:
            i = int(index)
            if where == ["process"]:
                where = [f"[[process]] #{i + 1}"]
            else:
                where[-1] += f"[{i}]"
            value = value[i] if isinstance(value, list) and i < len(value) else None
    if "matching regex" in what or what.startswith("Invalid enum value"):
        what = f"{value!r} must be {_SHAPES.get(last, 'of the documented form')}"
    elif what.startswith("Expected"):
        what = "expected" + what.removeprefix("Expected")
        if value is not None and ", got" not in what:
            what += f" (got {value!r})"
    return LayoutError(f"{src} {' '.join(where)}: {what}".replace(" :", ":"))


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
            cmd = [python, "-m", "agents.tools.deploy.router", "--log-level", log_level]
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


def _endpoints(value: list[str] | str) -> tuple[str, ...]:
    return (value,) if isinstance(value, str) else tuple(value)


def _file(base: Path, value: str | None) -> Path | None:
    if value is None:
        return None
    return (base / value).resolve() if not Path(value).is_absolute() else Path(value)


def _check_config(where: str, agent: str, config: dict) -> None:
    """An agent's configuration table against that agent's own ``Config`` type, so a misspelt
    field is refused here rather than by a child that then restart-loops."""
    try:
        cls = agent_class(agent)
    except UnknownAgent:
        return  # reported by unavailable_agents() with the import error
    from agents.systems.launch import agent_config

    try:
        agent_config(agent, cls, json.loads(json.dumps(config)))  # as `agent run --config` will read it
    except ValueError as exc:  # msgspec.ValidationError is a ValueError too
        raise LayoutError(f"{where}: config for {agent!r}: {exc}") from None


def parse_layout(data: dict, path: Path, *, check_files: bool = True) -> Layout:
    src = str(path)
    try:
        raw = msgspec.convert(data, _LayoutFile)
    except msgspec.ValidationError as exc:
        raise _shape_error(src, data, exc) from None
    name = raw.layout.name or path.stem
    home, bus = raw.layout.home, raw.bus
    listen, connect = _endpoints(bus.listen), _endpoints(bus.connect)
    base = path.parent
    router_cfg, client_cfg = _file(base, bus.router_config), _file(base, bus.client_config)
    if check_files:
        for key, f in (("router_config", router_cfg), ("client_config", client_cfg)):
            if f is not None and not f.is_file():
                raise LayoutError(f"{src} [bus] {key}: {f} does not exist")

    if not raw.process:
        raise LayoutError(f"{src}: no [[process]] entries")
    procs: list[ProcessSpec] = []
    seen_agents: dict[str, str] = {}
    for entry in raw.process:
        pname = entry.name
        where = f"{src} process {pname!r}"
        if any(p.name == pname for p in procs):
            raise LayoutError(f"{where}: a process of that name already exists")
        for a in entry.agents:
            if a not in AGENTS:
                raise LayoutError(f"{where}: unknown agent {a!r}; known: {', '.join(sorted(AGENTS))}")
            if a in seen_agents:
                raise LayoutError(f"{where}: agent {a!r} already runs in process {seen_agents[a]!r} "
                                  "(one instance per home: liveliness and keys would collide)")
            seen_agents[a] = pname
        if not entry.agents and not entry.router:
            raise LayoutError(f"{where}: a process that is not the router needs at least one agent")
        for a, cfg in entry.config.items():
            if a not in entry.agents:
                raise LayoutError(f"{where}: config for {a!r}, which this process does not run")
            _check_config(where, a, cfg)
        procs.append(ProcessSpec(pname, tuple(entry.agents), entry.router, entry.host, float(entry.speed),
                                 tuple(entry.listen), entry.config))

    routers = [p for p in procs if p.router]
    if bus.mode == "client":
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
    from agents.systems.launch import public_plaintext

    exposed = public_plaintext([*listen, *(ep for p in procs for ep in p.listen)])
    if exposed and not bus.insecure_public:
        raise LayoutError(f"{src}: {', '.join(exposed)} would listen without TLS on every interface; listen on "
                          "127.0.0.1, use TLS (the secured layout), or set [bus] insecure_public = true")
    return Layout(path, name, home, bus.mode, listen, connect, router_cfg, client_cfg, raw.supervisor,
                  tuple(procs), bus.insecure_public)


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
