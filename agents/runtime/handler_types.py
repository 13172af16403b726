"""``@on`` checks, when an agent class is made, that a handler's message annotation fits its key.

``@on(TOPIC)`` hands the handler ``TOPIC.type``; ``@on(TOPIC, sample=True)`` or ``@on("key/expr")``
a ``Sample``. An annotation naming another type is a wiring mistake found at import, not a
``handler_error`` at the first message.
"""
from __future__ import annotations

import inspect
import types
import typing
from typing import Any

from bus_schemas._base import Topic


def _message_annotation(fn) -> Any:
    """The annotation of a handler's message parameter (the one after ``self``), resolved if it can be
    at class creation; the raw string otherwise; ``inspect.Parameter.empty`` when there is none."""
    params = list(inspect.signature(fn).parameters.values())
    if len(params) < 2:
        return inspect.Parameter.empty
    ann = params[1].annotation
    if isinstance(ann, str):
        try:
            ann = typing.get_type_hints(fn).get(params[1].name, ann)
        except Exception:  # a name defined later in the module (or only under TYPE_CHECKING): compare names
            ann = ann.strip("'\"")
    return ann


def _accepts(ann: Any, delivered: type) -> bool:
    """Whether a handler annotated ``ann`` can take a ``delivered`` instance."""
    if ann is inspect.Parameter.empty or ann is Any or ann is object:
        return True
    if isinstance(ann, str):  # unresolved: the last dotted name, unions split on "|"
        names = {part.strip().rsplit(".", 1)[-1] for part in ann.split("|")}
        return delivered.__name__ in names or bool(names & {c.__name__ for c in delivered.__mro__[1:]})
    args = typing.get_args(ann)
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        return any(_accepts(a, delivered) for a in args if a is not type(None))
    origin = typing.get_origin(ann) or ann
    return isinstance(origin, type) and issubclass(delivered, origin)


def check_handler_annotation(cls, attr: str, fn, delivered: type, expr: Topic | str) -> None:
    """Raise ``TypeError`` naming agent, handler and key if ``fn``'s message annotation cannot take the
    ``delivered`` type (``TOPIC.type`` for ``@on(TOPIC)``, ``Sample`` with ``sample=True`` or a key
    expression): a wiring mistake, refused when the class is made."""
    ann = _message_annotation(fn)
    if _accepts(ann, delivered):
        return
    key = expr.key if isinstance(expr, Topic) else expr
    shown = ann if isinstance(ann, str) else getattr(ann, "__name__", repr(ann))
    raise TypeError(f"agent {getattr(cls, 'name', '') or cls.__name__!r}: handler {cls.__name__}.{attr} is annotated "
                    f"{shown} but @on({key!r}) delivers {delivered.__name__}")
