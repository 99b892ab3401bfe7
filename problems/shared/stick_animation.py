"""The stick-figure GIF drawn with Pillow: a study's motion in real time, right leg blue, left red (thinner, on top),
HAT and arms black, each foot's ground reaction an arrow from its centre of pressure, a metre scale on the ground.

Drawing each frame with matplotlib took 0.3 s (57 frames of a 2.25 s jump: 16.5 s, more than the jump's solve on a
coarse mesh); drawing the same lines straight into a palette image takes about a millisecond, so the GIF no longer
holds up a command. The picture keeps matplotlib's conventions of the other figures (colours C0 and C3, equal axes
in metres).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from gaitjump.files import write_atomic
from gaitjump.problems.shared.study_outputs import SIDES, StudyTrajectories

ARROW_M_PER_BW = 0.5
"""Length of a ground-reaction arrow per body weight of force [m]."""
GIF_FPS = 25
"""Frames per second; frames are sampled at 1/GIF_FPS s of the study's time: real time."""
GRAVITY = 9.81
MAX_SIZE_PX = (760, 440)
"""Largest width and height of the picture; the scale in pixels per metre is the same on both axes."""
MARGIN_M = (0.3, 0.1)
"""Room around the motion [m]: left and right, above (the ground reaction arrows start at the ground)."""
PALETTE = {"white": (255, 255, 255), "black": (0, 0, 0), "ground": (77, 77, 77), "text": (89, 89, 89),
           "r": (31, 119, 180), "l": (214, 39, 40)}
"""Colours by name; "r" and "l" are matplotlib's C0 and C3, the legs' colours in every other figure."""
INK = {name: index for index, name in enumerate(PALETTE)}
"""Palette index of each colour."""
LINE_PX = {"r": 4, "l": 2, None: 3}
"""Line widths of the right leg, the left leg and the unsided chains (HAT, trunk) [px]."""


def frame_indices(time: np.ndarray, fps: int = GIF_FPS) -> np.ndarray:
    """The first sample at or after each instant 1/fps apart: frames in real time whatever the (uneven) time grid."""
    instants = np.arange(time[0], time[-1] + 0.5 / fps, 1.0 / fps)
    return np.clip(np.searchsorted(time, instants), 0, time.size - 1)


def _finite_runs(chain: np.ndarray) -> list[np.ndarray]:
    """The runs of consecutive finite points of a (k, 2) chain."""
    finite = np.isfinite(chain).all(axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], finite.astype(int), [0]])))
    return [chain[start:stop] for start, stop in zip(edges[::2], edges[1::2])]


def _side(chain: str) -> str | None:
    return chain[-1] if chain[-2:] in ("_r", "_l") else None


class _Canvas:
    """Metres to pixels on equal axes framing every point of the motion and the arrows' room above the ground."""

    def __init__(self, result: StudyTrajectories) -> None:
        points = np.concatenate([chain.reshape(-1, 2) for chain in result.stick_points.values()])
        if not np.isfinite(points).all(axis=1).any():
            raise ValueError("stick_points: no finite point to animate")
        self.x0 = float(np.nanmin(points[:, 0])) - MARGIN_M[0]
        x1 = float(np.nanmax(points[:, 0])) + MARGIN_M[0]
        self.y0 = min(float(np.nanmin(points[:, 1])), 0.0) - 0.05
        y1 = max(float(np.nanmax(points[:, 1])), ARROW_M_PER_BW * 2.5) + MARGIN_M[1]
        self.top = 22  # the title's row
        self.scale = min(MAX_SIZE_PX[0] / (x1 - self.x0), (MAX_SIZE_PX[1] - self.top - 18) / (y1 - self.y0))
        self.size = (min(int(np.ceil((x1 - self.x0) * self.scale)), MAX_SIZE_PX[0]),
                     min(int(np.ceil((y1 - self.y0) * self.scale)) + self.top + 18, MAX_SIZE_PX[1]))
        self.height = self.size[1] - 18

    def xy(self, x: np.ndarray, y: np.ndarray) -> list[tuple[float, float]]:
        return list(zip(((np.asarray(x) - self.x0) * self.scale).tolist(),
                        (self.height - (np.asarray(y) - self.y0) * self.scale).tolist()))


def _palette_image(size: tuple[int, int]) -> Image.Image:
    image = Image.new("P", size, INK["white"])
    colours = list(PALETTE.values())
    image.putpalette([channel for colour in colours for channel in colour] + [0] * 3 * (256 - len(colours)))
    return image


