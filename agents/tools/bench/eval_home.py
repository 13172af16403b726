"""``hearth eval home``: does the robot carry out understood requests in homes? (execution, not language).

Each task of ``tests/data/home/*.toml`` (format: that folder's README.md) is played through the same
code as ``hearth home`` — all agents in this process on the in-memory bus and the virtual clock
(:func:`agents.systems.home.run_home`) — and its final state is checked against facts an expert would
state: where the robot ends (room, near or away from something, facing someone), what it holds,
where each named object is (on / in furniture, held, handed to a person), that every other object
stayed where it was, how each task ended and, for failures, what the reason must mention.

This module is the harness only: loading and validating tasks (:func:`load_tasks`), running one
(:func:`run_task`), judging a run (:func:`check`) and summarising (:func:`summarise`). The command
line lives in ``agents/cli/eval_cmd.py``.
"""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import msgspec

DATA_DIR = Path(__file__).resolve().parents[3] / "tests" / "data" / "home"
SPLITS = ("dev", "test")
UNCHANGED_TOL_M = 0.05  # an object nobody asked about may shift this much (physics settling)
FACING_TOL_RAD = math.radians(60)  # "facing" someone: heading within 60 degrees of the bearing
TARGET_PERCENT = 95.0  # the bar for the test split


class TaskError(ValueError):
    """A task file or entry that breaks the format (the message names the file and the task)."""


# ---------------------------------------------------------------- the task format

class _Spec(msgspec.Struct, forbid_unknown_fields=True, frozen=True):
    pass


class Near(_Spec):
    ref: str  # any id of the map: room, door, furniture, object, person
    max: float  # metres from the robot's (or object's) centre to the entity's nearest point


class Far(_Spec):
    ref: str
    min: float


class PathAvoid(_Spec):
    ref: str
    min: float  # every path point keeps at least this far from ref ...
    in_room: str | None = None  # ... counting only the points inside this room (region constraints)


class ObjectFacts(_Spec):
    on: str | None = None
    in_: str | None = msgspec.field(default=None, name="in")
    held: bool | None = None  # in the robot's gripper
    held_by: str | None = None  # a person's id after a hand-over
    floor: bool | None = None  # True: on nothing, in nothing, held by nobody
    room: str | list[str] | None = None
    near: Near | None = None
    near_start: float | None = None  # metres from where it stood at the start (put it back)
    near_robot: float | None = None  # metres from the robot's final position (put it down: within reach)


class Expect(_Spec):
    status: str = "succeeded"  # "succeeded" | "failed" | "none" (nothing may be attempted)
    statuses: list[str] | None = None  # per task of the scripted lines, in order (sequences)
    reason: list[str] | None = None  # one of these must appear in a failed task's reason or the replies
    said: list[str] | None = None  # one of these must appear in what the robot said
    robot_room: str | list[str] | None = None
    robot_near: list[Near] = []
    robot_far: list[Far] = []
    robot_faces: str | None = None  # an id the robot ends facing
    robot_holding: str | None = None  # an id, or "" for an empty gripper
    robot_moved_max: float | None = None  # metres from its start (a refusal before driving)
    objects: dict[str, ObjectFacts] = {}
    path_avoids: list[PathAvoid] = []
    may_move: list[str] = []  # objects besides those in ``objects`` allowed to move
    unchanged: bool = True  # every other object stays within UNCHANGED_TOL_M of its start


class Task(_Spec):
    id: str
    kind: str
    map: str
    say: list[str]  # the scripted utterances (clarification answers are just further lines)
    expect: Expect
    start: tuple[float, float, float] | None = None  # robot pose x, y, heading (else the map's)
    holding: str | None = None  # an object already in the gripper
    before: list[str] = []  # utterances played first, building the start state (their tasks are not judged)
    note: str | None = None  # why the task is there / what an expert expects, for people


class TaskFile(_Spec):
    task: list[Task] = []


STATUSES = ("succeeded", "failed", "none")


