"""``hri render``: film one episode of a scenario as an animated GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hri.errors import HRIError
from hri.scenario import load_scenario

__all__ = ["render_episode"]


def render_episode(
    scenario_path: str | Path, out: Path, *, seed: int | None = None, episode: int = 0, fps: int = 6
) -> Path:
    """Run the scenario's run for ``seed`` up to ``episode`` and write that episode's frames.

    Earlier episodes run unfilmed (the learner learns as in ``hri run``), so
    ``--episode 30`` shows the robot after 30 episodes of teaching.
    """
    from PIL import Image

    from hri import runner

    if out.suffix.lower() != ".gif":
        raise HRIError(f"{out}: only .gif output is supported (got {out.suffix or 'no suffix'!r})")
    if out.is_dir():
        raise HRIError(f"{out}: is a directory; --out names the .gif file to write")
    if not 1 <= fps <= 100:
        raise HRIError(f"fps {fps}: expected 1..100 frames per second")
    sc = load_scenario(scenario_path)
    n_eps = sc.budget.demo_episodes + sc.budget.practice_episodes
    if not 0 <= episode < n_eps:
        raise HRIError(f"--episode {episode}: the scenario has episodes 0..{n_eps - 1}")
    seed = sc.seeds.values()[0] if seed is None else seed
    frames: list[np.ndarray] = []
    # budget cut at the filmed episode; the scene renders every step of that one only
    budget = sc.budget.model_copy(
        update={
            "demo_episodes": min(sc.budget.demo_episodes, episode + 1),
            "practice_episodes": max(0, episode + 1 - sc.budget.demo_episodes),
        }
    )
    sc = sc.model_copy(update={"budget": budget})
    runner.run_scenario(sc, seed, frame_sink=frames, film_episode=episode)
    if not frames:
        raise HRIError(f"{scenario_path}: the scene {sc.scene.id!r} produced no frames")
    import io

    from hri.results import write_atomic

    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HRIError(f"{out}: cannot create its directory ({exc.strerror})") from None
    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(
        buf, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0
    )
    try:
        write_atomic(out, buf.getvalue())
    except OSError as exc:
        raise HRIError(f"{out}: cannot write ({exc.strerror})") from None
    return out
