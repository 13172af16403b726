"""``hearth coach``: run an exercise session with the simulated older adult; ``hearth coach history``.

    hearth coach --user NAME [--minutes 20] [--profile typical|frail|fit] [--condition relational|plain]
                 [--choice] [--virtual] [--seed N] [--json] [--data DIR]
                 [--perception auto|camera|direct] [--vision seed|room|auto] [--camera-hz HZ] [--record FILE.mcap]
                 [--user-events "freeze@300-660,absent@700-760,press:break@900"] [--next-session TEXT]
    hearth coach history --user NAME [--data DIR] [--json]

The session runs in one process on the virtual clock (``agents.systems.coach_run``): world (Bandit and
the camera), user_sim, perception, coach, speech, database and action. The transcript of what the
robot says and does goes to stderr; ``--json`` prints one JSON document on stdout (the Table 6.3
measures per game, the pipeline counts and the database path), otherwise the measures are set
beside Table 6.3 on stdout. The session is stored in SQLite in the data folder, so a second run
greets the user from their history; ``history`` prints their progress across sessions.
Without ``--seed`` every session draws its own (printed, in ``--json`` and stored with the
session; ``--seed N`` replays it). A database SQLite reports as damaged stops both commands before
anything runs (one line, exit 2); a session whose records did not all reach the database says so
(exit 1) instead of "stored".
"""
from __future__ import annotations

import argparse
import json
import sys

PERCEPTION_HELP = (
    "camera: frames rendered at --camera-hz and recognised by the perception agent, about 4.5 ms of CPU per "
    "frame on two threads (20 minutes at 10 Hz: about 55 s of CPU; hearth bench vision --session 20 times it); "
    "direct: the simulated user's true angles go straight to the coach, camera and vision skipped "
    "(20 minutes in about 3 s); auto (default): camera up to 5 minutes, else direct")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("coach", help="run an exercise session with the simulated older adult, or show history",
                       description=__doc__.split("\n\n")[0].replace("``", ""))
    p.add_argument("action", nargs="?", choices=("run", "history"), default="run",
                   help="run a session (default) or print the user's progress across sessions")
    p.add_argument("--user", required=True, help="the user's name (the robot greets and addresses them by it)")
    p.add_argument("--data", metavar="DIR", help="data folder for the database (else $HEARTH_DATA, else per-user)")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    g = p.add_argument_group("session (run)")
    g.add_argument("--minutes", type=float, default=20.0, help="session length (default 20)")
    g.add_argument("--profile", default="typical", choices=("typical", "frail", "fit"), help="simulated user")
    g.add_argument("--condition", default="relational", choices=("relational", "plain"),
                   help="relational (praise, empathy, humour, continuity) or plain feedback (Study 1)")
    g.add_argument("--choice", action="store_true", help="the user chooses the games by yes/no prompts (Study 2)")
    g.add_argument("--selection", choices=("schedule", "random", "user_choice", "fixed_cycle"),
                   help="game selection, overriding --choice (default: the session schedule)")
    g.add_argument("--virtual", action="store_true", help="an on-screen Bandit instead of the physical robot (ch. 6)")
    g.add_argument("--seed", type=int, default=None,
                   help="seed of the session and of the simulated user (default: a new one, printed)")
    g.add_argument("--user-events", default="", metavar="EVENTS",
                   help="what the simulated person does, in session seconds: freeze@START-END (no movement, "
                        "no press), absent@START-END (out of view), press:BUTTON@T; comma-separated")
    g.add_argument("--next-session", metavar="TEXT", help="the next planned session, for the farewell (e.g. Thursday)")
    g.add_argument("--perception", default="auto", choices=("auto", "camera", "direct"), help=PERCEPTION_HELP)
    g.add_argument("--vision", default="auto", choices=("seed", "room", "auto"),
                   help="arm-pose method for --perception camera: seed (threshold, dark curtain), room (background "
                        "learned from the fixed camera), auto (default: chosen from the first frame)")
    g.add_argument("--camera-hz", type=float, default=10.0, metavar="HZ",
                   help="camera frame rate for --perception camera (default 10; divisors of 20 are exact)")
    g.add_argument("--speech", default="estimate", choices=("estimate", "auto"),
                   help="speech timing: estimate (default) or auto (espeak-ng when installed; slower)")
    g.add_argument("--record", metavar="FILE.mcap", help="record the bus to an MCAP file")
    g.add_argument("--rerun-save", metavar="FILE.rrd", help="write a rerun recording of the session")
    g.add_argument("--rerun-connect", metavar="ADDR", help="stream to a running rerun viewer")
    p.set_defaults(func=_run)


