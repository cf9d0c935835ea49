"""The 3D view: viser's own server (127.0.0.1, another port) showing a working field as a height
surface (the paper's figure-2 "ramp") with the robots and ball standing on it, and the planner's
weights as read-only sliders.

It is read-only because viser's server has no notion of a token: any process, or any page its
Origin check lets through, could send a slider message. So nothing a viser client sends reaches
the match; weights change only through the dashboard and ``PUT /api/params`` (token required).
A viser client's message can still move a slider's knob (viser applies any GUI update); the next
refresh puts every slider back to the loop's weights. Its WebSocket checks Origin like
``/ws/live`` (``security.origin_ok``): a foreign page is closed (1008) before it is sent anything.

It is a viewer of the live stream like the dashboard: it listens to the broadcaster's ticks and
draws the field the loop inspected for it (only while a browser has the view open)."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import numpy.typing as npt
import viser
from websockets.asyncio.server import ServerConnection

from server.console.runtime import Console
from server.console.security import origin_ok
from server.console.ticks import Tick
from server.field import FieldSpec
from server.maps.inspect import parse_field_key, select_grid
from server.maps.params import PARAM_GROUPS, PARAM_SPECS
from server.world import Role, WorldState

REFRESH_S = 0.1
"""The scene follows the match at 10 Hz (the newest tick each time): smooth enough to watch,
cheap for the loop's machine."""
SURFACE_HEIGHT_M = 0.6
"""A field's range drawn as this many metres of height (the field is 2.74 m long)."""
ROBOT_RADIUS_M = 0.075
BALL_RADIUS_M = 0.0214


def surface_faces(ny: int, nx: int) -> npt.NDArray[np.int32]:
    """Two triangles per square of cell centres, vertices numbered row-major [iy, ix]."""
    iy, ix = np.meshgrid(np.arange(ny - 1), np.arange(nx - 1), indexing="ij")
    a = (iy * nx + ix).ravel()
    b, c, d = a + 1, a + nx, a + nx + 1
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int32)


def surface_vertices(
    spec: FieldSpec, grid: npt.NDArray[np.floating[Any]]
) -> npt.NDArray[np.float32]:
    """Cell centres in metres, height scaled so the field's range spans SURFACE_HEIGHT_M."""
    xs = -spec.half_length_m + (np.arange(spec.nx) + 0.5) * spec.cell_w_m
    ys = -spec.half_width_m + (np.arange(spec.ny) + 0.5) * spec.cell_h_m
    gx, gy = np.meshgrid(xs, ys)
    lo, hi = float(np.min(grid)), float(np.max(grid))
    z = (grid - lo) / (hi - lo) * SURFACE_HEIGHT_M if hi > lo else np.zeros_like(grid)
    return np.stack([gx.ravel(), gy.ravel(), np.asarray(z).ravel()], 1).astype(np.float32)


