"""A small numpy rasteriser for ``render()``: top-down RGB frames of the arena.

World axes: x to the right, y up; the frame covers the arena square |x|, |y| <= half width.
Drawn: the arena (water), vortex cores (faint rings), obstacles (grey disks), the success band
and standoff circle around the target (green), AUV trails, the target (red) and the AUVs
(coloured disks with a heading tick). Vehicle disks have a minimum size so that they stay
visible: at 512 px a pixel is 8 cm of a 40 m arena, larger than the 5 cm safety radius.
"""

from __future__ import annotations

import math

import numpy as np

WATER = (224, 238, 246)
BORDER = (40, 60, 90)
VORTEX = (170, 200, 225)
OBSTACLE = (110, 110, 120)
BAND = (200, 235, 200)
STANDOFF = (30, 140, 60)
TARGET = (210, 40, 40)
AUV_COLOURS = [
    (31, 119, 180),
    (255, 127, 14),
    (148, 103, 189),
    (23, 190, 207),
    (140, 86, 75),
    (227, 119, 194),
    (188, 189, 34),
    (127, 127, 127),
]


class Canvas:
    """An H×W×3 uint8 image with world-coordinate drawing primitives."""

    def __init__(self, width: int, height: int, half_width_m: float):
        self.width, self.height = int(width), int(height)
        self.image = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.image[:] = WATER
        self.half = float(half_width_m)
        self.scale = (min(self.width, self.height) - 1) / (2.0 * self.half)  # px per metre

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        return ((x + self.half) * self.scale, (self.half - y) * self.scale)

    def _window(self, cx: float, cy: float, r: float):
        x0 = max(int(math.floor(cx - r - 1)), 0)
        x1 = min(int(math.ceil(cx + r + 1)), self.width - 1)
        y0 = max(int(math.floor(cy - r - 1)), 0)
        y1 = min(int(math.ceil(cy + r + 1)), self.height - 1)
        if x0 > x1 or y0 > y1:
            return None
        ys, xs = np.mgrid[y0 : y1 + 1, x0 : x1 + 1]
        dist = np.hypot(xs - cx, ys - cy)
        return (slice(y0, y1 + 1), slice(x0, x1 + 1)), dist

    def disk(self, x, y, radius_m, colour, min_px=0.0):
        cx, cy = self.to_px(x, y)
        r = max(radius_m * self.scale, min_px)
        win = self._window(cx, cy, r)
        if win is not None:
            region, dist = win
            self.image[region][dist <= r] = colour

    def annulus(self, x, y, inner_m, outer_m, colour, min_width_px=1.0):
        cx, cy = self.to_px(x, y)
        r_out = outer_m * self.scale
        r_in = min(inner_m * self.scale, r_out - min_width_px)
        win = self._window(cx, cy, r_out)
        if win is not None:
            region, dist = win
            self.image[region][(dist <= r_out) & (dist >= r_in)] = colour

    def ring(self, x, y, radius_m, colour, width_px=1.5):
        r = radius_m * self.scale
        self.annulus(x, y, (r - width_px / 2) / self.scale, (r + width_px / 2) / self.scale, colour)

    def points(self, xy: np.ndarray, colour):
        """Single pixels at world points xy [n, 2]."""
        if len(xy) == 0:
            return
        px = np.rint((xy[:, 0] + self.half) * self.scale).astype(np.int64)
        py = np.rint((self.half - xy[:, 1]) * self.scale).astype(np.int64)
        ok = (px >= 0) & (px < self.width) & (py >= 0) & (py < self.height)
        self.image[py[ok], px[ok]] = colour

    def segment_px(self, p0, p1, colour, width_px=2.0):
        length = max(math.hypot(p1[0] - p0[0], p1[1] - p0[1]), 1.0)
        t = np.linspace(0.0, 1.0, int(length * 2) + 2)
        for dx in np.arange(-(width_px - 1) / 2, (width_px - 1) / 2 + 0.5):
            for dy in np.arange(-(width_px - 1) / 2, (width_px - 1) / 2 + 0.5):
                px = np.rint(p0[0] + (p1[0] - p0[0]) * t + dx).astype(np.int64)
                py = np.rint(p0[1] + (p1[1] - p0[1]) * t + dy).astype(np.int64)
                ok = (px >= 0) & (px < self.width) & (py >= 0) & (py < self.height)
                self.image[py[ok], px[ok]] = colour

    def border(self, colour, width_px=2):
        self.image[:width_px] = colour
        self.image[-width_px:] = colour
        self.image[:, :width_px] = colour
        self.image[:, -width_px:] = colour


def draw_frame(
    scenario: dict,
    target_xy,
    auv_xy,
    auv_heading,
    trails=None,
    size=(512, 512),
) -> np.ndarray:
    """The frame as an H×W×3 uint8 array; `scenario` is Scenario.to_dict()."""
    width, height = size
    canvas = Canvas(width, height, scenario["arena"]["half_width_m"])
    for vortex in scenario["current"]["vortex"]:
        cx, cy = vortex["centre_m"]
        canvas.ring(cx, cy, vortex["core_radius_m"], VORTEX, width_px=1.0)
    for obstacle in scenario["obstacle"]:
        cx, cy = obstacle["centre_m"]
        canvas.disk(cx, cy, obstacle["radius_m"], OBSTACLE, min_px=1.0)
    tx, ty = float(target_xy[0]), float(target_xy[1])
    band = scenario["success"]
    canvas.annulus(tx, ty, band["band_inner_m"], band["band_outer_m"], BAND)
    canvas.ring(tx, ty, scenario["reward"]["standoff_radius_m"], STANDOFF, width_px=1.5)
    if trails is not None and len(trails) > 1:
        history = np.asarray(trails)  # [steps, L, 2]
        for i in range(history.shape[1]):
            colour = AUV_COLOURS[i % len(AUV_COLOURS)]
            faded = tuple(int(0.45 * c + 0.55 * w) for c, w in zip(colour, WATER))
            canvas.points(history[:, i, :], faded)
    canvas.disk(tx, ty, scenario["target"]["safety_radius_m"], TARGET, min_px=4.0)
    for i, ((x, y), heading) in enumerate(zip(auv_xy, auv_heading)):
        colour = AUV_COLOURS[i % len(AUV_COLOURS)]
        canvas.disk(float(x), float(y), scenario["auv"]["safety_radius_m"], colour, min_px=4.0)
        p0 = canvas.to_px(float(x), float(y))
        p1 = (p0[0] + 11.0 * math.cos(heading), p0[1] - 11.0 * math.sin(heading))
        canvas.segment_px(p0, p1, colour)
    canvas.border(BORDER)
    return canvas.image