def _run(args) -> int:
    if args.action == "history":
        from agents.database.store.report import print_history

        return print_history(args.user, args.data, json=args.json)
    return _session(args)


def check_database(data: str | None) -> str | None:
    """Open (and so check) the database the session will use; the one-line reason if unusable."""
    from agents.database.store import DATABASE_NAME, DataDirError, SchemaVersionError, Store, StoreError, data_dir

    try:
        path = data_dir(data) / DATABASE_NAME
        if path.exists():
            with Store.open(path):
                pass
    except (DataDirError, StoreError, SchemaVersionError) as exc:
        return str(exc)
    return None


def _session(args) -> int:
    import sqlite3

    from agents.systems.coach_run import CoachOptions, CoachRunError, run_coach
    from agents.database.store import DataDirError, SchemaVersionError, StoreError

    try:
        opts = CoachOptions(user=args.user, minutes=args.minutes, profile=args.profile, condition=args.condition,
                            choice=args.choice, virtual=args.virtual, seed=args.seed, perception=args.perception,
                            camera_hz=args.camera_hz, data=args.data, speech=args.speech, record=args.record,
                            rerun_save=args.rerun_save, rerun_connect=args.rerun_connect,
                            game_selection=args.selection, user_events=args.user_events,
                            next_session=args.next_session, vision=args.vision)
    except CoachRunError as exc:
        print(f"hearth coach: {exc}", file=sys.stderr)
        return 2
    problem = check_database(opts.data)
    if problem is not None:  # before the session: a damaged database would lose it and greet a stranger
        print(f"hearth coach: {problem}; no session was run", file=sys.stderr)
        return 2
    print(f"hearth coach: seed {opts.seed}" + (" (drawn; replay with --seed " + str(opts.seed) + ")"
                                                 if opts.seed_drawn else ""), file=sys.stderr)
    try:
        doc = run_coach(opts, say=lambda s: print(s, file=sys.stderr))
    except DataDirError as exc:
        print(f"hearth coach: {exc}", file=sys.stderr)
        return 2
    except (StoreError, SchemaVersionError, sqlite3.Error) as exc:
        print(f"hearth coach: cannot use the database in {opts.data or 'the data folder'}: {exc}", file=sys.stderr)
        return 2
    except CoachRunError as exc:
        print(f"hearth coach: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(doc, indent=1))
    else:
        print(format_measures(doc))
    if not doc["summary_stored"] or doc["records_refused"]:
        first = doc["records_refused"][0] if doc["records_refused"] else "the summary was not confirmed"
        print(f"hearth coach: the session was NOT stored completely in {doc['database']}: "
              f"{len(doc['records_refused'])} record(s) refused ({first})", file=sys.stderr)
        return 1
    print(f"hearth coach: session stored in {doc['database']} ({doc['wall_seconds']:.1f} s wall "
          f"for {doc['sim_seconds'] / 60:.1f} min, seed {doc['seed']})", file=sys.stderr)
    return 0


def format_measures(doc: dict) -> str:
    """The session's measures beside Table 6.3 (older adults, n = 33), for people."""
    from skills.coach.measures import versus_table_6_3

    rows = versus_table_6_3([doc["measures"]])
    lines = [f"{doc['user']}: {doc['sim_seconds'] / 60:.1f} min, {doc['condition']}, {doc['embodiment']} robot, "
             f"perception {doc['perception']}", "",
             f"seed {doc['seed']}; speech: {doc['speech']['utterances']} utterances, exact_repeat_fraction "
             f"{doc['speech']['exact_repeat_fraction']:.3f}; safety: {doc['safety']['check_ins']} check-ins, "
             f"{doc['safety']['alerts']} alerts", "",
             f"{'measure':32s} {'this session':>12s} {'Table 6.3':>14s}"]
    for r in rows:
        ours = "-" if r["ours"] is None else f"{r['ours']:.2f}"
        lines.append(f"{r['name']:32s} {ours:>12s} {r['paper']:>7.2f} ({r['paper_sd']:.2f})")
    return "\n".join(lines)
