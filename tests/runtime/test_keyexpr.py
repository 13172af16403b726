"""Key expressions follow zenoh's rules, and invalid ones get a readable error."""
from __future__ import annotations

import pytest

from agents.runtime.keyexpr import KeyExprError, intersects, validate


@pytest.mark.parametrize("a,b,expected", [
    ("robot/*/pose", "robot/r1/pose", True),
    ("robot/*/pose", "robot/r1/a/pose", False),
    ("robot/**", "robot", True),
    ("a/**/b", "a/b", True),
    ("a/**/**/b", "a/x/y/b", True),  # non-canonical forms are canonised, not refused
    ("a/x$*", "a/xyz", True),
    ("a/x$*", "a/yx", False),
    ("hearth/h1/**", "hearth/h2/coach/say", False),
])
def test_examples(a, b, expected):
    assert intersects(a, b) is expected
    assert intersects(b, a) is expected


@pytest.mark.parametrize("bad", ["", "a//b", "/a", "a/", "a/b*c", "a/$b"])
def test_invalid_rejected_with_one_line(bad):
    with pytest.raises(KeyExprError) as err:
        validate(bad)
    assert repr(bad) in str(err.value) and "\n" not in str(err.value) and ".rs:" not in str(err.value)
