"""A short video of a run from a viewpoint that shows the arm, rendered with the simulator's own renderer."""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence

import numpy as np

from bullet_sim.sensors import Intrinsics, PinholeCamera, render


def look_at(eye_m: Sequence[float], target_m: Sequence[float], up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """world_T_link of a camera at ``eye_m`` looking at ``target_m`` (link convention: x forward, z up)."""
    eye, target = np.asarray(eye_m, dtype=float), np.asarray(target_m, dtype=float)
    x = target - eye
    x /= np.linalg.norm(x)
    y = np.cross(np.asarray(up, dtype=float), x)
    if np.linalg.norm(y) < 1e-9:
        raise ValueError("look_at: the view direction is parallel to 'up'")
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


class VideoRecorder:
    """Collects RGB frames of one pybullet client; use as a ``SimWorkcell.frame_sink``."""

    def __init__(self, client_id: int, width: int = 320, height: int = 240, hfov_rad: float = 1.0,
                 eye_m=(1.75, -0.05, 1.75), target_m=(0.40, 0.62, 0.95), max_frames: int = 600):
        self.client_id = int(client_id)
        self.camera = PinholeCamera(Intrinsics.from_hfov(width, height, hfov_rad), look_at(eye_m, target_m), 0.05,
                                    10.0)
        self.frames: List[np.ndarray] = []
        self.stamps_s: List[float] = []
        self.max_frames = max_frames

    def __call__(self, sim_time_s: float) -> None:
        if len(self.frames) < self.max_frames:
            self.frames.append(render(self.client_id, self.camera, with_depth=False).rgb)
            self.stamps_s.append(float(sim_time_s))

    def save_gif(self, path, speedup: float = 2.0) -> Path:
        """An animated GIF playing ``speedup`` times faster than sim time."""
        from PIL import Image

        if not self.frames:
            raise ValueError("save_gif: no frames were recorded")
        path = Path(path)
        period_s = (self.stamps_s[-1] - self.stamps_s[0]) / max(len(self.frames) - 1, 1) if len(self.frames) > 1 \
            else 0.1
        images = [Image.fromarray(f) for f in self.frames]
        images[0].save(path, save_all=True, append_images=images[1:], loop=0,
                       duration=max(20, int(round(1000.0 * period_s / speedup))))
        return path
