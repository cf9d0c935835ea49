"""Numba kernels behind ``server.maps.fast``: the working fields' sums and choices, cell by cell.

Every total is built with the same float operations, in the same order, as the numpy reference
in ``server.maps.fields`` and ``server.maps.elements``, and every choice takes the same first
best free cell, so the values and the targets agree bit for bit. The element kernels (regions,
shadows, the running maximum) are in ``server.maps.kernels_elements``.

The "go to" robots are planned in turn (``server.maps.team`` is the reference): a robot already
handed a target this frame counts there, and a cell whose target is nearer than the spacing to a
handed-out target is not chosen.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import numpy.typing as npt

from server.maps.kernel_args import (
    C_AREA_DEPTH,
    C_AREA_HALF_WIDTH,
    C_HALF_LENGTH,
    C_MARK,
    C_SPACING,
    W_ATTACK_DISH,
    W_ATTACK_ROBOT_HEIGHT,
    W_ATTACK_ROBOT_RADIUS,
    W_CLEAR_PATH_HEIGHT,
    W_CLEAR_PATH_RADIUS,
    W_DEFEND_DISH,
    W_DEFEND_HOME_HEIGHT,
    W_DEFEND_HOME_RADIUS,
    W_DEFEND_OPPONENT_HEIGHT,
    W_DEFEND_OPPONENT_RADIUS,
    W_KICK_CONTINUATION_GAIN,
    W_KICK_DISH,
    W_KICK_OPPONENT_HEIGHT,
    W_KICK_OPPONENT_RADIUS,
)
from server.maps.kernels_elements import (
    F64,
    I64,
    Bools,
    add_cone,
    add_disc,
    clear_disc,
    cones,
    disc_cells,
    disc_set,
    running_max,
    shadow,
    stamp_disc,
)


@nb.njit(cache=True)
def keep_out(x: float, y: float, c: F64) -> tuple[float, float]:
    """``fields.keep_out_of_goal_area``: a target in the home goal area moves to its front."""
    area_x = -c[C_HALF_LENGTH] + c[C_AREA_DEPTH]
    if x < area_x and abs(y) < c[C_AREA_HALF_WIDTH]:
        return area_x, y
    return x, y


@nb.njit(cache=True)
def intercept(x: float, y: float, c: F64) -> tuple[float, float]:
    """``fields.intercept_towards_home_goal``: the mark, towards the home goal centre."""
    dx, dy = -c[C_HALF_LENGTH] - x, 0.0 - y
    distance = math.sqrt(dx * dx + dy * dy)
    step = min(c[C_MARK], distance)
    if distance > 0:
        x, y = x + dx / distance * step, y + dy / distance * step
    return keep_out(x, y, c)


@nb.njit(cache=True)
def cell_target(x: float, y: float, attack: bool, c: F64) -> tuple[float, float]:
    return keep_out(x, y, c) if attack else intercept(x, y, c)


@nb.njit(cache=True)
def _free(x: float, y: float, taken: F64, n_taken: int, c: F64) -> bool:
    spacing2 = c[C_SPACING] * c[C_SPACING]
    for t in range(n_taken):
        dx = x - taken[t, 0]
        dy = y - taken[t, 1]
        if dx * dx + dy * dy < spacing2:
            return False
    return True


@nb.njit(cache=True)
def kick_to(xs: F64, ys: F64, grid: F64, base: F64, opponents: F64, bx: float, by: float,
            fiy: int, fix: int, w: F64, totals: F64, keep: bool) -> tuple[int, int]:  # fmt: skip
    """Algorithm 2's lowest cell: base + opponent regions, high value continuation of the
    regions from the ball, then the dish at the ball."""
    ny, nx = base.shape
    values, boxes = cones(
        xs, ys, grid, opponents, 0, opponents.shape[0],
        w[W_KICK_OPPONENT_HEIGHT], w[W_KICK_OPPONENT_RADIUS],
    )  # fmt: skip
    regions = np.zeros((ny, nx))
    for j in range(opponents.shape[0]):
        add_cone(regions, values, boxes, j)
    running = running_max(regions, fiy, fix)
    gain, dish = w[W_KICK_CONTINUATION_GAIN], w[W_KICK_DISH]
    best, best_iy, best_ix = math.inf, 0, 0
    for iy in range(ny):
        dy = ys[iy] - by
        for ix in range(nx):
            dx = xs[ix] - bx
            so_far = base[iy, ix] + regions[iy, ix]
            total = (so_far + gain * running[iy, ix]) + dish * (dx * dx + dy * dy)
            if keep:
                totals[0, iy, ix] = total
            if total < best:
                best, best_iy, best_ix = total, iy, ix
    return best_iy, best_ix


@nb.njit(cache=True)
def _add_others(regions: F64, values: F64, spans: I64, rows: I64, n: int, skip: int) -> None:
    """Every disc of the set but ``skip``'s, in world order (home robots, then opponents)."""
    for j in range(n):
        if j != skip:
            add_disc(regions, values, spans, rows, j)


