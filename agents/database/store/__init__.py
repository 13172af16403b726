"""The coach's SQLite store (database agent, seed §4.4) and the data-folder rules every command shares."""
from agents.database.store.history import Progress, SessionReport, UserHistory
from agents.database.store.paths import DATABASE_NAME, DataDirError, data_dir, database_path
from agents.database.store.records import RECORD_KINDS, DatabaseDamagedError, StoreError, UnknownSessionError, UnknownUserError
from agents.database.store.schema import LATEST_VERSION, SchemaVersionError
from agents.database.store.sqlite_store import Store

__all__ = [
    "DATABASE_NAME",
    "LATEST_VERSION",
    "RECORD_KINDS",
    "DataDirError",
    "DatabaseDamagedError",
    "Progress",
    "SchemaVersionError",
    "SessionReport",
    "Store",
    "StoreError",
    "UnknownSessionError",
    "UnknownUserError",
    "UserHistory",
    "data_dir",
    "database_path",
]
