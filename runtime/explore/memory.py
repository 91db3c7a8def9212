"""Memory: a voxel map that fuses instances across views and time, with low-level geometry per node.

Each node is one instance (an object, a fixture or a part): a label and the voxels it occupies.
A new instance cloud merges into a node of the same label when the backend's track hint agrees,
or when their voxel IoU (or the containment of the smaller in the larger) passes the threshold,
as RoboEXP merges by voxel IoU and feature similarity. A movable node whose centroid moved is
re-placed rather than unioned; a node that a view sees *through* (the view's depth lies beyond
its voxels) is gone and is removed. Voxels a fixture shows while it is open (a swung door, a
pulled-out tray) are kept apart from its closed-state geometry so containment stays meaningful.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from runtime.explore.perception import InstanceCloud, View

_OFF = 1 << 20
_BITS = 21


def voxel_keys(points: np.ndarray, size: float) -> np.ndarray:
    """Sorted unique int64 keys of the voxels that contain ``points``."""
    if len(points) == 0:
        return np.zeros(0, np.int64)
    ijk = np.floor(np.asarray(points) / size).astype(np.int64) + _OFF
    keys = (ijk[:, 0] << (2 * _BITS)) | (ijk[:, 1] << _BITS) | ijk[:, 2]
    return np.unique(keys)


def key_centres(keys: np.ndarray, size: float) -> np.ndarray:
    mask = (1 << _BITS) - 1
    ijk = np.stack([(keys >> (2 * _BITS)) & mask, (keys >> _BITS) & mask, keys & mask], axis=1) - _OFF
    return (ijk.astype(float) + 0.5) * size


@dataclass(frozen=True)
class Footprint:
    """An oriented rectangle in the floor plane and a height range."""

    centre: np.ndarray  # (2,)
    axes: np.ndarray  # (2, 2): rows are the rectangle's unit axes
    half: np.ndarray  # (2,)
    z: tuple[float, float]

    def local(self, p: np.ndarray) -> np.ndarray:
        return (np.atleast_2d(p)[:, :2] - self.centre) @ self.axes.T

    def contains_xy(self, p: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return np.all(np.abs(self.local(p)) <= self.half - margin, axis=1)


def oriented_footprint(points: np.ndarray, voxel: float, step_deg: int = 2) -> Footprint:
    xy = points[:, :2]
    best = (np.inf, 0.0)
    for deg in range(0, 90, step_deg):
        t = np.radians(deg)
        a = xy @ np.array([np.cos(t), np.sin(t)])
        b = xy @ np.array([-np.sin(t), np.cos(t)])
        area = np.ptp(a) * np.ptp(b)
        if area < best[0]:
            best = (area, t)
    t = best[1]
    axes = np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
    loc = xy @ axes.T
    lo, hi = loc.min(axis=0) - voxel / 2, loc.max(axis=0) + voxel / 2
    centre = ((lo + hi) / 2) @ axes
    return Footprint(
        centre, axes, (hi - lo) / 2, (float(points[:, 2].min() - voxel / 2), float(points[:, 2].max() + voxel / 2))
    )


@dataclass
class MemoryNode:
    id: str
    label: str
    kind: str  # fixture | part | movable
    hint: str | None
    static: np.ndarray  # voxel keys (closed-state / resting geometry)
    transient: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # seen while open
    articulated: bool = False  # a fixture currently open: new voxels go to ``transient``
    created: int = 0
    changed: int = 0  # step of the last geometry change that matters for relations
    last_seen: int = 0
    colour: np.ndarray = field(default_factory=lambda: np.zeros(3))
    colour_votes: dict[str, int] = field(default_factory=dict)  # colour word per view that saw it
    score: float = 0.0  # the most confident detection fused into it
    views: int = 0  # how many views saw it

    @property
    def colour_name(self) -> str | None:
        """The colour most views saw (None: never sure of one)."""
        return max(self.colour_votes, key=lambda c: self.colour_votes[c]) if self.colour_votes else None

    def keys(self) -> np.ndarray:
        return np.union1d(self.static, self.transient) if len(self.transient) else self.static


class VoxelMap:
    """The memory module: nodes with voxel geometry, fused view by view."""

    def __init__(self, cfg: dict[str, Any], kind_of: Any):
        m = cfg["memory"]
        self.size = float(m["voxel_size"])
        self.iou = float(m["iou_threshold"])
        self.containment = float(m["containment_threshold"])
        self.move_tol = float(m["move_tolerance"])
        self.stay_overlap = float(m["stay_overlap"])
        self.carve_tol = float(m["carve_depth_tolerance"])
        self.carve_fraction = float(m["carve_fraction"])
        self.carve_min = int(m["carve_min_points"])
        self.kind_of = kind_of  # label -> fixture | part | movable
        self.nodes: dict[str, MemoryNode] = {}
        self.step = 0
        self._footprints: dict[str, tuple[tuple[int, int, int], Footprint]] = {}

    # -- geometry queries ----------------------------------------------------------------------
    def points(self, node_id: str, static_only: bool = False) -> np.ndarray:
        n = self.nodes[node_id]
        return key_centres(n.static if static_only else n.keys(), self.size)

    def centroid(self, node_id: str) -> np.ndarray:
        return self.points(node_id).mean(axis=0)

    def bbox(self, node_id: str, static_only: bool = True) -> tuple[np.ndarray, np.ndarray]:
        p = self.points(node_id, static_only)
        h = self.size / 2
        return p.min(axis=0) - h, p.max(axis=0) + h

    def footprint(self, node_id: str) -> Footprint:
        """The node's oriented footprint rectangle (minimum area over a sweep of orientations), cached."""
        n = self.nodes[node_id]
        key = (len(n.static), int(n.static[0]) if len(n.static) else 0, int(n.static[-1]) if len(n.static) else 0)
        hit = self._footprints.get(node_id)
        if hit is not None and hit[0] == key:
            return hit[1]
        fp = oriented_footprint(key_centres(n.static, self.size), self.size)
        self._footprints[node_id] = (key, fp)
        return fp

    def shift(self, node_id: str, delta: np.ndarray) -> None:
        """Move a node's geometry (what lies in a drawer slides with it when the robot closes it)."""
        p = self.points(node_id, static_only=True) + np.asarray(delta)
        n = self.nodes[node_id]
        n.static = voxel_keys(p, self.size)
        self.step += 1
        n.changed = self.step

    def promote_transient(self, node_id: str, keep: Any) -> None:
        """Move the transient voxels for which ``keep(points) -> bool mask`` holds into the static geometry
        (an opened fixture's interior walls are body, its swung door is not)."""
        n = self.nodes[node_id]
        if len(n.transient):
            mask = np.asarray(keep(key_centres(n.transient, self.size)), bool)
            n.static = np.union1d(n.static, n.transient[mask])

    def set_articulated(self, node_id: str, is_open: bool) -> None:
        n = self.nodes[node_id]
        n.articulated = is_open
        if not is_open:
            n.transient = np.zeros(0, np.int64)
        self.step += 1
        n.changed = self.step

    # -- fusion --------------------------------------------------------------------------------
    def _new_id(self, label: str, hint: str | None) -> str:
        if hint is not None and hint not in self.nodes:
            return hint
        i = 1
        while (f"{label}_{i}" if i > 1 else label) in self.nodes:
            i += 1
        return f"{label}_{i}" if i > 1 else label

    def _match(self, cloud: InstanceCloud, keys: np.ndarray) -> MemoryNode | None:
        if cloud.hint is not None:
            for n in self.nodes.values():
                if n.hint == cloud.hint:
                    return n
        elif self.kind_of(cloud.label) == "fixture" and cloud.label in self.nodes:
            return self.nodes[
                cloud.label
            ]  # a kitchen has one of each fixture: a learned backend's second mask is the same one
        best, score = None, 0.0
        for n in self.nodes.values():
            if n.label != cloud.label:
                continue
            nk = n.keys()
            inter = len(np.intersect1d(nk, keys, assume_unique=True))
            if inter == 0:
                continue
            iou = inter / (len(nk) + len(keys) - inter)
            cont = inter / min(len(nk), len(keys))
            s = max(iou / self.iou, cont / self.containment)
            if s >= 1.0 and s > score:
                best, score = n, s
        return best

    def integrate(self, view: View, clouds: list[InstanceCloud]) -> dict[str, list[str]]:
        """Fuse one view's instance clouds; returns ``{"added", "moved", "removed"}`` node ids."""
        self.step += 1
        added, moved, seen = [], [], set()
        for c in clouds:
            keys = voxel_keys(c.points, self.size)
            if len(keys) == 0:
                continue
            node = self._match(c, keys)
            if node is None:
                nid = self._new_id(c.label, c.hint)
                kind = self.kind_of(c.label)
                node = MemoryNode(nid, c.label, kind, c.hint, keys, created=self.step, changed=self.step)
                self.nodes[nid] = node
                added.append(nid)
            elif node.kind in ("movable", "part"):  # parts move with their door or drawer
                if self._moved(node.static, keys):
                    node.static = keys
                    node.changed = self.step
                    moved.append(node.id)
                else:  # the same place seen from another side: accumulate the geometry
                    grown = np.union1d(node.static, keys)
                    if len(grown) > len(node.static):
                        node.static = grown
                        node.changed = self.step
            elif node.articulated:
                node.transient = np.union1d(node.transient, np.setdiff1d(keys, node.static, assume_unique=True))
            else:
                grown = np.union1d(node.static, keys)
                if len(grown) > len(node.static):
                    node.static = grown
                    node.changed = self.step
            node.last_seen = self.step
            node.score = max(node.score, float(c.score))
            node.views += 1
            node.colour = c.colour
            if c.colour_name is not None:
                node.colour_votes[c.colour_name] = node.colour_votes.get(c.colour_name, 0) + 1
            seen.add(node.id)
        removed = [nid for nid in list(self.nodes) if nid not in seen and self._seen_through(nid, view)]
        for nid in removed:
            del self.nodes[nid]
        return {"added": added, "moved": moved, "removed": removed}

    def _moved(self, old: np.ndarray, new: np.ndarray) -> bool:
        """A re-observed instance moved when too little of it lies in (one voxel around) its old geometry.

        Centroids are a poor test: two partial views of the same still object differ by up to its radius.
        """
        c_old = key_centres(old, self.size)
        c_new = key_centres(new, self.size)
        if float(np.linalg.norm(c_old.mean(axis=0) - c_new.mean(axis=0))) <= self.move_tol:
            return False
        offsets = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)]) * self.size
        dilated = voxel_keys((c_old[:, None, :] + offsets[None]).reshape(-1, 3), self.size)
        overlap = len(np.intersect1d(dilated, new, assume_unique=True)) / max(len(new), 1)
        return overlap < self.stay_overlap

    def _seen_through(self, node_id: str, view: View) -> bool:
        """True when the view's depth lies beyond the node's voxels: the node is no longer there."""
        n = self.nodes[node_id]
        if n.kind != "movable":
            return False
        p = key_centres(n.static, self.size)
        T = view.T_world_cam
        cam = (p - T[:3, 3]) @ T[:3, :3]
        z = cam[:, 2]
        ok = z > 0.05
        if ok.sum() < self.carve_min:
            return False
        u = np.round(view.K[0, 0] * cam[ok, 0] / z[ok] + view.K[0, 2]).astype(int)
        v = np.round(view.K[1, 1] * cam[ok, 1] / z[ok] + view.K[1, 2]).astype(int)
        h, w = view.depth.shape
        inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
        if inside.sum() < self.carve_min:
            return False
        d = view.depth[v[inside], u[inside]]
        beyond = d > z[ok][inside] + self.carve_tol
        return bool(beyond.mean() >= self.carve_fraction)

    def remove(self, node_id: str) -> None:
        self.nodes.pop(node_id, None)
