"""Import rules of DESIGN.md, checked on the source (R1): pure packages never touch the bus side."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = {
    "bus_schemas": {"agents", "zenoh", "rerun", "pymunk", "world2d", "skills", "dialogue", "cv2"},
    "skills": {"agents", "zenoh", "rerun", "pymunk", "world2d"},
    "dialogue": {"agents", "zenoh", "rerun", "pymunk", "world2d"},
    "world2d": {"agents", "zenoh", "rerun"},
}
ZENOH_ALLOWED = {"agents/runtime/zenoh_bus.py", "agents/runtime/keyexpr.py", "agents/tools/bench/_bare_zenoh.py"}
RERUN_ALLOWED = {"agents/inspector.py"}
# pymunk's autogeometry is plane geometry only (no space, no bodies): the polygon module uses its
# convex decomposition rather than a hand-written one
PURE_EXCEPTIONS = {"skills/geometry.py": {"pymunk"}}


def imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split(".")[0])
    return out


def sources(pkg: str):
    return sorted((ROOT / pkg).rglob("*.py"))


@pytest.mark.parametrize("pkg", sorted(FORBIDDEN))
def test_pure_packages_stay_pure(pkg):
    bad = {str(p.relative_to(ROOT)): sorted(imports(p) & FORBIDDEN[pkg] - PURE_EXCEPTIONS.get(str(p.relative_to(ROOT)), set()))
           for p in sources(pkg)}
    assert {k: v for k, v in bad.items() if v} == {}


def test_skills_geometry_uses_only_pymunks_autogeometry():
    tree = ast.parse((ROOT / "skills/geometry.py").read_text())
    used = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("pymunk")}
    used |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names if a.name.startswith("pymunk")}
    assert used == {"pymunk.autogeometry"}


def test_zenoh_and_rerun_each_have_one_home():
    zen, rr = [], []
    for p in sources("agents"):
        rel = str(p.relative_to(ROOT))
        names = imports(p)
        if "zenoh" in names and rel not in ZENOH_ALLOWED:
            zen.append(rel)
        if "rerun" in names and rel not in RERUN_ALLOWED:
            rr.append(rel)
    assert zen == [] and rr == []


def test_topics_are_well_formed_and_keys_unique():
    import msgspec

    from bus_schemas.keys import REGISTRY, SERVICES

    assert len(REGISTRY) >= 3
    for key, topic in REGISTRY.items():
        assert key == topic.key and "*" not in key and key == key.lower()
        assert issubclass(topic.type, msgspec.Struct)
    for key, service in SERVICES.items():
        assert key not in REGISTRY


# --- the agents/ tree (DESIGN.md "Layout"): the runtime, the CLI, system assemblies, tools, and one module
# or package per agent; dependencies point from assemblies and tools to agents and from agents to the runtime

def agent_modules() -> dict[str, str]:
    """Registry name → the dotted module (``agents.world``) or package (``agents.action``) of that agent."""
    from agents.systems.registry import AGENTS

    return {name: target.split(":")[0] for name, target in AGENTS.items()}


def agents_imports(path: Path) -> set[str]:
    """Every ``agents.…`` module a file imports, at top level or inside a function."""
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("agents.")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and node.module.startswith("agents"):
            if node.module == "agents":
                out |= {f"agents.{a.name}" for a in node.names}
            else:
                out.add(node.module)
    return out


def within(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def test_ls_agents_is_the_agent_table():
    names = {p.stem for p in (ROOT / "agents").iterdir() if not p.name.startswith(("_", ".")) and p.name != "__pycache__"}
    own = {m.split(".")[1] for m in agent_modules().values()}
    assert own == set(agent_modules())  # each agent lives in agents/<its registry name>
    assert names == own | {"runtime", "cli", "systems", "tools"}


def test_the_runtime_imports_no_agent_cli_assembly_or_tool():
    bad = {str(p.relative_to(ROOT)): sorted(m for m in agents_imports(p) if not within(m, "agents.runtime"))
           for p in sources("agents/runtime")}
    assert {k: v for k, v in bad.items() if v} == {}


def test_no_agent_imports_another_agent_or_a_tool():
    mods = agent_modules()
    bad = {}
    for name, mod in mods.items():
        root = ROOT / mod.replace(".", "/")
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root.with_suffix(".py")]
        for p in files:
            wrong = sorted(m for m in agents_imports(p)
                           if not within(m, mod) and not within(m, "agents.runtime"))
            if wrong:
                bad[str(p.relative_to(ROOT))] = wrong
    assert bad == {}


def test_tools_do_not_import_the_cli():
    bad = {str(p.relative_to(ROOT)): sorted(m for m in agents_imports(p) if within(m, "agents.cli"))
           for p in sources("agents/tools")}
    assert {k: v for k, v in bad.items() if v} == {}


# --- structured concurrency: agents start background work with Agent.spawn (their task group), tools and
# assemblies with a TaskSet or a TaskGroup; only the runtime's implementation creates tasks itself

TASK_STARTERS = {"create_task", "ensure_future"}
THREAD_STARTERS = {"to_thread", "run_in_executor"}  # agents use Agent.run_in_thread


def bare_task_starts(path: Path, starters: set[str] = TASK_STARTERS) -> list[int]:
    """Lines calling ``create_task``/``ensure_future`` (``starters``) other than on a TaskGroup opened
    by ``async with asyncio.TaskGroup() as name``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    groups: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.AsyncWith):
            for item in node.items:
                call = item.context_expr
                called = getattr(call.func, "attr", getattr(call.func, "id", "")) if isinstance(call, ast.Call) else ""
                if called == "TaskGroup" and isinstance(item.optional_vars, ast.Name):
                    groups.add(item.optional_vars.id)
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            on_group = isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id in groups
            if name in starters and not on_group:
                lines.append(node.lineno)
    return lines


# Following a turn still pumps its subscriptions with loose tasks that it cancels and awaits itself; the
# other tools and assemblies own theirs in a TaskSet (agents.runtime.tasks), agents in their task group.
LOOSE_TASKS_LEFT = {"agents/systems/scenario.py", "agents/tools/operator/client.py"}


def test_only_the_runtime_creates_tasks_outside_a_task_group():
    bad = {str(p.relative_to(ROOT)): lines for p in sources("agents")
           if not within(".".join(p.relative_to(ROOT).with_suffix("").parts), "agents.runtime")
           and (lines := bare_task_starts(p))}
    agent_files = {f for f in bad if any(within(".".join(Path(f).with_suffix("").parts), m)
                                         for m in agent_modules().values())}
    assert agent_files == set()  # agents start background work with Agent.spawn
    threads = {str(p.relative_to(ROOT)): lines for p in sources("agents")
               if any(within(".".join(p.relative_to(ROOT).with_suffix("").parts), m) for m in agent_modules().values())
               and (lines := bare_task_starts(p, THREAD_STARTERS))}
    assert threads == {}  # ... and hand work to threads with Agent.run_in_thread
    assert set(bad) <= LOOSE_TASKS_LEFT, sorted(set(bad) - LOOSE_TASKS_LEFT)  # the list only shrinks


def test_the_task_check_sees_bare_tasks_and_lets_task_groups_pass(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("import asyncio\n"
                   "async def f(loop, c):\n"
                   "    async with asyncio.TaskGroup() as tg:\n"
                   "        tg.create_task(c())\n"
                   "    loop.create_task(c())\n"
                   "    asyncio.ensure_future(c())\n")
    assert bare_task_starts(src) == [5, 6]