def load_tasks(path: str | Path, split: str | None = None) -> list[tuple[str, Task]]:
    """(split, task) pairs of one file; raises ``TaskError`` naming the file and the task."""
    from agents.tools.bench.language_corpus import read_toml

    p = Path(path)
    raw = read_toml(p, TaskError, "task file")
    entries = raw.get("task", [])
    if set(raw) - {"task"} or not isinstance(entries, list):
        raise TaskError(f"{p}: only [[task]] tables are allowed at the top level")
    tasks = []
    for i, entry in enumerate(entries):
        name = entry.get("id") if isinstance(entry, dict) and isinstance(entry.get("id"), str) else f"#{i + 1}"
        try:
            t = msgspec.convert(entry, Task)
        except msgspec.ValidationError as exc:
            raise TaskError(f"{p}: task {name}: {exc}") from None
        _validate(t, f"{p}: task {name}")
        tasks.append((split or p.stem, t))
    ids = [t.id for _, t in tasks]
    dup = next((i for i in ids if ids.count(i) > 1), None)
    if dup:
        raise TaskError(f"{p}: task {dup}: duplicate id")
    return tasks


def _validate(t: Task, where: str) -> None:
    e = t.expect
    if not t.say:
        raise TaskError(f"{where}: say needs at least one utterance")
    for s in [e.status, *(e.statuses or [])]:
        if s not in STATUSES:
            raise TaskError(f"{where}: status {s!r} is not one of {STATUSES}")


def load_split(split: str = "all", data_dir: Path = DATA_DIR) -> list[tuple[str, Task]]:
    names = SPLITS if split == "all" else (split,)
    if any(n not in SPLITS for n in names):
        raise TaskError(f"unknown split {split!r} (dev, test or all)")
    out = []
    for n in names:
        out += load_tasks(data_dir / f"{n}.toml", n)
    ids = [t.id for _, t in out]
    dup = next((i for i in ids if ids.count(i) > 1), None)
    if dup:
        raise TaskError(f"task {dup}: id used in more than one split")
    return out


def referenced_ids(t: Task) -> set[str]:
    """Every map id a task names (for the check that they exist in its map)."""
    e = t.expect
    ids = set(e.objects) | set(e.may_move)
    ids |= {n.ref for n in e.robot_near} | {f.ref for f in e.robot_far} | {a.ref for a in e.path_avoids}
    ids |= {a.in_room for a in e.path_avoids if a.in_room}
    for v in (e.robot_room,):
        ids |= set([v] if isinstance(v, str) else v or [])
    if e.robot_faces:
        ids.add(e.robot_faces)
    if e.robot_holding:
        ids.add(e.robot_holding)
    if t.holding:
        ids.add(t.holding)
    for o in e.objects.values():
        ids |= {x for x in (o.on, o.in_, o.held_by) if x}
        ids |= set([o.room] if isinstance(o.room, str) else o.room or [])
        if o.near:
            ids.add(o.near.ref)
    return ids


# ---------------------------------------------------------------- geometry of the facts

def _entity_distance(layout, ref: str, point: Sequence[float], final: dict) -> float:
    """Metres from ``point`` to the entity ``ref`` (objects and people where they are at the end)."""
    from skills import geometry as pg
    from skills.geometry import polygon_distance
    from world2d.layout import Door, Furniture, MobileObject, Person, Room

    e = layout.entity(ref)
    p = (float(point[0]), float(point[1]))
    if isinstance(e, (Room, Furniture)):
        return polygon_distance(e.polygon, p)
    if isinstance(e, Door):
        return pg.point_segment_distance(p, *e.segment)
    if isinstance(e, MobileObject):
        where = final["objects"].get(ref, {}).get("position", e.position)
        return pg.dist(p, where)
    if isinstance(e, Person):
        return pg.dist(p, e.position)
    raise KeyError(ref)


def _one_of(value, allowed) -> bool:
    return value in ([allowed] if isinstance(allowed, str) else allowed)


# ---------------------------------------------------------------- judging one run

