"""The data folder: --data, else $HEARTH_DATA, else the XDG per-user folder (DESIGN.md)."""
from __future__ import annotations

import pytest

from agents.database.store import DATABASE_NAME, DataDirError, data_dir, database_path


def test_explicit_folder_wins_over_the_environment(tmp_path):
    env = {"HEARTH_DATA": str(tmp_path / "env"), "XDG_DATA_HOME": str(tmp_path / "xdg")}
    assert data_dir(tmp_path / "cli", environ=env) == tmp_path / "cli"
    assert (tmp_path / "cli").is_dir()


def test_environment_variable_is_next(tmp_path):
    env = {"HEARTH_DATA": str(tmp_path / "env"), "XDG_DATA_HOME": str(tmp_path / "xdg")}
    assert data_dir(None, environ=env) == tmp_path / "env"
    assert data_dir("", environ=env) == tmp_path / "env"


def test_xdg_data_home_then_home(tmp_path):
    assert data_dir(None, environ={"XDG_DATA_HOME": str(tmp_path / "xdg")}) == tmp_path / "xdg" / "hearth"
    home_default = tmp_path / "home" / ".local" / "share" / "hearth"
    assert data_dir(None, environ={"HOME": str(tmp_path / "home")}) == home_default
    # A relative XDG_DATA_HOME is invalid per the XDG spec and is ignored.
    assert data_dir(None, environ={"XDG_DATA_HOME": "rel/dir", "HOME": str(tmp_path / "home")}) == home_default


def test_create_false_does_not_make_the_folder(tmp_path):
    path = data_dir(tmp_path / "later", create=False, environ={})
    assert path == tmp_path / "later" and not path.exists()


def test_a_file_in_the_way_is_a_clear_error(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(DataDirError, match="not a folder"):
        data_dir(tmp_path / "f")


def test_database_path_is_inside_the_folder(tmp_path):
    assert database_path(tmp_path) == tmp_path / DATABASE_NAME
