"""The robosuite world in fast fidelity: skills, statuses, determinism, scene specs, rendering.

One world (one compiled env) per module; every test resets it to the scene it needs.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sim import state as st  # noqa: E402
from sim.ontology import default_ontology  # noqa: E402
from sim.scene import SceneError, SceneSpec, sample_scene  # noqa: E402
from sim.skills import STATUSES  # noqa: E402

HAND_WRITTEN = """
powered: false
seed: 7
fixtures:
  table: {slot: 1, colour: white}
  fridge: {slot: 4}
objects:
  - {id: milk, on: fridge}
  - {id: cup, on: table}
  - {id: apple, under: cup}
  - {id: mug, on: counter, dirty: true}
  - {id: bread, on: counter}
  - {id: bowl, on: table}
  - {id: lemon, on: color_changer}
"""


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    from sim.world import World

    path = tmp_path_factory.mktemp("scene") / "kitchen.yaml"
    path.write_text(HAND_WRITTEN)
    w = World(path, camera_size=64)
    w.spec_path = path
    return w


def run(world, plan):
    return [(a, t, world.execute([(a, t)])[0]) for a, t in plan]


def statuses(world, plan):
    return [r.status for _, _, r in run(world, plan)]


def test_robosuite_make_with_camera_args():
    import robosuite

    import sim.env  # noqa: F401  (registers BeastKitchen)

    env = robosuite.make(
        "BeastKitchen",
        robots="PandaOmron",
        use_camera_obs=True,
        has_offscreen_renderer=True,
        camera_names="beast_head",
        camera_heights=32,
        camera_widths=32,
        camera_depths=True,
        camera_segmentations="instance",
    )
    try:
        obs = env.reset()
        assert obs["beast_head_image"].shape == (32, 32, 3)
        assert obs["beast_head_depth"].shape[:2] == (32, 32)
        assert obs["beast_head_segmentation_instance"].max() > 0
        assert env.action_dim == 12 and "base" in env.robots[0]._action_split_indexes
    finally:
        env.close()


def test_hand_written_scene_loads(world):
    world.reset(world.spec_path)
    p = set(world.predicates())
    assert ("inside", "milk", "fridge") in p
    assert ("under", "apple", "cup") in p
    assert ("on", "bowl", "table") in p
    assert ("closed", "fridge") in p
    assert ("powered",) not in p
    assert ("dirty", "mug") in p


def test_every_skill_succeeds(world):
    world.reset(world.spec_path)
    plan = [
        ("goto", "fuse_box"),
        ("open", "fuse_box"),
        ("toggle", "lever"),
        ("close", "fuse_box"),
        ("goto", "fridge"),
        ("open", "fridge"),
        ("pickup", "milk"),
        ("goto", "table"),
        ("place", "table"),
        ("goto", "color_changer"),
        ("pickup", "lemon"),
        ("goto", "counter"),
        ("place", "counter"),
        ("goto", "table"),
        ("pickup", "cup"),
        ("place", "table"),
        ("pickup", "apple"),
        ("goto", "color_changer"),
        ("place", "color_changer"),
        ("toggle", "button_blue"),
        ("pickup", "apple"),
        ("goto", "counter"),
        ("place", "counter"),
        ("pickup", "mug"),
        ("goto", "sink"),
        ("clean", "sink"),
        ("fill", "sink"),
        ("goto", "table"),
        ("pour", "bowl"),
        ("place", "table"),
        ("goto", "counter"),
        ("pickup", "bread"),
        ("goto", "microwave"),
        ("open", "microwave"),
        ("place", "microwave"),
        ("close", "microwave"),
        ("toggle", "microwave"),
        ("goto", "lamp"),
        ("toggle", "lamp"),
        ("goto", "sink"),
        ("toggle", "sink"),
        ("rotate", "left_90"),
        ("rotate", "right_45"),
        ("move", "backward"),
        ("move", "forward"),
        ("look_around", "none"),
        ("unsure", "none"),
        ("goto", "previous"),
        ("goto", "drawer"),
        ("open", "drawer"),
        ("close", "drawer"),
        ("goto", "cabinet"),
        ("open", "cabinet"),
        ("close", "cabinet"),
    ]
    done = run(world, plan)
    failed = [(a, t, r.status, r.message) for a, t, r in done if not r.success]
    assert not failed
    assert {a for a, _, _ in done} == set(default_ontology().actions)
    p = set(world.predicates())
    for pred in [
        ("powered",),
        ("chilled", "milk"),
        ("on", "milk", "table"),
        ("colour", "apple", "blue"),
        ("cleaned", "mug"),
        ("filled", "bowl"),
        ("heated", "bread"),
        ("inside", "bread", "microwave"),
        ("on", "lamp"),
        ("on", "sink"),
        ("open", "fridge"),
        ("closed", "drawer"),
    ]:
        assert pred in p, pred
    assert ("dirty", "mug") not in p


def test_every_status_has_its_cause(world):
    world.reset(world.spec_path)
    seen = {}

    def expect(action, target, status):
        r = world.execute([(action, target)])[0]
        assert r.status == status, (action, target, r.status, r.message)
        seen[status] = True

    expect("toggle", "lamp", "TargetOutOfRange")  # from the room centre
    expect("place", "table", "ObjectNotPickedUp")  # nothing held
    expect("pickup", "fridge", "InvalidCommand")  # not afforded ...
    assert world.execute([("pickup", "fridge")])[0].resolved == "fridge"  # ... and the metadata names it
    expect("fly", "none", "UnsupportedAction")  # no such action
    expect("goto", "previous", "UnsupportedNavigation")  # nowhere to go back to
    expect("goto", "lamp", "ActionSuccessful")
    expect("toggle", "lamp", "ObjectUnpowered")  # fuse box lever is off
    expect("goto", "fridge", "ActionSuccessful")
    expect("pickup", "milk", "ReceptacleIsClosed")  # inside the closed fridge
    expect("goto", "table", "ActionSuccessful")
    expect("pickup", "apple", "TargetInaccessible")  # under the cup
    expect("pickup", "bowl", "ActionSuccessful")
    expect("pickup", "cup", "AlreadyHoldingObject")
    expect("goto", "microwave", "ActionSuccessful")
    expect("place", "microwave", "ReceptacleIsClosed")
    expect("open", "microwave", "ActionSuccessful")
    expect("place", "microwave", "ActionSuccessful")
    expect("goto", "counter", "ActionSuccessful")
    expect("pickup", "bread", "ActionSuccessful")
    expect("goto", "microwave", "ActionSuccessful")
    expect("place", "microwave", "ReceptacleIsFull")  # capacity 1
    assert set(seen) == set(STATUSES)


def test_batch_stops_at_first_failure(world):
    world.reset(world.spec_path)
    out = world.execute([("goto", "fridge"), ("pickup", "milk"), ("open", "fridge")])
    assert [r.status for r in out] == ["ActionSuccessful", "ReceptacleIsClosed"]
    assert out[-1].observation is not None and out[-1].observation.rgb.shape == (64, 64, 3)


def test_same_seed_same_scene_and_state(world):
    assert sample_scene(11).to_dict() == sample_scene(11).to_dict()
    plans = []
    for _ in range(2):
        world.reset(11)
        spec = world.spec.to_dict()
        target = sorted(world.active)[0]
        world.execute([("goto", target), ("pickup", target), ("goto", "table"), ("place", "table")])
        pos = {o: np.round(world.d.xpos[world.env.movable_body_ids[o]], 4).tolist() for o in world.active}
        plans.append((spec, world.predicates(), pos))
    assert plans[0] == plans[1]


def test_sampled_scenes_are_valid(world):
    for seed in range(20):
        world.reset(seed)
        placed = {p[1] for p in world.predicates() if p[0] in ("on", "inside", "under")}
        assert placed == world.active, seed


def test_fixture_footprints_are_the_built_sizes(world):
    from sim.scene import fixture_footprint

    for name, fx in world.env.fixtures.items():
        back, front, half = fixture_footprint(world.cfg, name)
        assert (2 * half, front - back) == pytest.approx(fx.size[:2]), name


def test_base_collides_names_the_first_fixture_a_pose_is_within_reach_of(world):
    """``World.base_collides`` (all fixtures at once) against the plain rule, fixture by fixture:
    the clearance circle round a point 0.2 m behind the base within ``footprint_radius`` of a
    footprint box; on poses over the whole room, near and far from every fixture, in two layouts."""
    import math

    def plain(x, y, yaw):
        c = np.array([x, y]) - 0.2 * np.array([math.cos(yaw), math.sin(yaw)])
        r, half = world.cfg["robot"]["footprint_radius"], world.cfg["room"]["half_size"]
        if np.any(np.abs(c) > half - r):
            return "wall"
        for name, fx in world.env.fixtures.items():
            bid = world.env.fixture_body_ids[name]
            local = world.d.xmat[bid].reshape(3, 3)[:2, :2].T @ (c - world.d.xpos[bid][:2])
            ext = np.array([fx.size[1] / 2, fx.size[0] / 2])
            if np.linalg.norm(local - np.clip(local, -ext, ext)) < r:
                return name
        return None

    rng = np.random.default_rng(0)
    half = world.cfg["room"]["half_size"]
    for seed in (0, 7):
        world.reset(seed)
        poses = [(*rng.uniform(-half, half, 2), rng.uniform(-math.pi, math.pi)) for _ in range(400)]
        poses += [world.approach_pose(f) for f in world.env.fixtures]
        got = [world.base_collides(*q) for q in poses]
        assert got == [plain(*q) for q in poses], seed
        assert {"wall", None} < set(got) and len(set(got)) > 4, set(got)  # walls, free floor, fixtures
    world.reset(world.spec_path)


def test_sampled_layouts_keep_fixtures_and_open_doors_apart(world):
    # a corner slot's fixture, turned to face the room, used to sit across its neighbours' ends
    # (a cabinet door inside a sink could never open); every door and drawer is opened fully here
    for seed in range(30):
        world.reset(seed)
        assert not st.fixture_contacts(world), seed
        st.open_every_part(world)
        assert not st.fixture_contacts(world), f"seed {seed} with every door open"
    world.reset(world.spec_path)


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"objects": [{"id": "unicorn", "on": "table"}]}, "unknown object"),
        ({"objects": [{"id": "apple", "on": "lamp"}]}, "not a receptacle"),
        ({"objects": [{"id": "apple"}]}, "exactly one of"),
        ({"objects": [{"id": "apple", "under": "mug"}, {"id": "mug", "on": "table"}]}, "only a cup"),
        ({"fixtures": {"toaster": {}}}, "unknown fixture"),
        ({"objects": [{"id": "apple", "on": "table", "colour": "plaid"}]}, "unknown colour"),
    ],
)
def test_invalid_specs_fail_clearly(bad, message):
    with pytest.raises(SceneError, match=message) as e:
        SceneSpec.from_dict(bad)
    assert "\n" not in str(e.value)


def test_overlapping_placements_fail_clearly(world):
    spec = SceneSpec.from_dict(
        {"objects": [{"id": "plate", "on": "table", "xy": [0, 0]}, {"id": "bowl", "on": "table", "xy": [0, 0]}]}
    )
    with pytest.raises(SceneError, match="no free spot"):
        world.reset(spec)
    world.reset(world.spec_path)


def test_scene_config_overrides_are_checked():
    from sim.scene import load_scene_config, override_config

    cfg = override_config(load_scene_config(), ["physics.control_every=2", "physics.base.kp=1.5"])
    assert cfg["physics"]["control_every"] == 2 and cfg["physics"]["base"]["kp"] == 1.5
    for bad in ("physics.control_evry=2", "physics.base.kp", "nope.kp=1"):
        with pytest.raises(SceneError, match="no such key") as e:
            override_config(load_scene_config(), [bad])
        assert "\n" not in str(e.value)


def test_a_world_with_other_fixture_dimensions_gets_its_own_model(world):
    """The compiled env is cached; a World whose config gives the shelf another height, built in the
    same process as one with the default, was handed the default's model (the cache was keyed by the
    fixtures' names only): the low-shelf tests of test_physics.py ran on the 1.5 m shelf."""
    from sim.scene import load_scene_config, override_config
    from sim.world import World

    def top_board(w) -> float:
        g = w.m.geom("shelf_body_top").id
        return float(w.d.geom_xpos[g][2] + w.m.geom_size[g][2])

    low = World(world.spec_path, config=override_config(load_scene_config(), ["fixtures.shelf.height=1.2"]))
    assert abs(top_board(low) - 1.2) < 1e-6
    assert abs(top_board(world) - load_scene_config()["fixtures"]["shelf"]["height"]) < 1e-6


