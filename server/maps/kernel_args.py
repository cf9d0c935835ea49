"""The fast path's two argument arrays, by name: the working fields' weights (``W_*``) and
Algorithm 1's thresholds and field geometry (``C_*``).

numba kernels take plain float arrays; the names here are the only place an index is given a
meaning, and ``kernel_arrays`` is the only place the arrays are filled. The kernels import the
indices (numba reads them as compile-time constants, so naming costs nothing).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from server.field import FieldSpec
from server.maps.goalie import APPROACHING_SPEED_MPS, ROBOT_HALF_WIDTH_M
from server.maps.params import Params

F64 = npt.NDArray[np.float64]

# Weights of the working fields (Algorithms 2-4), signed as the fields add them.
(
    W_KICK_OPPONENT_HEIGHT,
    W_KICK_OPPONENT_RADIUS,
    W_KICK_CONTINUATION_GAIN,
    W_KICK_DISH,
    W_KICK_SLOPE,
    W_KICK_BEHIND_GAIN,
    W_KICK_SHORT_HEIGHT,
    W_KICK_SHORT_RADIUS,
    W_KICK_BACK,
    W_ATTACK_ROBOT_HEIGHT,
    W_ATTACK_ROBOT_RADIUS,
    W_CLEAR_PATH_HEIGHT,
    W_CLEAR_PATH_RADIUS,
    W_ATTACK_DISH,
    W_DEFEND_OPPONENT_HEIGHT,
    W_DEFEND_OPPONENT_RADIUS,
    W_DEFEND_HOME_HEIGHT,  # negative: Algorithm 4's "large negative" region
    W_DEFEND_HOME_RADIUS,
    W_DEFEND_DISH,  # negative: "the negative distance from current position"
    W_COUNT,
) = range(20)

# Algorithm 1's thresholds and the field's geometry.
(
    C_KICKER_HYSTERESIS,
    C_GAIN,
    C_LOSE,
    C_AREA_DEPTH,
    C_AREA_HALF_WIDTH,
    C_MARK,
    C_GOALIE_DEPTH,
    C_HALF_LENGTH,
    C_HALF_WIDTH,
    C_GOAL_REACH,
    C_APPROACHING,
    C_SPACING,
    C_COUNT,
) = range(13)


def kernel_arrays(spec: FieldSpec, params: Params) -> tuple[F64, F64]:
    """The weights and the control arrays for one field and parameter set."""
    w = np.zeros(W_COUNT, dtype=np.float64)
    w[W_KICK_OPPONENT_HEIGHT] = params.kick_opponent_height
    w[W_KICK_OPPONENT_RADIUS] = params.kick_opponent_radius_m
    w[W_KICK_CONTINUATION_GAIN] = params.kick_continuation_gain
    w[W_KICK_DISH] = params.kick_dish_per_m2
    w[W_KICK_SLOPE] = params.kick_dish_slope_per_m
    w[W_KICK_BEHIND_GAIN] = params.kick_behind_gain
    w[W_KICK_BACK] = params.kick_back_height
    w[W_KICK_SHORT_HEIGHT] = params.kick_short_height
    w[W_KICK_SHORT_RADIUS] = params.kick_short_radius_m
    w[W_ATTACK_ROBOT_HEIGHT] = params.attack_robot_height
    w[W_ATTACK_ROBOT_RADIUS] = params.attack_robot_radius_m
    w[W_CLEAR_PATH_HEIGHT] = params.clear_path_height
    w[W_CLEAR_PATH_RADIUS] = params.clear_path_radius_m
    w[W_ATTACK_DISH] = params.attack_dish_per_m2
    w[W_DEFEND_OPPONENT_HEIGHT] = params.defend_opponent_height
    w[W_DEFEND_OPPONENT_RADIUS] = params.defend_opponent_radius_m
    w[W_DEFEND_HOME_HEIGHT] = -params.defend_home_height
    w[W_DEFEND_HOME_RADIUS] = params.defend_home_radius_m
    w[W_DEFEND_DISH] = -params.defend_dish_per_m2
    c = np.zeros(C_COUNT, dtype=np.float64)
    c[C_KICKER_HYSTERESIS] = params.kicker_hysteresis_m
    c[C_GAIN] = params.control_gain_margin_m
    c[C_LOSE] = params.control_lose_margin_m
    c[C_AREA_DEPTH] = params.goal_area_depth_m
    c[C_AREA_HALF_WIDTH] = params.goal_area_half_width_m
    c[C_MARK] = params.mark_distance_m
    c[C_GOALIE_DEPTH] = params.goalie_depth_m
    c[C_HALF_LENGTH] = spec.half_length_m
    c[C_HALF_WIDTH] = spec.half_width_m
    c[C_GOAL_REACH] = max(spec.goal_width_m / 2.0 - ROBOT_HALF_WIDTH_M, 0.0)
    c[C_APPROACHING] = APPROACHING_SPEED_MPS
    c[C_SPACING] = params.target_spacing_m
    return w, c
