"""The corner (or axle) in the workbench's 3D view: the MeshCat viewer's parts, and the handles.

The parts are those of :func:`pinsusp.viz.scene.scene_parts` (the URDF visuals
in their material colours, the spring helix, the ground; an axle's:
:func:`pinsusp.viz.axle_viewer.axle_parts`) at their poses
(:mod:`pinsusp.workbench.engine`), drawn with viser primitives into one
tab's ``client.scene``: cylinders (along local z, as in Pinocchio), spheres,
the helix as a spline through its coil points, the ground as a box.  A design
change resizes the parts in place (viser's assignable ``radius``/``height``).
Hardpoint handles are small spheres at the points' frames; the selected one
carries a transform gizmo (translation only) while the design pose is shown.

World coordinates: Pinocchio's world, the ISO 8855 chassis frame with its origin
at the corner's frame 0 (``lower_arm_pivot`` of a MacPherson strut) (m).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["GIZMO_SCALE", "HANDLE_COLOUR", "SELECTED_COLOUR", "CornerScene"]

#: RGB of a hardpoint handle, and of the selected one.
HANDLE_COLOUR = (255, 190, 40)
SELECTED_COLOUR = (230, 40, 40)
_HANDLE_RADIUS = 0.014  # m
#: Length of the gizmo's arrows (m; viser's ``add_transform_controls(scale=...)``).
GIZMO_SCALE = 0.15
_HELIX_POINTS = 24  # per turn
# no shadow pass: software WebGL (a CI's, a laptop without GPU) draws each frame faster
_NO_SHADOW = {"cast_shadow": False, "receive_shadow": False}


def _rgb(rgba) -> tuple[int, int, int]:
    return tuple(round(255 * c) for c in rgba[:3])


def _wxyz(m: np.ndarray) -> tuple[float, float, float, float]:
    r = m[:3, :3]
    scale = np.linalg.norm(r, axis=0)
    quat = pin.Quaternion(r / scale)
    return (float(quat.w), float(quat.x), float(quat.y), float(quat.z))


def _helix(part, m: np.ndarray) -> np.ndarray:
    n = max(int(part.turns * _HELIX_POINTS), 8)
    t = np.linspace(0.0, 1.0, n)
    ang = 2.0 * np.pi * part.turns * t
    local = np.column_stack(
        [part.radius * np.cos(ang), part.radius * np.sin(ang), part.length * t, np.ones(n)]
    )
    return (m @ local.T).T[:, :3]


class CornerScene:
    """One tab's 3D view of a corner.

    Args:
        scene: the tab's ``client.scene``.
        on_select: called with a hardpoint name when its handle is clicked.
        on_drag: called with (name, world position (m), phase) while the gizmo moves;
            phase ``"start"``, ``"update"`` or ``"end"``.
    """

    def __init__(self, scene, on_select, on_drag) -> None:
        self.scene = scene
        self.on_select, self.on_drag = on_select, on_drag
        self.parts: dict[str, object] = {}
        self.shapes: dict[str, tuple] = {}
        self.poses: dict[str, tuple] = {}
        self.handles: dict[str, object] = {}
        self.gizmo = None
        self.gizmo_point: str | None = None
        self.selected: str | None = None
        self.dragging = False

    def place_camera(self, client, up, position, look_at) -> None:
        """Put the tab's camera at ``position`` (m), looking at ``look_at``."""
        with client.atomic():
            client.camera.up_direction = tuple(float(v) for v in up)
            client.camera.position = tuple(float(v) for v in position)
            client.camera.look_at = tuple(float(v) for v in look_at)

    def draw(self, placed) -> None:
        """Draw (or resize and move) every part of ``placed``: (part, world pose 4x4) pairs."""
        for part, m in placed:
            self._part(part, m)

    def _part(self, part, m: np.ndarray) -> None:
        name = f"/corner/{part.name}"
        shape = (part.shape, part.radius, part.length, part.size)
        handle = self.parts.get(name)
        if part.shape == "helix":
            pts = _helix(part, m)
            if handle is None:
                self.parts[name] = self.scene.add_spline_catmull_rom(
                    name, pts, thickness=2.0 * part.wire, color=_rgb(part.rgba)
                )
            else:
                handle.points = pts
            return
        pos, wxyz = tuple(float(v) for v in m[:3, 3]), _wxyz(m)
        if handle is None:
            colour = _rgb(part.rgba)
            if part.shape == "cylinder":
                handle = self.scene.add_cylinder(
                    name, radius=part.radius, height=part.length, color=colour,
                    position=pos, wxyz=wxyz, **_NO_SHADOW,
                )  # fmt: skip
            elif part.shape == "sphere":
                handle = self.scene.add_icosphere(
                    name, radius=part.radius, color=colour, position=pos, wxyz=wxyz, **_NO_SHADOW
                )
            else:
                handle = self.scene.add_box(
                    name, color=colour, dimensions=part.size, position=pos, wxyz=wxyz,
                    **_NO_SHADOW,
                )  # fmt: skip
            self.parts[name], self.shapes[name] = handle, shape
            self.poses[name] = (pos, wxyz)
            return
        if self.shapes.get(name) != shape:
            if part.shape == "cylinder":
                handle.radius, handle.height = part.radius, part.length
            elif part.shape == "sphere":
                handle.radius = part.radius
            self.shapes[name] = shape
        old = self.poses.get(name)
        if old is None or not np.allclose(old[0] + old[1], pos + wxyz, rtol=0.0, atol=1e-9):
            handle.position, handle.wxyz = pos, wxyz  # only what moved is sent
            self.poses[name] = (pos, wxyz)

    def show_handles(self, points: dict[str, np.ndarray], *, editable: bool) -> None:
        """Put the handles at ``points`` (world, m); the gizmo only if ``editable``."""
        for name, p in points.items():
            h = self.handles.get(name)
            pos = tuple(float(v) for v in p)
            if h is None:
                h = self.scene.add_icosphere(
                    f"/handles/{name}", radius=_HANDLE_RADIUS, color=self._colour(name),
                    position=pos, **_NO_SHADOW,
                )  # fmt: skip
                h.on_click(lambda _event, n=name: self.on_select(n))
                self.handles[name] = h
            elif not np.allclose(h.position, pos, rtol=0.0, atol=1e-9):
                h.position = pos
        self._gizmo(points.get(self.selected) if editable else None)

    def _colour(self, name: str) -> tuple[int, int, int]:
        return SELECTED_COLOUR if name == self.selected else HANDLE_COLOUR

    def select(self, name: str | None) -> None:
        """Mark ``name`` as the selected handle (colour); the gizmo follows at the next show."""
        old, self.selected = self.selected, name
        for n in (old, name):
            if n in self.handles:
                self.handles[n].color = self._colour(n)

    def _gizmo(self, p) -> None:
        if p is None:
            if self.gizmo is not None:
                self.gizmo.visible = False
            return
        pos = tuple(float(v) for v in p)
        if self.gizmo is None:
            self.gizmo = self.scene.add_transform_controls(
                "/gizmo", scale=GIZMO_SCALE, disable_rotations=True, depth_test=False, position=pos
            )
            self.gizmo.on_update(self._dragged)
        elif not self.dragging and (
            self.gizmo_point != self.selected or not np.allclose(self.gizmo.position, pos)
        ):
            self.gizmo.position = pos
        self.gizmo.visible = True
        self.gizmo_point = self.selected

    async def _dragged(self, event) -> None:  # on viser's event loop: phases stay in order
        self.dragging = event.phase != "end"
        if self.gizmo_point is not None:
            self.on_drag(self.gizmo_point, np.array(event.target.position, dtype=float),
                         event.phase)  # fmt: skip