def test_spec_round_trips(tmp_path):
    spec = sample_scene(3)
    for name in ("s.yaml", "s.json"):
        spec.save(tmp_path / name)
        assert SceneSpec.load(tmp_path / name).to_dict() == spec.to_dict()


def test_lamp_changes_pixels(world):
    world.reset(world.spec_path)
    world.execute([("goto", "fuse_box"), ("open", "fuse_box"), ("toggle", "lever"), ("goto", "lamp")])
    world.execute([("rotate", "right_45")])  # the bulb sits above the view centre; look from the side
    off = world.render(camera="overview", size=64).rgb.astype(int)
    world.execute([("toggle", "lamp")])
    on = world.render(camera="overview", size=64).rgb.astype(int)
    assert np.abs(on - off).sum() > 0
    assert ("on", "lamp") in world.predicates()


def test_depth_is_metric_and_backprojects_onto_the_object(world):
    from sim.camera import backproject

    world.reset(world.spec_path)
    world.execute([("goto", "counter")])
    obs = world.observe(size=64)
    assert "mug" in obs.visible or "bread" in obs.visible
    name = "mug" if "mug" in obs.visible else "bread"
    pts = backproject(obs.depth, obs.K, obs.T_world_cam, obs.mask_of(name))
    body = world.d.xpos[world.env.movable_body_ids[name]]
    assert np.linalg.norm(pts.mean(0) - body) < 0.08
    cam = obs.T_world_cam[:3, 3]
    assert 0.3 < float(np.median(obs.depth[obs.mask_of(name)])) < np.linalg.norm(body - cam) + 0.1


