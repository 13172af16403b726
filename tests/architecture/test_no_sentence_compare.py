"""Agents couple through typed fields, never through the words of a message (DESIGN.md: reasons and
kinds that code branches on are enums beside the human-readable text).

Checked on the source: no comparison of a ``text``/``reason``/``summary`` attribute with a string
literal (``==``, ``!=``, ``in``, ``not in``, either side) and no ``.startswith``/``.endswith`` of one
with a literal. Narrow on purpose: it catches the pattern, not every way to read a sentence.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SENTENCE_FIELDS = {"text", "reason", "summary"}
CHECKED = ("agents", "world2d")  # skills/ and dialogue/ read words for a living (tokens have .text)


def _is_sentence(node: ast.AST) -> bool:
    return isinstance(node, ast.Attribute) and node.attr in SENTENCE_FIELDS


def _is_literal(node: ast.AST) -> bool:
    if isinstance(node, ast.Constant):
        return isinstance(node.value, str)
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return bool(node.elts) and all(_is_literal(e) for e in node.elts)
    return False


def sentence_comparisons(source: str, filename: str = "<src>") -> list[tuple[int, str]]:
    """(line, code) of every comparison of a message sentence with a string literal in ``source``."""
    found = []
    for node in ast.walk(ast.parse(source, filename=filename)):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(_is_sentence(s) for s in sides) and any(_is_literal(s) for s in sides):
                found.append((node.lineno, ast.unparse(node)))
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
              and node.func.attr in ("startswith", "endswith") and _is_sentence(node.func.value)
              and any(_is_literal(a) for a in node.args)):
            found.append((node.lineno, ast.unparse(node)))
    return found


def test_the_check_catches_what_it_names():
    src = ('a = msg.reason.startswith("I did not")\nb = res.reason == "blocked"\nc = "Press Yes" in s.text\n'
           'd = m.summary in ("x", "y")\ne = msg.cause == "blocked"\nf = text.startswith("#")\n'
           'g = m.text == other.text\n')
    assert [line for line, _ in sentence_comparisons(src)] == [1, 2, 3, 4]


def test_no_agent_compares_a_message_sentence_with_a_literal():
    found = {}
    for pkg in CHECKED:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            hits = sentence_comparisons(path.read_text(), str(path))
            if hits:
                found[str(path.relative_to(ROOT))] = hits
    assert found == {}
