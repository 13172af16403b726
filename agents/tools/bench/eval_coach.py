"""``hearth eval coach [--seeds A-B | --split NAME] [--profile P] [--minutes M] [--json]``.

Is a population of simulated older adults as varied as the study's? One offline session
(``skills.coach.simulate_session``, virtual time, no bus) per seed, and per Table 6.3 measure the
table's mean and SD beside the population's, the SD factor (ours / table) and whether the mean
lies within one table SD and the SD within a factor 2 (``world2d.user_population``). The seed
splits are ``world2d.user_population.SEED_SPLITS``: tune on ``dev``, judge on ``test``/``test2``.
Exit status 1 when a measure fails, 2 on bad arguments.
"""
from __future__ import annotations

import json
import platform
import sys
import time

from skills.coach.measures import SPREAD_FACTOR, ZERO_SD_TOL

BASELINE = "seed Table 6.3 (n = 33 older adults, session 4)"


def register(esub) -> None:
    """Add ``coach`` to the ``hearth eval`` subcommands."""
    e = esub.add_parser("coach", help="spread of a simulated population against Table 6.3")
    e.add_argument("--seeds", metavar="A-B", help="seeds, inclusive (a range, one seed or a split name)")
    e.add_argument("--split", default="test", help="a named seed split: dev, test, test2 (default test)")
    e.add_argument("--profile", default="typical", help="simulated user profile (default typical)")
    e.add_argument("--minutes", type=float, default=20.0, help="session length (default 20)")
    e.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    e.set_defaults(func=main)


def json_rows(rows: list[dict], seeds: range, label: str) -> list[dict]:
    """Two results per measure in the bench format: the mean (target: within one table SD) and
    the SD (target: within a factor 2 of the table's). A measure no session had is ``null``."""
    extra = {"split": label, "seeds": f"{seeds.start}-{seeds.stop - 1}", "sessions": len(seeds)}
    out = []
    for r in rows:
        for kind, ours, base, target, met in (
                ("mean", r["ours"], r["paper"], r["paper_sd"] or ZERO_SD_TOL, r["within_sd"]),
                ("sd", r["ours_sd"] if r["ours"] is not None else None, r["paper_sd"], SPREAD_FACTOR,
                 r["within_spread"])):
            ratio = round(ours / base, 3) if ours is not None and base else None
            out.append({"name": f"{r['name']}_{kind}", "metric": kind, "ours": ours, "baseline": base,
                        "baseline_name": BASELINE, "ratio": ratio, "better": "closer", "target": target,
                        "met": bool(met), **extra})
    return out


def format_table(rows: list[dict], label: str) -> str:
    lines = [f"{'measure':<31} {'table mean (SD)':>16} {label + ' mean (SD)':>20} {'factor':>6}  pass"]
    for r in rows:
        factor = "-" if r["sd_factor"] is None else f"{r['sd_factor']:.2f}"
        ours = "-" if r["ours"] is None else f"{r['ours']:.2f} ({r['ours_sd']:.2f})"
        lines.append(f"{r['name']:<31} {r['paper']:>8.2f} ({r['paper_sd']:5.2f}) {ours:>20} {factor:>6}  "
                     f"{'yes' if r['passed'] else 'NO'}")
    return "\n".join(lines)


def main(args) -> int:
    from agents.tools.bench.rows import cpu_name
    from skills.coach import CoachError
    from world2d.user_population import compare, parse_seeds, simulate_population

    try:
        label = args.seeds if args.seeds else args.split
        seeds = parse_seeds(label)
        if not 1.0 <= args.minutes <= 120.0:
            raise CoachError(f"--minutes must be within 1..120, got {args.minutes}")
        t0 = time.perf_counter()
        rows = compare(simulate_population(seeds, args.profile, args.minutes))
    except CoachError as exc:
        print(f"hearth eval coach: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    failed = [r["name"] for r in rows if not r["passed"]]
    if args.json:
        doc = {"bench": "coach_population", "python": platform.python_version(), "cpu": cpu_name(),
               "profile": args.profile, "minutes": args.minutes, "results": json_rows(rows, seeds, label),
               "passed": not failed}
        print(json.dumps(doc, indent=2))
    else:
        print(format_table(rows, f"{label} {seeds.start}-{seeds.stop - 1}"))
        print(f"{len(rows) - len(failed)} of {len(rows)} measures pass"
              + (f"; failing: {', '.join(failed)}" if failed else ""))
    print(f"{len(seeds)} sessions of {args.minutes:g} min in {wall:.1f} s wall", file=sys.stderr)
    return 1 if failed else 0
