"""The held-roles check that lets reallocation skip the solver: it says "held roles are best"
only when the solver would return them, and the numba kernel answers as the reference does."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import linear_sum_assignment

from server.maps.kernels_roles import held_is_unique_optimum
from server.maps.roles import STRICT_M, _held_is_unique_optimum


def _matrices() -> list[np.ndarray]:
    rng = np.random.default_rng(13)
    out = []
    for n in (1, 2, 3, 4, 5, 6):
        for _ in range(150):
            cost = rng.uniform(0.0, 3.0, (n, n))
            cost[np.diag_indices(n)] -= rng.choice([0.0, 0.5, 2.0])  # the held role's bonus
            if rng.random() < 0.3:  # ties: another assignment exactly as good
                i, j = rng.choice(n, 2) if n > 1 else (0, 0)
                cost[i, j] = cost[i, i] + cost[j, j] - cost[j, i] if i != j else cost[i, j]
            out.append(cost)
    return out


def test_held_is_best_exactly_when_it_beats_every_other_assignment() -> None:
    said_best = 0
    for cost in _matrices():
        n = cost.shape[0]
        held = float(np.trace(cost))
        others = [
            sum(cost[i, p[i]] for i in range(n))
            for p in itertools.permutations(range(n))
            if list(p) != list(range(n))
        ]
        strictly_best = all(total > held + 1e-7 for total in others)
        tied = any(total <= held for total in others)
        answer = _held_is_unique_optimum(cost.tolist())
        if strictly_best:
            assert answer
        if tied:
            assert not answer
        if answer:
            said_best += 1
            rows, columns = linear_sum_assignment(cost)
            assert columns.tolist() == list(range(n)) and rows.tolist() == list(range(n))
    assert said_best > 100  # the check does skip the solver, on the usual matrices


def test_the_kernel_answers_as_the_reference() -> None:
    for cost in _matrices():
        assert held_is_unique_optimum(cost, STRICT_M) == _held_is_unique_optimum(cost.tolist())