def _background(canvas: _Canvas, chains: list[str], font: ImageFont.ImageFont) -> Image.Image:
    """Ground line, a tick and label every 0.5 m along it, the axis name and the legend: drawn once."""
    image = _palette_image(canvas.size)
    draw = ImageDraw.Draw(image)
    (left, ground), (right, _) = canvas.xy([canvas.x0, canvas.x0 + canvas.size[0] / canvas.scale], [0.0, 0.0])
    draw.line([(left, ground), (right, ground)], fill=INK["ground"], width=1)
    for metre in np.arange(np.ceil(canvas.x0 * 2) / 2, canvas.x0 + canvas.size[0] / canvas.scale, 0.5):
        (x, y), = canvas.xy([metre], [0.0])
        draw.line([(x, y), (x, y + 4)], fill=INK["ground"], width=1)
        draw.text((x + 2, y + 4), f"{metre + 0.0:g}", fill=INK["text"], font=font)
    draw.text((canvas.size[0] - 110, canvas.size[1] - 14), "forward x [m]", fill=INK["text"], font=font)
    legend = [side for side in SIDES if any(_side(chain) == side for chain in chains)]
    for row, side in enumerate(legend):
        y = canvas.top + 6 + 14 * row
        draw.line([(canvas.size[0] - 70, y), (canvas.size[0] - 50, y)], fill=INK[side], width=LINE_PX[side])
        draw.text((canvas.size[0] - 45, y - 6), {"r": "right", "l": "left"}[side], fill=INK["black"], font=font)
    return image


def _arrow(draw: ImageDraw.ImageDraw, start: tuple[float, float], end: tuple[float, float], ink: int) -> None:
    draw.line([start, end], fill=ink, width=2)
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = float(np.hypot(dx, dy))
    if length < 1.0:
        return
    ux, uy = dx / length, dy / length
    head = min(8.0, 0.4 * length)
    base = (end[0] - head * ux, end[1] - head * uy)
    draw.polygon([end, (base[0] - 0.5 * head * uy, base[1] + 0.5 * head * ux),
                  (base[0] + 0.5 * head * uy, base[1] - 0.5 * head * ux)], fill=ink)


def write_stick_gif(result: StudyTrajectories, path: Path, fps: int = GIF_FPS) -> Path:
    """Write the stick-figure GIF of `result` to `path` atomically (real time at `fps` frames per second)."""
    if not result.stick_points:
        raise ValueError("stick_points: no segments to animate")
    canvas = _Canvas(result)
    chains = sorted(result.stick_points, key=lambda name: name.endswith("_l"))  # left drawn last, on top
    font = ImageFont.load_default()
    background = _background(canvas, chains, font)
    weight = result.body_mass * GRAVITY
    frames = []
    for k in frame_indices(result.time, fps):
        image = background.copy()
        draw = ImageDraw.Draw(image)
        for name in chains:
            side = _side(name)
            colour = INK[side] if side else INK["black"]
            chain = result.stick_points[name][k]
            for run in _finite_runs(chain):   # a segment with an unmeasured end (NaN) is not drawn
                points = canvas.xy(run[:, 0], run[:, 1])
                if len(points) > 1:
                    draw.line(points, fill=colour, width=LINE_PX[side], joint="curve")
                for x, y in points:
                    draw.ellipse([x - 2, y - 2, x + 2, y + 2], fill=colour)
        for side in SIDES:
            cop, fx, fy = (result.grf[f"{side}_{q}"][k] for q in ("copx", "fx", "fy"))
            if np.isfinite(cop) and np.isfinite(fx) and np.isfinite(fy) and fy > 0.0:
                length = ARROW_M_PER_BW / weight
                start, end = canvas.xy([cop, cop + fx * length], [0.0, fy * length])
                _arrow(draw, start, end, INK[side])
        draw.text((8, 4), f"t = {result.time[k]:.2f} s  (ground reaction: 1 BW = {ARROW_M_PER_BW:g} m)",
                  fill=INK["black"], font=font)
        frames.append(image)
    duration_ms = int(round(1000.0 / fps))
    return write_atomic(Path(path), lambda stream: frames[0].save(
        stream, format="GIF", save_all=True, append_images=frames[1:], duration=duration_ms, loop=0), binary=True)
