"""What the match loop asks of its frame source and of a simulated world, so it never touches
the simulator's types.

Every source (``server.console.sources``) is a ``LoopSource``; the simulator's
(``server.console.sim_source.SimSource``) is also the ``SimControls``, and league vision's
(``server.league.source.LeagueSource``) the ``LeagueControls``. With a camera there is no such
world and the loop holds None. Every method runs in the loop's thread.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from server.console.ticks import SimStatus
from server.vision.pipeline import VisionResult
from server.vision.sources import CapturedFrame
from server.vision.tracking import Tracker
from server.world import Plan, WorldState


class LoopSource(Protocol):
    paced: bool
    """True: the loop ticks at its own rate (files, the simulator); False: ``read`` waits for
    the device's next frame (a camera)."""
    name: str

    def read(self) -> CapturedFrame | None:
        """The next frame (None: the source has ended); an error frame has no image."""
        ...

    def close(self) -> None: ...


class SimControls(Protocol):
    on_restart: Callable[[], None] | None
    """Called when the referee restarts play (kick-off, free ball): the planner forgets."""

    @property
    def holding(self) -> bool:
        """The referee has stopped play for a restart: the robots must stand still."""
        ...

    def truth(self) -> WorldState: ...

    def pause(self) -> None: ...

    def resume(self) -> None: ...

    def reset(self, seed: int | None = None) -> None:
        """A fresh match from kick-off (``seed`` None: the same seed as before)."""
        ...

    def set_opponents(self, preset: str) -> None:
        """A new match against ``preset``; ValueError names an unknown one."""
        ...

    def set_speed(self, speed: float) -> None:
        """Times real time; ValueError out of bounds."""
        ...

    def set_failure(self, robot_id: int, failed: bool) -> None:
        """Robot ``robot_id`` stops obeying (or obeys again); ValueError for no such robot."""
        ...

    def take_events(self) -> list[tuple[str, str]]:
        """The referee's events (kind, detail) since the last call."""
        ...

    def name_keeper(self, plan: Plan) -> None:
        """Tell the referee which robot keeps goal (the plan's live goalie): the one robot the
        goal area lets in, which changes when reallocation replaces a failed goalie."""
        ...

    def status(self) -> SimStatus: ...


class LeagueControls(Protocol):
    """A source whose world arrives already seen, with a referee's word on the match (league
    vision and the game controller: ``server.league.source.LeagueSource``)."""

    @property
    def tracker(self) -> Tracker:
        """The tracks the source keeps (the loop reads and resets them like its own)."""
        ...

    @property
    def halted(self) -> bool:
        """The referee stops every robot (HALT, a timeout)."""
        ...

    def see(self) -> VisionResult:
        """The world after what came since the last call."""
        ...

    def restrain(self, plan: Plan, world: WorldState) -> Plan:
        """The plan as the referee allows it (STOP: clear of the ball, no kicks)."""
        ...

    def take_events(self) -> list[tuple[str, str]]:
        """The referee's changes (kind, detail) since the last call."""
        ...


class WorldOut(Protocol):
    """Somewhere each tick's world goes besides the robots (``--ssl-out``)."""

    def send(self, world: WorldState, t_capture_ns: int) -> None: ...

    def close(self) -> None: ...
