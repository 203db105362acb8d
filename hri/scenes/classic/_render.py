"""Draw a classic scene: the grid of cells, the agent, its tutors and the cues perceived.

Layout characters (:attr:`TabularScene.layout`): ``.`` floor, ``#`` wall, ``~``
cliff, ``S`` start, ``G`` goal, ``+``/``-`` the +1/-1 exits, ``[`` ``]`` the
left/right ends of the random walk, any other letter a floor cell labelled by it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from hri.scenes.text import cue_lines

if TYPE_CHECKING:
    from hri.scenes.classic._tabular import TabularScene

__all__ = ["CELL", "KINDS", "render_ansi", "render_rgb"]

CELL = 32  # pixels per cell
MARGIN = 1  # cells of margin around the grid (tutors stand above, labels go below)
FLOOR, GRIDLINE = (245, 245, 240), (200, 200, 195)
#: layout character -> (fill colour, label drawn in the cell)
KINDS: dict[str, tuple[tuple[int, int, int], str]] = {
    ".": (FLOOR, ""),
    "#": ((70, 70, 80), ""),
    "~": ((120, 90, 60), ""),
    "S": ((225, 235, 250), "S"),
    "G": ((150, 220, 150), "G"),
    "+": ((150, 220, 150), "+1"),
    "-": ((235, 150, 150), "-1"),
    "[": ((200, 200, 200), "0"),
    "]": ((150, 220, 150), "+1"),
}
AGENT, TUTOR, POINT_RAY, GAZE = (40, 40, 40), (240, 170, 60), (200, 0, 160), (230, 170, 0)


def _kind(ch: str) -> tuple[tuple[int, int, int], str]:
    return KINDS.get(ch, (FLOOR, ch if ch.isalpha() else ""))


def _px(p: np.ndarray) -> tuple[float, float]:
    """Cue-frame point (x, y in cells) -> pixel."""
    return float((p[0] + MARGIN) * CELL), float((p[1] + MARGIN) * CELL)


def render_rgb(scene: TabularScene) -> np.ndarray:
    """``((rows + 2) * 32, (cols + 2) * 32, 3)`` uint8 image of the scene now."""
    rows, cols = scene.shape
    img = Image.new(
        "RGB", ((cols + 2 * MARGIN) * CELL, (rows + 2 * MARGIN) * CELL), (255, 255, 255)
    )
    draw = ImageDraw.Draw(img)
    for r, line in enumerate(scene.layout):
        for c, ch in enumerate(line):
            x0, y0 = (c + MARGIN) * CELL, (r + MARGIN) * CELL
            fill, label = _kind(ch)
            draw.rectangle((x0, y0, x0 + CELL - 1, y0 + CELL - 1), fill=fill, outline=GRIDLINE)
            if label:
                draw.text((x0 + 3, y0 + 2), label, fill=(60, 60, 60))
    if scene.column_labels:
        y0 = (rows + MARGIN) * CELL + 8
        for c, label in enumerate(scene.column_labels):
            draw.text(((c + MARGIN) * CELL + 12, y0), label, fill=(40, 80, 160))
    ax, ay = _px(scene._robot_position())
    draw.ellipse((ax - 10, ay - 10, ax + 10, ay + 10), fill=AGENT)
    cues = scene.perceived_cues()
    length = float(max(rows, cols)) * 1.5
    for i, body in enumerate(scene.tutor_bodies()):
        hx, hy = _px(body.head)
        draw.ellipse((hx - 9, hy - 9, hx + 9, hy + 9), fill=TUTOR, outline=(120, 80, 20))
        for kind, colour in (("gaze", GAZE), ("point", POINT_RAY)):
            row = cues[kind][i]
            if row[0] > 0:
                origin, d = row[1:3], row[3:5]
                draw.line(
                    [_px(origin), _px(origin + d * length)],
                    fill=colour,
                    width=2 if kind == "gaze" else 3,
                )
        f = cues["feedback"][i]
        if f != 0:
            draw.text(
                (hx + 10, hy - 6), "+" if f > 0 else "-", fill=(0, 140, 0) if f > 0 else (200, 0, 0)
            )
    return np.asarray(img, dtype=np.uint8)


def render_ansi(scene: TabularScene) -> str:
    """The layout with ``@`` at the agent, the column labels, the cues, then the state."""
    grid = [list(line) for line in scene.layout]
    r, c = (int(v) for v in scene.state_cells[scene.state])
    grid[r][c] = "@"
    lines = ["".join(row) for row in grid]
    if scene.column_labels:
        lines.append(scene.column_labels)
    lines.extend(cue_lines(scene))
    lines.append(f"step {scene._t}  state {scene.state}  return {scene._return:g}")
    return "\n".join(lines)