class ViserView:
    """viser's server and a refresh thread; ``close`` stops both (idempotent)."""

    def __init__(self, console: Console, port: int) -> None:
        self.console = console
        self.server = viser.ViserServer(
            host="127.0.0.1", port=port, label="MAPS Console 3D", verbose=False
        )
        self.url = f"http://127.0.0.1:{self.server.get_port()}"
        self.refused_origins = 0
        # viser offers no hook on the handshake; its transport's connect callbacks run after it,
        # before anything is sent (viser 1.1, pinned). Clients that came before the hook was in
        # place are dropped so they reconnect through it.
        self._transport = self.server._websock_server
        self._transport.on_client_connect(self._check_origin)
        self._transport.disconnect_all_clients()
        # No HDRI: the default environment map would be fetched from the internet.
        self.server.scene.configure_environment_map(hdri=None)
        self.server.scene.set_up_direction("+z")
        self.server.scene.add_light_ambient("/lights/ambient", intensity=0.9)
        self.server.scene.add_light_directional("/lights/sun", intensity=1.6, position=(1, -1, 3))
        self.server.initial_camera.position = (0.0, -2.6, 2.2)
        self.server.initial_camera.look_at = (0.0, 0.0, 0.0)
        self._stop = threading.Event()
        self._tick: Tick | None = None
        self._seen_seq = -1
        # Any: mypy reads viser's value setter (defined under its getter's hook) as read-only.
        self._sliders: dict[str, Any] = {}
        self._build_gui()
        self._faces: npt.NDArray[np.int32] | None = None
        self._nodes: dict[str, Any] = {}
        self._listener = console.hub.listen(self._on_tick)
        self._thread = threading.Thread(target=self._run, name="viser view", daemon=True)
        self._thread.start()

    # --- GUI --------------------------------------------------------------------------------

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown("**MAPS Console**: the selected working field as a height surface.")
        self.field_choice = gui.add_dropdown(
            "field", self._field_options(), initial_value="kick_to", hint="the surface shown"
        )
        self.status = gui.add_markdown("waiting for the first tick")
        params = self.console.loop.params
        for group in PARAM_GROUPS:
            with gui.add_folder(group, expand_by_default=group == "base"):
                for spec in (s for s in PARAM_SPECS if s.group == group):
                    slider = gui.add_slider(
                        spec.name,
                        min=spec.min,
                        max=spec.max,
                        step=spec.step,
                        initial_value=float(getattr(params, spec.name)),
                        hint=f"{spec.help} [{spec.unit or 'no unit'}; default {spec.default:g}]"
                        " (read-only here: change it on the dashboard)",
                        disabled=True,
                    )
                    self._sliders[spec.name] = slider

    def _field_options(self) -> list[str]:
        tick = self._tick
        ids = [] if tick is None else [r.id for r in tick.world.home if r.role is not Role.GOALIE]
        options = ["kick_to", "action_selection"]
        for kind in ("attack_goto", "defend_goto"):
            options += [f"{kind}/{i}" for i in ids]
        return options

    async def _check_origin(self, client: viser.infra.WebsockClientConnection) -> None:
        """Close a connection from a foreign page (1008) before the scene is sent to it."""
        connection: ServerConnection | None = self._transport._live_connections.get(
            client.client_id
        )
        if connection is None or connection.request is None:
            return
        origin = connection.request.headers.get("Origin")
        allowed = self.console.settings.allowed_origins
        if not origin_ok(origin, self.server.get_port(), allowed):
            self.refused_origins += 1
            await connection.close(1008, "origin not allowed")

    # --- the scene ---------------------------------------------------------------------------

    def _on_tick(self, tick: Tick) -> None:
        self._tick = tick  # the loop's thread: hand it on, latest wins

    def _run(self) -> None:
        while not self._stop.wait(REFRESH_S):
            try:
                self.refresh()
            except Exception as error:  # a bad frame must not end the view
                self.status.content = f"3D view error: {type(error).__name__}: {error}"

    def refresh(self) -> None:
        """Draw the newest tick (if there is a new one) and ask for the field now chosen."""
        tick = self._tick
        key = parse_field_key(self.field_choice.value)
        # Inspecting fields costs the loop; ask only while someone watches.
        self._listener.want((str(key),) if self.server.get_clients() else ())
        if tick is None or tick.seq == self._seen_seq:
            return
        self._seen_seq = tick.seq
        # Every refresh, not only on a change of weights: a knob a viser client moved goes back.
        for name, slider in self._sliders.items():
            value = float(getattr(tick.params, name))
            if slider.value != value:
                slider.value = value
            if not slider.disabled:
                slider.disabled = True
        options = self._field_options()
        if tuple(options) != tuple(self.field_choice.options):
            self.field_choice.options = options
        grid = None if tick.fields is None else select_grid(tick.fields, key)
        self._draw(tick.world, grid)
        self.status.content = f"tick {tick.seq}, {tick.state.value}, field `{key}`"

    def _draw(self, world: WorldState, grid: npt.NDArray[np.floating[Any]] | None) -> None:
        spec = world.field
        scene = self.server.scene
        heights: npt.NDArray[np.float32] | None = None
        if grid is not None:
            if self._faces is None or len(self._faces) != 2 * (spec.ny - 1) * (spec.nx - 1):
                self._faces = surface_faces(spec.ny, spec.nx)
            vertices = surface_vertices(spec, grid)
            heights = vertices[:, 2].reshape(spec.ny, spec.nx)
            scene.add_mesh_simple(
                "/field/surface",
                vertices,
                self._faces,
                color=(60, 170, 90),
                flat_shading=True,
                side="double",
            )
            scene.add_mesh_simple(
                "/field/wire",
                vertices,
                self._faces,
                color=(200, 255, 200),
                wireframe=True,
                opacity=0.35,
            )

        def z_at(x_m: float, y_m: float) -> float:
            if heights is None:
                return 0.0
            iy, ix = spec.cell_of(x_m, y_m)
            return float(heights[iy, ix])

        # Handles are made once and moved after: re-adding a node each refresh makes it flicker.
        for robot in world.home:
            at = (robot.x_m, robot.y_m, z_at(robot.x_m, robot.y_m) + 0.075)
            self._place(f"/robots/home/{robot.id}", at, (240, 210, 0), str(robot.id))
        for i, opp in enumerate(world.opponents):
            self._place(
                f"/robots/opponents/{i}",
                (opp.x_m, opp.y_m, z_at(opp.x_m, opp.y_m) + 0.075),
                (30, 90, 230),
                None,
            )
        ball = world.ball
        if ball is not None:
            at = (ball.x_m, ball.y_m, z_at(ball.x_m, ball.y_m) + BALL_RADIUS_M * 1.5)
            handle = self._nodes.get("/ball")
            if handle is None:
                handle = scene.add_icosphere(
                    "/ball", radius=BALL_RADIUS_M * 1.5, color=(255, 120, 0), position=at
                )
                self._nodes["/ball"] = handle
            handle.position = at

    def _place(
        self,
        name: str,
        at: tuple[float, float, float],
        colour: tuple[int, int, int],
        label: str | None,
    ) -> None:
        handle = self._nodes.get(name)
        if handle is None:
            handle = self.server.scene.add_cylinder(
                name, radius=ROBOT_RADIUS_M, height=0.15, color=colour, position=at
            )
            if label is not None:
                self.server.scene.add_label(f"{name}/id", label, position=(0.0, 0.0, 0.1))
            self._nodes[name] = handle
        handle.position = at

    def close(self) -> None:
        self.console.hub.unlisten(self._listener)
        self._stop.set()
        self._thread.join(2.0)
        self.server.stop()
