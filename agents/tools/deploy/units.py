"""Environment files for the systemd units in ``deploy/systemd`` from a layout.

``python -m agents.tools.deploy.units deploy/layouts/single-host.toml /etc/hearth --host robot`` writes
``/etc/hearth/hearth.env`` (home, endpoints, zenoh configs, where hearth is installed) and one
``/etc/hearth/processes/NAME.env`` per agent process of that host, which
``hearth-agent@NAME.service`` reads (``HEARTH_AGENTS``, ``HEARTH_EXTRA_ARGS``). The router process
is ``hearth-router.service``. Prints the ``systemctl enable`` line to run.
"""
from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

from agents.tools.deploy.layout import Layout, LayoutError, load_layout


def _quote(value: str) -> str:
    """A value for a systemd EnvironmentFile (double quotes, backslash escapes)."""
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def unit_environment(layout: Layout, *, home: str | None = None, host: str | None = None,
                     bin_dir: str | None = None) -> dict[str, dict[str, str]]:
    """``{"hearth.env": {...}, "processes/NAME.env": {...}, ...}`` for one host of a layout."""
    if layout.mode != "client":
        raise LayoutError(f"{layout.path}: the systemd units run a router and its clients; "
                          "use hearth-up.service for a peer layout")
    router = layout.router
    shared = {
        "HEARTH_BIN": bin_dir or str(Path(sys.executable).parent),
        "HEARTH_HOME": home or layout.home,
        "HEARTH_LISTEN": (router.listen or layout.listen)[0],
        "HEARTH_CONNECT": layout.connect[0],
        "HEARTH_ROUTER_CONFIG": str(layout.router_config or ""),
        "HEARTH_CLIENT_CONFIG": str(layout.client_config or ""),
        "HEARTH_DATA": "/var/lib/hearth",
        "HEARTH_LOG_LEVEL": "info",
        "HEARTH_ROUTER_ARGS": "--insecure-public" if layout.insecure_public else "",
    }
    files = {"hearth.env": shared}
    for proc in layout.selected(host):
        if proc.router and not proc.agents:
            continue
        if proc.router:
            raise LayoutError(f"{layout.path} process {proc.name!r}: hearth-router.service runs no agents; "
                              "move them to a process of their own")
        extra = []
        if proc.speed != 1.0:
            extra += ["--speed", repr(proc.speed)]
        for agent, cfg in sorted(proc.config.items()):
            extra += ["--config", f"{agent}={json.dumps(cfg, separators=(',', ':'))}"]
        for word in extra:
            if shlex.split(word) != [word] or "'" in word:  # the unit's shell splits on whitespace
                raise LayoutError(f"{layout.path} process {proc.name!r}: argument {word!r} would not "
                                  "survive word splitting in the unit; use hearth-up.service")
        files[f"processes/{proc.name}.env"] = {"HEARTH_AGENTS": " ".join(proc.agents),
                                               "HEARTH_EXTRA_ARGS": " ".join(extra)}
    return files


def write_unit_environment(layout: Layout, directory: str | Path, **kw) -> list[Path]:
    out = Path(directory)
    written = []
    for rel, values in unit_environment(layout, **kw).items():
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("".join(f"{k}={_quote(v)}\n" for k, v in values.items()))
        written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.tools.deploy.units", description=__doc__.splitlines()[0])
    p.add_argument("layout")
    p.add_argument("directory", help="e.g. /etc/hearth")
    p.add_argument("--host", help="only this host's processes")
    p.add_argument("--home")
    p.add_argument("--bin", help="folder holding hearth and python (default: this interpreter's)")
    args = p.parse_args(argv)
    try:
        layout = load_layout(args.layout, check_files=False)
        paths = write_unit_environment(layout, args.directory, home=args.home, host=args.host, bin_dir=args.bin)
    except LayoutError as exc:
        print(f"agents.tools.deploy.units: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(f"wrote {path}", file=sys.stderr)
    names = [path.stem for path in paths if path.parent.name == "processes"]
    router = layout.router is not None and layout.router in layout.selected(args.host)
    units = (["hearth-router"] if router else []) + [f"hearth-agent@{n}" for n in names]
    print(f"sudo systemctl enable --now hearth.target {' '.join(units)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
