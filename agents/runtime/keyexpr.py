"""Key expressions with zenoh's own semantics (``zenoh.KeyExpr``), also for the in-memory bus.

The in-memory bus routes by the same ``intersects`` as a Zenoh router, so a subscription that
works in a test works across machines. Results are cached: a home uses a few hundred distinct
keys and expressions, and routes are looked up on every publish.
"""
from __future__ import annotations

from functools import lru_cache

import zenoh


class KeyExprError(ValueError):
    """A key expression zenoh rejects (empty chunk, leading or trailing slash, stray ``*``/``$``)."""


@lru_cache(maxsize=4096)
def _key_expr(expr: str) -> zenoh.KeyExpr:
    try:
        return zenoh.KeyExpr.autocanonize(expr)
    except zenoh.ZError as exc:
        reason = str(exc).split(" at ", 1)[0]
        raise KeyExprError(f"invalid key expression {expr!r}: {reason}") from None


def validate(expr: str) -> str:
    """``expr`` itself, when zenoh accepts it as a key expression; else ``KeyExprError``."""
    _key_expr(expr)
    return expr


@lru_cache(maxsize=16384)
def intersects(a: str, b: str) -> bool:
    """True when some key is matched by both expressions (zenoh ``KeyExpr.intersects``)."""
    return _key_expr(a).intersects(_key_expr(b))
