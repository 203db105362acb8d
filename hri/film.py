"""The frames ``hri render`` writes: one episode, each frame with a caption, a step counter
and a legend of what the picture shows.

:class:`Film` is the frame sink the run loop fills (``run_scenario(frame_sink=...)``): the
run loop calls :meth:`Film.start` with the scene when the filmed episode begins, then
:meth:`Film.append` with a rendering after the reset and after every step. On the
tabletop a step is a whole skill (``skill_steps`` physics steps), so the film takes its
own frames from the physics loop instead, ``per_second`` per simulated second, through
the world's ``on_tick`` callbacks: the arm moves smoothly, at a steady frame rate.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Film", "compose", "legend_for", "write_frames"]

#: what the pictures of each kind of scene show: (swatch colour, text)
LEGENDS: dict[str, list[tuple[tuple[int, int, int], str]]] = {
    "grid": [
        ((40, 40, 40), "robot"),
        ((240, 170, 60), "tutor's head"),
        ((200, 0, 160), "pointing ray (as the robot perceives it)"),
        ((255, 200, 0), "gaze cone"),
        ((220, 60, 60), "objects (circle, square, triangle) and bins (outlined)"),
        ((150, 120, 90), "named places"),
        ((0, 140, 0), "+ / - feedback over the tutor"),
    ],
    "classic": [
        ((40, 40, 40), "agent"),
        ((240, 170, 60), "tutor"),
        ((200, 0, 160), "pointing ray"),
        ((255, 200, 0), "gaze"),
    ],
    "tabletop": [
        ((230, 200, 40), "pointing ray (yellow)"),
        ((40, 200, 220), "gaze ray (cyan)"),
        ((200, 200, 200), "Franka Panda; the tutor avatar across the table"),
    ],
}


def legend_for(scene_id: str) -> list[tuple[tuple[int, int, int], str]]:
    """The legend of a scene id (``grid/fetch-v0`` -> the grid's)."""
    return LEGENDS.get(scene_id.split("/", 1)[0], [])


def _font(size: int) -> Any:
    from PIL import ImageFont

    return ImageFont.load_default(size=size)  # Pillow's bundled scalable font


class Film:
    """The filmed episode's frames, each with the step it shows.

    ``per_second``: frames per simulated second taken from a physics world's ticks (the
    tabletop); None takes the run loop's frames, one per step."""

    def __init__(self, per_second: int | None = None) -> None:
        self.per_second = per_second
        self.frames: list[np.ndarray] = []
        self.steps: list[int] = []
        #: simulated seconds since the episode began, per frame (None without physics)
        self.times: list[float | None] = []
        self._t0: int | None = None
        self._step = 0
        self._ticking = False
        self._scene: Any = None

    def start(self, scene: Any) -> None:
        """The filmed episode begins in ``scene`` (called by the run loop after the reset)."""
        self._scene = scene
        world = getattr(scene, "world", None)  # a scene with physics (the tabletop)
        if self.per_second and world is not None and hasattr(world, "on_tick"):
            from hri.scenes.tabletop.world import SIM_HZ

            every = max(1, round(SIM_HZ / self.per_second))
            start = self._t0 = world.n_steps

            def tick() -> None:
                if (world.n_steps - start) % every == 0:
                    self._keep(scene.render())

            world.on_tick.append(tick)
            self._ticking = True

    def append(self, frame: np.ndarray) -> None:
        """A rendering after the reset (the first call) or after a step."""
        first = not self.frames and self._step == 0
        if not first:
            self._step += 1
        if first or not self._ticking:
            self._keep(frame)
        elif self._ticking and self._scene is not None and self._done():
            self._keep(frame)  # the last picture of the episode

    def _done(self) -> bool:
        agents = getattr(self._scene, "agents", None)
        return agents is not None and not agents

    def _keep(self, frame: np.ndarray) -> None:
        self.frames.append(np.asarray(frame))
        self.steps.append(self._step)
        world = getattr(self._scene, "world", None)
        if self._ticking and world is not None:
            from hri.scenes.tabletop.world import SIM_HZ

            self.times.append((world.n_steps - (self._t0 or 0)) / SIM_HZ)
        else:
            self.times.append(None)

    def __len__(self) -> int:
        return len(self.frames)

    def __bool__(self) -> bool:
        return bool(self.frames)


def compose(
    frame: np.ndarray,
    caption: str,
    counter: str,
    legend: list[tuple[tuple[int, int, int], str]],
    *,
    min_width: int = 480,
) -> np.ndarray:
    """``frame`` with a caption above and the step counter and legend below, on a canvas
    at least ``min_width`` px wide (text wraps to it; nothing is cut)."""
    from PIL import Image, ImageDraw

    img = Image.fromarray(np.asarray(frame, dtype=np.uint8))
    width = max(img.width, min_width)
    size = 15 if width >= 600 else 12
    font, small = _font(size), _font(size - 2)
    pad, line = 6, size + 6
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))

    def wrap(text: str, f: Any, room: int) -> list[str]:
        words, lines, cur = text.split(), [], ""
        for w in words:
            nxt = f"{cur} {w}".strip()
            if probe.textlength(nxt, font=f) <= room or not cur:
                cur = nxt
            else:
                lines.append(cur)
                cur = w
        return [*lines, cur] if cur else lines

    head = wrap(caption, font, width - 2 * pad)
    # legend entries laid out left to right, wrapping to the width
    rows: list[list[tuple[tuple[int, int, int], str, float]]] = [[]]
    x = pad
    for colour, text in legend:
        w = 14 + probe.textlength(text, font=small) + 16
        if rows[-1] and x + w > width - pad:
            rows.append([])
            x = pad
        rows[-1].append((colour, text, w))
        x += w
    top = pad + line * len(head)
    bottom = line + (line - 2) * len([r for r in rows if r]) + pad
    canvas = Image.new("RGB", (width, top + img.height + bottom), (255, 255, 255))
    canvas.paste(img, ((width - img.width) // 2, top))
    draw = ImageDraw.Draw(canvas)
    for i, text in enumerate(head):
        draw.text((pad, pad + i * line), text, fill=(20, 20, 20), font=font)
    y = top + img.height + 4
    draw.text((pad, y), counter, fill=(20, 20, 20), font=font)
    y += line
    for row in rows:
        x = pad
        for colour, text, w in row:
            draw.rectangle((x, y + 3, x + 10, y + 13), fill=colour, outline=(90, 90, 90))
            draw.text((x + 14, y), text, fill=(50, 50, 50), font=small)
            x += w
        y += line - 2
    return np.asarray(canvas, dtype=np.uint8)


def write_frames(frames: list[np.ndarray], out: Path, fps: int) -> bytes:
    """Encode ``frames`` as ``out``'s format (.gif with Pillow; .mp4 with imageio-ffmpeg,
    the ``video`` extra); returns the bytes."""
    import io

    if out.suffix.lower() == ".mp4":
        import tempfile

        import imageio.v2 as imageio

        h = max(f.shape[0] for f in frames)
        w = max(f.shape[1] for f in frames)
        h, w = h + h % 2, w + w % 2  # H.264 wants even sizes
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "film.mp4"
            with imageio.get_writer(
                path, fps=fps, codec="libx264", pixelformat="yuv420p", macro_block_size=1
            ) as writer:
                for f in frames:
                    canvas = np.full((h, w, 3), 255, dtype=np.uint8)
                    canvas[: f.shape[0], : f.shape[1]] = f
                    writer.append_data(canvas)
            return path.read_bytes()
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(
        buf, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0
    )
    return buf.getvalue()