@nb.njit(cache=True)
def _clear(regions: F64, spans: I64, rows: I64, n: int, skip: int) -> None:
    """Zero what ``_add_others`` added, disc by disc; all at once when the discs cover the grid
    (a memset beats clearing overlapping discs)."""
    covered = 0
    for j in range(n):
        if j != skip:
            covered += disc_cells(spans, rows, j)
    if covered >= regions.size:
        regions[:] = 0.0
        return
    for j in range(n):
        if j != skip:
            clear_disc(regions, spans, rows, j)


@nb.njit(cache=True)
def _attack_total(field: F64, fixed: F64, regions: F64, mask: F64, count: npt.NDArray[np.int32],
                  own_shadow: Bools, path_height: float, xs: F64, ys: F64, fx: float, fy: float,
                  dish: float) -> None:  # fmt: skip
    """Algorithm 3's sum for one focal robot, every cell, in the reference's order: base, the
    other robots' regions, the position mask, clear path (a cell hidden by any occluder but the
    robot itself), the dish. A pass of its own, apart from the choice, so it vectorises."""
    ny, nx = field.shape
    for iy in range(ny):
        dy = ys[iy] - fy
        dy2 = dy * dy
        row, fixed_row, region_row = field[iy], fixed[iy], regions[iy]
        mask_row, count_row, shadow_row = mask[iy], count[iy], own_shadow[iy]
        for ix in range(nx):
            dx = xs[ix] - fx
            total = (fixed_row[ix] + region_row[ix]) + mask_row[ix]
            hidden = count_row[ix] - shadow_row[ix]
            total = total + (path_height if hidden > 0 else 0.0)
            row[ix] = total + dish * (dx * dx + dy2)


@nb.njit(cache=True)
def _defend_total(field: F64, fixed: F64, regions: F64, xs: F64, ys: F64, fx: float, fy: float,
                  dish: float) -> None:  # fmt: skip
    """Algorithm 4's sum for one focal robot: base and the opponents' regions (``fixed``), the
    other home robots' negative regions, the negative dish; in the reference's order."""
    ny, nx = field.shape
    for iy in range(ny):
        dy = ys[iy] - fy
        dy2 = dy * dy
        row, fixed_row, region_row = field[iy], fixed[iy], regions[iy]
        for ix in range(nx):
            dx = xs[ix] - fx
            row[ix] = (fixed_row[ix] + region_row[ix]) + dish * (dx * dx + dy2)


