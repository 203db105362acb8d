"""``hri render``: film one episode of a scenario as an animated GIF or an MP4.

Every frame carries a caption (scenario, episode, its kind and outcome, seed, tutors,
learner), a step counter and a legend (:mod:`hri.film`). The tabletop is filmed from its
physics loop at ``fps`` frames per simulated second, at 640x480 unless the scenario sets
``render_width`` / ``render_height``; other scenes give one frame per step.
"""

from __future__ import annotations

from pathlib import Path

from hri.errors import HRIError
from hri.scenario import load_scenario

__all__ = ["FORMATS", "render_episode"]

#: output suffix -> what writes it
FORMATS = {".gif": "Pillow", ".mp4": "imageio-ffmpeg (pip install 'hri-sim[video]')"}
#: frames per second when none is given: per step (grid, classic), per simulated second (tabletop)
DEFAULT_FPS = {"tabletop": 12}
STEP_FPS = 6
#: the tabletop's film size unless the scenario sets one
TABLETOP_SIZE = (640, 480)


def default_fps(scene_id: str) -> int:
    return DEFAULT_FPS.get(scene_id.split("/", 1)[0], STEP_FPS)


def _check_out(out: Path) -> None:
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise HRIError(
            f"{out}: expected a .gif or .mp4 file to write (got {out.suffix or 'no suffix'!r})"
        )
    if out.is_dir():
        raise HRIError(f"{out}: is a directory; --out names the {suffix} file to write")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise HRIError(
                f"{out}: writing MP4 needs imageio-ffmpeg: pip install 'hri-sim[video]' "
                "(or write a .gif)"
            ) from None


def render_episode(
    scenario_path: str | Path,
    out: Path,
    *,
    seed: int | None = None,
    episode: int = 0,
    fps: int | None = None,
) -> Path:
    """Run the scenario's run for ``seed`` up to ``episode`` and write that episode's frames.

    Earlier episodes run unfilmed (the learner learns as in ``hri run``), so
    ``--episode 30`` shows the robot after 30 episodes of teaching. ``fps`` (default
    :func:`default_fps`): on the tabletop, frames per simulated second (the film plays in
    real time); elsewhere, steps shown per second.
    """
    from hri import runner
    from hri.film import Film, compose, legend_for, write_frames
    from hri.results import write_atomic

    out = Path(out)
    _check_out(out)
    sc = load_scenario(scenario_path)
    fps = default_fps(sc.scene.id) if fps is None else fps
    if not 1 <= fps <= 100:
        raise HRIError(f"fps {fps}: expected 1..100 frames per second")
    n_eps = sc.budget.demo_episodes + sc.budget.practice_episodes
    if not 0 <= episode < n_eps:
        raise HRIError(f"--episode {episode}: the scenario has episodes 0..{n_eps - 1}")
    seed = sc.seeds.values()[0] if seed is None else seed
    physics = sc.scene.id.startswith("tabletop/")
    if physics:  # film size: 640x480 unless the scenario says otherwise
        w, h = TABLETOP_SIZE
        options = {"render_width": w, "render_height": h, **sc.scene.options}
        sc = sc.model_copy(update={"scene": sc.scene.model_copy(update={"options": options})})
    # budget cut at the filmed episode; the scene renders every step of that one only
    budget = sc.budget.model_copy(
        update={
            "demo_episodes": min(sc.budget.demo_episodes, episode + 1),
            "practice_episodes": max(0, episode + 1 - sc.budget.demo_episodes),
        }
    )
    sc = sc.model_copy(update={"budget": budget})
    film = Film(per_second=fps if physics else None)
    result = runner.run_scenario(sc, seed, frame_sink=film, film_episode=episode)
    if not film:
        raise HRIError(f"{scenario_path}: the scene {sc.scene.id!r} produced no frames")
    row = result.rows[-1]
    outcome = "succeeded" if int(row["success"]) else "did not succeed"
    caption = (
        f"{sc.name}: episode {episode} ({row['kind']}), seed {seed}; "
        f"tutors {sc.tutor_label()}, learner {sc.learner.id}; {outcome}, "
        f"return {float(row['return']):.3g} in {row['steps']} steps"
    )
    legend = legend_for(sc.scene.id)
    frames = []
    for frame, step, t in zip(film.frames, film.steps, film.times, strict=True):
        counter = f"step {step}/{row['steps']}" + (
            f", t = {t:.2f} s simulated" if t is not None else ""
        )
        frames.append(compose(frame, caption, counter, legend))
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HRIError(f"{out}: cannot create its directory ({exc.strerror})") from None
    data = write_frames(frames, out, fps)
    try:
        write_atomic(out, data)
    except OSError as exc:
        raise HRIError(f"{out}: cannot write ({exc.strerror})") from None
    return out
