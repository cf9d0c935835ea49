"""Who changed which weight, and when: the dashboard's change log (newest last, bounded)."""

from __future__ import annotations

from collections import deque

from server.console.ticks import ParamChange
from server.maps.params import PARAM_SPECS, Params

PARAM_LOG_KEPT = 200


class ParamLog:
    def __init__(self, kept: int = PARAM_LOG_KEPT) -> None:
        self.entries: deque[ParamChange] = deque(maxlen=kept)
        self.rev = 0
        """Rises with every logged change, so a viewer can ask for what came since."""

    def add(self, old: Params, new: Params, t_ns: int, by: str) -> None:
        """Log the weights that really changed from ``old`` to ``new`` (none: nothing logged)."""
        diff = {
            spec.name: (float(getattr(old, spec.name)), float(getattr(new, spec.name)))
            for spec in PARAM_SPECS
            if getattr(old, spec.name) != getattr(new, spec.name)
        }
        if diff:
            self.rev += 1
            self.entries.append(ParamChange(self.rev, t_ns, by, diff))
