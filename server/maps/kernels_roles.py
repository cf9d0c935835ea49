"""Reallocation's "are the held roles still best?" check in numba, for the fast path.

The same loop, in the same float operations, as ``server.maps.roles._held_is_unique_optimum``
(the reference's, which a one-shot plan runs without loading numba), so both answer alike;
tests/maps/test_roles_check.py proves it on random matrices.
"""

from __future__ import annotations

import math

import numba as nb

from server.maps.kernels_elements import F64


@nb.njit(cache=True)
def held_is_unique_optimum(cost: F64, strict_m: float) -> bool:
    n = cost.shape[0]
    d = cost.copy()
    for i in range(n):
        for j in range(n):
            d[i, j] = math.inf if i == j else cost[i, j] - cost[i, i]
    for k in range(n):
        for i in range(n):
            dik = d[i, k]
            if dik == math.inf:
                continue
            for j in range(n):
                through = dik + d[k, j]
                if through < d[i, j]:  # noqa: PLR1730 (the reference's loop, step for step)
                    d[i, j] = through
    for i in range(n):  # noqa: SIM110 (a plain loop: numba compiles it without a generator)
        if not d[i, i] > strict_m:
            return False
    return True