@dataclass
class Outcome:
    task: Task
    split: str
    ok: bool
    failed_facts: list[str] = field(default_factory=list)
    said: list[str] = field(default_factory=list)
    reasons: list[str] = field(default_factory=list)
    statuses: list[str] = field(default_factory=list)
    seconds: float = 0.0


def check(task: Task, doc: dict, layout) -> list[str]:
    """The facts of ``task.expect`` that ``doc`` (a ``hearth home --json`` document) breaks."""
    from skills import geometry as pg

    e = task.expect
    bad: list[str] = []
    judged = doc["turns"][len(task.before):]
    tasks = [t for turn in judged for t in turn["tasks"]]
    statuses = [t["status"] for t in tasks]
    said = " ".join(s for turn in judged for s in turn.get("said", []))
    reasons = " ".join(t["reason"] or "" for t in tasks if t["status"] != "succeeded")
    final = doc["final"]
    robot = final["robot"]
    rpos = robot["pose"][:2]

    if e.statuses is not None:
        if statuses != e.statuses:
            bad.append(f"statuses {statuses} != expected {e.statuses}")
    elif e.status == "succeeded":
        if not tasks or any(s != "succeeded" for s in statuses):
            bad.append(f"status: expected every task to succeed, got {statuses or 'no task'}")
    elif e.status == "failed":
        if any(s == "succeeded" for s in statuses) and not any(s == "failed" for s in statuses):
            bad.append(f"status: expected a failure, got {statuses}")
    elif e.status == "none" and tasks:
        bad.append(f"status: expected nothing attempted, got {statuses}")
    if e.reason and not any(k.lower() in (reasons + " " + said).lower() for k in e.reason):
        bad.append(f"reason: none of {e.reason} in the reasons / replies")
    if e.said and not any(k.lower() in said.lower() for k in e.said):
        bad.append(f"said: none of {e.said} in the replies")

    if e.robot_room is not None and not _one_of(robot["room"], e.robot_room):
        bad.append(f"robot room {robot['room']!r}, expected {e.robot_room!r}")
    for n in e.robot_near:
        d = _entity_distance(layout, n.ref, rpos, final)
        if d > n.max:
            bad.append(f"robot {d:.2f} m from {n.ref}, expected <= {n.max}")
    for f in e.robot_far:
        d = _entity_distance(layout, f.ref, rpos, final)
        if d < f.min:
            bad.append(f"robot {d:.2f} m from {f.ref}, expected >= {f.min}")
    if e.robot_faces:
        tx, ty = _target_point(layout, e.robot_faces, final)
        bearing = math.atan2(ty - rpos[1], tx - rpos[0])
        off = abs((robot["pose"][2] - bearing + math.pi) % (2 * math.pi) - math.pi)
        if off > FACING_TOL_RAD:
            bad.append(f"robot faces {math.degrees(off):.0f} deg away from {e.robot_faces}")
    if e.robot_holding is not None and (robot["holding"] or "") != e.robot_holding:
        bad.append(f"robot holding {robot['holding']!r}, expected {e.robot_holding or None!r}")
    start = task.start or layout.robot.pose
    if e.robot_moved_max is not None and pg.dist(rpos, start[:2]) > e.robot_moved_max:
        bad.append(f"robot moved {pg.dist(rpos, start[:2]):.2f} m, expected <= {e.robot_moved_max}")
    seat = next((f.id for f in layout.furniture if pg.contains_point(f.polygon, rpos)), None)
    if seat:
        bad.append(f"robot ends inside furniture {seat}")

    objs = final["objects"]
    starts = {o.id: o.position for o in layout.objects}
    for oid, f in e.objects.items():
        o = objs.get(oid)
        if o is None:
            bad.append(f"{oid}: not in the final state")
            continue
        bad += [f"{oid}: {m}" for m in _object_facts(layout, oid, o, f, starts, final)]
    if e.unchanged:
        free = set(e.objects) | set(e.may_move) | ({task.holding} if task.holding else set())
        for oid, o in objs.items():
            if oid in free or oid not in starts:
                continue
            d = pg.dist(o["position"], starts[oid])
            if d > UNCHANGED_TOL_M or o["held"] or o["held_by"]:
                bad.append(f"{oid} was disturbed (moved {d:.2f} m, held={o['held']}, held_by={o['held_by']})")
    for a in e.path_avoids:
        pts = [p for t in tasks for p in t["path"]]
        if a.in_room:
            room = layout.room(a.in_room)
            pts = [p for p in pts if pg.contains_point(room.polygon, p)]
        close = min((_entity_distance(layout, a.ref, p, final) for p in pts), default=math.inf)
        if close < a.min:
            bad.append(f"path came {close:.2f} m from {a.ref}" + (f" in {a.in_room}" if a.in_room else "")
                       + f", expected >= {a.min}")
    return bad


