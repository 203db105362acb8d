"""Drawing the tabletop scene: a TinyRenderer image (rays as thin cylinders) or text."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hri.scenes.tabletop.errors import PhysicsError

if TYPE_CHECKING:
    from hri.scenes.tabletop.scene import TabletopScene

__all__ = ["CAMERA", "camera_matrices", "render_ansi", "render_rgb"]

#: eye, target (m) and vertical field of view (deg) of the rgb_array camera
CAMERA = {"eye": (-0.55, -1.25, 1.05), "target": (0.65, 0.0, 0.22), "fov": 55.0}


def camera_matrices(scene: TabletopScene) -> tuple[list[float], list[float]]:
    """pybullet (view, projection) matrices of the scene's camera (column-major, 16 each)."""
    p = scene.world.p
    o = scene.options
    view = p.computeViewMatrix(CAMERA["eye"], CAMERA["target"], [0, 0, 1])
    proj = p.computeProjectionMatrixFOV(CAMERA["fov"], o.render_width / o.render_height, 0.05, 6.0)
    return view, proj


def render_rgb(scene: TabletopScene) -> np.ndarray:
    """``(render_height, render_width, 3)`` uint8 image from pybullet's TinyRenderer.

    The tutor avatars and the rays the robot perceives (pointing: yellow,
    gaze: cyan) are bodies in the world, so they appear in the image.
    """
    p = scene.world.p
    o = scene.options
    view, proj = camera_matrices(scene)
    try:
        _, _, rgba, _, _ = p.getCameraImage(
            o.render_width, o.render_height, view, proj, renderer=p.ER_TINY_RENDERER
        )
    except Exception as exc:
        raise PhysicsError(f"pybullet getCameraImage failed: {exc}") from exc
    img = np.asarray(rgba, dtype=np.uint8).reshape(o.render_height, o.render_width, 4)
    return np.ascontiguousarray(img[:, :, :3])


def _fmt(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:+.3f}" for x in v) + ")"


def render_ansi(scene: TabletopScene) -> str:
    """A textual summary: the hand, what it holds, objects, bins, tutors' cues, the phase."""
    w = scene.world
    ee = w.arm.ee_pose()[0]
    held = scene.held_object()
    o = scene._oracle_now
    lines = [
        f"tabletop  step {scene._t}/{scene.options.max_cycles}  task: {scene.task_text()}"
        f"  phase: {o.phase_name} ({o.phase})  success: {scene._success}",
        f"  hand {_fmt(ee)} m  gripper {w.arm.gripper_width() * 100:.1f} cm"
        f"  holding: {scene.object_names[held] if held >= 0 else '-'}"
        f"  last action: {scene.skills.names[scene._last_action] if scene._last_action >= 0 else '-'}",
    ]
    for name, pos in zip(scene.object_names, w.object_positions(), strict=True):
        lines.append(f"  object {name:<16} {_fmt(pos)}")
    for j, name in enumerate(scene.bin_names):
        inside = [scene.object_names[i] for i in range(len(w.objects)) if w.in_bin(i, j)]
        lines.append(
            f"  bin    {name:<16} {_fmt(w.bin_positions()[j])}  holds: {', '.join(inside) or '-'}"
        )
    cues = scene.perceived_cues()
    for i in range(scene.options.n_tutors):
        parts = []
        for kind in ("point", "gaze"):
            row = cues[kind][i]
            parts.append(
                f"{kind} {_fmt(row[1:4])}->{_fmt(row[4:7])}" if row[0] > 0.5 else f"{kind} -"
            )
        fb = cues["feedback"][i]
        parts.append(f"feedback {int(fb):+d}" if fb != 0 else "feedback -")
        lines.append(f"  tutor_{i}: " + "; ".join(parts))
    return "\n".join(lines)
