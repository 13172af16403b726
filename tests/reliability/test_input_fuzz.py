"""Map files, scenario scripts and utterances fuzzed: clear errors, no tracebacks.

* ``world2d.layout.parse_map`` on random edits of the shipped maps (lines dropped, duplicated,
  swapped, numbers replaced by extreme or non-numeric values, characters overwritten, the text cut
  short) returns a valid layout or raises ``MapError`` with a message — never another exception.
* ``hearth map check`` and ``hearth home`` as subprocesses on corrupt files exit 1 or 2 with a
  one-line message on stderr and no "Traceback".
* ``agents.systems.scenario.read_script``, the scripts' option header and ``Dialogue.interpret`` on random
  text give a result (or, for a bad header, a ``ScenarioError``), never another exception.
"""
from __future__ import annotations

import copy
import re
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.systems.scenario import read_script
from world2d.layout import MAPS_DIR, HomeLayout, MapError, parse_map
from world2d.scenarios import ScenarioError, read_options

from .conftest import REPO

MAPS = {p.stem: p.read_text() for p in sorted(MAPS_DIR.glob("*.toml"))}
NUMBER = re.compile(r"-?\d+(\.\d+)?")
ODD_NUMBERS = ("nan", "inf", "-inf", "1e308", "-1e308", "0", "-0.0", "1e-300", '"3"', "[]", "{}", "true", "99999999999")


@st.composite
def edited_map(draw) -> str:
    lines = MAPS[draw(st.sampled_from(sorted(MAPS)))].splitlines()
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["drop", "dup", "swap", "number", "char", "cut"]))
        if op == "drop":
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "number" and NUMBER.search(lines[i]):
            matches = list(NUMBER.finditer(lines[i]))
            m = matches[draw(st.integers(0, len(matches) - 1))]
            new = draw(st.sampled_from(ODD_NUMBERS) | st.floats(-50, 50).map(lambda v: f"{v:.3f}"))
            lines[i] = lines[i][:m.start()] + new + lines[i][m.end():]
        elif op == "char" and lines[i]:
            k = draw(st.integers(0, len(lines[i]) - 1))
            lines[i] = lines[i][:k] + draw(st.characters(codec="utf-8")) + lines[i][k + 1:]
        elif op == "cut":
            lines = lines[:i]
    return "\n".join(lines)


@settings(max_examples=150, deadline=None)
@given(text=edited_map())
def test_an_edited_map_is_a_layout_or_a_map_error_with_a_message(text):
    try:
        layout = parse_map(text, source="fuzzed.toml")
    except MapError as exc:
        assert str(exc).startswith("fuzzed.toml") or str(exc), "a MapError names what is wrong"
        return
    assert isinstance(layout, HomeLayout) and layout.rooms


def test_the_shipped_maps_parse():
    for name, text in MAPS.items():
        assert parse_map(text, source=name).map.name == name


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=300) | st.binary(max_size=200).map(lambda b: b.decode("latin-1")))
def test_read_script_and_its_header_take_any_text(text):
    lines = read_script(text)
    assert all(isinstance(ln, str) and ln and ln == ln.strip() and not ln.startswith("#") for ln in lines)
    try:
        opts = read_options(text, source="fuzzed.txt")
    except ScenarioError as exc:
        assert "fuzzed.txt" in str(exc)
    else:
        assert set(opts) == {"map", "start", "holding"}


@pytest.fixture(scope="module")
def dialogues():
    from dialogue import Dialogue, load_model
    from dialogue.scene_kb import SceneKnowledgeBase

    model = load_model()
    return {name: Dialogue(SceneKnowledgeBase.from_layout(parse_map(text, source=name)), copy.deepcopy(model))
            for name, text in MAPS.items()}


WORDS = st.sampled_from(["go", "to", "the", "kitchen", "pick", "up", "it", "put", "on", "table", "desk", "juan",
                         "mary", "him", "pen", "between", "and", "then", "not", "yes", "no", "stop", "wait", "by",
                         "a", "little", "more", "left", "bring", "me", "xyzzy", "?", ",", "'s", "3", "one"])


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(sorted(MAPS)), text=st.text(max_size=80) | st.lists(WORDS, max_size=20).map(" ".join))
def test_interpret_answers_any_text_on_every_shipped_map(dialogues, name, text):
    out = dialogues[name].interpret(text)
    assert isinstance(out.reply, str) and (out.reply or out.instructions)


CORRUPT_MAPS = {
    "not-toml.toml": "[map\nname = 'x'",
    "no-rooms.toml": "[map]\nname = \"x\"\nsize = [5.0, 5.0]\n",
    "binary.toml": "\x00\xff\xfe garbage \x01",
    "nan-room.toml": MAPS["home"].replace("polygon = [[0, 5]", "polygon = [[nan, 5]", 1),
}


def _hearth(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "agents", *args], cwd=REPO, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_the_command_line_answers_corrupt_files_with_one_line_and_no_traceback(tmp_path):
    for name, text in CORRUPT_MAPS.items():
        (tmp_path / name).write_text(text, errors="surrogateescape")
    (tmp_path / "bad-start.txt").write_text("# start: one, two\nGo to the kitchen\n")
    (tmp_path / "only-comments.txt").write_text("# nothing to say\n\n# really\n")
    (tmp_path / "map-missing.txt").write_text("# map: no-such-map\nGo to the kitchen\n")
    runs = {f"map check {n}": _hearth("map", "check", str(tmp_path / n)) for n in CORRUPT_MAPS}
    runs["map check missing"] = _hearth("map", "check", str(tmp_path / "missing.toml"))
    runs["home bad map"] = _hearth("home", "--map", str(tmp_path / "no-rooms.toml"), "--script",
                                   str(tmp_path / "only-comments.txt"))
    for script in ("bad-start.txt", "only-comments.txt", "map-missing.txt"):
        runs[f"home {script}"] = _hearth("home", "--script", str(tmp_path / script))
    runs["home no script"] = _hearth("home", "--script", str(tmp_path / "none.txt"))
    try:
        results = {k: (p.communicate(timeout=60), p.returncode) for k, p in runs.items()}
    finally:
        for p in runs.values():
            if p.poll() is None:
                p.kill()
                p.wait(5)
    for what, ((out, err), rc) in results.items():
        assert rc in (1, 2), (what, rc, err)
        assert "Traceback" not in err and "Traceback" not in out, (what, err)
        message = [ln for ln in err.splitlines() if ln.strip()]
        assert len(message) == 1 and message[0].startswith("hearth "), (what, err)
