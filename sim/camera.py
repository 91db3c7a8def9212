"""Offscreen rendering, metric depth, camera geometry and point clouds.

Set ``MUJOCO_GL=egl`` (and ``PYOPENGL_PLATFORM=egl``) before importing mujoco: Mesa's software
EGL works on CPU machines, osmesa returns empty segmentation and garbage depth (DESIGN.md).

Conventions: images are row 0 at the top; depth is metric distance along the optical axis
(metres); intrinsics ``K`` and extrinsics ``T_world_cam`` use the OpenCV camera frame (x right,
y down, z forward), so ``p_world = T[:3, :3] @ (z * K^-1 [u, v, 1]) + T[:3, 3]``.
"""

from __future__ import annotations

import atexit
import os
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

# the robot's own bodies (the wrist camera does not see its arm)
ROBOT_PREFIXES = ("robot0_", "gripper0_", "mobilebase0_")
# MuJoCo's camera frame looks down -z with y up; OpenCV's looks down +z with y down.
_GL_TO_CV = np.diag([1.0, -1.0, -1.0])


_EXIT_HOOK = False


def new_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A ``mujoco.Renderer`` whose GL context is freed before the process's EGL display is torn down.

    mujoco.egl terminates the display in an exit hook that it registers with the first context;
    contexts that garbage collection frees after that print EGL_NOT_INITIALIZED (or, during module
    teardown, ``'NoneType' object has no attribute 'eglGetCurrentContext'``) tracebacks on stderr,
    after the program's own last words. Every renderer is made here, so that one hook, registered
    after mujoco's (exit hooks run last-in first-out), frees them all first.
    """
    global _EXIT_HOOK
    renderer = mujoco.Renderer(model, height=height, width=width)
    if not _EXIT_HOOK:
        atexit.register(_free_renderers)
        _EXIT_HOOK = True
    return renderer


def _free_renderers() -> None:
    import gc

    from mujoco import gl_context

    live = gc.get_objects()
    for r in [o for o in live if type(o) is mujoco.Renderer]:  # type(): no proxy attribute lookups
        gl, mjr = r._gl_context, r._mjr_context
        r._gl_context = r._mjr_context = None
        for ctx in (gl, mjr):
            _free_quietly(ctx)
    if gl_context.GLContext is not None:  # contexts made without a Renderer (robosuite's offscreen one)
        for c in [o for o in live if type(o) is gl_context.GLContext]:
            _free_quietly(c)


def _free_quietly(ctx: object) -> None:
    if ctx is None:
        return
    try:
        ctx.free()  # type: ignore[attr-defined]
    except Exception:  # the display was ended already (robosuite's context ends it too): nothing to free
        if hasattr(ctx, "_context"):
            ctx._context = None  # so that its __del__ does not try again


@dataclass
class Frame:
    """One camera view: RGB, metric depth, per-pixel geom ids (-1 background), and the camera."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres
    geom_ids: np.ndarray  # (H, W) int32
    K: np.ndarray  # (3, 3)
    T_world_cam: np.ndarray  # (4, 4)


class CameraRenderer:
    """Renders named cameras of one model at one size; reuse it (creating a GL context is slow)."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int):
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.model, self.width, self.height = model, width, height
        self.renderer = new_renderer(model, height, width)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[0] = 0  # collision geoms hidden, as robosuite renders
        self.option.sitegroup[:] = 0

    def render(self, data: mujoco.MjData, camera: str, rgb: bool = True, depth: bool = True, seg: bool = True) -> Frame:
        cam_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            raise KeyError(f"no camera named {camera!r}")
        r = self.renderer
        r.update_scene(data, camera=cam_id, scene_option=self.option)
        h, w = self.height, self.width
        out_rgb = r.render().copy() if rgb else np.zeros((h, w, 3), np.uint8)
        out_depth = np.zeros((h, w), np.float32)
        if depth:
            r.enable_depth_rendering()
            out_depth = r.render().astype(np.float32)
            r.disable_depth_rendering()
        ids = np.full((h, w), -1, np.int32)
        if seg:
            r.enable_segmentation_rendering()
            s = r.render()
            r.disable_segmentation_rendering()
            is_geom = s[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
            ids = np.where(is_geom, s[..., 0], -1).astype(np.int32)
        return Frame(out_rgb, out_depth, ids, intrinsics(self.model, cam_id, w, h), extrinsics(data, cam_id))

    def close(self) -> None:
        self.renderer.close()


def robot_geom_ids(model: mujoco.MjModel) -> np.ndarray:
    """Every geom of the robot's bodies (``ROBOT_PREFIXES``)."""
    bodies = {b for b in range(model.nbody) if model.body(b).name.startswith(ROBOT_PREFIXES)}
    return np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies], int)