def _target_point(layout, ref: str, final: dict) -> tuple[float, float]:
    from world2d.layout import MobileObject, Person

    e = layout.entity(ref)
    if isinstance(e, MobileObject):
        return tuple(final["objects"][ref]["position"])
    if isinstance(e, Person):
        return e.position
    from skills import geometry as pg

    return pg.centroid(e.polygon) if hasattr(e, "polygon") else e.midpoint


def _object_facts(layout, oid: str, o: dict, f: ObjectFacts, starts: dict, final: dict) -> list[str]:
    from skills import geometry as pg

    bad = []
    for key, want, got in (("on", f.on, o["on"]), ("in", f.in_, o["in"]), ("held_by", f.held_by, o["held_by"])):
        if want is not None and got != want:
            bad.append(f"{key} {got!r}, expected {want!r}")
    if f.held is not None and o["held"] != f.held:
        bad.append(f"held {o['held']}, expected {f.held}")
    if f.floor is not None:
        on_floor = not (o["on"] or o["in"] or o["held"] or o["held_by"])
        if on_floor != f.floor:
            bad.append(f"on the floor: {on_floor}, expected {f.floor}")
    if f.room is not None and not _one_of(o["room"], f.room):
        bad.append(f"room {o['room']!r}, expected {f.room!r}")
    if f.near is not None:
        d = _entity_distance(layout, f.near.ref, o["position"], final)
        if d > f.near.max:
            bad.append(f"{d:.2f} m from {f.near.ref}, expected <= {f.near.max}")
    if f.near_start is not None:
        d = pg.dist(o["position"], starts[oid])
        if d > f.near_start:
            bad.append(f"{d:.2f} m from where it was, expected <= {f.near_start}")
    if f.near_robot is not None:
        d = pg.dist(o["position"], final["robot"]["pose"][:2])
        if d > f.near_robot:
            bad.append(f"{d:.2f} m from the robot, expected <= {f.near_robot}")
    return bad


# ---------------------------------------------------------------- running

def run_task(task: Task, split: str = "dev") -> Outcome:
    """Play one task through ``hearth home``'s code in memory and judge it; never raises for a task."""
    from agents.systems.home import HomeOptions, run_home
    from world2d.layout import MapError, load_map

    t0 = time.perf_counter()
    try:
        layout = load_map(task.map)
    except MapError as exc:
        return Outcome(task, split, False, [f"map rejected: {exc}"], seconds=time.perf_counter() - t0)
    opts = HomeOptions(map=task.map, start=tuple(task.start) if task.start else None, holding=task.holding)
    try:
        doc = run_home([*task.before, *task.say], opts)
    except Exception as exc:  # a crash is a failed task with its cause, not a stopped eval
        return Outcome(task, split, False, [f"run crashed: {type(exc).__name__}: {exc}"],
                       seconds=time.perf_counter() - t0)
    judged = doc["turns"][len(task.before):]
    tasks = [t for turn in judged for t in turn["tasks"]]
    bad = check(task, doc, layout)
    return Outcome(task, split, not bad, bad, said=[s for turn in judged for s in turn.get("said", [])],
                   reasons=[t["reason"] for t in tasks if t["reason"]], statuses=[t["status"] for t in tasks],
                   seconds=time.perf_counter() - t0)