def test_mask_target_resolves_by_iou(world):
    world.reset(world.spec_path)
    world.execute([("goto", "counter")])
    obs = world.observe(size=64)
    name = obs.visible[[instance in world.active for instance in obs.visible].index(True)]
    r = world.execute([("pickup", obs.mask_of(name))])[0]
    assert r.status == "ActionSuccessful" and r.resolved == name and world.held == name


def test_look_around_returns_four_views_and_keeps_the_world(world):
    world.reset(world.spec_path)
    before = world.d.qpos.copy()
    r = world.execute([("look_around", "none")])[0]
    assert r.success and len(r.observation.views) == 4
    assert np.allclose(before[world._robot_qadr], world.d.qpos[world._robot_qadr], atol=1e-6)


def test_physics_skills_cover_every_action_and_refuse_a_fast_world(world):
    """Every action has a physics skill (tests/test_physics.py runs them); called on a world built
    for fast fidelity they refuse instead of mixing kinematic and controlled motion."""
    from sim.skills import skills_for

    skills = skills_for("physics")
    assert set(skills) == set(default_ontology().actions)
    status, _, _, _ = skills["goto"](world, "table")
    assert status == "UnsupportedAction"


def _arm(world):
    return world.d.qpos[world._arm_qadr].copy()


def test_pickup_and_open_move_the_arm_and_return_to_carry(world):
    world.reset(world.spec_path)
    carry = np.asarray(world.cfg["robot"]["arm_carry_qpos"])
    tol = world.arm.tolerance
    for action, target in [("goto", "fridge"), ("open", "fridge"), ("pickup", "milk")]:
        poses: list = []
        world.arm_observer = lambda w, r, poses=poses: poses.append((_arm(w), w.arm.grip(), r.target))
        base = world.base_pose()
        r = world.execute([(action, target)])[0]
        world.arm_observer = None
        assert r.success, (action, r.message)
        if action == "goto":
            assert not world.reach_trace
            continue
        assert poses and world.reach_trace[0].residual <= tol
        assert all(np.abs(q - carry).max() > 0.05 for q, _, _ in poses)  # the arm moved out of carry
        assert all(np.linalg.norm(grip - goal) <= tol for _, grip, goal in poses)  # and the grip got there
        assert np.allclose(_arm(world), carry) and world.d.qpos[world._torso_qadr] == 0.0
        assert np.allclose(world.base_pose(), base, atol=1e-6)  # a base roll during a reach rolls back
    assert world.reach_trace[0].label == "milk" and world.held == "milk"
    assert ("holding", "milk") in world.predicates()


