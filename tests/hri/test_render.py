"""``hri render``: captioned frames with a step counter and a legend; the tabletop filmed
from its physics at a steady frame rate, 640x480; MP4 with the video extra; no pybullet
chatter on the terminal."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from hri.film import Film, compose, legend_for

TABLETOP = """
name = "tiny_tabletop"
[scene]
id = "tabletop/pick-place-v0"
options = { n_objects = 3, n_bins = 2, skill_steps = 48, max_cycles = 4 }
[learner]
id = "random"
[budget]
practice_episodes = 1
"""


def test_compose_adds_caption_counter_and_legend_without_cutting():
    frame = np.zeros((100, 200, 3), dtype=np.uint8)
    legend = legend_for("grid/fetch-v0")
    out = compose(frame, "a caption " * 30, "step 3/19", legend)
    assert out.shape[1] == 480  # at least 480 wide: the text has room
    assert out.shape[0] > 100 + 3 * 18  # caption lines above, counter and legend below
    # the frame itself is pasted unchanged, centred
    x0 = (480 - 200) // 2
    rows = np.flatnonzero((out[:, x0 : x0 + 200] == 0).all(axis=(1, 2)))
    assert rows.size == 100 and (rows[-1] - rows[0]) == 99
    # text is drawn: the bands above and below are not blank
    assert (out[: rows[0]] < 128).any() and (out[rows[-1] + 1 :] < 128).any()
    assert legend and all(text for _, text in legend)


class FakeWorld:
    def __init__(self):
        self.on_tick = []
        self.n_steps = 0

    def step(self, n):
        for _ in range(n):
            self.n_steps += 1
            for cb in self.on_tick:
                cb()


class FakeScene:
    def __init__(self):
        self.world = FakeWorld()
        self.agents = ["robot"]

    def render(self):
        return np.full((4, 4, 3), self.world.n_steps % 256, dtype=np.uint8)


def test_film_takes_frames_from_physics_at_a_steady_rate():
    scene = FakeScene()
    film = Film(per_second=12)  # 240 Hz physics: one frame every 20 physics steps
    film.start(scene)
    film.append(scene.render())  # after the reset
    for skill in range(3):  # three skills of 120 physics steps each
        scene.world.step(120)
        if skill == 2:
            scene.agents = []
        film.append(scene.render())
    assert film.times[:3] == [0.0, 20 / 240, 40 / 240]
    gaps = np.diff([t for t in film.times if t is not None])
    assert np.allclose(gaps[: 3 * 6], 1 / 12)  # steady: 12 frames per simulated second
    assert len(film) == 1 + 3 * 6 + 1  # reset, 6 per skill, the last picture
    assert film.steps[:8] == [0, 0, 0, 0, 0, 0, 0, 1]  # frames during a skill show steps done


def test_film_without_physics_keeps_one_frame_per_step():
    film = Film(per_second=12)
    film.start(object())  # no physics world
    for k in range(4):
        film.append(np.full((2, 2, 3), k, dtype=np.uint8))
    assert len(film) == 4 and film.steps == [0, 1, 2, 3] and film.times == [None] * 4


def test_tabletop_film_is_640x480_smooth_mp4_and_quiet(tmp_path):
    ffmpeg = pytest.importorskip("imageio_ffmpeg")

    sc = tmp_path / "t.toml"
    sc.write_text(TABLETOP)
    out = tmp_path / "arm.mp4"
    r = subprocess.run(
        [sys.executable, "-m", "hri.cli", "render", str(sc), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "argv[0]" not in r.stdout + r.stderr and "pybullet build time" not in r.stderr
    assert r.stdout.strip() == f"wrote {out}"
    n_frames, _ = ffmpeg.count_frames_and_secs(str(out))
    frames = ffmpeg.read_frames(str(out))
    meta = next(frames)  # the stream's header; closing the generator ends ffmpeg
    frames.close()
    # 4 skills x 48 physics steps at 240 Hz, filmed at 12 per simulated second: every 20
    # steps -> 9 frames, plus the reset and the last picture
    assert 9 <= n_frames <= 12, n_frames
    assert meta["fps"] == 12
    w, h = meta["size"]
    assert w == 640 and h > 480  # the 640x480 picture with its caption and legend


def test_mp4_without_the_encoder_says_what_to_install(tmp_path, monkeypatch):
    from hri.errors import HRIError
    from hri.render_episode import _check_out

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if not installed
    with pytest.raises(HRIError, match=r"pip install 'hri-sim\[video\]'"):
        _check_out(tmp_path / "x.mp4")


def test_render_help_explains_every_argument(capsys):
    from hri.cli import build_parser

    with pytest.raises(SystemExit):
        build_parser().parse_args(["render", "--help"])
    text = capsys.readouterr().out
    for arg in ("scenario", "--out", "--seed", "--episode", "--fps"):
        line = next(ln for ln in text.splitlines() if ln.strip().startswith(arg))
        assert len(line.split(maxsplit=1)) == 2 or arg == "scenario", line
    assert "a scenario TOML file" in text and "frames per simulated second" in text
