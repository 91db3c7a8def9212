"""The Arena-style world: a scene in the robosuite kitchen, driven by ``(action, target)`` batches.

::

    world = World(seed=3)                      # or World(SceneSpec.load("scene.yaml"))
    results = world.execute([("goto", "fridge"), ("open", "fridge"), ("pickup", "milk")])
    results[-1].status                         # "ActionSuccessful"
    results[-1].observation.rgb                # robot camera after the batch

A target is an instance id or ontology symbol (``cup`` picks the best ``cup`` instance), a
special symbol (``none``, ``previous``, a direction), or a binary mask over the robot camera
image, resolved with the Arena policy: the ground-truth instance with the highest IoU in the
camera's instance segmentation. A batch stops at the first action that does not succeed
(Arena behaviour); the results list has one entry per executed action.

In ``fast`` fidelity the robot is posed, not controlled: the base teleports, the arm reaches
each skill's target by IK (:mod:`sim.arm`, see :mod:`sim.skills`) and goes back to a carry pose
tucked out of the head camera's view; ``settle`` then runs physics with the robot pinned there.
In ``physics`` fidelity (:mod:`sim.physics_motion`) the robot's own controllers drive the base,
torso, arm and gripper through physics instead, and ``settle`` is control steps holding still.

The compiled robosuite env is cached per (scene config, pool), so ``World(...)`` and
``reset(seed)`` after the first build only re-place things (milliseconds, not the ~8 s build).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from sim import state as st
from sim.arm import BASE_JOINTS, GRIP_SITE, TORSO_JOINT, ArmIK, Reach
from sim.camera import CameraRenderer, Frame
from sim.objects import instance_symbol
from sim.ontology import default_ontology
from sim.scene import SceneError, SceneGeometry, SceneSpec, load_scene_config, sample_scene

BASE_BODY = "mobilebase0_base"

_ENVS: dict[tuple, Any] = {}


@dataclass
class Observation:
    """What the robot camera saw: RGB, metric depth, instance map (indices into ``instance_ids``, -1 none)."""

    rgb: np.ndarray
    depth: np.ndarray
    instance: np.ndarray
    instance_ids: list[str]
    visible: list[str]
    robot_pose: tuple[float, float, float]
    held: str | None
    K: np.ndarray
    T_world_cam: np.ndarray
    views: list[Observation] = field(default_factory=list)  # look_around: the four views

    def mask_of(self, instance: str) -> np.ndarray:
        return self.instance == self.instance_ids.index(instance)


@dataclass
class StepResult:
    action: str
    target: str  # as given ("<mask>" for a mask)
    resolved: str | None  # the instance acted on, when there is one
    status: str
    message: str = ""
    observation: Observation | None = None
    robot_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    held: str | None = None
    seconds: float = 0.0

    @property
    def success(self) -> bool:
        return self.status == "ActionSuccessful"


def _get_env(cfg: dict[str, Any], pool: dict[str, int]):
    import sim.env  # noqa: F401  (registers BeastKitchen)
    from sim.env import BeastKitchen

    # the whole config, not only the fixtures' names: a World with other dimensions (a taller shelf)
    # in the same process was given the env compiled from the first config
    key = (json.dumps(cfg, sort_keys=True, default=str), tuple(sorted(pool.items())))
    if key not in _ENVS:
        env = BeastKitchen(robots="PandaOmron", pool=pool, scene_config=cfg)
        env.reset()
        _ENVS[key] = env
    return _ENVS[key]


def resolve_by_iou(mask: np.ndarray, instance: np.ndarray, ids: list[str]) -> str | None:
    """The instance of a render (``instance`` indexes ``ids``, -1 none) with the highest IoU against ``mask``."""
    mask = np.asarray(mask, bool)
    best, best_iou = None, 0.0
    for idx in np.unique(instance[mask]):
        if idx < 0:
            continue
        gt = instance == idx
        iou = float((gt & mask).sum() / max((gt | mask).sum(), 1))
        if iou > best_iou:
            best, best_iou = ids[idx], iou
    return best


class SortedIds(set):
    """A set of instance ids that iterates in sorted order.

    The scene's movables are looked up by membership everywhere, but many callers also loop over
    them and take the first match (the cup over an object, the plate under it) or build ordered
    lists from them; a plain ``set[str]`` iterates in an order that changes with the process's
    string-hash seed, which made the same seeded mission differ between runs."""

    def __iter__(self):
        return iter(sorted(set.__iter__(self)))


class World:
    def __init__(
        self,
        scene: SceneSpec | int | str | Path | None = None,
        fidelity: str = "fast",
        camera_size: int | None = None,
        seed: int | None = None,
        config: dict[str, Any] | None = None,
    ):
        from sim.skills import skills_for

        self.cfg = config or load_scene_config()
        self.onto = default_ontology()
        self.fidelity = fidelity
        self.skills = skills_for(fidelity)
        self.camera_size = int(camera_size or self.cfg["render"]["camera_size"])
        self.grip_site = GRIP_SITE
        self.pool = dict(self.cfg["pool"])
        self._renderers: dict[int, CameraRenderer] = {}
        self.render_every_action = False
        self.frames: list[np.ndarray] | None = None  # set to [] to record an RGB frame after every action
        self.reach_trace: list[Reach] = []  # the arm's reaches during the last action, in order
        self.arm_observer: Callable[[World, Reach], None] | None = None  # called at every reached pose
        if scene is None:
            scene = seed if seed is not None else 0
        self.reset(scene)

    # -- building and resetting ----------------------------------------------------------
    def _bind(self, env: Any) -> None:
        self.env = env
        self.m: mujoco.MjModel = env.sim.model._model
        self.d: mujoco.MjData = env.sim.data._data
        m = self.m
        # the model as compiled, snapshotted once per cached env: a second World in the same
        # process must not take a scene's changes (colours, parked objects) for the original
        if not hasattr(env, "_beast_original_model"):
            env._beast_original_model = {
                k: getattr(m, k).copy()
                for k in (
                    "geom_rgba",
                    "geom_matid",
                    "geom_contype",
                    "geom_conaffinity",
                    "mat_rgba",
                    "mat_emission",
                    "light_active",
                    "body_pos",
                    "body_quat",
                    "body_gravcomp",
                )
            }
        self._orig = env._beast_original_model
        self._base_qadr = [m.jnt_qposadr[m.joint(j).id] for j in BASE_JOINTS]
        robot_joints = [
            j for j in range(m.njnt) if m.joint(j).name.startswith(("mobilebase0_", "robot0_", "gripper0_"))
        ]
        self._robot_qadr = np.array([m.jnt_qposadr[j] for j in robot_joints])
        self._robot_dadr = np.array([m.jnt_dofadr[j] for j in robot_joints])
        self._arm_qadr = [m.jnt_qposadr[m.joint(f"robot0_joint{i}").id] for i in range(1, 8)]
        self._torso_qadr = m.jnt_qposadr[m.joint(TORSO_JOINT).id]
        self.arm = ArmIK(m, self.d, self.cfg["robot"]["ik"])
        self._finger_qadr = [m.jnt_qposadr[m.joint(f"gripper0_right_finger_joint{i}").id] for i in (1, 2)]
        self._base_bid = m.body(BASE_BODY).id
        for i in range(m.nsite):  # robosuite's grip-axis marker would draw a line through every view
            if m.site(i).name.startswith("gripper0_"):
                m.site_rgba[i, 3] = 0.0
        # instance table: fixtures, their parts, movables; geoms map to it for segmentation
        self.instance_ids: list[str] = []
        body_instance: dict[int, int] = {}
        for name, fx in env.fixtures.items():
            body_instance[env.fixture_body_ids[name]] = len(self.instance_ids)
            self.instance_ids.append(name)
            for part, body in fx.parts.items():
                inst = part if part.startswith("button_") or part == "lever" else f"{name}_{part}"
                body_instance[m.body(fx.name_of(body)).id] = len(self.instance_ids)
                self.instance_ids.append(inst)
        for name, bid in env.movable_body_ids.items():
            body_instance[bid] = len(self.instance_ids)
            self.instance_ids.append(name)
        self.geom_instance = np.full(m.ngeom + 1, -1, np.int32)
        for g in range(m.ngeom):
            b = m.geom_bodyid[g]
            while b > 0 and b not in body_instance:
                b = m.body_parentid[b]
            self.geom_instance[g] = body_instance.get(b, -1)
        self.visual_geoms = {n: [] for n in env.movables}
        self.contact_geoms = {n: [] for n in env.movables}
        inst_index = {n: i for i, n in enumerate(self.instance_ids)}
        for g in range(m.ngeom):
            idx = self.geom_instance[g]
            name = self.instance_ids[idx] if idx >= 0 else None
            if name in self.visual_geoms:
                (self.visual_geoms if m.geom_group[g] == 1 else self.contact_geoms)[name].append(g)
        self._inst_index = inst_index
        self.geometry = SceneGeometry(
            objects={
                n: (float(o.horizontal_radius), float(o.top_offset[2] - o.bottom_offset[2]))
                for n, o in env.movables.items()
            },
            regions={},
        )
        mujoco.mj_forward(m, self.d)
        for name in env.fixtures:
            reg = st.fixture_region(self, name)
            if reg is not None:
                self.geometry.regions[name] = tuple(float(v) for v in reg.half)

    def reset(self, scene: SceneSpec | int | str | Path | None = None) -> list[st.Predicate]:
        """Start a scene (a spec, a seed, or a spec file), reusing the compiled env."""
        if not hasattr(self, "env"):
            self._bind(_get_env(self.cfg, self.pool))
        if scene is None:
            scene = self.spec
        if isinstance(scene, int | np.integer):
            self._apply_sampled(int(scene))
            return st.predicates(self)
        if isinstance(scene, str | Path):
            spec = SceneSpec.load(scene)
        else:
            spec = scene
            spec.validate(self.cfg)
        counts: dict[str, int] = {}
        for o in spec.objects:
            counts[instance_symbol(o.id)] = counts.get(instance_symbol(o.id), 0) + 1
        missing = [o.id for o in spec.objects if o.id not in self.env.movables]
        if missing:  # a bigger pool than the compiled one: build (and cache) another env
            for sym in counts:
                needed = max(_index(o.id) for o in spec.objects if instance_symbol(o.id) == sym)
                self.pool[sym] = max(self.pool.get(sym, 0), needed)
            self._renderers = {}
            self._bind(_get_env(self.cfg, self.pool))
        self.spec = spec
        self._apply(spec)
        return st.predicates(self)

    def _apply_sampled(self, seed: int) -> None:
        """Sample and apply; a rare unplaceable draw is redrawn deterministically (same seed, next attempt)."""
        error: SceneError | None = None
        for attempt in range(self.cfg["sampler"]["redraws"] + 1):
            try:
                spec = sample_scene(seed, self.cfg, self.geometry, self.pool, attempt=attempt)
                self.spec = spec
                self._apply(spec)
                return
            except SceneError as e:
                error = e
        raise SceneError(f"seed {seed}: no placeable scene after {attempt + 1} draws ({error})")

    def _apply(self, spec: SceneSpec) -> None:
        m, d = self.m, self.d
        for k, v in self._orig.items():
            getattr(m, k)[:] = v
        mujoco.mj_resetData(m, d)
        self.held = None
        self.previous: tuple[float, float, float] | None = None
        self.devices = st.DeviceStates()
        self.spec_colour: dict[str, str] = {}
        self.joint_targets: dict[int, float] = {}
        rng = np.random.default_rng(spec.seed if spec.seed is not None else 0)
        # fixtures: pose, colour, door state
        slots = self.cfg["slots"]
        taken = {f.slot for f in spec.fixtures.values() if f.slot is not None and f.pose is None}
        free = iter([i for i in range(len(slots)) if i not in taken])
        for name, fx in self.env.fixtures.items():
            f = spec.fixtures.get(name)
            if f is not None and f.pose is not None:
                x, y, yaw = f.pose
            else:
                slot = f.slot if f is not None and f.slot is not None else next(free)
                x, y = slots[slot]
                yaw = math.atan2(-y, -x)
            bid = self.env.fixture_body_ids[name]
            m.body_pos[bid] = (x, y, 0.0)
            m.body_quat[bid] = (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))
            colour = (f.colour if f is not None else None) or self.cfg["default_colours"].get(name)
            if colour is not None:
                rgba = self.cfg["colours"][colour]
                for local in fx.body_geom_names:
                    for suffix in ("", "_visual"):
                        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of(local + suffix))
                        if gid >= 0 and suffix == "_visual":
                            m.geom_rgba[gid] = rgba
            for local, js in fx.joint_specs_local.items():
                if local == "lever_hinge":
                    value = js.open if spec.powered else js.closed
                elif local in ("door_hinge", "tray_slide"):
                    value = js.open if (f is not None and f.open) else js.closed
                else:
                    continue
                self.set_joint(fx.name_of(local), value)
        # robot
        self.set_base_pose(*self.cfg["robot"]["start"])
        self.set_gripper(closed=False)
        self.carry_arm()
        mujoco.mj_forward(m, d)
        for motion in {id(s.motion): s.motion for s in self.skills.values()}.values():
            motion.reset(self)
        # movables: park all, then place the scene's in support order
        self.active: SortedIds = SortedIds()
        park = np.array(self.cfg["park"], dtype=float)
        for i, name in enumerate(self.env.movables):
            self._park(name, park + np.array([0.4 * i, 0.0, 0.0]))
        for o in spec.objects:
            self.active.add(o.id)
            self._enable(o.id, True)
        placed: set[str] = set()
        by_id = {o.id: o for o in spec.objects}
        order = _support_order(spec)
        for oid in order:
            o = by_id[oid]
            self._place_initial(o, by_id, placed, rng)
            placed.add(oid)
            if o.colour is not None:
                st.set_colour(self, oid, o.colour)
                self.spec_colour[oid] = o.colour
            for flag in ("broken", "dirty", "filled"):
                if getattr(o, flag):
                    self.devices.set(oid, flag)
        mujoco.mj_forward(m, d)
        self._placing = True  # the scene's own settle is kinematic in every fidelity
        try:
            self.settle()
        finally:
            self._placing = False
        if self.fidelity == "physics":  # doors and buttons are free from here; the lever keeps its detent
            levers = {self.m.jnt_qposadr[j] for j in range(self.m.njnt) if self.m.joint(j).name.endswith("lever_hinge")}
            self.joint_targets = {a: v for a, v in self.joint_targets.items() if a in levers}
        st.chill_contents(self)

    def _park(self, name: str, pos: np.ndarray) -> None:
        self._enable(name, False)
        self.set_object_pose(name, pos)

    def _enable(self, name: str, on: bool) -> None:
        bid = self.env.movable_body_ids[name]
        self.m.body_gravcomp[bid] = 0.0 if on else 1.0
        for g in self.contact_geoms[name]:
            self.m.geom_contype[g] = self._orig["geom_contype"][g] if on else 0
            self.m.geom_conaffinity[g] = self._orig["geom_conaffinity"][g] if on else 0

    def _place_initial(self, o: Any, by_id: dict, placed: set[str], rng: np.random.Generator) -> None:
        if o.under is not None:
            cup = o.under
            ec, eo = st.object_extent(self, cup), st.object_extent(self, o.id)
            inner = ec.radius - self.cfg["objects"]["cup"]["t"]
            if eo.radius >= inner or eo.height >= ec.height:
                raise SceneError(f"object {o.id!r} does not fit under {cup!r} (radius {eo.radius:.3f} vs {inner:.3f})")
            pc = st.object_pos(self, cup)
            z_floor = pc[2] + ec.bottom
            self.set_object_pose(o.id, np.array([pc[0], pc[1], z_floor - eo.bottom + 0.002]))
            return
        pos = self.free_spot(o.on, o.id, xy=o.xy, rng=rng)
        if pos is None:
            raise SceneError(f"cannot place {o.id!r} on {o.on!r}: no free spot (placements overlap or it does not fit)")
        # a cup that covers something is placed over it later; a covered chain shares this spot
        self.set_object_pose(o.id, pos)

    # -- low-level state setters -----------------------------------------------------------
    def set_joint(self, joint: str, value: float, pin: bool = True) -> None:
        adr = self.m.jnt_qposadr[self.m.joint(joint).id]
        self.d.qpos[adr] = value
        self.d.qvel[self.m.jnt_dofadr[self.m.joint(joint).id]] = 0.0
        if pin:
            self.joint_targets[adr] = value

    def release_joint(self, joint: str) -> None:
        self.joint_targets.pop(self.m.jnt_qposadr[self.m.joint(joint).id], None)

    def set_object_pose(self, name: str, pos: np.ndarray, quat: np.ndarray | None = None, sync: bool = True) -> None:
        """Set a movable's free joint; ``sync`` refreshes body positions (skip it inside a step loop)."""
        j = self.m.joint(self.env.movable_joint[name])
        adr, dadr = self.m.jnt_qposadr[j.id], self.m.jnt_dofadr[j.id]
        self.d.qpos[adr : adr + 3] = pos
        self.d.qpos[adr + 3 : adr + 7] = quat if quat is not None else (1.0, 0.0, 0.0, 0.0)
        self.d.qvel[dadr : dadr + 6] = 0.0
        if sync:
            mujoco.mj_kinematics(self.m, self.d)

    def base_pose(self) -> tuple[float, float, float]:
        p = self.d.xpos[self._base_bid]
        R = self.d.xmat[self._base_bid].reshape(3, 3)
        return float(p[0]), float(p[1]), float(math.atan2(R[1, 0], R[0, 0]))

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Teleport the mobile base (body ``mobilebase0_base``) to a world pose through its joints."""
        m, d = self.m, self.d
        fa, sa, ya = self._base_qadr
        parent = m.body_parentid[self._base_bid]
        Rp = d.xmat[parent].reshape(3, 3)
        yaw0 = math.atan2(Rp[1, 0], Rp[0, 0])
        d.qpos[ya] = _wrap(yaw - yaw0)
        d.qpos[fa] = d.qpos[sa] = 0.0
        mujoco.mj_kinematics(m, d)
        delta = Rp.T @ (np.array([x, y, 0.0]) - d.xpos[self._base_bid])
        d.qpos[fa], d.qpos[sa] = delta[0], delta[1]
        mujoco.mj_kinematics(m, d)
        if hasattr(self, "_robot_target"):
            self._robot_target = d.qpos[self._robot_qadr].copy()

    def set_gripper(self, closed: bool) -> None:
        q = self.cfg["robot"]["gripper_closed" if closed else "gripper_open"]
        self.d.qpos[self._finger_qadr[0]] = q
        self.d.qpos[self._finger_qadr[1]] = -q
        self.hold_robot()

    def carry_arm(self) -> None:
        """The torso down and the arm in its carry pose (tucked out of the head camera's view)."""
        self.d.qpos[self._torso_qadr] = 0.0
        self.d.qpos[self._arm_qadr] = self.cfg["robot"]["arm_carry_qpos"]
        mujoco.mj_kinematics(self.m, self.d)
        self.hold_robot()

    def hold_robot(self) -> None:
        """Pin the robot where its joints are now: ``settle`` holds it there kinematically."""
        self._robot_target = self.d.qpos[self._robot_qadr].copy()
        if self.held is not None:
            self.set_object_pose(self.held, self._carry_pose())

    def base_roll_range(self) -> tuple[float, float]:
        """How far (m) the base can roll back and forth along its heading without hitting anything."""
        x, y, yaw = self.base_pose()
        limit = float(self.cfg["robot"]["ik"]["base_roll"])
        now = self.base_collides(x, y, yaw)  # goto may leave the footprint touching a fixture: not worse
        out = []
        for sign in (-1.0, 1.0):
            free = 0.0
            for s in np.linspace(0.025, limit, 14):
                hit = self.base_collides(x + sign * s * math.cos(yaw), y + sign * s * math.sin(yaw), yaw)
                if hit is not None and hit != now:
                    break
                free = float(s)
            out.append(sign * free)
        return out[0], out[1]

    def _carry_pose(self) -> np.ndarray:
        grip = self.d.site(GRIP_SITE).xpos
        return (
            grip
            + np.asarray(self.cfg["robot"]["carry_offset"])
            + np.array([0, 0, st.object_extent(self, self.held).bottom])
        )

    def settle(self, steps: int | None = None) -> None:
        """A short physics settle: the robot and pinned joints are held kinematically, the held object follows.

        In ``physics`` fidelity, once a scene is placed, the robot's controllers hold it instead
        (:meth:`sim.physics_motion.PhysicsMotion.settle`): nothing is pinned or carried kinematically.
        """
        if self.fidelity == "physics" and not getattr(self, "_placing", False):
            self.skills["goto"].motion.settle(self, steps)
            return
        m, d = self.m, self.d
        n = int(steps if steps is not None else self.cfg["physics"]["settle_steps"])
        pins = list(self.joint_targets.items())
        for _ in range(n):
            d.qpos[self._robot_qadr] = self._robot_target
            d.qvel[self._robot_dadr] = 0.0
            for adr, v in pins:
                d.qpos[adr] = v
            if self.held is not None:
                mujoco.mj_kinematics(m, d)
                self.set_object_pose(self.held, self._carry_pose(), sync=False)
            mujoco.mj_step(m, d)
        d.qpos[self._robot_qadr] = self._robot_target
        d.qvel[self._robot_dadr] = 0.0
        if self.held is not None:
            mujoco.mj_kinematics(m, d)
            self.set_object_pose(self.held, self._carry_pose())
        mujoco.mj_forward(m, d)

    # -- geometry helpers for skills -------------------------------------------------------
    def free_spot(
        self,
        receptacle: str,
        obj: str,
        xy: list[float] | None = None,
        rng: np.random.Generator | None = None,
        accept: Callable[[np.ndarray], bool] | None = None,
        near: np.ndarray | None = None,
    ):
        """A collision-free resting position for ``obj`` on/in ``receptacle`` (one ``accept`` likes), or None.

        ``near`` (a world xy): of the sampled spots, the one nearest to it first (a robot sets a thing
        down in front of itself, where it can take it again, not in the receptacle's far corner)."""
        e = st.object_extent(self, obj)
        sym = instance_symbol(receptacle)
        if sym in ("bowl", "plate"):
            q, eq = st.object_pos(self, receptacle), st.object_extent(self, receptacle)
            floor = q[2] + eq.bottom + self.cfg["objects"][sym]["t"]
            spot = np.array([q[0], q[1], floor - e.bottom + 0.003])
            return spot if accept is None or accept(spot) else None
        reg = st.fixture_region(self, receptacle)
        if reg is None:
            return None
        margin = self.cfg["sampler"]["placement_margin"]
        hx, hy = reg.half[0] - e.radius - margin, reg.half[1] - e.radius - margin
        if hx < 0 or hy < 0 or (receptacle in self.cfg["sampler"]["containers"] and e.height > 2 * reg.half[2]):
            return None
        others = []
        for other in self.active:
            if other in (obj, self.held) or st.covering_cup(self, other) is not None:
                continue
            p = st.object_pos(self, other)
            if reg.contains(p, margin=0.05):
                others.append((reg.local(p)[:2], st.object_extent(self, other).radius))
        rng = rng or np.random.default_rng(len(self.active))
        tries = [np.array(xy, dtype=float) * (hx, hy)] if xy is not None else []
        tries += [np.array([0.0, 0.0])] if xy is None else []
        tries += [rng.uniform((-hx, -hy), (hx, hy)) for _ in range(self.cfg["sampler"]["placement_tries"])]
        if xy is not None:
            tries = tries[:1]
        elif near is not None:
            tries.sort(key=lambda t: float(np.linalg.norm(reg.to_world(np.array([t[0], t[1], 0.0]))[:2] - near)))
        for t in tries:
            if all(np.linalg.norm(t - q) >= e.radius + r + margin for q, r in others):
                spot = reg.to_world(np.array([t[0], t[1], -reg.half[2] - e.bottom + 0.003]))
                if accept is None or accept(spot):
                    return spot
        return None

    def target_point(self, instance: str) -> np.ndarray:
        """Where an action on ``instance`` is aimed: handle, press site, region or body."""
        if instance in self.env.movables:
            return st.object_pos(self, instance)
        if instance.startswith("button_") or instance == "lever":
            fx = self.env.fixtures["color_changer" if instance.startswith("button_") else "fuse_box"]
            return self.d.site(fx.name_of(f"{instance}_site")).xpos.copy()
        fx = self.env.fixtures[instance]
        for local in ("handle", "start_site", "press", "surface", "inside"):
            if local in fx.site_names or local in ("start_site", "press"):
                sid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_SITE, fx.name_of(local))
                if sid >= 0:
                    return self.d.site_xpos[sid].copy()
        return self.d.xpos[self.env.fixture_body_ids[instance]].copy()

    def object_radius(self, instance: str) -> float:
        """A movable's horizontal radius (its size in the hand), 0 for anything else."""
        return st.object_extent(self, instance).radius if instance in self.env.movables else 0.0

    def hover_point(self, instance: str) -> np.ndarray:
        """A point over ``instance`` for a reach that pours, fills or cleans above it."""
        hover = float(self.cfg["robot"]["ik"]["hover"])
        if instance in self.env.movables:
            return st.object_pos(self, instance) + np.array([0.0, 0.0, st.object_extent(self, instance).top + hover])
        reg = st.fixture_region(self, instance)
        if reg is not None:
            return reg.centre + np.array([0.0, 0.0, reg.half[2]])
        return self.target_point(instance) + np.array([0.0, 0.0, hover])

    def distance_to(self, instance: str) -> float:
        x, y, _ = self.base_pose()
        p = self.target_point(instance)
        if instance in self.env.fixtures:
            reg = st.fixture_region(self, instance)
            if reg is not None:  # the nearest point of a surface or container counts
                loc = reg.local(np.array([x, y, reg.centre[2]]))
                clamped = np.clip(loc, -reg.half, reg.half)
                q = reg.to_world(clamped)
                return float(min(np.hypot(q[0] - x, q[1] - y), np.hypot(p[0] - x, p[1] - y)))
        return float(np.hypot(p[0] - x, p[1] - y))

    def in_reach(self, instance: str) -> bool:
        return self.distance_to(instance) <= self.cfg["robot"]["reach"]

    def support_fixture(self, instance: str) -> str | None:
        """The fixture ``instance`` is (a part of) or rests on, through whatever it stands on or under
        (a cup over it); None for an object on the floor or held."""
        fixture = instance if instance in self.env.fixtures else None
        if instance.startswith("button_"):
            fixture = "color_changer"
        elif instance == "lever":
            fixture = "fuse_box"
        elif fixture is None and instance in self.env.movables:
            loc = st.location_of(self, instance) if instance != self.held else None
            support = loc[1] if loc else None
            cup = st.covering_cup(self, instance)
            if cup is not None:
                loc = st.location_of(self, cup)
                support = loc[1] if loc else None
            while support is not None and support in self.env.movables:
                loc = st.location_of(self, support)
                support = loc[1] if loc else None
            fixture = support
        return fixture

    def approach_pose(self, instance: str) -> tuple[float, float, float]:
        """The base pose in front of a fixture (or of the fixture an object rests on)."""
        rc = self.cfg["robot"]
        fixture = self.support_fixture(instance)
        if fixture is not None:
            fx = self.env.fixtures[fixture]
            bid = self.env.fixture_body_ids[fixture]
            p, R = self.d.xpos[bid], self.d.xmat[bid].reshape(3, 3)
            front = fx.size[1] / 2 + rc["approach_distance"]
            target = p + R @ np.array([front, 0.0, 0.0])
            yaw = math.atan2(R[1, 0], R[0, 0]) + math.pi
            return float(target[0]), float(target[1]), _wrap(yaw)
        p = st.object_pos(self, instance)
        x, y, _ = self.base_pose()
        direction = np.array([x - p[0], y - p[1]])
        direction /= max(np.linalg.norm(direction), 1e-6)
        target = p[:2] + direction * rc["object_approach"]
        return float(target[0]), float(target[1]), float(math.atan2(-direction[1], -direction[0]))

    def base_collides(self, x: float, y: float, yaw: float) -> str | None:
        """What a base pose would hit: ``wall``, a fixture name, or None."""
        rc = self.cfg["robot"]
        cx, cy = x - 0.2 * math.cos(yaw), y - 0.2 * math.sin(yaw)
        r = rc["footprint_radius"]
        half = self.cfg["room"]["half_size"]
        if abs(cx) > half - r or abs(cy) > half - r:
            return "wall"
        # every fixture at once (path planning asks this ~50,000 times a physics mission): the point in
        # each footprint's frame, its distance to the footprint box; the first fixture it is within r of
        names, bids, ext = self._footprints()
        if not names:
            return None
        p, R = self.d.xpos[bids], self.d.xmat[bids]  # R row-major: R[:, 3 * i + j]
        dx, dy = cx - p[:, 0], cy - p[:, 1]
        lx, ly = R[:, 0] * dx + R[:, 3] * dy, R[:, 1] * dx + R[:, 4] * dy  # R.T @ (c - p)
        gap = np.hypot(lx - np.clip(lx, -ext[:, 0], ext[:, 0]), ly - np.clip(ly, -ext[:, 1], ext[:, 1]))
        hit = np.flatnonzero(gap < r)
        return names[int(hit[0])] if hit.size else None

    def _footprints(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """The fixtures' names, body ids and footprint half sizes (n, 2), kept until a reset changes them."""
        fixtures, ids = self.env.fixtures, self.env.fixture_body_ids
        have = getattr(self, "_footprint_cache", None)
        if have is None or have[0] is not fixtures or have[1] is not ids:  # another env, or its ids set again
            names = list(fixtures)
            bids = np.array([ids[n] for n in names], dtype=int)
            ext = np.array([[fixtures[n].size[1] / 2, fixtures[n].size[0] / 2] for n in names]).reshape(-1, 2)
            self._footprint_cache = have = (fixtures, ids, names, bids, ext)
        return have[2], have[3], have[4]

    def robot_at(self) -> str | None:
        x, y, _ = self.base_pose()
        best, dist = None, 0.3
        for name in self.env.fixtures:
            ax, ay, _ = self.approach_pose(name)
            dd = math.hypot(ax - x, ay - y)
            if dd < dist:
                best, dist = name, dd
        return best

    def fixture_map(self) -> dict[str, tuple[float, float, float]]:
        """The floor plan: each fixture's (x, y) centre and the radius of its footprint (half its widest side)."""
        out = {}
        for name, fx in self.env.fixtures.items():
            x, y, _ = self.d.body(fx.root_body).xpos
            out[name] = (float(x), float(y), max(fx.size[0], fx.size[1]) / 2)
        return out

    def nearest_fixture(self, x: float, y: float, among: Iterable[str] | None = None) -> str | None:
        """The fixture (of ``among``, default all) whose floor-plan centre is nearest to (x, y)."""
        plan = self.fixture_map()
        names = [f for f in (plan if among is None else among) if f in plan]
        return min(names, key=lambda f: math.hypot(plan[f][0] - x, plan[f][1] - y), default=None)

    def viewpoints(self) -> dict[str, tuple[float, float, float]]:
        """Static viewpoints per area for a find behaviour: one in front of every fixture."""
        return {name: self.approach_pose(name) for name in self.env.fixtures}

    # -- rendering -------------------------------------------------------------------------
    def renderer(self, size: int | None = None) -> CameraRenderer:
        size = int(size or self.camera_size)
        if size not in self._renderers:
            self._renderers[size] = CameraRenderer(self.m, size, size)
        return self._renderers[size]

    def render(self, camera: str | None = None, size: int | None = None) -> Frame:
        return self.renderer(size).render(self.d, camera or self.cfg["robot"]["camera"])

    def observe(self, size: int | None = None, camera: str | None = None) -> Observation:
        frame = self.render(camera, size)
        inst = np.where(frame.geom_ids >= 0, self.geom_instance[np.maximum(frame.geom_ids, 0)], -1)
        counts = np.bincount(inst[inst >= 0].ravel(), minlength=len(self.instance_ids))
        min_px = self.cfg["render"]["min_visible_pixels"]
        visible = [self.instance_ids[i] for i in np.nonzero(counts >= min_px)[0]]
        return Observation(
            frame.rgb,
            frame.depth,
            inst,
            self.instance_ids,
            visible,
            self.base_pose(),
            self.held,
            frame.K,
            frame.T_world_cam,
        )

    def look_around(self) -> list[Observation]:
        """Four views (0, 90, 180, 270 degrees) from the current spot; the world is left unchanged."""
        x, y, yaw = self.base_pose()
        qpos = self.d.qpos.copy()
        views = []
        for k in range(4):
            self.set_base_pose(x, y, _wrap(yaw + k * math.pi / 2))
            if self.held is not None:
                self.set_object_pose(self.held, self._carry_pose())
            mujoco.mj_forward(self.m, self.d)
            views.append(self.observe())
        self.d.qpos[:] = qpos
        self.set_base_pose(x, y, yaw)
        mujoco.mj_forward(self.m, self.d)
        return views

    # -- targets ---------------------------------------------------------------------------
    def resolve_mask(self, mask: np.ndarray) -> str | None:
        """Arena policy: the ground-truth instance with the highest IoU against ``mask``."""
        obs = self.observe(size=mask.shape[0])
        return resolve_by_iou(mask, obs.instance, self.instance_ids)

    def instances_of(self, symbol: str) -> list[str]:
        if symbol in self.env.fixtures:
            return [symbol]
        if symbol == "button":
            return ["button_red", "button_green", "button_blue"]
        if symbol == "lever":
            return ["lever"] if "fuse_box" in self.env.fixtures else []
        return sorted(o for o in self.active if instance_symbol(o) == symbol)

    def is_accessible(self, instance: str) -> bool:
        return instance not in self.env.movables or st.covering_cup(self, instance) is None

    # -- the batch API -----------------------------------------------------------------------
    def execute(self, batch: list[tuple[str, Any]]) -> list[StepResult]:
        """Run ``(action, target)`` pairs in order; stop after the first that does not succeed."""
        results: list[StepResult] = []
        for action, target in batch:
            t0 = time.perf_counter()
            label = "<mask>" if isinstance(target, np.ndarray) else str(target)
            self.reach_trace = []
            skill = self.skills.get(action)
            if skill is None:
                res = StepResult(action, label, None, "UnsupportedAction", f"unknown action {action!r}")
            else:
                status, resolved, message, extra = skill(self, target)
                res = StepResult(action, label, resolved, status, message)
                if extra is not None:
                    res.observation = extra
            res.robot_pose, res.held = self.base_pose(), self.held
            if self.render_every_action and res.observation is None:
                res.observation = self.observe()
            if self.frames is not None:
                self.frames.append(self.render(size=self.camera_size).rgb)
            res.seconds = time.perf_counter() - t0
            results.append(res)
            if not res.success:
                break
        if results and results[-1].observation is None:
            results[-1].observation = self.observe()
        return results

    def goto_viewpoint(self, pose: tuple[float, float, float]) -> StepResult:
        """Drive to a static viewpoint (a pose, as Arena's viewpoint navigation): the find behaviour and
        "go back to the X" use it. ``goto previous`` afterwards returns to where the robot was."""
        t0 = time.perf_counter()
        x, y, yaw = (float(v) for v in pose)
        hit = self.base_collides(x, y, yaw)
        if hit == "wall":
            res = StepResult("goto", "<viewpoint>", None, "UnsupportedNavigation", "the viewpoint is outside the room")
        else:
            from sim.skills import Failure

            self.previous = self.base_pose()
            try:
                motion = self.skills["goto"].motion
                motion.drive_to(self, motion.stand_clear(self, (x, y, yaw)))
                res = StepResult("goto", "<viewpoint>", None, "ActionSuccessful", "at the viewpoint")
            except Failure as f:  # physics: the base can be blocked on the way (a status, not a crash)
                res = StepResult("goto", "<viewpoint>", None, f.status, f.message)
        res.robot_pose, res.held = self.base_pose(), self.held
        if self.frames is not None:
            self.frames.append(self.render(size=self.camera_size).rgb)
        res.observation = self.observe()
        res.seconds = time.perf_counter() - t0
        return res

    def predicates(self) -> list[st.Predicate]:
        return st.predicates(self)


def _wrap(a: float) -> float:
    return float((a + math.pi) % (2 * math.pi) - math.pi)


def _index(instance: str) -> int:
    """``cup`` -> 1, ``cup_3`` -> 3: how many instances of the symbol the pool needs."""
    return 1 if instance == instance_symbol(instance) else int(instance.rpartition("_")[2])


def _support_order(spec: SceneSpec) -> list[str]:
    """Objects resting on fixtures first, then what rests on/under them (plates, bowls, cups)."""
    by_id = {o.id: o for o in spec.objects}
    depth: dict[str, int] = {}

    def depth_of(oid: str) -> int:
        if oid not in depth:
            o = by_id[oid]
            parent = o.on if o.on is not None else o.under
            depth[oid] = 0 if parent not in by_id else depth_of(parent) + 1
        return depth[oid]

    return sorted(by_id, key=lambda i: (depth_of(i), spec.objects.index(by_id[i])))