def test_door_is_followed_along_its_arc(world):
    world.reset(world.spec_path)
    world.execute([("goto", "fridge")])
    r = world.execute([("open", "fridge")])[0]
    assert r.success and len(world.reach_trace) >= 2
    held = [t for t in world.reach_trace if t.ok(world.arm.tolerance)]
    assert len({tuple(np.round(t.target, 3)) for t in held}) >= 2  # the handle moved and the gripper kept it


def test_opening_what_is_open_succeeds_without_moving(world):
    """A scene may start with a door open; "open" then has nothing to do (in physics, taking the handle
    and following no arc pushed the door shut), and "close" on a closed door likewise."""
    from sim.scene import SceneSpec

    spec = SceneSpec.load(world.spec_path)
    spec.fixtures["fridge"].open = True
    world.reset(spec)
    hinge = world.env.fixtures["fridge"].name_of("door_hinge")
    q0 = float(world.d.joint(hinge).qpos[0])
    out = world.execute([("goto", "fridge"), ("open", "fridge")])
    assert [r.status for r in out] == ["ActionSuccessful"] * 2 and out[1].message == "fridge already open"
    assert float(world.d.joint(hinge).qpos[0]) == q0 and ("open", "fridge") in world.predicates()
    out = world.execute([("close", "fridge"), ("close", "fridge")])
    assert [r.message for r in out] == ["fridge closed", "fridge already closed"] and all(r.success for r in out)


