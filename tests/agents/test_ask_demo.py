"""The skill learner asks for demonstrations (``ask_demo``, agents.skills.asking) and learns
from the stretches it is shown: when it asks and when not, the budgets, what it learns, short
fragments, determinism, and that asking is what makes it learn fast.

The scenario is the shipped ``scenarios/grid/ask_demo_fetch.toml`` (fetch among 6 objects, no
demonstrations up front, a quiet tutor who shows the asked-for phase), with small budgets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents.skills.asking import Asker
from hri.errors import ScenarioError
from hri.runner import run_scenario
from hri.scenario import load_scenario
from hri.scenes.robot_signals import ASK_DEMO, ASK_POINT
from tests.agents.study_helpers import learner_after

SCENARIO = "scenarios/grid/ask_demo_fetch.toml"


def _scenario(episodes=6, stop=False, tutor=None, **learner):
    sc = load_scenario(SCENARIO)
    d = sc.model_dump()
    d["learner"]["params"].update(learner)
    d["tutors"][0]["params"].update(tutor or {})
    d["budget"].update(practice_episodes=episodes, stop_at_criterion=stop)
    return type(sc).model_validate(d)


def test_the_asker_asks_for_a_demonstration_first_and_within_its_budgets():
    asker = Asker(budget=3, per_episode=2, min_confidence=0.5, min_gap=0.05, novelty=False)
    vague = np.array([0.5, 0.5])
    assert asker.decide("s", vague, np.array([1.0, 0.0]), demo=True) == ASK_DEMO
    assert asker.decide("s", vague, np.array([1.0, 0.0])) == ASK_POINT
    assert asker.decide("s", vague, np.array([1.0, 0.0]), demo=True) == 0  # 2 this episode
    asker.start_episode()
    assert asker.decide("s", vague, np.array([1.0, 0.0]), demo=True) == ASK_DEMO
    assert asker.decide("s", vague, np.array([1.0, 0.0]), demo=True) == 0  # 3 over the run
    assert asker.asked_ == {"point": 1, "judge": 0, "demo": 2}
    # ask = "never": no point or judgement, a demonstration still
    quiet = Asker(budget=9, per_episode=9, min_confidence=1.0, min_gap=9.0, novelty=True)
    assert quiet.decide("s", vague, np.array([1.0, 0.0]), uncertain=False) == 0
    assert quiet.decide("s", vague, np.array([1.0, 0.0]), uncertain=False, demo=True) == ASK_DEMO


def test_it_asks_while_it_has_no_skill_for_its_hand_and_stops_once_it_has_both():
    learner, rows = learner_after(_scenario(), 6, 0)
    asked = [r["asked_demo"] for r in rows]
    print("asked_demo after each episode", asked, "skills", [r["n_skills"] for r in rows])
    assert asked[0] >= 2  # the empty hand, then the held cup
    assert rows[0]["n_skills"] == 2  # reach-and-pick, carry-and-put-down
    assert asked[-1] == asked[1]  # skilled for both hand conditions: no more requests
    assert {s.needs for s in learner.skills_ if s.learned} == {"empty", "holding"}


def test_unfamiliar_asks_more_than_unskilled_and_never_asks_none():
    skilled = learner_after(_scenario(), 6, 1)[1][-1]["asked_demo"]
    unfamiliar = learner_after(_scenario(ask_demo="unfamiliar"), 6, 1)[1][-1]["asked_demo"]
    print("asked: unskilled", skilled, "unfamiliar", unfamiliar)
    assert unfamiliar >= skilled > 0
    rows = run_scenario(_scenario(ask_demo="never"), 1).rows
    assert sum(r["robot_asks"] for r in rows) == 0 and sum(r["demos"] for r in rows) == 0
    assert "asked_demo" not in rows[0]  # the column comes with the mode


def test_the_budgets_hold():
    rows = run_scenario(_scenario(ask_budget=2, ask_per_episode=1), 2).rows
    asks = [r["robot_asks"] for r in rows]
    print("asks per episode", asks)
    assert max(asks) <= 1 and sum(asks) == 2 == rows[-1]["asked_demo"]
    rows = run_scenario(_scenario(ask_budget=0), 2).rows
    assert sum(r["robot_asks"] for r in rows) == 0 and sum(r["demos"] for r in rows) == 0


def test_an_answered_request_teaches_a_skill_and_its_values():
    sc = _scenario(tutor={"responsiveness": 1.0})
    before = learner_after(sc, 0, 3)[0]
    learner, rows = learner_after(sc, 1, 3)
    print(
        "shown steps", rows[0]["demos"], "values", len(before.values_), "->", len(learner.values_)
    )
    assert rows[0]["demos"] > 0 and rows[0]["n_demo_stretches"] >= 1
    assert sum(s.learned for s in learner.skills_) == 2 and len(learner.values_) > 0
    # learned in the task it practises (none recognised): the shown stretches are no demos
    assert learner.task_ is None and rows[0]["n_demos"] == 0
    # the pick skill bound to the blue cup is now the best first option wherever it stands
    start = next(iter(k for k in learner.values_.full if k[1][0] == "object:a5:empty"))
    best = max((v, okey) for (state, okey), v in learner.values_.full.items() if state == start[0])
    print("best first option", best)
    assert best[1][0] == "object:a5:empty"


def test_one_step_answers_and_short_fragments_never_crash_or_change_the_task():
    rows = run_scenario(_scenario(episodes=8, tutor={"demo_answer": "step"}), 4).rows
    print("shown per episode", [r["demos"] for r in rows])
    assert rows[-1]["n_demo_stretches"] == sum(r["demos"] for r in rows)  # one step each
    # fragments of 1 and 2 steps beside a whole demonstration: segmented, the HMM fitted
    # to the whole one only, the task that of the whole one
    sc = _scenario(episodes=1)
    d = sc.model_dump()
    d["budget"]["demo_episodes"] = 1
    learner, _ = learner_after(type(sc).model_validate(d), 1, 4)
    task = learner.task_
    whole = learner.demos_[0]
    for cut in (1, 2):
        stretch = [(5, whole[:cut], [np.zeros_like(learner.demo_features_[0][0])] * (cut + 1))]
        learner._take_demonstrations(stretch)
        learner._learn_from_demos()
    assert learner.task_ == task and learner.demo_partial_ == [False, True, True]
    assert len(learner.demo_segmentation()) == 1


def test_the_same_seed_gives_the_same_rows():
    a = run_scenario(_scenario(episodes=4), 5).rows
    b = run_scenario(_scenario(episodes=4), 5).rows
    assert a == b and sum(r["demos"] for r in a) > 0


def test_asking_for_demonstrations_is_what_makes_it_learn_fast():
    """Fails if asking is switched off: 3 seeds to the criterion, asking vs not asking."""
    seeds = (0, 1, 2)

    def etc(**learner):
        out = []
        for seed in seeds:
            s = run_scenario(_scenario(episodes=60, stop=True, **learner), seed).summary
            out.append(s["episodes_to_criterion"] or 61)
        return out

    asking, passive = etc(), etc(ask_demo="never")
    print("episodes to criterion, asking", asking, "not asking", passive)
    assert max(asking) <= 25 and min(passive) > 30


def test_bad_values_are_clear_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    text = Path(SCENARIO).read_text()
    bad.write_text(text.replace('ask_demo = "unskilled"', 'ask_demo = "sometimes"'))
    with pytest.raises(
        ScenarioError,
        match=r"bad.toml: learner.params.ask_demo: Input should be 'never', 'unskilled' or "
        r"'unfamiliar' \(got 'sometimes'\)",
    ):
        load_scenario(bad)
    sc = _scenario()
    d = sc.model_dump()
    d["scene"]["options"]["robot_signals"] = False
    with pytest.raises(ValueError, match="ask_demo='unskilled' needs a scene with robot signals"):
        run_scenario(type(sc).model_validate(d), 0)


def test_the_learner_page_example_runs_and_gives_what_it_states():
    import contextlib
    import io
    import re

    doc = Path(__file__).resolve().parents[2] / "docs" / "learner.md"
    text = doc.read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "ask_demo" in b)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, str(doc), "exec"), {})
    assert out.getvalue().split("\n")[:2] == ["16 2", "['object:a5:empty', 'place:a6:holding']"]
    assert "# 16 2" in block  # what the page says it prints


def test_with_two_tutors_asked_one_answers_and_the_other_is_not_left_showing():
    """Both tutors see the request; the first who demonstrates answers it. The other's demo
    channel closes (it stayed open before, its steps discarded by the scene, for the whole
    phase)."""
    from hri.runner import make_learner
    from hri.session import TutorSession

    sc = _scenario(episodes=1, tutor={"responsiveness": 1.0})
    d = sc.model_dump()
    d["tutors"] = [d["tutors"][0], dict(d["tutors"][0])]
    session = TutorSession.from_scenario(type(sc).model_validate(d))
    learner = make_learner(sc, session.scene, session.seed(0))
    obs, _ = session.start_episode()
    learner.start_episode(obs)
    shown, open_at_once = [], 0
    while not session.done:
        obs, r, term, trunc, info = session.step(learner.act(obs))
        learner.observe(obs, r, term, trunc, info)
        demos = [int(session.actions[t]["demo"]) > 0 for t in ("tutor_0", "tutor_1")]
        shown.append(demos)
        open_at_once = max(open_at_once, len(session._showing))
    shown = np.array(shown)
    print("steps shown by tutor 0 / tutor 1:", shown.sum(axis=0).tolist())
    assert shown[:, 0].sum() >= 5  # tutor 0 answered (the first in order)
    assert shown[:, 1].sum() == 0 and open_at_once <= 1
    assert session.infos["robot"]["effort"]["demos"] == shown[:, 0].sum()
