"""Drawing the grid scene: an RGB image with pointing rays and gaze cones, or text."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

from hri.scenes.text import cue_lines

if TYPE_CHECKING:
    from hri.scenes.grid.scene import GridScene

CELL = 32
RGB = {"red": (220, 60, 60), "green": (60, 170, 80), "blue": (60, 100, 220)}
COLOUR_LIST = list(RGB.values())
WALL, FLOOR, GRIDLINE = (70, 70, 80), (245, 245, 240), (215, 215, 210)
ROBOT, TUTOR = (40, 40, 40), (240, 170, 60)
POINT_RAY, GAZE_CONE = (200, 0, 160), (255, 200, 0, 90)


def _px(p: np.ndarray) -> tuple[float, float]:
    return float(p[0] * CELL), float(p[1] * CELL)


def render_rgb(scene: GridScene) -> np.ndarray:
    """``(height*32, width*32, 3)`` uint8 image of the scene and the cues now perceived."""
    w, h = scene.width, scene.height
    img = Image.new("RGB", (w * CELL, h * CELL), FLOOR)
    draw = ImageDraw.Draw(img, "RGBA")
    walls = scene.layout.walls()
    for y in range(h):
        for x in range(w):
            box = (x * CELL, y * CELL, (x + 1) * CELL - 1, (y + 1) * CELL - 1)
            draw.rectangle(box, fill=WALL if walls[y, x] else FLOOR, outline=GRIDLINE)
    for k, (x, y) in enumerate(scene.place_cells):
        box = (x * CELL + 2, y * CELL + 2, (x + 1) * CELL - 3, (y + 1) * CELL - 3)
        colour = COLOUR_LIST[k] if k < scene.n_bins else (150, 120, 90)
        draw.rectangle(box, outline=colour, width=3)
        if k >= scene.n_bins:  # the whole name, centred on its cell, kept inside the image
            name = scene.place_names[k]
            tw = draw.textlength(name)
            tx = min(max(x * CELL + (CELL - tw) / 2, 1), w * CELL - tw - 1)
            draw.text((tx, y * CELL + 10), name, fill=colour)
    for i, (x, y) in enumerate(scene.obj_pos):
        if i == scene.held:
            continue
        cx, cy = (x + 0.5) * CELL, (y + 0.5) * CELL
        colour = COLOUR_LIST[int(scene.object_colour[i])]
        r = CELL * 0.28
        shape = int(scene.object_shape[i])
        if shape == 0:
            draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=colour)
        elif shape == 1:
            draw.rectangle((cx - r, cy - r, cx + r, cy + r), fill=colour)
        else:
            draw.polygon([(cx, cy - r), (cx + r, cy + r), (cx - r, cy + r)], fill=colour)
    rx, ry = _px(scene.robot.astype(float) + 0.5)
    draw.ellipse((rx - 11, ry - 11, rx + 11, ry + 11), fill=ROBOT)
    if scene.held >= 0:
        colour = COLOUR_LIST[int(scene.object_colour[scene.held])]
        draw.ellipse((rx - 5, ry - 5, rx + 5, ry + 5), fill=colour)
    cues = scene.perceived_cues()
    length = float(max(w, h)) * 1.5
    for i, body in enumerate(scene.tutor_bodies()):
        hx, hy = _px(body.head)
        draw.ellipse((hx - 12, hy - 12, hx + 12, hy + 12), fill=TUTOR, outline=(120, 80, 20))
        g = cues["gaze"][i]
        cone = max(2.0 * scene.options.noise("gaze_noise", i), 0.12)
        if g[0] > 0:
            origin, d = g[1:3], g[3:5]
            pts = [_px(origin)]
            for s in (-cone, cone):
                c, sn = np.cos(s), np.sin(s)
                rd = np.array([c * d[0] - sn * d[1], sn * d[0] + c * d[1]])
                pts.append(_px(origin + rd * length * 0.5))
            draw.polygon(pts, fill=GAZE_CONE)
        else:  # show the head's heading as a short tick
            tip = body.head + body.heading * 0.45
            draw.line([_px(body.head), _px(tip)], fill=(120, 80, 20), width=3)
        p = cues["point"][i]
        if p[0] > 0:
            origin, d = p[1:3], p[3:5]
            draw.line([_px(origin), _px(origin + d * length)], fill=POINT_RAY, width=3)
            ox, oy = _px(origin)
            draw.ellipse((ox - 4, oy - 4, ox + 4, oy + 4), fill=POINT_RAY)
        f = cues["feedback"][i]
        if f != 0:
            draw.text(
                (hx - 4, hy - 26), "+" if f > 0 else "-", fill=(0, 140, 0) if f > 0 else (200, 0, 0)
            )
    return np.asarray(img, dtype=np.uint8)


def render_ansi(scene: GridScene) -> str:
    """One character per cell: ``#`` wall, ``R``/``r`` robot (empty/holding), ``T``
    tutor, ``o`` object, ``U`` bin, ``H`` named place; then the cues perceived."""
    grid = [["#" if c == "#" else "." for c in row] for row in scene.layout.rows]
    for x, y in scene.place_cells[: scene.n_bins]:
        grid[y][x] = "U"
    for x, y in scene.place_cells[scene.n_bins :]:
        grid[y][x] = "H"
    for i, (x, y) in enumerate(scene.obj_pos):
        if i != scene.held and grid[y][x] == ".":
            grid[y][x] = "o"
    for b in scene.tutor_bodies():
        grid[int(b.head[1])][int(b.head[0])] = "T"
    rx, ry = int(scene.robot[0]), int(scene.robot[1])
    grid[ry][rx] = "r" if scene.held >= 0 else "R"
    lines = ["".join(row) for row in grid]
    lines.extend(cue_lines(scene))
    held = scene.object_names[scene.held] if scene.held >= 0 else "nothing"
    lines.append(f"step {scene._t}  holding {held}  phase {scene._oracle_now.phase_name}")
    return "\n".join(lines)
