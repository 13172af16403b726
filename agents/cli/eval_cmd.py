"""``hearth eval nlu [--json] [--data FILE] [--seed N]``: accuracy of the semantic interpreter.

Runs the seed's two-fold cross-validation (§8.1: randomised 50/50 split, train on one half, test
on the other, swap, average) on the bundled training data and compares the three accuracies with
Table 8.1 (command 99.2 %, path 87.8 %, static relation 80.7 %, on the seed's 128 examples).
"""
from __future__ import annotations

import argparse
import json
import platform
import sys

from agents.tools.bench import eval_coach, eval_home, eval_language

EVALS = ("nlu", "language", "home")
TABLE_8_1 = {"command": 99.2, "path": 87.8, "static_relation": 80.7}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("eval", help="accuracy evaluations against the seed's published figures")
    esub = p.add_subparsers(dest="eval", required=True, metavar="NAME")
    e = esub.add_parser("nlu", help="two-fold cross-validation of the Naive Bayes interpreter (Table 8.1)")
    e.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    e.add_argument("--data", help="training TSV (default: dialogue/data/training.tsv)")
    e.add_argument("--seed", type=int, default=0, help="seed of the random split (default 0)")
    e.add_argument("--repeats", type=int, default=10, help="random splits averaged (default 10)")
    e.set_defaults(func=_nlu)
    eval_language.register(esub)
    eval_home.register(esub)
    eval_coach.register(esub)


def nlu_rows(data: str | None = None, seed: int = 0, repeats: int = 10) -> list[dict]:
    from agents.tools.bench.rows import result
    from dialogue.training import load_examples, two_fold

    examples = load_examples(data)
    rows = []
    for cascade, suffix in (("focused", ""), ("all", "_all_five_observations")):
        runs = [two_fold(examples, seed=seed + k, cascade=cascade) for k in range(max(1, repeats))]
        got = {"command": sum(r.command for r in runs) / len(runs), "path": sum(r.dsr for r in runs) / len(runs),
               "static_relation": sum(r.ssr for r in runs) / len(runs)}
        rows += [result(f"{name}_accuracy{suffix}", "percent", round(100 * got[name], 1), TABLE_8_1[name],
                        "seed Table 8.1 (two-fold CV, 128 examples)", "higher", target=None,
                        examples=len(examples), splits=len(runs), cascade=cascade)
                 for name in ("command", "path", "static_relation")]
    return rows


def _nlu(args) -> int:
    from agents.tools.bench.rows import cpu_name
    from dialogue.training import TrainingDataError

    try:
        rows = nlu_rows(args.data, args.seed, args.repeats)
    except (TrainingDataError, OSError) as exc:
        print(f"hearth eval nlu: {exc}", file=sys.stderr)
        return 2
    doc = {"bench": "nlu_eval", "python": platform.python_version(), "cpu": cpu_name(), "results": rows}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        for r in rows:
            print(f"{r['name']:<26} ours {r['ours']:5.1f} %   seed {r['baseline']:5.1f} %   ({r['examples']} examples)")
    return 0