def _run_one(args: tuple[str, Task]) -> Outcome:
    return run_task(args[1], args[0])


def run_all(tasks: Sequence[tuple[str, Task]], jobs: int = 1) -> list[Outcome]:
    """Every task, in order; ``jobs`` > 1 spreads them over that many processes."""
    if jobs <= 1:
        return [run_task(t, s) for s, t in tasks]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(_run_one, tasks, chunksize=1))


# ---------------------------------------------------------------- summarising

def summarise(outcomes: Sequence[Outcome]) -> list[dict]:
    """Benchmark rows (DESIGN.md "Benchmark output"): per split, overall and per kind, percent succeeded."""
    from agents.tools.bench.rows import result

    rows = []
    for split in SPLITS:
        mine = [o for o in outcomes if o.split == split]
        if not mine:
            continue
        groups = {"all": mine}
        for o in mine:
            groups.setdefault(o.task.kind, []).append(o)
        for kind, group in groups.items():
            pct = round(100.0 * sum(o.ok for o in group) / len(group), 1)
            rows.append(result(f"{split}_{kind}_success", "percent", pct, None, None, "higher",
                               target=TARGET_PERCENT, tasks=len(group), succeeded=sum(o.ok for o in group)))
    return rows


# ---------------------------------------------------------------- command line

def register(esub) -> None:
    """Add ``home`` to the ``hearth eval`` subcommands."""
    e = esub.add_parser("home", help="execution of requests in homes: tasks with final-state facts")
    e.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    e.add_argument("--split", default="dev", choices=("dev", "test", "all"), help="which tasks (default dev)")
    e.add_argument("--failures", action="store_true", help="print each failing task with its cause")
    e.add_argument("--jobs", type=int, default=1, help="processes to spread the tasks over (default 1)")
    e.add_argument("--only", metavar="TEXT", help="run only tasks whose id or kind contains TEXT")
    e.add_argument("--data", metavar="DIR", help="task folder (default tests/data/home)")
    e.set_defaults(func=main)


def main(args) -> int:
    import json
    import platform
    import sys

    from agents.tools.bench.rows import cpu_name

    try:
        tasks = load_split(args.split, Path(args.data) if args.data else DATA_DIR)
    except TaskError as exc:
        print(f"hearth eval home: {exc}", file=sys.stderr)
        return 2
    if args.only:
        tasks = [(s, t) for s, t in tasks if args.only in t.id or args.only in t.kind]
    t0 = time.perf_counter()
    outcomes = run_all(tasks, max(1, args.jobs))
    wall = time.perf_counter() - t0
    rows = summarise(outcomes)
    out = sys.stderr if args.json else sys.stdout
    if args.failures:
        for o in outcomes:
            if not o.ok:
                print(format_failure(o), file=out)
    if args.json:
        doc = {"bench": "home_eval", "python": platform.python_version(), "cpu": cpu_name(),
               "tasks": len(outcomes), "wall_s": round(wall, 1), "results": rows}
        print(json.dumps(doc, indent=2))
    else:
        print(f"{'split/kind':<34} {'ok':>4} / {'n':<4} {'success':>8}")
        for r in rows:
            print(f"{r['name'].removesuffix('_success'):<34} {r['succeeded']:>4} / {r['tasks']:<4} {r['ours']:7.1f} %")
    print(f"{len(outcomes)} tasks in {wall:.1f} s wall", file=sys.stderr)
    return 0


def format_failure(o: Outcome) -> str:
    lines = [f"FAIL [{o.split}] {o.task.id} ({o.task.kind}, {o.task.map}): {' / '.join(o.task.say)}"]
    lines += [f"    fact: {f}" for f in o.failed_facts]
    if o.statuses:
        lines.append(f"    tasks: {', '.join(o.statuses)}")
    lines += [f"    reason: {r}" for r in o.reasons]
    if o.said:
        lines.append(f"    robot: {' | '.join(o.said)}")
    return "\n".join(lines)
