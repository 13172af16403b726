"""Planning speed: field computation + planning on the home map against a pure-Python heapq A*.

Ours: ``skills.planning.plan_instruction`` end to end (cost fields, goal fields, every search,
path extraction) on a grid built once, median of ``--repeat`` runs. Baseline, in the same run: the
same plan with every search problem it poses solved instead by plain pure-Python heapq searches on
the same graph and the same edge weights — A* to the nearest cell of each goal set (octile or
Euclidean-to-the-set heuristic) and heapq Dijkstra for the full wavefront searches of ``around``.
Baseline time = our plan time minus our search time plus the pure-Python search time; a second
row per task compares the searches alone. The baseline is handed each problem's per-edge weights
as Python lists without timing their construction (our searches read per-cell costs and need no
such array), so its figure is if anything low. Targets: ≤ 20 ms per plan and ≥ 10× the
baseline (``speedup`` / ``speedup_met``, on wall-clock medians). Every row also carries CPU-time
medians (``cpu_median_ms`` / ``baseline_cpu_median_ms`` / ``cpu_speedup``), which a machine
shared with other work disturbs far less than wall time, and ``backend`` (``c``: the compiled
searches; ``scipy``: the fallback when the extension was not built).
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from contextlib import contextmanager

from agents.tools.bench.rows import result

TARGET_MS = 20.0
TARGET_SPEEDUP = 10.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--map", default="home", help="shipped map name or TOML path (default home)")
    parser.add_argument("--resolution", type=float, default=0.05, help="grid cell, m (default 0.05)")
    parser.add_argument("--repeat", type=int, default=41, help="timed runs of our planner (default 41)")
    parser.add_argument("--baseline-repeat", type=int, default=9, help="timed baseline runs (default 9; medians of 3 swung by 30 %% on a busy machine)")


def _tasks():
    from bus_schemas.dialogue import Instruction

    return {
        "go_to_kitchen": Instruction(command="robot_movement", dsr="to", ssr="at", reference=("kitchen",),
                                     text="go to the kitchen"),
        "go_around_dining_table": Instruction(command="robot_movement", dsr="around", reference=("F-dtable",),
                                              text="go around the dining table"),
        "take_cup_to_kitchen": Instruction(command="object_movement", dsr="to", ssr="at", figure="C2",
                                           reference=("kitchen",), text="take the cup to the kitchen"),
    }


@contextmanager
def _recording():
    """Record every search problem our planner solves: its weights, start, goal set and answer."""
    import skills.planning.context as context
    from skills.planning.search import SearchGraph

    problems: list[dict] = []
    orig_solve, orig_nearest = SearchGraph.solve, context.nearest

    def solve(self, sources, weights, theta=None, box=None):
        c, t = time.process_time(), time.perf_counter()
        res = orig_solve(self, sources, weights, theta=theta, box=box)
        problems.append({"kind": "full", "seconds": time.perf_counter() - t, "cpu": time.process_time() - c,
                         "graph": self, "weights": weights, "start": tuple(sources[0]), "answer": res.dist,
                         "box": box})
        return res

    def nearest(graph, start, goal_mask, weights):
        c, t = time.process_time(), time.perf_counter()
        leg = orig_nearest(graph, start, goal_mask, weights)
        problems.append({"kind": "nearest", "seconds": time.perf_counter() - t, "cpu": time.process_time() - c,
                         "graph": graph, "weights": weights, "start": tuple(start), "goals": goal_mask.copy(),
                         "answer": None if leg is None else leg.cost})
        return leg

    SearchGraph.solve, context.nearest = solve, nearest
    try:
        yield problems
    finally:
        SearchGraph.solve, context.nearest = orig_solve, orig_nearest


def _solve_in_python(problems) -> tuple[float, float, float]:
    """Solve every recorded problem with pure-Python heapq searches; (seconds, CPU seconds, worst cost gap).

    A leg to the nearest of a goal set is A* with the Euclidean distance to the set as heuristic
    (octile for one goal); a full search (around's wavefronts) is heapq Dijkstra. Converting the
    arrays to Python lists and building the heuristic are not timed.
    """
    import cv2
    import numpy as np

    from skills.planning.search import astar_python, dijkstra_python, octile_to

    total, cpu, gap = 0.0, 0.0, 0.0
    for p in problems:
        graph = p["graph"]
        grid = graph.grid
        w = grid.width
        indptr, indices, weights = graph.csr_lists(p["weights"])
        start = int(graph.node_of[p["start"][0] * w + p["start"][1]])
        if p["kind"] == "full":
            c, t = time.process_time(), time.perf_counter()
            dist = dijkstra_python(indptr, indices, weights, start)
            total += time.perf_counter() - t
            cpu += time.process_time() - c
            ours, box = p["answer"], p["box"]
            for node, d in list(dist.items())[:: max(1, len(dist) // 200)]:
                i, j = divmod(int(graph.cells[node]), w)
                if box is not None:  # (a box search's answer is over its box)
                    i, j = i - box[0].start, j - box[1].start
                gap = max(gap, abs(d - ours[i, j]) / max(d, 1e-9))
            continue
        goals_flat = np.flatnonzero(p["goals"].ravel())
        goal_nodes = graph.node_of[goals_flat]
        goal_nodes = goal_nodes[goal_nodes >= 0]
        if len(goal_nodes) == 1:
            h = octile_to([divmod(int(c), w) for c in graph.cells], int(goal_nodes[0]), grid.resolution)
        else:
            edt = cv2.distanceTransform((~p["goals"]).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
            h = (edt.ravel()[graph.cells] * grid.resolution * (1 - 1e-6)).tolist()
        c, t = time.process_time(), time.perf_counter()
        cost, _ = astar_python(indptr, indices, weights, h, start, set(goal_nodes.tolist()))
        total += time.perf_counter() - t
        cpu += time.process_time() - c
        if p["answer"] is not None:
            gap = max(gap, abs(cost - p["answer"]) / max(p["answer"], 1e-9))
    return total, cpu, gap


def _baseline_run(scene, grid, ins, pose, base, base_cpu, gaps, base_search, base_search_cpu) -> None:
    """One baseline run: our plan with every search it solves timed again in pure Python."""
    from skills.planning import plan_instruction

    with _recording() as searches:
        c, t = time.process_time(), time.perf_counter()
        plan_instruction(scene, grid, ins, robot_pose=pose)
        total, total_cpu = time.perf_counter() - t, time.process_time() - c
    py_s, py_cpu, gap = _solve_in_python(searches)
    base.append(total - sum(s["seconds"] for s in searches) + py_s)
    base_cpu.append(total_cpu - sum(s["cpu"] for s in searches) + py_cpu)
    base_search.append(py_s)
    base_search_cpu.append(py_cpu)
    gaps.append(gap)


def run(args) -> list[dict]:
    from skills.grid import Grid
    from skills.planning import plan_instruction, prepare, search
    from skills.scene import Scene
    from world2d.layout import load_map

    scene = Scene.from_layout(load_map(getattr(args, "map", "home")))
    grid = Grid(scene, getattr(args, "resolution", 0.05))
    prepare(grid)  # what the planning agent does at start-up: per-grid caches, not per-plan work
    pose = scene.robot_pose
    repeat = max(1, int(getattr(args, "repeat", 41)))
    base_repeat = max(1, int(getattr(args, "baseline_repeat", 9)))
    rows = []
    for name, ins in _tasks().items():
        plan_instruction(scene, grid, ins, robot_pose=pose)  # warm the grid's cached distance fields
        ours, cpu, search_s, search_cpu = [], [], [], []
        base, base_cpu, gaps, base_search, base_search_cpu = [], [], [], [], []
        # Interleaved: the baseline runs spread among ours, so both see the same machine (a shared
        # machine's speed drifts by 2x within seconds; blocks of one then the other skew the ratio).
        base_after = [min(repeat - 1, (2 * k + 1) * repeat // (2 * base_repeat)) for k in range(base_repeat)]
        for k in range(repeat):
            with _recording() as searches:
                c, t = time.process_time(), time.perf_counter()
                plan = plan_instruction(scene, grid, ins, robot_pose=pose)
                ours.append(time.perf_counter() - t)
                cpu.append(time.process_time() - c)
            search_s.append(sum(s["seconds"] for s in searches))
            search_cpu.append(sum(s["cpu"] for s in searches))
            for _ in range(base_after.count(k)):
                _baseline_run(scene, grid, ins, pose, base, base_cpu, gaps, base_search, base_search_cpu)
        med = lambda xs: statistics.median(xs) * 1e3  # noqa: E731  (ms)
        common = dict(searches=len(searches), steps=[s.kind for s in plan.steps], variants=list(plan.variants),
                      max_cost_gap=round(max(gaps), 9), grid=list(grid.shape), resolution_m=grid.resolution,
                      repeat=repeat, baseline_repeat=base_repeat,
                      load_average=round(os.getloadavg()[0], 2))
        for row_name, metric, o, b, oc, bc, target, label in (
                (name, "median_ms", ours, base, cpu, base_cpu, TARGET_MS,
                 "same plan, searches by pure-Python heapq A*"),
                (f"{name}_search", "search_median_ms", search_s, base_search, search_cpu, base_search_cpu, None,
                 "pure-Python heapq A*")):
            o_ms, b_ms, oc_ms, bc_ms = med(o), med(b), med(oc), med(bc)
            speedup = b_ms / o_ms if o_ms > 0 else math.inf
            rows.append(result(row_name, metric, round(o_ms, 3), round(b_ms, 3), label, "lower", target,
                               speedup=round(speedup, 2), speedup_target=TARGET_SPEEDUP,
                               speedup_met=speedup >= TARGET_SPEEDUP, cpu_median_ms=round(oc_ms, 3),
                               baseline_cpu_median_ms=round(bc_ms, 3),
                               cpu_speedup=round(bc_ms / oc_ms, 2) if oc_ms > 0 else math.inf, **common))
    return rows