@nb.njit(cache=True)
def goto_cells(xs: F64, ys: F64, grid: F64, base: F64, masks: F64, points: F64, n_home: int,
               focal: I64, roles: I64, bx: float, by: float, kicker_at: int, attack: bool,
               placed: F64, is_placed: Bools, taken: F64, n_taken: int, w: F64, c: F64,
               cells: I64, targets: F64, totals: F64, keep: bool) -> None:  # fmt: skip
    """Algorithm 3 (attack: lowest cell) or 4 (defence: highest) for each focal robot in turn,
    into rows 1.. of ``cells`` and ``targets``. ``placed``/``is_placed`` (home robots) and
    ``taken`` (the first ``n_taken`` rows) are what was handed out before; each choice adds to
    them. A home robot's region is at its handed-out target once it has one, so the disc set
    holds one region per robot, moved when the robot is placed."""
    ny, nx = base.shape
    n = points.shape[0]
    if attack:
        height, radius = w[W_ATTACK_ROBOT_HEIGHT], w[W_ATTACK_ROBOT_RADIUS]
        n_discs = n
        shadows = np.zeros((n, ny, nx), dtype=np.bool_)
        count = np.zeros((ny, nx), dtype=np.int32)
        for j in range(n):
            if j == kicker_at:
                # The kicker is no occluder for support robots' clear path (docs/planner.md);
                # it is never a focal robot, so its shadow is not needed at all.
                continue
            shadow(shadows, j, count, xs, ys, grid, bx, by, points[j, 0], points[j, 1],
                   w[W_CLEAR_PATH_RADIUS])  # fmt: skip
        fixed = base
        dish = w[W_ATTACK_DISH]
    else:
        height, radius = w[W_DEFEND_HOME_HEIGHT], w[W_DEFEND_HOME_RADIUS]
        n_discs = n_home
        opponent_radius = w[W_DEFEND_OPPONENT_RADIUS]
        o_values, o_spans, o_rows = disc_set(xs, ys, grid, n - n_home, opponent_radius)
        fixed = base.copy()
        for j in range(n - n_home):
            ox, oy = points[n_home + j, 0], points[n_home + j, 1]
            stamp_disc(o_values, o_spans, o_rows, j, xs, ys, grid, ox, oy,
                       w[W_DEFEND_OPPONENT_HEIGHT], opponent_radius)  # fmt: skip
        if n > n_home:
            # base + (the opponents' regions summed in order), as the reference adds them
            opponent_regions = np.zeros((ny, nx))
            for j in range(n - n_home):
                add_disc(opponent_regions, o_values, o_spans, o_rows, j)
            for iy in range(ny):
                for ix in range(nx):
                    fixed[iy, ix] = base[iy, ix] + opponent_regions[iy, ix]
        shadows = np.zeros((1, 1, 1), dtype=np.bool_)
        count = np.zeros((1, 1), dtype=np.int32)
        dish = w[W_DEFEND_DISH]
    values, spans, rows = disc_set(xs, ys, grid, n_discs, radius)
    for j in range(n_discs):
        at = placed if j < n_home and is_placed[j] else points
        stamp_disc(values, spans, rows, j, xs, ys, grid, at[j, 0], at[j, 1], height, radius)
    regions = np.zeros((ny, nx))
    field = np.empty((ny, nx))
    path_height = w[W_CLEAR_PATH_HEIGHT]
    sign = 1.0 if attack else -1.0  # attack takes the lowest cell, defence the highest
    for f in range(focal.shape[0]):
        i = focal[f]
        _add_others(regions, values, spans, rows, n_discs, i)
        role = roles[f]
        fx, fy = points[i, 0], points[i, 1]
        if attack:
            _attack_total(field, fixed, regions, masks[role], count, shadows[i], path_height,
                          xs, ys, fx, fy, dish)  # fmt: skip
        else:
            _defend_total(field, fixed, regions, xs, ys, fx, fy, dish)
        if keep:
            totals[f + 1] = field
        best, best_iy, best_ix = math.inf, -1, -1
        any_best, any_iy, any_ix = math.inf, 0, 0
        for iy in range(ny):
            for ix in range(nx):
                score = sign * field[iy, ix]
                if score < any_best:
                    any_best, any_iy, any_ix = score, iy, ix
                if score < best:
                    tx, ty = cell_target(xs[ix], ys[iy], attack, c)
                    if _free(tx, ty, taken, n_taken, c):
                        best, best_iy, best_ix = score, iy, ix
        if best_iy < 0:
            best_iy, best_ix = any_iy, any_ix
        cells[f + 1, 0], cells[f + 1, 1] = best_iy, best_ix
        tx, ty = cell_target(xs[best_ix], ys[best_iy], attack, c)
        targets[f + 1, 0], targets[f + 1, 1] = tx, ty
        placed[i, 0], placed[i, 1] = tx, ty
        taken[n_taken, 0], taken[n_taken, 1] = tx, ty
        n_taken += 1
        if f + 1 == focal.shape[0]:
            is_placed[i] = True
            break  # the last robot: no one is left to see its region at its target
        _clear(regions, spans, rows, n_discs, i)
        is_placed[i] = True
        stamp_disc(values, spans, rows, i, xs, ys, grid, tx, ty, height, radius)


@nb.njit(cache=True)
def plan_cells(xs: F64, ys: F64, grid: F64, base: F64, masks: F64, points: F64, n_home: int,
               focal: I64, roles: I64, bx: float, by: float, fiy: int, fix: int, kicker_at: int,
               attack: bool, placed: F64, is_placed: Bools, taken: F64, n_taken: int, w: F64,
               c: F64, totals: F64, keep: bool) -> tuple[I64, F64]:  # fmt: skip
    """Row 0: the kick-to cell (with a kicker); row 1 + f: focal robot f's attack or defend cell
    and its target. With ``keep``, each working field's total also goes to ``totals`` (one grid
    per row). ``placed``, ``is_placed`` and ``taken`` are updated in place."""
    cells = np.zeros((focal.shape[0] + 1, 2), dtype=np.int64)
    targets = np.zeros((focal.shape[0] + 1, 2))
    if kicker_at >= 0:
        cells[0, 0], cells[0, 1] = kick_to(
            xs, ys, grid, base, points[n_home:], bx, by, fiy, fix, w, totals, keep
        )
        targets[0, 0], targets[0, 1] = xs[cells[0, 1]], ys[cells[0, 0]]
    if focal.shape[0] > 0:
        goto_cells(
            xs, ys, grid, base, masks, points, n_home, focal, roles, bx, by, kicker_at, attack,
            placed, is_placed, taken, n_taken, w, c, cells, targets, totals, keep,
        )  # fmt: skip
    return cells, targets