def test_unreachable_reach_is_target_out_of_range(world):
    world.reset(world.spec_path)
    out = world.execute([("goto", "counter"), ("pickup", "bread"), ("goto", "trash_can"), ("place", "trash_can")])
    assert all(r.success for r in out), [r.message for r in out]
    r = world.execute([("pickup", "bread")])[0]  # on the bin's floor, below the arm's reach
    assert r.status == "TargetOutOfRange" and "cannot reach" in r.message
    assert world.held is None and world.reach_trace[-1].residual > world.arm.tolerance
    assert np.allclose(_arm(world), world.cfg["robot"]["arm_carry_qpos"])
    assert ("on", "bread", "trash_can") in world.predicates()


def test_close_is_blocked_by_an_object_in_the_door_arc(world):
    import mujoco

    from sim import state as st

    world.reset(world.spec_path)
    world.execute([("goto", "counter"), ("pickup", "bread"), ("goto", "cabinet"), ("open", "cabinet")])
    world.execute([("place", "cabinet")])
    fx = world.env.fixtures["cabinet"]
    R = world.d.xmat[world.env.fixture_body_ids["cabinet"]].reshape(3, 3)
    inside = st.fixture_region(world, "cabinet")
    front = inside.centre + R[:, 0] * (fx.size[1] / 2 - 0.01)  # across the door plane
    front[2] = st.object_pos(world, "bread")[2]
    world.set_object_pose("bread", front)
    mujoco.mj_forward(world.m, world.d)
    assert st.door_blockers(world, "cabinet", closing=True) == ["bread"]
    r = world.execute([("close", "cabinet")])[0]
    assert (r.status, r.message) == ("TargetInaccessible", "something is blocking the cabinet door")
    assert ("open", "cabinet") in world.predicates()
    world.set_object_pose("bread", inside.centre - np.array([0, 0, inside.half[2] - 0.05]))
    world.settle()
    assert world.execute([("close", "cabinet")])[0].success


def test_arm_stays_out_of_the_head_camera(world):
    world.reset(world.spec_path)
    world.execute([("goto", "table")])
    frame = world.render(size=64)
    m = world.m
    robot = {g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith(("robot0_", "gripper0_"))}
    assert not robot & set(np.unique(frame.geom_ids).tolist())


def test_gl_contexts_are_freed_before_the_egl_display_ends():
    # A context that garbage collection frees after mujoco's exit hook terminated the EGL display
    # prints a traceback after the program's last words (a Ctrl-C'd mission run's "--resume" hint).
    import subprocess
    import sys
    from pathlib import Path

    code = """
import atexit
import mujoco
from sim.camera import new_renderer
m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>")
kept = {}
# registered before mujoco's own hook (made with the first context), so it runs after the display ended
atexit.register(lambda: print("freed" if kept["r"]._gl_context is None and kept["c"]._context is None else "alive"))
kept["r"] = new_renderer(m, 16, 16)
kept["r"].update_scene(mujoco.MjData(m))
kept["r"].render()
kept["c"] = mujoco.GLContext(16, 16)  # one made without a Renderer, as robosuite's offscreen context is
raise SystemExit(130)
"""
    env = dict(os.environ, MUJOCO_GL="egl", PYOPENGL_PLATFORM="egl")
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=Path(__file__).parents[1], env=env, capture_output=True, text=True
    )
    assert res.returncode == 130, res.stderr[-2000:]
    assert res.stdout.split() == ["freed"] and "Exception ignored" not in res.stderr, res.stdout + res.stderr[-2000:]
