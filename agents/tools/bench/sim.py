"""Simulation speed: simulated seconds per wall second for the home, robot driving, laser at 10 Hz.

Ours: ``World`` on the shipped home with a reactive wanderer driving the Pioneer from the laser
(numpy ray caster) at 10 Hz. Baseline: the same world replaying the same commands with no sensors.
A second row compares one 181-beam scan by the vectorised caster against one ``segment_query_first``
per beam (the pymunk reference caster). Target: >= 50x real time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from agents.tools.bench.rows import result


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sim-seconds", type=float, default=120.0, help="simulated seconds per run (default 120)")
    parser.add_argument("--repeats", type=int, default=3, help="best of N runs (default 3)")
    parser.add_argument("--seed", type=int, default=0)


def _wander(scan) -> tuple[float, float]:
    """Drive ahead; turn away from the nearer side when something is within 0.8 m in front."""
    n = len(scan.ranges)
    front = scan.ranges[n // 3: 2 * n // 3]
    if front.min() > 0.8:
        return 0.5, 0.0
    left = scan.ranges[n // 2:].mean()
    right = scan.ranges[: n // 2].mean()
    return 0.05, 1.2 if left > right else -1.2


def _with_sensors(layout, seconds: float, seed: int):
    from world2d.laser import LaserConfig
    from world2d.world import World, WorldConfig

    w = World(layout, WorldConfig(seed=seed, laser=LaserConfig(rate_hz=10.0)))
    commands = []
    t0 = time.perf_counter()
    for _ in range(int(round(seconds * 10))):
        v, om = _wander(w.last_scan or w.scan())
        commands.append((v, om))
        w.command(v, om)
        w.step(0.1)
    wall = time.perf_counter() - t0
    return seconds / wall, commands, w.snapshot().robot.distance_m


def _without_sensors(layout, commands, seed: int) -> float:
    from world2d.world import World, WorldConfig

    w = World(layout, WorldConfig(seed=seed, laser_enabled=False))
    t0 = time.perf_counter()
    for v, om in commands:
        w.command(v, om)
        w.step(0.1)
    wall = time.perf_counter() - t0
    return len(commands) * 0.1 / wall


def _scan_ms(world, caster: str, n: int = 200) -> float:
    from dataclasses import replace

    world.config = replace(world.config, laser_caster=caster)
    t0 = time.perf_counter()
    for _ in range(n):
        world.scan()
    return (time.perf_counter() - t0) / n * 1e3


def run(args: argparse.Namespace) -> list[dict]:
    from world2d.layout import load_map
    from world2d.world import World, WorldConfig

    seconds = getattr(args, "sim_seconds", 120.0)
    repeats = max(1, getattr(args, "repeats", 3))
    seed = getattr(args, "seed", 0)
    layout = load_map("home")
    ours, base, dist = 0.0, 0.0, 0.0
    for _ in range(repeats):
        rt, commands, dist = _with_sensors(layout, seconds, seed)
        ours = max(ours, rt)
        base = max(base, _without_sensors(layout, commands, seed))
    rows = [result("home_drive_laser_10hz", "sim_s_per_wall_s", round(ours, 1), round(base, 1),
                   "same world, same commands, no sensors", "higher", target=50.0,
                   sim_seconds=seconds, distance_driven_m=round(dist, 2))]
    w = World(layout, WorldConfig(seed=seed, laser_enabled=False))
    numpy_ms = min(_scan_ms(w, "numpy") for _ in range(repeats))
    pymunk_ms = min(_scan_ms(w, "pymunk") for _ in range(repeats))
    rows.append(result("laser_scan_181_beams", "mean_ms", round(numpy_ms, 4), round(pymunk_ms, 4),
                       "pymunk segment_query_first per beam", "lower",
                       beams=int(np.size(w.scan().ranges))))
    return rows
