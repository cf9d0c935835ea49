"""Scripted test scenes for vision: truth worlds over time, rendered by the simulator's camera.

Home robots run on two concentric circles in opposite directions (the inner pair passes the
outer three side by side, 18 cm centre to centre); opponents run a figure-eight (paths
crossing); the ball shuttles fast along the centre line between the two groups.
"""

from __future__ import annotations

import math

import numpy as np

from server.world import Ball, HomeRobot, Opponent, Role, WorldState

HOME_CENTRE = (-0.72, 0.0)
OUTER_R, INNER_R = 0.50, 0.32
OUTER_W, INNER_W = 2.0, -2.5  # rad/s: about 1.0 and 0.8 m/s, opposite ways
EIGHT_CENTRE_X, EIGHT_A, EIGHT_B, EIGHT_W = 0.72, 0.50, 1.10, 1.0
BALL_SPEED_MPS, BALL_HALF_TRAVEL_M = 3.0, 0.66
ROLES = (Role.GOALIE, Role.DEFENDER, Role.LEFT_WING, Role.RIGHT_WING, Role.CENTRE)


def _home_pose(i: int, t_s: float) -> tuple[float, float, float]:
    if i < 3:
        r, w, phase = OUTER_R, OUTER_W, 2.0 * math.pi * i / 3.0
    else:
        r, w, phase = INNER_R, INNER_W, math.pi * (i - 3) + 0.4
    a = phase + w * t_s
    x = HOME_CENTRE[0] + r * math.cos(a)
    y = HOME_CENTRE[1] + r * math.sin(a)
    tangent = a + math.copysign(math.pi / 2.0, w)
    theta = tangent + 0.4 * math.sin(1.3 * t_s + i)  # robots do not always face their way
    return x, y, math.remainder(theta, 2.0 * math.pi)


def _opponent_xy(k: int, t_s: float) -> tuple[float, float]:
    phi = 2.0 * math.pi * k / 5.0 + EIGHT_W * t_s
    return (
        EIGHT_CENTRE_X + EIGHT_A * math.sin(phi),
        EIGHT_B * math.sin(phi) * math.cos(phi),
    )


def _ball_xy(t_s: float) -> tuple[float, float]:
    travel = 4.0 * BALL_HALF_TRAVEL_M
    s = (BALL_SPEED_MPS * t_s) % travel  # a triangle wave: bounces off the touch lines
    y = s - BALL_HALF_TRAVEL_M if s < travel / 2 else 3 * BALL_HALF_TRAVEL_M - s
    return 0.05 * math.sin(0.7 * t_s), y


def _velocity(fn, t_s: float) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    h = 1e-4
    (x0, y0), (x1, y1) = fn(t_s - h)[:2], fn(t_s + h)[:2]
    return (x1 - x0) / (2 * h), (y1 - y0) / (2 * h)


def truth(t_s: float, *, speed: float = 1.0, ball: bool = True) -> WorldState:
    """The scene at time t_s; ``speed`` scales every motion (0.05: a slow restart)."""
    home = []
    for i in range(5):
        x, y, theta = _home_pose(i, speed * t_s)
        vx, vy = _velocity(lambda t, i=i: _home_pose(i, speed * t), t_s)
        home.append(HomeRobot(i, x, y, theta, ROLES[i], vx, vy))
    opponents = []
    for k in range(5):
        x, y = _opponent_xy(k, speed * t_s)
        vx, vy = _velocity(lambda t, k=k: _opponent_xy(k, speed * t), t_s)
        opponents.append(Opponent(x, y, vx, vy))
    the_ball = None
    if ball:
        bx, by = _ball_xy(speed * t_s)
        bvx, bvy = _velocity(lambda t: _ball_xy(speed * t), t_s)
        the_ball = Ball(bx, by, bvx, bvy)
    return WorldState(the_ball, tuple(home), tuple(opponents), t_ns=round(t_s * 1e9))


def close_quarters(rng: np.random.Generator) -> WorldState:
    """Ten robots packed at random (17 cm apart at least), the ball touching one of them."""
    pts: list[tuple[float, float]] = []
    while len(pts) < 10:
        p = (float(rng.uniform(-1.25, 1.25)), float(rng.uniform(-0.65, 0.65)))
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) >= 0.17 for q in pts):
            pts.append(p)
    touch = 0.075 + 0.02135 + 0.005
    ball = (0.0, 0.0)
    for _ in range(1000):
        k = int(rng.integers(10))
        a = float(rng.uniform(-math.pi, math.pi))
        ball = (pts[k][0] + touch * math.cos(a), pts[k][1] + touch * math.sin(a))
        inside = abs(ball[0]) < 1.33 and abs(ball[1]) < 0.73
        if inside and all(math.hypot(ball[0] - q[0], ball[1] - q[1]) >= touch - 1e-9 for q in pts):
            break
    home = tuple(
        HomeRobot(i, *pts[i], float(rng.uniform(-math.pi, math.pi)), ROLES[i]) for i in range(5)
    )
    return WorldState(Ball(*ball), home, tuple(Opponent(*pts[5 + i]) for i in range(5)))


def min_separation_m(t_s: float) -> float:
    """The smallest centre distance between any two robots at a time (for checking the scene)."""
    world = truth(t_s)
    pts = np.array([(r.x_m, r.y_m) for r in world.home] + [(o.x_m, o.y_m) for o in world.opponents])
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    return float(d[np.triu_indices(len(pts), 1)].min())
