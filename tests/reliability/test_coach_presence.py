"""The coach when its eyes go (it pauses and resumes the session).

Coach, speech and database on the in-memory bus and virtual clock, with a simulated user whose
arm states stop arriving mid-game — as when the perception agent dies — and come back 60 s later.
A coach that pauses shows no new exercise while it cannot see the user and goes on once it can.
Arm states older than a second count as unseen (agents/coach.py), so the coach cannot carry on
with a stale pose, and the session pauses the game until the user is seen again
(skills/coach/session.py).
"""
from __future__ import annotations

import pytest

from bus_schemas import coach as C
from bus_schemas import database as D
from bus_schemas import speech as SP
from agents.coach import CoachAgent, CoachAgentConfig
from agents.database import DatabaseAgent, DatabaseConfig
from agents.runtime.clock import run_virtual
from agents.runtime.harness import Harness
from agents.runtime.memory_bus import MemoryBus
from agents.speech import SpeechAgent, SpeechConfig
from agents.user_sim import UserSimAgent, UserSimConfig

from .conftest import unique_home

GONE_S = 60.0


class VanishingUser(UserSimAgent):
    """The real simulated user; while ``gone`` nothing reaches the coach (perception is dead)."""

    gone = False

    def tick(self, dt: float) -> None:
        if not self.gone:
            super().tick(dt)


def _session_with_blind_minute(tmp_path) -> dict:
    async def main(clock):
        async with Harness(MemoryBus(unique_home("blind")), clock) as h:
            user = VanishingUser(h.bus, clock, UserSimConfig(perception="direct", seed=3))
            await h.start(SpeechAgent(h.bus, clock, SpeechConfig(engine="estimate")),
                          DatabaseAgent(h.bus, clock, DatabaseConfig(data_dir=str(tmp_path))), user,
                          CoachAgent(h.bus, clock, CoachAgentConfig(user="Bea", minutes=6.0, autostart=False,
                                                                    game_selection="fixed_cycle", seed=3)))
            h.publish(C.START_SESSION, C.StartSessionCmd(user="Bea", minutes=6.0, game_selection="fixed_cycle"))
            game = await h.wait_for(C.SESSION, lambda m: m.kind == "game_start" and m.game != "imitation",
                                    timeout_s=200)
            await clock.sleep(20.0)
            n_demo = len(h.outputs[C.GESTURE.key])
            n_say = len(h.outputs[SP.SAY.key])
            user.gone = True
            n_rec = len(h.outputs[D.RECORD.key])
            await clock.sleep(10.0)  # grace: a coach may take a few seconds to notice
            n_demo_grace = len(h.outputs[C.GESTURE.key])
            await clock.sleep(GONE_S - 10.0)
            gone_demos = [g for g in h.outputs[C.GESTURE.key][n_demo_grace:] if g.kind == "demonstrate"]
            said_gone = [s.text for s in h.outputs[SP.SAY.key][n_say:]]
            scored_gone = [r.data.get("outcome") for r in h.outputs[D.RECORD.key][n_rec:] if r.kind == "exercise"]
            user.gone = False
            n_back, n_rec = len(h.outputs[C.GESTURE.key]), len(h.outputs[D.RECORD.key])
            ended = await h.wait_for(C.SESSION, lambda m: m.kind == "ended", timeout_s=600)
            back_demos = [g for g in h.outputs[C.GESTURE.key][n_back:] if g.kind == "demonstrate"]
            scored_back = [r.data.get("outcome") for r in h.outputs[D.RECORD.key][n_rec:] if r.kind == "exercise"]
            stored = h.outputs[D.RECORD_RESULT.key]
            return {"game": game.game, "before": n_demo, "gone_demos": len(gone_demos), "said_gone": said_gone,
                    "scored_gone": scored_gone, "back_demos": len(back_demos), "scored_back": scored_back,
                    "ended": ended, "all_stored": all(r.stored for r in stored)}

    return run_virtual(main)


@pytest.fixture(scope="module")
def blind_minute(tmp_path_factory):
    return _session_with_blind_minute(tmp_path_factory.mktemp("blind-db"))


def test_the_session_goes_on_once_the_user_is_seen_again(blind_minute):
    r = blind_minute
    assert r["before"] > 0
    assert r["back_demos"] > 0 and r["scored_back"], "exercises go on once the arms come back"
    assert r["ended"].summary and r["all_stored"], "the session ends with its farewell and every record stored"


def test_the_coach_pauses_while_it_cannot_see_the_user(blind_minute):
    r = blind_minute
    scored = [o for o in r["scored_gone"] if o != "interrupted"]  # the exercise on show when the pause began
    assert not scored, f"exercises scored while the user could not be seen: {r['scored_gone']}"
    assert r["gone_demos"] == 0, f"{r['gone_demos']} gestures shown to nobody"
    assert any("see you" in t for t in r["said_gone"]), r["said_gone"]
