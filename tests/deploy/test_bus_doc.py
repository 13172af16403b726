"""The wire documented for foreign clients: docs/bus.md is what the generator makes of this build,
and ``hearth schema export`` writes one JSON Schema per message type with an index of keys."""
from __future__ import annotations

import json

import msgspec

from agents.cli import main as hearth
from agents.tools.deploy import acl
from agents.tools.deploy.bus_doc import DOC_PATH, generate
from bus_schemas import keys


def test_checked_in_docs_bus_md_is_up_to_date():
    assert DOC_PATH.read_text() == generate(), "docs/bus.md is stale: run `hearth schema doc`"


def test_the_doc_names_every_key_with_its_type_qos_and_limit():
    text = generate()
    for t in keys.all_topics():
        row = next(line for line in text.splitlines() if line.startswith(f"| `{t.key}` |"))
        assert f"`{t.type.__name__}`" in row and t.qos.value in row and f"| {keys.max_bytes(t.key)} |" in row
    for k in keys.SERVICES:
        assert f"| `{k}` |" in text


def test_the_access_table_matches_the_rules_zenoh_is_given():
    assert acl.permits("operator", "h", "ingress", "put", "hearth/h/dialogue/utterance")
    assert not acl.permits("operator", "h", "ingress", "put", "hearth/other/dialogue/utterance")
    assert not acl.permits("operator", "h", "ingress", "put", "hearth/h/action/drive")
    assert not acl.permits("operator", "h", "egress", "put", "hearth/h/world/camera")
    assert not acl.permits("operator", "h", "egress", "put", "hearth/h/database/record")
    assert acl.permits("operator", "h", "egress", "put", "hearth/h/dialogue/reply")
    assert acl.permits("caregiver", "h", "egress", "put", "hearth/h/coach/alert")
    assert acl.permits("caregiver", "h", "ingress", "query", "hearth/h/database/history")
    assert not acl.permits("caregiver", "h", "ingress", "put", "hearth/h/dialogue/utterance")
    assert not acl.permits("caregiver", "h", "egress", "put", "hearth/h/world/camera")
    assert acl.permits("agent", "h", "ingress", "put", "hearth/h/action/drive")
    camera = next(line for line in generate().splitlines() if line.startswith("| `world/camera` |"))
    assert camera.endswith("| — | — |")  # nobody but the robot's agents sends or reads it


def test_schema_export_writes_one_schema_per_type_and_an_index(tmp_path, capsys):
    assert hearth(["schema", "export", str(tmp_path)]) == 0
    index = json.loads((tmp_path / "index.json").read_text())
    assert set(index["keys"]) == set(keys.REGISTRY) and set(index["services"]) == set(keys.SERVICES)
    types = {t.type for t in keys.all_topics()} | {tp for s in keys.SERVICES.values() for tp in (s.request, s.reply)}
    files = sorted(p.name for p in tmp_path.glob("*.json") if p.name != "index.json")
    assert len(files) == len(types)
    utt = index["keys"]["dialogue/utterance"]
    assert utt["guarded"] and utt["max_bytes"] == keys.max_bytes("dialogue/utterance")
    schema = json.loads((tmp_path / utt["schema"]).read_text())
    assert schema["properties"]["type"] == {"enum": ["UtteranceEvent"]} and "text" in schema["required"]
    for name in files:  # every schema's required fields are the type's required fields
        schema = json.loads((tmp_path / name).read_text())
        tp = next(t for t in types if f"{t.__module__}.{t.__qualname__}.json" == name)
        required = {f.encode_name for f in msgspec.inspect.type_info(tp).fields if f.required}
        assert set(schema.get("required", [])) - {"type"} == required, name
