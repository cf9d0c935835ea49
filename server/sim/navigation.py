"""On-board local navigation (paper §2.5): pick a heading towards a goal that keeps clear of
robots, the walls and the home goal area, by scoring a fan of straight look-ahead segments.

A numpy-free reference written in plain loops so numba compiles it; ``choose_heading`` is the
compiled kernel (cache=True) with the same signature.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numba
import numpy as np
import numpy.typing as npt

N_CANDIDATES = 24
BLOCKED = 1e9


def choose_heading_reference(
    x: float,
    y: float,
    theta: float,
    gx: float,
    gy: float,
    obstacles: npt.NDArray[np.float64],
    self_radius: float,
    clearance: float,
    half_length: float,
    half_width: float,
    area_x0: float,
    area_x1: float,
    area_half_width: float,
    lookahead: float,
) -> tuple[float, float]:
    """The best heading (rad) towards (gx, gy) and its worst clearance (m, may be negative).

    ``obstacles`` is (n, 3): x, y, radius. The forbidden area is the rectangle
    [area_x0, area_x1] x [-area_half_width, area_half_width] (empty when x0 >= x1). A candidate is
    scored by how far it turns from the goal direction plus a penalty that grows as its segment's
    clearance to any obstacle falls below ``clearance``; a segment that hits a wall, an obstacle
    or enters the area is blocked unless every candidate is.
    """
    dx, dy = gx - x, gy - y
    dist = math.sqrt(dx * dx + dy * dy)
    goal_heading = math.atan2(dy, dx) if dist > 1e-9 else theta
    reach = min(lookahead, dist)
    best_cost = 2.0 * BLOCKED
    best_heading = goal_heading
    best_clear = -1.0
    inside_area = area_x0 < x < area_x1 and abs(y) < area_half_width
    for k in range(N_CANDIDATES):
        # Offsets 0, +d, -d, +2d, -2d, ... so ties go to the straighter heading.
        step = (k + 1) // 2
        sign = 1.0 if k % 2 == 1 else -1.0
        offset = sign * step * (2.0 * math.pi / N_CANDIDATES)
        heading = goal_heading + offset
        c, s = math.cos(heading), math.sin(heading)
        ex, ey = x + c * reach, y + s * reach
        cost = 1.0 - math.cos(offset)
        # A small preference for the current heading damps dithering between near-equal choices.
        cost += 0.15 * (1.0 - math.cos(heading - theta))
        worst = 1.0
        # Walls: only the segment's end can be nearer a wall than its start.
        wall_clear = min(half_length - abs(ex), half_width - abs(ey)) - self_radius
        start_wall = min(half_length - abs(x), half_width - abs(y)) - self_radius
        if wall_clear < 0.0 and wall_clear < start_wall:
            cost += BLOCKED
        elif wall_clear < clearance:
            cost += 2.0 * (1.0 - max(wall_clear, 0.0) / clearance) ** 2
        if area_x0 < area_x1 and not inside_area:
            margin = self_radius
            for frac in (0.5, 1.0):
                px, py = x + c * reach * frac, y + s * reach * frac
                if area_x0 - margin < px < area_x1 + margin and abs(py) < area_half_width + margin:
                    cost += BLOCKED
                    break
        for i in range(obstacles.shape[0]):
            ox, oy, orad = obstacles[i, 0], obstacles[i, 1], obstacles[i, 2]
            rx, ry = ox - x, oy - y
            t = rx * c + ry * s
            t = min(max(t, 0.0), reach)
            qx, qy = x + c * t - ox, y + s * t - oy
            gap = math.sqrt(qx * qx + qy * qy) - orad - self_radius
            start_gap = math.sqrt(rx * rx + ry * ry) - orad - self_radius
            worst = min(worst, gap)
            if gap < 0.0 and gap < start_gap - 1e-6:
                cost += BLOCKED
            elif gap < clearance:
                cost += 3.0 * (1.0 - max(gap, 0.0) / clearance) ** 2
        if cost < best_cost:
            best_cost = cost
            best_heading = heading
            best_clear = worst
    return best_heading, best_clear


def approach_direction_reference(
    bx: float,
    by: float,
    base: float,
    back: float,
    limit: float,
    obstacles: npt.NDArray[np.float64],
    half_length: float,
    half_width: float,
    margin: float,
) -> tuple[float, float]:
    """The unit direction to drive a ball at (bx, by) in: ``base`` or the nearest turn of it
    (up to 90 degrees) whose spot ``back`` behind the ball is ``limit`` from every obstacle and
    ``margin`` inside the walls; ``base`` itself when none is.
    """
    for k in range(11):
        step = (k + 1) // 2
        turn = (1.0 if k % 2 == 1 else -1.0) * step * 0.3
        ux, uy = math.cos(base + turn), math.sin(base + turn)
        ax, ay = bx - ux * back, by - uy * back
        if abs(ax) > half_length - margin or abs(ay) > half_width - margin:
            continue
        free = True
        for i in range(obstacles.shape[0]):
            dx, dy = ax - obstacles[i, 0], ay - obstacles[i, 1]
            if dx * dx + dy * dy < limit * limit:
                free = False
                break
        if free:
            return ux, uy
    return math.cos(base), math.sin(base)


approach_direction = cast(
    Callable[..., tuple[float, float]],
    numba.njit(cache=True, nogil=True)(approach_direction_reference),
)

choose_heading = cast(
    Callable[..., tuple[float, float]],
    numba.njit(cache=True, nogil=True)(choose_heading_reference),
)
