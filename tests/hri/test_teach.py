"""hri teach: a person teaches the robot live -- the session without the web, the server's
token, and a scripted person in a real headless browser (timings printed, never asserted)."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from hri.scenario import load_scenario
from hri.steplog import feedback_given, read_step_log
from hri.teach.live import LiveTeaching

SCENARIO = """
name = "teachtest"
[scene]
id = "grid/fetch-v0"
options = { layout = "two_rooms", target = "blue cup", object_layout = "random", random_start = true }
[[tutors]]
id = "human"
[learner]
id = "combined"
params = { feedback = "policy_shaping", use_cues = true, feedback_lag = 3, credit = "uniform", credit_spread = 1 }
[budget]
demo_episodes = 1
practice_episodes = 2
max_steps = 10
"""


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / "teachtest.toml"
    path.write_text(SCENARIO)
    return load_scenario(path)


def test_a_person_teaches_without_the_web(scenario, tmp_path):
    live = LiveTeaching(scenario, tmp_path)
    assert live.kind == "demo" and live.waits_for_person
    cup = [r["name"] for r in live.referents()].index("blue cup")
    while not live.done:
        if live.waits_for_person:
            live.person.demonstrate(live.action_names.index("east"))
        else:
            live.person.point_at(cup)
            live.person.give_feedback(-1.0)
        live.step()
    log = read_step_log(live.log_path)
    assert log.n_episodes == 3 and log.meta["tutors"][0]["id"] == "person"
    demo = log.steps["act/tutor_0/demo"]
    first = log.episode_slices()[0][0]
    assert (demo[first] == live.action_names.index("east") + 1).all()  # every demo step driven
    assert np.array_equal(log.steps["executed"][first], demo[first] - 1)
    practice = slice(first.stop, None)
    assert (log.steps["act/tutor_0/point"][practice] == cup + 1).all()
    assert (feedback_given(log, "tutor_0")[practice] == -1).all()
    # what the robot perceived: the person's ray on every practice step, the feedback a step on
    rays = log.obs["robot/point"]
    assert (rays[log.episode_slices()[1][1]][1:, 0, 0] == 1.0).all()
    assert (log.obs["robot/feedback"][log.episode_slices()[1][1]][2:, 0] == -1.0).all()


def test_stopping_mid_episode_keeps_every_finished_episode(scenario, tmp_path):
    live = LiveTeaching(scenario, tmp_path)
    for _ in range(10 + 4):  # the demo episode (10 steps, the robot's own moves) and 4 more
        live.takeover = False
        if live.waits_for_person:
            live.person.demonstrate(0)
        live.step()
    del live  # the server stops: nothing is flushed on the way out
    files = list((tmp_path / "steps").glob("*.npz"))
    assert len(files) == 1
    assert read_step_log(files[0]).n_episodes == 1


def _serve(live, step_seconds):
    pytest.importorskip("uvicorn")
    from hri.teach.app import TeachServer, bind, uvicorn_server

    sock = bind(0)
    server = TeachServer(live, step_seconds=step_seconds)
    uv = uvicorn_server(server)
    thread = threading.Thread(target=uv.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not uv.started and time.monotonic() < deadline:
        time.sleep(0.02)
    assert uv.started
    return server, uv, thread, sock


def test_the_page_needs_the_token(scenario, tmp_path):
    pytest.importorskip("starlette")
    from starlette.testclient import TestClient

    from hri.teach.app import TeachServer, make_app

    server = TeachServer(LiveTeaching(scenario, tmp_path), step_seconds=10)
    with TestClient(make_app(server)) as client:
        assert client.get("/").status_code == 403
        assert client.get("/?token=wrong").status_code == 403
        page = client.get(f"/?token={server.token}")
        assert page.status_code == 200 and "Teach the robot" in page.text
        with client.websocket_connect(f"/ws?token={server.token}") as ws:
            first = ws.receive_json()
            assert first["type"] == "state" and first["image"].startswith("data:image/png;base64,")
            assert first["kind"] == "demo" and first["waits_for_person"]
            ws.send_text("not json")
            assert ws.receive_json()["type"] == "error"
            ws.send_text("[1, 2]")  # JSON, but not an object: refused, the socket stays open
            assert ws.receive_json() == {
                "type": "error",
                "error": "a message must be a JSON object, got list",
            }
            ws.send_text('{"type": "feedback"}')
            assert ws.receive_json()["error"] == "the 'feedback' message has no 'value' field"
        from starlette.websockets import WebSocketDisconnect

        with pytest.raises(WebSocketDisconnect), client.websocket_connect("/ws?token=wrong") as ws:
            ws.receive_json()


def test_a_scripted_person_teaches_in_a_real_browser(browser, scenario, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    live = LiveTeaching(scenario, tmp_path)
    # the robot's own steps come every 0.4 s: a loaded machine's browser round trips (about
    # 0.1-0.5 s each at load 8) must fit between them, or presses fall between steps
    server, uv, thread, sock = _serve(live, step_seconds=0.4)
    from hri.teach.app import url

    address = url(sock, server.token)
    try:
        t0 = time.perf_counter()
        browser.get(address)
        wait = WebDriverWait(browser, 60, poll_frequency=0.02)
        wait.until(lambda d: d.execute_script("return window.hriTimings.firstState !== null"))
        load_ms = (time.perf_counter() - t0) * 1000
        nav = browser.execute_script(
            "const t = performance.getEntriesByType('navigation')[0];"
            "return [t.domContentLoadedEventEnd, window.hriTimings.firstState];"
        )
        body = browser.find_element(By.TAG_NAME, "body")
        img = browser.find_element(By.ID, "scene")

        def state():
            return browser.execute_script("return window.hriState")

        # episode 1 is a demonstration: drive the robot with the arrow keys
        keys = [Keys.ARROW_RIGHT, Keys.ARROW_DOWN, Keys.ARROW_LEFT, Keys.ARROW_UP]
        for i in range(40):
            s = state()
            if s["kind"] != "demo":
                break
            body.send_keys(keys[i % 4])
            wait.until(
                lambda d, n=s["step"], e=s["episode"]: (
                    state()["step"] != n or state()["episode"] != e
                )
            )
        assert state()["kind"] == "practice"
        # practice: click the blue cup in the picture, say good and bad, take over once
        cup = [r["name"] for r in state()["referents"]].index("blue cup")
        took_over, presses = False, 0
        while not state()["done"]:
            s = state()
            px = s["referents"][cup]["px"]
            w, h = img.size["width"], img.size["height"]
            natural = browser.execute_script(
                "return [arguments[0].naturalWidth, arguments[0].naturalHeight]", img
            )
            dx = px[0] * w / natural[0] - w / 2
            dy = px[1] * h / natural[1] - h / 2
            ActionChains(browser).move_to_element_with_offset(img, dx, dy).click().perform()
            body.send_keys("g" if presses % 2 else "b")
            presses += 1
            now = state()  # s may be some steps old: take over with 3 steps of room left
            if not took_over and now["episode"] == 2 and 2 <= now["step"] <= 5:
                body.send_keys("t")
                wait.until(lambda d: state()["takeover"])
                for _ in range(3):
                    n = state()["step"]
                    body.send_keys(Keys.ARROW_RIGHT)
                    wait.until(lambda d, n=n: state()["step"] != n or state()["done"])
                body.send_keys("t")
                wait.until(lambda d: not state()["takeover"])
                took_over = True
            wait.until(
                lambda d, n=s["step"], e=s["episode"]: (
                    state()["step"] != n or state()["episode"] != e or state()["done"]
                )
            )
        clicks = browser.execute_script("return window.hriTimings.clicks")
        rows = browser.find_elements(By.CSS_SELECTOR, "#episodes tr[id^=ep-]")
        assert len(rows) == 3
    finally:
        uv.should_exit = True
        thread.join(10)
        sock.close()
    ms = [c["ms"] for c in clicks]
    print(
        f"\nteach page: load {load_ms:.0f} ms to the first frame (DOM ready {nav[0]:.0f} ms, "
        f"first state at {nav[1]:.0f} ms); click -> perceived pointing: median {np.median(ms):.0f} ms, "
        f"max {max(ms):.0f} ms over {len(ms)} clicks (step period 400 ms)"
    )
    assert len(ms) >= 3
    log = read_step_log(live.log_path)
    assert log.n_episodes == 3
    practice = slice(log.episode_slices()[1][0].start, None)
    points = log.steps["act/tutor_0/point"][practice]
    assert (points == cup + 1).sum() >= 5  # the clicks became pointing at the cup
    given = feedback_given(log, "tutor_0")[practice]
    assert (given > 0).sum() >= 2 and (given < 0).sum() >= 2
    demo = log.steps["act/tutor_0/demo"]
    assert (demo[practice] == live.action_names.index("east") + 1).sum() == 3  # taken over
    assert (demo[log.episode_slices()[0][0]] > 0).all()  # the demonstration episode, driven
    stats = live.learner.stats()  # the scenario's learner learned from it live
    print("learner after the session:", stats)
    assert stats["n_demos"] >= 1 and stats["n_values"] > 0


def test_hri_teach_serves_and_stops_cleanly(tmp_path):
    """The command: prints the URL with its token, serves the page, stops on Ctrl-C."""
    import re
    import signal
    import subprocess
    import sys
    import urllib.error
    import urllib.request

    pytest.importorskip("uvicorn")
    path = tmp_path / "teachtest.toml"
    path.write_text(SCENARIO)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "hri.cli",
            "teach",
            str(path),
            "--port",
            "0",
            "--out",
            str(tmp_path),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/\?token=\S+", line).group(0)
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(url.split("?")[0], timeout=10)
        assert refused.value.code == 403
        refused.value.close()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert "stopped: no finished episode" in err and "Traceback" not in err


def test_a_graded_second_tutor_sets_the_levels_of_the_scene_and_the_slider(tmp_path):
    # the person takes the first seat; the second tutor grades its feedback in 5 levels,
    # so the scene reads indices as k / 5 and the person's slider has 5 levels too
    path = tmp_path / "graded.toml"
    path.write_text(
        SCENARIO.replace(
            '[[tutors]]\nid = "human"\n',
            '[[tutors]]\nid = "human"\n[[tutors]]\nid = "human"\n'
            "params = { feedback_levels = 5 }\n",
        )
    )
    live = LiveTeaching(load_scenario(path), tmp_path)
    assert live.session.scene.options.feedback_levels == 5
    assert live.levels == live.person.levels == 5
    assert [s.name for s in live.session.seats] == ["person", "human"]


def test_a_scene_with_robot_signals_can_be_taught(tmp_path):
    """The robot's action is a move beside its look and ask there: the page's actions are the
    moves (hri teach failed at start-up with an AttributeError on the Dict space)."""
    from hri.scenario import load_scenario

    live = LiveTeaching(load_scenario("scenarios/grid/ask_demo_fetch.toml"), tmp_path, episodes=1)
    assert live.action_names[:2] == ["wait", "north"] and len(live.action_names) == 7
    for _ in range(5):
        live.step()


@pytest.mark.parametrize(
    ("msg", "error"),
    [
        ({"type": "point", "referent": 99}, r"referent 99: expected 0\.\.\d"),
        ({"type": "point", "referent": -1}, r"referent -1: expected 0\.\.\d"),
        ({"type": "point", "referent": "2"}, r"expected an integer index"),
        ({"type": "point", "referent": 1e308}, r"referent .*: expected 0\.\."),
        ({"type": "demo", "action": 7}, r"action 7: expected 0\.\.6"),
        ({"type": "demo", "action": 1.5}, r"expected an integer index"),
        ({"type": "feedback", "value": float("nan")}, r"expected a number in \[-1, 1\]"),
    ],
)
def test_a_bad_message_is_refused_before_it_reaches_the_step_loop(scenario, tmp_path, msg, error):
    import asyncio

    from hri.teach.app import TeachServer

    live = LiveTeaching(scenario, tmp_path)  # episode 0 is a demonstration: it waits for the person
    server = TeachServer(live, step_seconds=10)
    with pytest.raises((ValueError, TypeError), match=error):
        asyncio.run(server.handle(msg))
    assert live.person._demo is None and live.person._point_left == 0  # nothing reached it
    live.step()  # and the session steps on


def test_a_failing_step_stops_the_loop_with_a_message(scenario, tmp_path, capsys, monkeypatch):
    import asyncio

    from hri.teach.app import TeachServer

    live = LiveTeaching(scenario, tmp_path)
    live.takeover = False
    server = TeachServer(live, step_seconds=0)

    def broken():
        raise RuntimeError("scene exploded")

    monkeypatch.setattr(live, "step", broken)
    monkeypatch.setattr(type(live), "waits_for_person", property(lambda self: False))
    asyncio.run(asyncio.wait_for(server.run(), 10))
    assert server.error == "the session stopped: RuntimeError: scene exploded"
    assert "hri teach: error: the session stopped" in capsys.readouterr().err


def test_an_unwritable_out_is_refused_before_anyone_teaches(tmp_path, capsys):
    """It was found only when the first episode ended: that episode was lost, the message
    said it was saved, and the page went on serving."""
    from hri.cli import main

    (tmp_path / "teachtest.toml").write_text(SCENARIO)
    (tmp_path / "afile").write_text("")
    args = ["teach", str(tmp_path / "teachtest.toml"), "--port", "0"]
    assert main([*args, "--out", str(tmp_path / "afile")]) == 2
    err = capsys.readouterr().err
    assert "--out: cannot write the step logs to" in err and "Not a directory" in err
    assert "Traceback" not in err
