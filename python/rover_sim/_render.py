"""Pictures of the environments for ``render_mode="rgb_array"``, composed with NumPy from a
snapshot of the Rust side (row 0 of the grid at the bottom, as the arena is drawn)."""

from __future__ import annotations

import numpy as np

FREE = (235, 235, 230)
BLOCKED = (60, 60, 70)
VISITED = (170, 200, 240)
AGENT = (30, 110, 220)
GOAL = (40, 170, 60)
START = (240, 170, 40)
MOVER = (210, 50, 50)
LIDAR = (250, 120, 0)


def _cells(blocked: np.ndarray, scale: int) -> np.ndarray:
    image = np.empty(blocked.shape + (3,), dtype=np.uint8)
    image[...] = FREE
    image[blocked] = BLOCKED
    return image


def _upscale(image: np.ndarray, scale: int) -> np.ndarray:
    # Flip so that row 0 (y = 0) is at the bottom of the picture.
    return np.repeat(np.repeat(image[::-1], scale, axis=0), scale, axis=1)


def grid_rgb(snapshot: dict, scale: int = 8) -> np.ndarray:
    """The grid (``scale`` pixels a cell): obstacles, visited cells, start, goal, movers and
    the agent."""
    image = _cells(snapshot["blocked"], scale)
    image[snapshot["visited"]] = VISITED
    for key, colour in (("start", START), ("goal", GOAL)):
        col, row = snapshot[key]
        image[row, col] = colour
    for col, row in snapshot["movers"]:
        image[row, col] = MOVER
    col, row = snapshot["agent"]
    image[row, col] = AGENT
    return _upscale(image, scale)


def drive_rgb(snapshot: dict, pixels_per_metre: float = 16.0) -> np.ndarray:
    """The arena from above: the occupancy grid, goal, movers, lidar hits and the rover."""
    blocked = snapshot["blocked"]
    width, height = snapshot["size"]
    w, h = max(1, int(round(width * pixels_per_metre))), max(1, int(round(height * pixels_per_metre)))
    rows = (np.arange(h)[::-1] + 0.5) / pixels_per_metre
    cols = (np.arange(w) + 0.5) / pixels_per_metre
    cell_rows = np.minimum((rows / height * blocked.shape[0]).astype(int), blocked.shape[0] - 1)
    cell_cols = np.minimum((cols / width * blocked.shape[1]).astype(int), blocked.shape[1] - 1)
    image = np.empty((h, w, 3), dtype=np.uint8)
    image[...] = FREE
    image[blocked[cell_rows][:, cell_cols]] = BLOCKED
    ys, xs = rows[:, None], cols[None, :]

    def disc(x: float, y: float, r: float, colour) -> None:
        image[(xs - x) ** 2 + (ys - y) ** 2 <= r * r] = colour

    disc(*snapshot["goal"], 0.3, GOAL)
    for x, y, _, r in snapshot["movers"]:
        disc(x, y, r, MOVER)
    for x, y in snapshot["lidar_hits"]:
        disc(x, y, 0.06, LIDAR)
    x, y, heading = snapshot["rover"]
    r = snapshot["radius"]
    disc(x, y, r, AGENT)
    disc(x + 0.7 * r * np.cos(heading), y + 0.7 * r * np.sin(heading), 0.3 * r, FREE)
    return image
