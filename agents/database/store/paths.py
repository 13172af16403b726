"""Where Hearth keeps its data: databases, recordings and audio (DESIGN.md "Public command line").

``--data DIR``, else ``$HEARTH_DATA``, else the per-user data folder of the XDG base-directory
specification: ``$XDG_DATA_HOME/hearth`` when that is an absolute path, else ``~/.local/share/hearth``.
"""
from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

ENV_VAR = "HEARTH_DATA"
DATABASE_NAME = "hearth.sqlite3"


class DataDirError(OSError):
    """The data folder cannot be used (it is a file, or cannot be created)."""


def data_dir(explicit: str | os.PathLike[str] | None = None, *, create: bool = True,
             environ: Mapping[str, str] | None = None) -> Path:
    """Resolve (and by default create) the data folder.

    Args:
        explicit: the ``--data`` argument, if given; wins over everything else.
        create: make the folder (and its parents) when missing.
        environ: environment to read instead of ``os.environ`` (tests).

    Raises:
        DataDirError: the path exists but is not a folder, or cannot be created.
    """
    env = os.environ if environ is None else environ
    if explicit is not None and str(explicit).strip():
        path = Path(explicit).expanduser()
    elif env.get(ENV_VAR, "").strip():
        path = Path(env[ENV_VAR]).expanduser()
    else:
        xdg = env.get("XDG_DATA_HOME", "").strip()
        # The XDG spec says relative values are invalid and must be ignored.
        base = Path(xdg) if xdg and Path(xdg).is_absolute() else _home(env) / ".local" / "share"
        path = base / "hearth"
    path = path.absolute()
    if path.exists() and not path.is_dir():
        raise DataDirError(f"data folder {path} exists and is not a folder")
    if create:
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataDirError(f"cannot create data folder {path}: {exc.strerror or exc}") from None
    return path


def database_path(folder: str | os.PathLike[str] | None = None, **kwargs) -> Path:
    """The coach database inside the data folder (``folder`` as for :func:`data_dir`)."""
    return data_dir(folder, **kwargs) / DATABASE_NAME


def _home(env: Mapping[str, str]) -> Path:
    home = env.get("HOME", "").strip()
    return Path(home) if home else Path.home()
