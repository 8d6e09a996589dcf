"""The viser 3D view: UAVs at altitude, UGVs on the ground, trails, search map, threat volumes.

viser runs its own server thread; this class samples the runtime from the GCS's asyncio loop
and pushes changes through scene handles. The whole fleet is two batched nodes (one per marker
mesh: UAV dart, UGV wedge) updated atomically, all trails one line-segments node, the map one
textured plane. The default HDRI is switched off: software WebGL renders it at ~1 fps.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Any

import numpy as np
import viser

from gcs.config.world import ThreatZone
from gcs.domain.heading import heading_deg
from gcs.domain.state import LinkState, VehicleKind, VehicleState
from gcs.services.background import BackgroundLoop
from gcs.services.missions import Mission
from gcs.services.runtime import GcsRuntime
from gcs.views.colormap import colorize
from gcs.views.geometry import (
    dart_mesh,
    heading_quaternions,
    marker_size_m,
    ned_to_scene,
    prism_mesh,
    scene_scale_m,
    trail_segments,
    wedge_mesh,
)

log = logging.getLogger(__name__)

KIND_RGB = {VehicleKind.UAV: (40, 120, 255), VehicleKind.UGV: (255, 140, 0)}
LOST_RGB = (150, 150, 150)
THREAT_STYLE = {  # colour, opacity
    "mountain": ((140, 100, 60), 0.55),
    "no_fly": ((220, 40, 40), 0.30),
    "bad_weather": ((90, 110, 160), 0.25),
}
MAP_LAYER_ORDER = ("probability", "certainty", "hormone")


def _heading(s: VehicleState) -> float:
    h = heading_deg(s)  # the dashboard's rule too: GPS heading, else yaw, else course
    return 0.0 if h is None else h


class Scene3D:
    """A viser server showing one runtime; start() in the GCS loop, stop() at shutdown."""

    def __init__(
        self,
        runtime: GcsRuntime,
        host: str = "127.0.0.1",
        port: int = 8081,
        update_hz: float = 10.0,
        trail_points: int = 600,
        trail_period_s: float = 1.0,
        map_period_s: float = 2.0,
    ) -> None:
        self.runtime = runtime
        self.host = host
        self.requested_port = port
        self.update_period_s = 1.0 / update_hz
        self.trail_points = trail_points
        self.trail_period_s = trail_period_s
        self.map_period_s = map_period_s
        world = runtime.scenario.world
        extent = max(world.area.size_ned_m) if world is not None else None
        self.metres_per_unit = scene_scale_m(extent)
        self.server: viser.ViserServer | None = None
        self.port: int | None = None
        self.updates = 0
        self._loop = BackgroundLoop("viser-scene", self._run)
        self._fleet: dict[VehicleKind, Any] = {}
        self._fleet_n: dict[VehicleKind, int] = {}
        self._trails: Any = None
        self._map: Any = None
        self._map_key: tuple | None = None
        self._threats_for: str | None = None
        self._threat_nodes: list[Any] = []
        self._leader: Any = None
        self._next_trail = 0.0
        self._next_map = 0.0

    # -- lifecycle -----------------------------------------------------------------------------
    async def start(self) -> Scene3D:
        """Start viser (port may differ from the request: viser takes the next free one)."""
        self.server = await asyncio.to_thread(
            viser.ViserServer, host=self.host, port=self.requested_port, verbose=False
        )
        self.port = self.server.get_port()
        scene = self.server.scene
        scene.configure_environment_map(hdri=None)
        scene.set_up_direction("+z")
        # without the HDRI nothing lights standard materials: a soft ambient plus a "sun"
        scene.add_light_ambient("/lights/ambient", intensity=0.9)
        scene.add_light_directional("/lights/sun", intensity=1.6, position=(-1.0, -2.0, 4.0))
        self._setup_camera_and_ground()
        self.show_threats(
            self.runtime.scenario.world.threats if self.runtime.scenario.world else []
        )
        self._loop.start()
        log.info("3D view on http://%s:%d/", self.host, self.port)
        return self

    async def stop(self) -> None:
        """Stop updating and shut viser down."""
        await self._loop.stop()
        if self.server is not None:
            server, self.server = self.server, None
            await asyncio.to_thread(server.stop)

    async def _run(self) -> None:
        while True:
            t0 = time.monotonic()
            try:
                self.update(t0)
            except Exception:
                log.exception("3D view update failed")
            await asyncio.sleep(max(0.0, self.update_period_s - (time.monotonic() - t0)))

    # -- static content ------------------------------------------------------------------------
    def _setup_camera_and_ground(self) -> None:
        assert self.server is not None
        world = self.runtime.scenario.world
        u = self.metres_per_unit
        if world is not None:
            n_m, e_m = world.area.size_ned_m
            centre = np.array([e_m / 2, n_m / 2, 0.0]) / u
            span = max(n_m, e_m) / u
        else:
            centre = np.array([1000.0, 1000.0, 0.0]) / u
            span = 4000.0 / u
        cam = self.server.initial_camera
        cam.far = max(1000.0, 20.0 * span)
        cam.near = max(0.001, span / 1e5)
        cam.look_at = tuple(centre)
        cam.position = tuple(centre + np.array([-0.6 * span, -0.9 * span, 0.7 * span]))
        cam.up = (0.0, 0.0, 1.0)
        grid = max(10.0, span * 1.2)
        self.server.scene.add_grid(
            "/ground/grid",
            width=grid,
            height=grid,
            plane="xy",
            cell_size=grid / 20,
            section_size=grid / 4,
            position=tuple(centre - np.array([0, 0, 0.001 * span])),
        )

    def show_threats(self, threats: list[ThreatZone]) -> None:
        """Threat volumes: mountains to their height, no-fly and bad weather as tall prisms."""
        assert self.server is not None
        for node in self._threat_nodes:
            node.remove()
        self._threat_nodes.clear()
        u = self.metres_per_unit
        ceiling_m = self._ceiling_m()
        for z in threats:
            poly = np.asarray(z.polygon_ne_m, dtype=float)[:, ::-1] / u  # (east, north)
            top = (z.height_m if z.kind == "mountain" else ceiling_m) / u
            verts, faces = prism_mesh(poly, 0.0, top)
            color, opacity = THREAT_STYLE.get(z.kind, ((200, 200, 200), 0.3))
            self._threat_nodes.append(
                self.server.scene.add_mesh_simple(
                    f"/threats/{z.id}",
                    verts.astype(np.float32),
                    faces,
                    color=color,
                    opacity=opacity,
                    side="double",
                    flat_shading=True,
                )
            )
            label_pos = (poly.mean(axis=0)[0], poly.mean(axis=0)[1], top)
            self._threat_nodes.append(
                self.server.scene.add_label(f"/threats/{z.id}_label", z.id, position=label_pos)
            )

    def _ceiling_m(self) -> float:
        uav = self.runtime.scenario.uav
        alt = getattr(uav.airframe, "max_alt_m", None) or 3000.0
        return float(min(alt, 3000.0))

    # -- live content --------------------------------------------------------------------------
    def update(self, wall_s: float) -> None:
        """One refresh: fleet every call, trails and map at their own periods."""
        self._update_fleet()
        if wall_s >= self._next_trail:
            self._next_trail = wall_s + self.trail_period_s
            self._update_trails()
        mission = self._mission()
        if mission is not None and mission.id != self._threats_for:
            self._threats_for = mission.id
            if mission.scenario.world is not None:
                self.show_threats(mission.scenario.world.threats)
        if wall_s >= self._next_map:
            self._next_map = wall_s + self.map_period_s
            self._update_map(mission)
            self._update_leader(mission)
        self.updates += 1

    def _mission(self) -> Mission | None:
        missions = self.runtime.missions
        active = missions.active()
        if active is not None:
            return active
        started = [m for m in missions.list() if m.program is not None]
        return started[-1] if started else None

    def _update_fleet(self) -> None:
        assert self.server is not None
        states = [s for s in self.runtime.cc.store.snapshot().values() if s.pos_ned_m is not None]
        u = self.metres_per_unit
        for kind, mesh in ((VehicleKind.UAV, dart_mesh()), (VehicleKind.UGV, wedge_mesh())):
            group = sorted((s for s in states if s.kind == kind), key=lambda s: s.id)
            if not group:
                continue
            pos_ned = np.array([s.pos_ned_m for s in group], dtype=float)
            positions = ned_to_scene(pos_ned, u).astype(np.float32)
            wxyzs = heading_quaternions([_heading(s) for s in group]).astype(np.float32)
            colors = np.array(
                [
                    KIND_RGB[kind] if s.link_state == LinkState.CONNECTED else LOST_RGB
                    for s in group
                ],
                dtype=np.uint8,
            )
            if kind == VehicleKind.UAV:
                size_m = marker_size_m(pos_ned[:, :2], 0.03, 20.0, 800.0)
            else:
                size_m = marker_size_m(pos_ned[:, :2], 0.04, 1.5, 400.0)
            scales = np.full(len(group), size_m / u, dtype=np.float32)
            node = self._fleet.get(kind)
            if node is None:
                verts, faces = mesh
                self._fleet[kind] = self.server.scene.add_batched_meshes_simple(
                    f"/fleet/{kind.value}",
                    verts.astype(np.float32),
                    faces,
                    batched_wxyzs=wxyzs,
                    batched_positions=positions,
                    batched_scales=scales,
                    batched_colors=colors,
                    side="double",
                    lod="off",
                )
                self._fleet_n[kind] = len(group)
                continue
            with self.server.atomic():
                node.batched_positions = positions
                node.batched_wxyzs = wxyzs
                node.batched_scales = scales
                node.batched_colors = colors
            self._fleet_n[kind] = len(group)

    def _update_trails(self) -> None:
        assert self.server is not None
        store = self.runtime.cc.store
        tracks, colours = [], []
        for vid, pts in self.runtime.tracks.tracks.items():
            tail = list(pts)[-self.trail_points :]
            if len(tail) < 2:
                continue
            ned = np.array([p[1:] for p in tail], dtype=float)
            tracks.append(ned_to_scene(ned, self.metres_per_unit))
            st = store.state(vid)
            colours.append(KIND_RGB.get(st.kind if st else VehicleKind.OTHER, (200, 200, 200)))
        segs, owner = trail_segments(tracks)
        if len(segs) == 0:
            return
        rgb = np.asarray(colours, dtype=np.uint8)[owner]
        seg_colors = np.repeat(rgb[:, None, :], 2, axis=1)
        if self._trails is None:
            self._trails = self.server.scene.add_line_segments(
                "/trails",
                segs.astype(np.float32),
                seg_colors,
                thickness=2.0,
                thickness_units="screen",
            )
        else:
            with self.server.atomic():
                self._trails.points = segs.astype(np.float32)
                self._trails.colors = seg_colors

    def _update_map(self, mission: Mission | None) -> None:
        """The first available layer of the mission as a texture on the ground (south at -y)."""
        assert self.server is not None
        if mission is None or mission.program is None or mission.scenario.world is None:
            return
        try:
            layers = mission.program.layers() or {}
        except Exception:
            log.exception("mission %s: layers() failed", mission.id)
            return
        name = next((n for n in MAP_LAYER_ORDER if n in layers), next(iter(layers), None))
        if name is None:
            return
        area = mission.scenario.world.area
        grid = np.asarray(layers[name], dtype=float).reshape(area.cells_x, area.cells_y)
        rgb = colorize(grid)  # row 0 = southmost = image top = scene -y (viser image frame)
        key = (mission.id, name, hash(rgb.tobytes()))
        if key == self._map_key:
            return
        self._map_key = key
        u = self.metres_per_unit
        n_m, e_m = area.size_ned_m
        if self._map is None:
            self._map = self.server.scene.add_image(
                "/ground/map",
                rgb,
                render_width=e_m / u,
                render_height=n_m / u,
                format="png",
                position=(e_m / 2 / u, n_m / 2 / u, 0.0),
                receive_shadow=False,
                cast_shadow=False,
            )
        else:
            self._map.image = rgb

    def _update_leader(self, mission: Mission | None) -> None:
        assert self.server is not None
        if mission is None or mission.program is None:
            return
        try:
            overlay = mission.program.overlay() or {}
        except Exception:
            log.exception("mission %s: overlay() failed", mission.id)
            return
        leader = overlay.get("leader") if isinstance(overlay, dict) else None
        pos = leader.get("pos_ne_m") if isinstance(leader, dict) else None
        if pos is None or len(pos) != 2 or not np.all(np.isfinite(pos)):
            return
        u = self.metres_per_unit
        xyz = (float(pos[1]) / u, float(pos[0]) / u, 0.0)
        if self._leader is None:
            self._leader = self.server.scene.add_icosphere(
                "/fleet/leader", radius=max(2.0, 0.5 * u) / u, color=(230, 0, 180), position=xyz
            )
        else:
            self._leader.position = xyz
