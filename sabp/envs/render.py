"""An RGB frame of the training scene: the barrier's potential, its cutoff disc, the target
disc, the wall, the particle and its path (numpy, with a matplotlib colormap; no figure)."""

from __future__ import annotations

import numpy as np

from sabp.params import PhysicsParams
from sabp.physics import barrier_center, potential

_TARGET = (40, 160, 60)
_PARTICLE = (220, 30, 30)
_PATH = (250, 140, 40)
_OUTLINE = (70, 70, 70)


def render_frame(physics: PhysicsParams, omega: float, t: float, a_p: float,
                 path_x: np.ndarray, path_y: np.ndarray, size: int = 320) -> np.ndarray:
    """(size, size, 3) uint8: the box |x|, |y| <= L at time t, +y up.

    Background: U(x, t) / U0 (white 0 to dark blue 1); dashed circle: the cutoff R_c around
    the peak, dot: the peak; green: the target disc (at least 2 pixels wide so that it
    shows); grey line: the wall; orange: the particle's path so far, red: the particle.
    """
    from matplotlib import colormaps  # only a colormap lookup: no backend, no figure

    half = physics.box_half_width
    pix = 2.0 * half / size
    centres = (np.arange(size) + 0.5) * pix - half
    gx, gy = np.meshgrid(centres, centres[::-1])  # row 0 is the top (+L)
    u = potential(physics, omega, gx, gy, t) / physics.U0 if physics.U0 > 0 else 0.0 * gx
    frame = (colormaps["Blues"](np.clip(u, 0.0, 1.0))[..., :3] * 255).astype(np.uint8)

    def disc(cx: float, cy: float, radius: float, color: tuple[int, int, int]) -> None:
        frame[(gx - cx) ** 2 + (gy - cy) ** 2 <= max(radius, 1.5 * pix) ** 2] = color

    bx, by = (float(v) for v in barrier_center(physics, omega, t))
    r = np.hypot(gx - bx, gy - by)
    ring = (np.abs(r - physics.cutoff_radius) <= 0.6 * pix) & (np.sin(np.arctan2(gy - by,
                                                                                  gx - bx)
                                                                       * 24) > 0)
    frame[ring] = _OUTLINE
    disc(bx, by, 0.5, _OUTLINE)
    frame[:, np.abs(centres - physics.wall_x) <= 0.5 * pix] = _OUTLINE
    disc(*physics.goal, physics.target_radius(a_p), _TARGET)
    cols = np.clip(((np.asarray(path_x) + half) / pix).astype(int), 0, size - 1)
    rows = np.clip(((half - np.asarray(path_y)) / pix).astype(int), 0, size - 1)
    frame[rows, cols] = _PATH
    if len(path_x):
        disc(float(path_x[-1]), float(path_y[-1]), 0.5 * a_p, _PARTICLE)
    return frame
