"""MeshCat animation of a ride run: the corner and its body move, the post and the road too.

The corner is drawn as :mod:`pinsusp.viz.viewer` draws it (URDF visuals, spring helix), on the
rig model, so the chassis mounts move with the body coordinate.  The ground plate becomes
the post: its top is the road surface under the statically deflected tyre, i.e. at the
contact point's height at the static equilibrium plus z_r(t) (a tyre deflection beyond the
static one shows as the wheel sinking into the plate, a lift-off as a gap).  For profiles
along the road (bump, ISO 8608, CSV in distance) the road is also drawn as a line z_r(x)
in the forward (ISO x) direction that slides backwards at the crossing speed, so the point
under the tyre is the one acting on it.  One standalone HTML file (meshcat's static page,
as :func:`pinsusp.viz.viewer.export_html`).
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin

from pinsusp.io import atomic_write, check_writable
from pinsusp.viz import viewer as vw
from pinsusp.viz._meshcat import Animation, mg, tf
from pinsusp.viz.keyframes import key_rows, validate_speed
from pinsusp.viz.scene import SCENE_ROOT, SPECULAR

__all__ = ["export_ride_html"]

_ROAD_COLOUR = 0x303030
_ROAD_SAMPLES_PER_M = 50


def export_ride_html(res, path: str | os.PathLike, *, speed: float = 1.0) -> dict:
    """Write the ride run as an animated standalone HTML page (atomically).

    Args:
        res: a :class:`~pinsusp.ride.simulate.RideResult`.
        path: the ``.html`` file.
        speed: playback speed (factor of real time).

    Returns:
        {"html": path, "bytes": size, "frames": keys, "playback_s": length}.

    Raises:
        InputError: a bad speed or an unwritable path.
    """
    check_writable(path)
    speed = validate_speed(speed)
    rig = res.linear.rig
    susp = rig.susp
    nq = susp.model.nq
    # the trajectory's rows (a thinned subset of res.t on long runs) carry the states
    t_all = np.asarray(res.trajectory.t, dtype=float)
    rows = key_rows(t_all, speed)
    t = t_all[rows]
    q = np.asarray(res.trajectory.states[rows, :nq], dtype=float)
    zr = np.interp(t, np.asarray(res.t, dtype=float), np.asarray(res.series["road"]))
    parts = vw.scene_parts(susp)
    poses = vw.part_poses(susp, parts, q)
    data = susp.model.createData()
    pin.framesForwardKinematics(susp.model, data, res.linear.equilibrium.q)
    p8_eq = data.oMf[rig.fm.p8_frame].translation.copy()
    ground_top = susp.to_world(susp.chart.p8_reference)[2]
    vis, window = vw.recording_visualizer()
    cam = vw.camera_view(susp)
    vis["/Background"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Cameras/default/rotated"].set_object(
        mg.PerspectiveCamera(fov=cam["fov"], aspect=1.0, near=0.01, far=100.0)
    )
    x, y, z = (float(c) for c in cam["position"] * 1.3)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
    root = vis[SCENE_ROOT]
    root.set_transform(tf.translation_matrix(-cam["centre"]))

    def post_pose(k: int) -> np.ndarray:
        m = np.eye(4)
        m[2, 3] = p8_eq[2] - ground_top + zr[k]  # the plate's own pose puts its top at ground_top
        return m

    for j, part in enumerate(parts):
        material = mg.MeshPhongMaterial(
            color=vw.rgba_hex(part.rgba), opacity=float(part.rgba[3]), specular=SPECULAR,
            shininess=30,
        )  # fmt: skip
        root[part.name].set_object(vw.meshcat_geometry(part), material)
        pose = post_pose(0) @ poses[0, j] if part.name == "ground" else poses[0, j]
        root[part.name].set_transform(vw.meshcat_pose(part, pose))
    road = res.road
    line = road is not None and road.speed is not None
    if line:
        s = np.linspace(0.0, road.speed * float(t_all[-1]) + 2.0, _ROAD_SAMPLES_PER_M * int(
            road.speed * float(t_all[-1]) + 3))  # fmt: skip
        zs, _ = road(s / road.speed)
        pts = np.vstack([p8_eq[0] + s, np.full_like(s, p8_eq[1]), p8_eq[2] + zs])
        root["road"].set_object(
            mg.Line(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=_ROAD_COLOUR, linewidth=2))
        )
    if len(t) > 1:
        anim = Animation(default_framerate=vw.FPS)
        for k in range(len(t)):
            with anim.at_frame(root, (float(t[k]) - float(t[0])) / speed * vw.FPS) as frame:
                for j, part in enumerate(parts):
                    if not part.moving and part.name != "ground":
                        continue
                    pose = post_pose(k) @ poses[k, j] if part.name == "ground" else poses[k, j]
                    m = vw.meshcat_pose(part, pose)
                    if part.shape == "helix":
                        scale = float(np.linalg.norm(m[:3, 2]))
                        m = m.copy()
                        m[:3, 2] /= scale
                        frame[part.name].set_property("scale", "vector3", [1.0, 1.0, scale])
                    frame[part.name].set_transform(m)
                if line:
                    frame["road"].set_transform(
                        tf.translation_matrix([-road.speed * float(t[k]), 0.0, 0.0])
                    )
        vis.set_animation(anim, play=True, repetitions=1)
    html = vw.static_html(
        window,
        info={"model": susp.name, "t0": float(t[0]), "t1": float(t[-1]), "speed": float(speed)},
    )
    atomic_write(path, lambda fh: fh.write(html))
    return {"html": str(path), "bytes": len(html.encode("utf-8")), "frames": len(t),
            "playback_s": (float(t[-1]) - float(t[0])) / speed}  # fmt: skip