def render_look_at(
    renderer: mujoco.Renderer,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    eye: np.ndarray,
    target: np.ndarray,
    fovy: float,
    option: mujoco.MjvOption | None = None,
    hidden_geoms: np.ndarray | None = None,
) -> Frame:
    """A free camera at ``eye`` looking at ``target`` (world frame): the virtual wrist camera.

    ``hidden_geoms`` are made transparent for this render only (the robot's own body, say).
    ``model.vis.global_.fovy`` is set to ``fovy`` (free cameras take their field of view from there).
    """
    import math

    eye, target = np.asarray(eye, float), np.asarray(target, float)
    d = target - eye
    dist = float(np.linalg.norm(d))
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = target
    cam.distance = dist
    cam.azimuth = math.degrees(math.atan2(d[1], d[0]))
    cam.elevation = math.degrees(math.asin(d[2] / max(dist, 1e-9)))
    model.vis.global_.fovy = float(fovy)
    hidden = np.asarray(hidden_geoms if hidden_geoms is not None else [], int)
    saved = model.geom_rgba[hidden, 3].copy()
    model.geom_rgba[hidden, 3] = 0.0
    try:
        renderer.update_scene(data, camera=cam, scene_option=option)
    finally:
        model.geom_rgba[hidden, 3] = saved
    rgb = renderer.render().copy()
    renderer.enable_depth_rendering()
    depth = renderer.render().astype(np.float32)
    renderer.disable_depth_rendering()
    renderer.enable_segmentation_rendering()
    seg = renderer.render()
    renderer.disable_segmentation_rendering()
    is_geom = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
    ids = np.where(is_geom, seg[..., 0], -1).astype(np.int32)
    # the GL camera of the scene gives the exact pose used (OpenCV convention: x right, y down, z fwd)
    gl = renderer.scene.camera
    fwd, up = np.array(gl[0].forward), np.array(gl[0].up)
    T = np.eye(4)
    T[:3, :3] = np.stack([np.cross(fwd, up), -up, fwd], axis=1)
    T[:3, 3] = (np.array(gl[0].pos) + np.array(gl[1].pos)) / 2
    h, w = rgb.shape[:2]
    f = 0.5 * h / math.tan(math.radians(fovy) / 2)
    K = np.array([[f, 0.0, (w - 1) / 2], [0.0, f, (h - 1) / 2], [0.0, 0.0, 1.0]])
    return Frame(rgb, depth, ids, K, T)


def intrinsics(model: mujoco.MjModel, cam_id: int, width: int, height: int) -> np.ndarray:
    """Pinhole ``K`` from the camera's vertical field of view (square pixels)."""
    fovy = np.deg2rad(model.cam_fovy[cam_id])
    f = 0.5 * height / np.tan(fovy / 2)
    return np.array([[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])


def extrinsics(data: mujoco.MjData, cam_id: int) -> np.ndarray:
    """``T_world_cam`` (4x4) in the OpenCV camera convention."""
    T = np.eye(4)
    T[:3, :3] = data.cam_xmat[cam_id].reshape(3, 3) @ _GL_TO_CV
    T[:3, 3] = data.cam_xpos[cam_id]
    return T


def backproject(
    depth: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, mask: np.ndarray | None = None
) -> np.ndarray:
    """World-frame points (N, 3) of the pixels in ``mask`` (all valid pixels when None)."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w]
    valid = (depth > 0) & (depth < 50)
    if mask is not None:
        valid &= mask
    z = depth[valid]
    x = (u[valid] - K[0, 2]) / K[0, 0] * z
    y = (v[valid] - K[1, 2]) / K[1, 1] * z
    cam = np.stack([x, y, z], axis=1)
    return cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]


def point_cloud(points: np.ndarray, colours: np.ndarray | None = None):
    """An open3d ``PointCloud`` of ``points`` (colours in [0, 1] or uint8)."""
    import open3d as o3d

    pc = o3d.geometry.PointCloud()
    pc.points = o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64))
    if colours is not None:
        c = np.asarray(colours, dtype=np.float64)
        pc.colors = o3d.utility.Vector3dVector(c / 255.0 if c.max() > 1.0 else c)
    return pc


def frame_point_cloud(frame: Frame, mask: np.ndarray | None = None):
    """The frame's back-projected, coloured point cloud (open3d)."""
    valid = (frame.depth > 0) & (frame.depth < 50)
    if mask is not None:
        valid &= mask
    pts = backproject(frame.depth, frame.K, frame.T_world_cam, valid)
    return point_cloud(pts, frame.rgb[valid])


def object_point_clouds(frame: Frame, instance_map: np.ndarray, instance_ids: list[str]) -> dict[str, object]:
    """One open3d point cloud per instance visible in ``instance_map`` (ids index ``instance_ids``)."""
    out = {}
    for idx in np.unique(instance_map):
        if idx < 0:
            continue
        out[instance_ids[idx]] = frame_point_cloud(frame, instance_map == idx)
    return out
