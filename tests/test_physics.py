"""Physics fidelity: each implemented skill, driven by the robot's controllers, on a fixed scene.

Every assertion reads MuJoCo state back (predicates, joint qpos, contacts, weld activity). One
world per module; each test resets it to the scene it needs.
"""

from __future__ import annotations

import copy
import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sim import state as st  # noqa: E402

SCENE = """
powered: true
seed: 7
fixtures:
  table: {slot: 1, colour: white}
  fridge: {slot: 4}
objects:
  - {id: milk, on: fridge}
  - {id: cup, on: table}
  - {id: apple, under: cup}
  - {id: mug, on: counter}
  - {id: bread, on: counter}
  - {id: bowl, on: table}
  - {id: lemon, on: color_changer}
"""


def kitchen(tmp_path_factory, overrides: tuple[str, ...] = ()):
    """A physics World of SCENE (its spec file kept as ``spec_path``), with scene config ``overrides``."""
    from sim.scene import load_scene_config, override_config
    from sim.world import World

    path = tmp_path_factory.mktemp("scene") / "kitchen.yaml"
    path.write_text(SCENE)
    cfg = override_config(load_scene_config(), list(overrides)) if overrides else None
    w = World(path, fidelity="physics", camera_size=32, config=cfg)
    w.spec_path = path
    return w


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    return kitchen(tmp_path_factory)


@pytest.fixture(scope="module")
def low_shelf(tmp_path_factory):
    """The kitchen with the shelf's top board 0.37 m over its middle one (``fixtures.shelf.height``
    1.2, the default before session 22): too low for a hand pointing down, so the side grasp, the
    front entry and the stop-short check are what take things from it."""
    return kitchen(tmp_path_factory, ("fixtures.shelf.height=1.2",))


def do(world, *plan):
    out = world.execute(list(plan))
    assert all(r.success for r in out), [(r.action, r.target, r.status, r.message) for r in out]
    return out


def layout(tmp_path, seed: int, slots: dict, objects: str = "{id: mug, on: table}", powered: bool = True) -> object:
    """A scene file with a bench_physics seed's fixtures (those given) in their slots, powered, a mug on the
    table (or the one object given)."""
    path = tmp_path / f"seed{seed}.yaml"
    path.write_text(
        f"powered: {str(powered).lower()}\nseed: {seed}\nfixtures:\n"
        + "".join(f"  {name}: {{slot: {slot}}}\n" for name, slot in slots.items())
        + f"objects:\n  - {objects}\n"
    )
    return path


def alone_in(world, seed: int, obj: str, box: str):
    """Reset ``world`` to seed ``seed`` with ``obj`` moved alone into ``box``, opened by the scene spec
    (as ``bench_pickup.py --onto``). Returns the physics motion."""
    world.reset(seed)
    spec = copy.deepcopy(world.spec)
    for o in spec.objects:
        if o.id == obj:
            o.on, o.xy, o.under = box, None, None
    spec.objects = [o for o in spec.objects if o.id == obj or (o.on != box and o.under != obj)]
    spec.fixtures[box].open = True
    world.reset(spec)
    return world.skills["goto"].motion


def mission_scene(seed: int, fixtures: dict[str, int], objects: dict[str, str]):
    """The scene of a Table 4 mission of the suite: fixtures in their slots, objects on their supports, powered."""
    from sim.scene import SceneSpec

    return SceneSpec.from_dict(
        {
            "seed": seed,
            "powered": True,
            "fixtures": {name: {"slot": slot} for name, slot in fixtures.items()},
            "objects": [{"id": name, "on": on} for name, on in objects.items()],
        }
    )


def put_in_open_drawer(world, obj: str) -> None:
    """Open the drawer, take ``obj`` and place it in the drawer: it must end inside, the tray still out
    (within 5 cm of how far it was open)."""
    do(world, ("goto", "drawer"), ("open", "drawer"), ("goto", obj), ("pickup", obj), ("goto", "drawer"))
    slide = world.d.joint(world.env.fixtures["drawer"].name_of("tray_slide"))
    opened = float(slide.qpos[0])
    do(world, ("place", "drawer"))
    assert st.location_of(world, obj) == ("inside", "drawer"), st.location_of(world, obj)
    assert opened - float(slide.qpos[0]) < 0.05, (opened, float(slide.qpos[0]))  # the tray stayed out


def side_out_onto_the_counter(world, box: str, obj: str, pitch: float) -> None:
    """Open ``box``; its side grasp of ``obj`` must point ``pitch`` degrees down; take it out from the
    side and put it on the counter."""
    motion = world.skills["goto"].motion
    do(world, ("goto", box), ("open", box))
    side = motion._side_target(world, obj, world.env.movable_body_ids[obj])
    assert side is not None and side[4] == pitch, side
    do(world, ("pickup", obj))
    assert world.held == obj and motion.grasp_kind == "side"
    do(world, ("goto", "counter"), ("place", "counter"))
    assert world.held is None and ("on", obj, "counter") in world.predicates()


def bench_scene(world, tmp_path, seed: int, slots: dict, obj: str, on: str, pose, steps, powered: bool = True):
    """Reset ``world`` to bench_physics seed ``seed``'s layout with only ``obj`` (on ``on``, at ``pose``,
    where the seed has it), and run the episode's ``steps`` before the one under test (their statuses
    as they come: a refused move is part of how the base arrives). Returns the physics motion."""
    world.reset(layout(tmp_path, seed, slots, objects=f"{{id: {obj}, on: {on}}}", powered=powered))
    world.set_object_pose(obj, np.array(pose))
    motion = world.skills["goto"].motion
    motion.hold(world, 5)
    for step in steps:
        world.execute([step])
    return motion


def test_physics_is_selected_and_steps_the_controllers(world):
    from sim.physics_motion import PhysicsMotion

    motion = world.skills["goto"].motion
    assert isinstance(motion, PhysicsMotion)
    assert set(world.env.robots[0]._action_split_indexes) >= {"right", "torso", "base", "right_gripper"}
    world.reset(world.spec_path)
    s0 = motion.steps
    do(world, ("goto", "table"))
    assert motion.steps - s0 > 10  # it drove there through control steps, not a teleport
    x, y, yaw = world.base_pose()
    ax, ay, ayaw = world.approach_pose("table")
    assert math.hypot(x - ax, y - ay) < 0.05 and abs(yaw - ayaw) < 0.08
    assert ("robot_at", "table") in world.predicates()


def test_a_blocked_viewpoint_is_a_status_not_a_crash(world):
    """The find behaviour's viewpoint drive: no way into a pose inside the table (or a base stopped
    short on the way) is answered with the status; the skill's Failure raised out of the agent before."""
    world.reset(world.spec_path)
    p = world.d.body(world.env.fixtures["table"].root_body).xpos
    res = world.goto_viewpoint((float(p[0]), float(p[1]), 0.0))
    assert not res.success and res.status == "UnsupportedNavigation" and res.message
    assert res.observation is not None  # the agent still gets its view


def test_rotate_and_move(world):
    world.reset(world.spec_path)
    do(world, ("goto", "table"))
    x0, y0, yaw0 = world.base_pose()
    do(world, ("rotate", "left_90"))
    x1, y1, yaw1 = world.base_pose()
    assert abs(((yaw1 - yaw0 + math.pi) % (2 * math.pi) - math.pi) - math.pi / 2) < 0.08
    assert math.hypot(x1 - x0, y1 - y0) < 0.05  # turned in place
    do(world, ("move", "backward"))
    x2, y2, _ = world.base_pose()
    assert abs(math.hypot(x2 - x1, y2 - y1) - world.cfg["robot"]["move_step"]) < 0.05


def test_pickup_holds_with_both_fingers_and_place_rests_on_the_table(world):
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    do(world, ("goto", "counter"), ("pickup", "bread"))
    body = world.env.movable_body_ids["bread"]
    assert world.held == "bread" and ("holding", "bread") in world.predicates()
    assert all(motion._pad_contacts(world, {body}))  # real contact on both finger pads
    assert world.d.eq_active[world._physics_weld] == 1  # the assist engaged only after that
    assert st_pos(world, "bread")[2] > 0.95  # lifted off the 0.9 m counter
    do(world, ("goto", "table"), ("place", "table"))
    assert world.held is None and ("on", "bread", "table") in world.predicates()
    assert not world.d.eq_active.any()


def test_a_pick_back_from_out_of_reach_lets_go_and_puts_the_thing_back_in_its_spot(world):
    """The explorer's pick-back (``world_rules.place_at``) with the spot out of the arm's reach: the
    kinematic put-back switches the grasp weld off and opens the hand, so the thing stays in its
    spot and nothing else moves. It kept the weld on (clean_deliver-000 with a learned graph): the
    can, set into the sink while still welded to the hand, was torn back into it and the bottle
    beside the spot was flung out of the room; the can then rode along in the 'empty' hand."""
    from runtime.explore import world_rules as wr

    world.reset(world.spec_path)
    spot = st_pos(world, "bread").copy()
    do(world, ("goto", "counter"), ("pickup", "bread"))
    others = {o: st_pos(world, o).copy() for o in world.active if o != "bread"}
    do(world, ("goto", "fridge"))
    x, y, _ = world.base_pose()
    assert math.hypot(spot[0] - x, spot[1] - y) > world.cfg["robot"]["reach"]  # the premise
    assert wr.place_at(world, spot)
    assert world.held is None and not world.d.eq_active.any()
    assert np.linalg.norm(st_pos(world, "bread") - spot) < 0.05 and st.location_of(world, "bread") == ("on", "counter")
    moved = {o: float(np.linalg.norm(st_pos(world, o) - p)) for o, p in others.items()}
    assert max(moved.values()) < 0.05, moved
    do(world, ("goto", "table"))  # the hand is empty: the bread does not come along
    assert np.linalg.norm(st_pos(world, "bread") - spot) < 0.05


def test_a_thing_let_go_off_its_spot_is_placed_if_it_rests_on_what_the_spot_is_on(world):
    """``place``: let go, a thing that came to rest more than ``place.rest_tolerance`` off its spot
    but on or in what the spot is on or in is placed (a banana turned as it was let go in the
    microwave, 0.12 m off its spot, was reported as failed, 17 times in the Table 4 run at 3359bb3);
    off the receptacle, or higher or lower than the tolerance, it is not."""
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    rest = st_pos(world, "mug").copy()  # standing on the counter, as let go there
    reg = st.fixture_region(world, "counter")
    tol = float(world.cfg["physics"]["place"]["rest_tolerance"])
    shifts = [rest + np.array([dx, dy, 0.0]) for dx, dy in ((0.15, 0), (-0.15, 0), (0, 0.15), (0, -0.15))]
    aside = next(p for p in shifts if reg.contains(p, margin=0.0))
    assert float(np.linalg.norm((aside - rest)[:2])) > tol and st.location_at(world, aside, "mug") == ("on", "counter")
    assert motion.missed_spot(world, "mug", rest) is None
    assert motion.missed_spot(world, "mug", aside) is None  # 0.15 m off, on the counter all the same
    far = reg.centre + (aside - rest) * 8  # well off the counter
    assert st.location_at(world, far, "mug") != ("on", "counter")
    assert "came to rest" in motion.missed_spot(world, "mug", far)
    assert "above the spot" in motion.missed_spot(world, "mug", aside + np.array([0.0, 0.0, 2 * tol]))


def test_a_plate_is_pinched_at_its_rim_carried_and_set_down_flat(world, tmp_path):
    """A plate is a shallow bowl (a 2.5 cm rim round its floor): the fingers pinch the rim nearest the
    robot, both pads on it, and it is carried and set down lying flat. As a flat 1.2 cm disc it was
    refused ("too wide for the gripper (0.20 m)": bench_physics seeds 7, 50, 65, 82)."""
    world.reset(layout(tmp_path, 7, {"table": 1, "fridge": 4}, objects="{id: plate, on: table}"))
    motion = world.skills["goto"].motion
    body = world.env.movable_body_ids["plate"]
    z0 = float(st_pos(world, "plate")[2])
    do(world, ("goto", "table"), ("pickup", "plate"))
    assert world.held == "plate" and all(motion._pad_contacts(world, {body}))
    assert world.d.eq_active[world._physics_weld] == 1 and float(st_pos(world, "plate")[2]) > z0 + 0.1
    do(world, ("goto", "counter"), ("place", "counter"))
    up = world.d.xmat[body].reshape(3, 3)[2, 2]
    assert world.held is None and ("on", "plate", "counter") in world.predicates() and up > math.cos(math.radians(5))
    world.reset(world.spec_path)


def test_a_bowl_is_pinched_square_across_one_wall_panel_and_held(world):
    """A ring's wall is flat panels: the fingers close along one panel's normal (not the bare
    direction to the robot, up to 18 degrees askew), squeezing past their closed stop, and the
    bowl, pinched at one side of its wall, follows the probe lift instead of tilting out."""
    import math

    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    do(world, ("goto", "table"))
    body = world.env.movable_body_ids["bowl"]
    z0 = float(st_pos(world, "bowl")[2])
    do(world, ("pickup", "bowl"))
    assert world.held == "bowl" and all(motion._pad_contacts(world, {body}))
    assert float(st_pos(world, "bowl")[2]) > z0 + 0.05
    _, R = motion._grip_pose(world)
    Rb = world.d.xmat[body].reshape(3, 3)
    rel = math.degrees(math.atan2(R[1, 0], R[0, 0]) - math.atan2(Rb[1, 0], Rb[0, 0]))
    assert min(abs(rel - 36 * round(rel / 36)), 36) < 4  # along a panel normal (10 panels, 36 degrees apart)
    acts = world.env.robots[0]._ref_actuators_indexes_dict["right_gripper"]
    assert world.m.actuator_ctrlrange[acts].min() < 0 < world.m.actuator_ctrlrange[acts].max()
    do(world, ("place", "table"))


def test_place_into_the_trash_can_lets_go_above_its_rim(world):
    """The floor inside the 0.5 m bin is out of the arm's reach; the bread is let go over the rim
    and counts once it rests inside."""
    from sim import state as st

    world.reset(world.spec_path)
    do(world, ("goto", "counter"), ("pickup", "bread"), ("goto", "trash_can"), ("place", "trash_can"))
    assert world.held is None and st.location_of(world, "bread")[1] == "trash_can"
    assert not world.d.eq_active.any()


def test_a_shelf_grasp_in_a_later_episode_comes_in_from_the_front(world):
    """Missions reset one world per mission. After an earlier episode the controllers' goals are
    those of the robot as reset (the torso no longer drives to where the last episode left it),
    and a grasp under the shelf's top board goes in front of the shelf first: a joint path
    straight from the carry pose swept the hand through that board and the bowl was never reached."""
    from sim.scene import SceneSpec

    world.reset(world.spec_path)
    do(world, ("goto", "counter"), ("pickup", "bread"), ("goto", "table"), ("place", "table"))
    spec = SceneSpec.load(world.spec_path)
    for o in spec.objects:
        if o.id == "bowl":
            o.on = "shelf"
    world.reset(spec)
    motion = world.skills["goto"].motion
    torso = world.env.robots[0].part_controllers["torso"]
    assert abs(float(np.ravel(torso.goal_qpos)[0]) - motion._torso(world)) < 1e-3  # nothing left of the last episode
    # nor of the hand's: the goal is where the hand is now, not where the last episode left it (the
    # controllers' copies of the robot's state were stale at the reset, and a scene went differently
    # after another one than in a fresh world)
    arm = world.env.robots[0].part_controllers["right"]
    goal = np.array(arm.goal_pos)
    arm.update(force=True)
    assert np.allclose(goal, arm.ref_pos, atol=1e-4), (goal, arm.ref_pos)
    do(world, ("goto", "bowl"), ("pickup", "bowl"))
    assert world.held == "bowl" and motion._entry_point is not None


def test_an_episode_after_a_reset_runs_step_for_step_as_one_before_it(world):
    """A reset leaves nothing of the episode before: the gripper's command ramp (robosuite keeps it
    on the gripper model, 0.2 a step towards the action) was what the last episode left, so after a
    grasp the fingers of the next episode shut for its first steps, and bench_physics' seed 62 went
    differently after seeds 50-61 in the same world than alone."""
    motion = world.skills["goto"].motion

    def episode() -> np.ndarray:
        world.reset(world.spec_path)
        qpos = []
        motion.observer = lambda w: qpos.append(w.d.qpos.copy())
        try:
            motion.hold(world, 8)
        finally:
            motion.observer = None
        return np.array(qpos)

    first = episode()
    motion._gripper(world, close=True)  # the last episode ended with the hand shut
    assert np.array_equal(episode(), first)


def test_a_cup_under_the_shelf_top_board_is_taken_from_the_side(low_shelf):
    """On the low shelf's middle level the top board is 0.26 m over the cup's grasp point; a hand pointing
    down has link 6 about 0.3 m above the grip and met the board in front of the shelf. The hand
    comes in level instead, fingers across the cup's foot, and carries it out, level: the carry posture
    (hand pointing down) would lay it on its side, and it would be put down lying."""
    world = low_shelf
    from sim.scene import SceneSpec

    spec = SceneSpec.load(world.spec_path)
    for o in spec.objects:
        if o.id == "cup":
            o.on, o.xy = "shelf", None
        if o.id == "apple":  # it stays on the table, not under the cup
            o.under, o.on = None, "table"
    world.reset(spec)
    motion = world.skills["goto"].motion
    body = world.env.movable_body_ids["cup"]

    def axis() -> np.ndarray:
        return world.d.xmat[body].reshape(3, 3)[:, 2].copy()

    stood = axis()
    do(world, ("goto", "cup"), ("pickup", "cup"))
    assert world.held == "cup" and motion.grasp_kind == "side"
    assert st.object_pos(world, "cup")[2] > 0.9  # lifted clear of the shelf, in the carry pose
    assert stood @ axis() > math.cos(math.radians(30))  # carried about as it stood (the top-down carry: 90)
    # held level over the sink to rinse it: planned with the hand pointing down, the OSC could not turn
    # the level hand there ("the cup did not get over the sink": bench_physics seed 0's cup_2)
    do(world, ("goto", "sink"), ("clean", "sink"))
    do(world, ("goto", "table"), ("place", "table"))
    assert world.held is None and ("on", "cup", "table") in world.predicates()
    assert stood @ axis() > math.cos(math.radians(10))  # put down standing, not lying


def test_a_mug_on_the_shelf_is_pinched_at_its_wall_from_above(world):
    """bench_physics seed 59: under the 1.2 m shelf's top board link 5 met the board and the mug (a ring,
    never taken from the side) slipped twice. With the top board 0.67 m over the middle one the hand
    comes down on the wall as on the counter, and the mug is carried off and set on the table."""
    from sim.scene import SceneSpec

    spec = SceneSpec.load(world.spec_path)
    for o in spec.objects:
        if o.id == "mug":
            o.on, o.xy = "shelf", None
    world.reset(spec)
    motion = world.skills["goto"].motion
    do(world, ("goto", "mug"), ("pickup", "mug"))
    assert world.held == "mug" and motion.grasp_kind == "top"
    assert st.object_pos(world, "mug")[2] > 1.0  # lifted off the shelf to the carry pose
    do(world, ("goto", "table"), ("place", "table"))
    assert world.held is None and ("on", "mug", "table") in world.predicates()
    world.reset(world.spec_path)


def test_a_hand_is_not_clear_where_it_would_be_inside_a_panel(world):
    """bench_physics seed 60: a can 7.5 cm in front of the shelf's back panel, its fingers closing
    towards the panel: the rays down from 0.3 m over the grip start inside the 1.5 m panel and find no
    surface, and the hand came down onto the panel's edge (stopped 8 cm short). A hand end inside a
    fixture's box is not clear, and the grasp closes along a line that keeps the hand off the panel."""
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    reg = st.fixture_region(world, "shelf")
    inward, across = motion._inward(reg)
    p = reg.to_world([-0.076, 0.0, 0.0])
    p[2] = reg.bottom_z + 0.05
    world.set_object_pose("bread", p)
    motion.hold(world, 5)
    body = world.env.movable_body_ids["bread"]
    point = st.object_pos(world, "bread")
    assert not motion._hand_clear(world, point, inward, body, fingers=True)  # an end in the back panel
    assert motion._hand_clear(world, point, across, body, fingers=True)
    _, u = motion._grasp_target(world, "bread")
    assert abs(float(u @ inward)) < 0.75, u  # not towards the panel
    world.reset(world.spec_path)


def test_a_carton_taken_from_the_side_is_set_down_standing_on_the_table(low_shelf, tmp_path):
    """bench_physics seed 25: the milk, taken level from the shelf, was lowered onto the table by
    the OSC, which stalled the level hand 4 cm over it; let go there, the carton fell over ("came to
    rest 0.11 m beside and -0.07 m above the spot"). A level-held object is now set down on an open
    surface as into a container: joint paths down until it touches, out back along the approach."""
    world = low_shelf
    slots = dict(table=6, counter=7, shelf=10, cabinet=0, drawer=1, microwave=8, fridge=4, sink=5)
    slots.update(time_machine=3, color_changer=2, fuse_box=9, trash_can=15, lamp=13)
    # the episode's own steps, so that the base comes to the table as it did (its move is refused)
    steps = [("goto", "microwave"), ("rotate", "left_90"), ("move", "backward")]
    motion = bench_scene(world, tmp_path, 25, slots, "milk", "shelf", [-1.83506, 0.0000751, 0.86075], steps, False)
    do(world, ("goto", "milk"), ("pickup", "milk"))
    assert motion.grasp_kind == "side"
    do(world, ("goto", "table"), ("place", "table"))
    up = world.d.xmat[world.env.movable_body_ids["milk"]].reshape(3, 3)[2, 2]
    assert ("on", "milk", "table") in world.predicates() and up > math.cos(math.radians(10))
    world.reset(world.spec_path)


def test_a_cereal_box_is_pinched_by_the_pads_near_its_top(world, tmp_path):
    """bench_physics seed 62: the cereal's 3 cm sides, gripped 3 cm below its top, met the finger links
    above the pads first; the pads closed to 3.7 cm with one of them on the box, and both tries slipped.
    Gripped ``grasp.depth_of.cereal`` (1.2 cm) below its top, only the pads meet it."""
    slots = dict(table=3, counter=11, shelf=2, cabinet=0, drawer=6, microwave=10, fridge=4, sink=1)
    slots.update(time_machine=7, color_changer=8, fuse_box=14, trash_can=13, lamp=9)
    steps = [("goto", "fridge"), ("rotate", "right_90"), ("move", "backward")]
    motion = bench_scene(world, tmp_path, 62, slots, "cereal", "table", [-1.3842, -1.73477, 0.82458], steps)
    body = world.env.movable_body_ids["cereal"]
    do(world, ("goto", "cereal"), ("pickup", "cereal"))
    assert world.held == "cereal" and all(motion._pad_contacts(world, {body}))
    assert world.d.eq_active[world._physics_weld] == 1
    world.reset(world.spec_path)


def test_a_hand_that_stops_short_under_a_shelf_board_is_target_out_of_range(low_shelf, tmp_path):
    """bench_physics seed 39: the hand, going in under the shelf's board to the cereal at its back,
    stalled 0.22 m short and closed on nothing ("the grasp of the cereal slipped"). It is not closed
    there: TargetOutOfRange (the agent's recovery drives closer and retries), the arm back at the carry
    pose, the cereal where it stood."""
    world = low_shelf
    slots = dict(table=5, counter=4, shelf=6, cabinet=8, drawer=3, microwave=11, fridge=9, sink=7)
    slots.update(time_machine=10, color_changer=0, fuse_box=2, trash_can=1, lamp=15)
    steps = [("goto", "trash_can"), ("rotate", "right_90"), ("move", "backward"), ("goto", "cereal")]
    motion = bench_scene(world, tmp_path, 39, slots, "cereal", "shelf", [2.01659, 0.85143, 0.87458], steps)
    p0 = st_pos(world, "cereal").copy()
    r = world.execute([("pickup", "cereal")])[0]
    assert r.status == "TargetOutOfRange" and "short of the cereal" in r.message, (r.status, r.message)
    assert world.held is None and motion._grip < 0 and not world.d.eq_active.any()
    lp, _ = motion._ctx(world)["carry"]
    bp, bR = motion._base_frame(world)
    assert np.linalg.norm(motion._grip_pose(world)[0] - (bp + bR @ lp)) < 0.05  # tucked again
    assert np.linalg.norm(st_pos(world, "cereal") - p0) < 0.01
    world.reset(world.spec_path)


def test_a_cup_in_the_time_machine_is_taken_from_the_side(world, tmp_path):
    """Table 4 find_hidden-001 (seed 16001's time machine in slot 1): from above, under the time machine's
    top, the hand stopped 0.18-0.22 m short of the cup; the time machine is now a ``grasp.side_under``."""
    world.reset(
        layout(
            tmp_path,
            16001,
            {"time_machine": 1, "microwave": 0, "counter": 2, "table": 3},
            "{id: cup, on: time_machine}",
        )
    )
    do(world, ("goto", "time_machine"), ("open", "time_machine"), ("pickup", "cup"))
    _, R = world.skills["goto"].motion._grip_pose(world)
    assert world.held == "cup" and abs(R[2, 2]) < 0.5  # the hand level, not pointing down


def test_a_bottle_low_in_the_time_machine_is_taken_by_a_hand_pointing_further_down(world):
    """Table 4 repair_deliver-015 (also -001, -023, -029: a can or a bottle in the time machine): the
    side grip 5 cm over the box's floor, the hand ``grasp.side_pitch`` down had its forearm (link 5) on
    the floor's front edge, stopped 3 cm short, and the pads closed in front of the bottle. A grip that
    low in a box points ``grasp.box_pitch`` down; the bottle comes out and onto the counter."""
    fixtures = {"table": 15, "counter": 10, "shelf": 12, "cabinet": 7, "drawer": 5, "microwave": 4, "fridge": 1}
    fixtures |= {"sink": 9, "time_machine": 2, "color_changer": 0, "fuse_box": 3, "trash_can": 8, "lamp": 11}
    world.reset(mission_scene(10015, fixtures, {"bottle": "time_machine", "bowl": "counter"}))
    side_out_onto_the_counter(world, "time_machine", "bottle", world.cfg["physics"]["grasp"]["box_pitch"])


def test_a_lemon_in_the_time_machine_is_taken_by_a_hand_pointing_that_boxs_low_pitch_down(world):
    """Table 4 pickup_deliver-002 (also find_hidden-008, pickup_deliver-010, toggle_device-023): a lemon
    is lower than twice ``grasp.side_low``, taken at half its height with the hand pointing
    ``grasp.low_pitch`` down; at the microwave's 30 degrees the forearm met the time machine's floor at
    its front edge and the lemon slipped from the pads. The time machine's own 40 take it; it goes
    onto the counter."""
    fixtures = {"table": 8, "counter": 3, "shelf": 12, "cabinet": 2, "drawer": 6, "microwave": 13, "fridge": 11}
    fixtures |= {"sink": 1, "time_machine": 5, "color_changer": 7, "fuse_box": 9, "trash_can": 4, "lamp": 14}
    world.reset(mission_scene(5002, fixtures, {"lemon": "time_machine", "banana": "counter"}))
    side_out_onto_the_counter(
        world, "time_machine", "lemon", world.cfg["physics"]["grasp"]["low_pitch"]["time_machine"]
    )


def test_a_tape_in_the_microwave_is_taken_out_from_the_side_at_half_its_height(world, tmp_path):
    """Table 4 heat_deliver-011, color_deliver-002: a tape is a ring, so it was taken from above, and
    under the microwave's top the hand stopped 0.26-0.30 m short of it (also of the tape it had just
    heated there). In a box things go into level it is taken from the side, across it (7 cm), the
    hand pointing ``grasp.low_pitch`` down with the pads at half its 3 cm height (at the default
    ``side_low`` they closed over its top edge), and it comes out onto the table."""
    world.reset(
        layout(
            tmp_path, 16001, {"time_machine": 1, "microwave": 0, "counter": 2, "table": 3}, "{id: tape, on: microwave}"
        )
    )
    motion = world.skills["goto"].motion
    do(world, ("goto", "microwave"), ("open", "microwave"), ("pickup", "tape"))
    _, R = motion._grip_pose(world)
    assert world.held == "tape" and motion.grasp_kind == "side" and abs(R[2, 2]) < 0.7  # not pointing down
    do(world, ("goto", "table"), ("place", "table"))
    assert world.held is None and ("on", "tape", "table") in world.predicates()


def test_a_bowl_in_the_time_machine_is_pinched_by_its_rim_at_the_side_and_comes_out(world, tmp_path):
    """Table 4 heat_deliver-017, color_deliver-029: a bowl (0.15 m across) is too wide for the open
    fingers from the side, and from above, under a box's top, the hand stopped 0.24-0.28 m short of
    it. The hand now comes in over the rim, pointing ``grasp.rim_pitch`` down, and goes down onto the
    wall where it runs along the approach; the probe lift counts the rim rising with the pads (the
    bowl tilts about its far edge, its centre rising half as much). It comes out onto the table."""
    world.reset(
        layout(
            tmp_path,
            16001,
            {"time_machine": 1, "microwave": 0, "counter": 2, "table": 3},
            "{id: bowl, on: time_machine}",
        )
    )
    motion = world.skills["goto"].motion
    do(world, ("goto", "time_machine"), ("open", "time_machine"), ("pickup", "bowl"))
    assert world.held == "bowl" and motion.grasp_kind == "side"
    do(world, ("goto", "table"), ("place", "table"))
    assert world.held is None and ("on", "bowl", "table") in world.predicates()


def test_a_mug_in_the_microwave_with_its_handle_away_is_pinched_by_its_rim(world, tmp_path):
    """Table 4 pickup_deliver-027, repair_deliver-014: a mug (0.08 m across) with its handle away from
    the hand was out of reach in a box (taken by its handle only when that faced the hand). Its wall
    is pinched at the side of the rim away from the handle, the hand 15 degrees down (at 20 link 6
    met the microwave's top, at 10 the palm its front wall)."""
    world.reset(
        layout(
            tmp_path, 16001, {"time_machine": 1, "microwave": 0, "counter": 2, "table": 3}, "{id: mug, on: microwave}"
        )
    )
    motion = world.skills["goto"].motion
    do(world, ("goto", "microwave"), ("open", "microwave"))
    inward, _ = motion._inward(st.fixture_region(world, "microwave"))
    pos = st_pos(world, "mug")
    handle = motion._mug_handle(world, "mug")
    h = world.d.geom_xpos[handle] - pos
    turn = math.atan2(inward[1], inward[0]) - math.atan2(h[1], h[0])
    q = np.zeros(4)
    mujoco.mju_mulQuat(
        q,
        np.array([math.cos(turn / 2), 0.0, 0.0, math.sin(turn / 2)]),
        world.d.xquat[world.env.movable_body_ids["mug"]],
    )
    world.set_object_pose("mug", pos, q)
    motion.hold(world, 5)
    h = world.d.geom_xpos[handle] - st_pos(world, "mug")
    assert float(h[:2] @ inward[:2]) > 0.9 * float(np.linalg.norm(h[:2]))  # the handle points away
    do(world, ("pickup", "mug"))
    assert world.held == "mug" and motion.grasp_kind == "side"


def test_a_drive_that_turns_holds_the_arm_and_leaves_an_open_door_alone(world):
    """bench_pickup --onto microwave seed 1: the goto to a thing in the open microwave turns the base
    3 rad on the way, and the OSC's per-step deltas lagged the turn: the hand swung 0.23 m out to the
    side and pushed the door from -1.6 to -0.44 rad, shut enough that the pickup was refused
    (``ReceptacleIsClosed``). The drive now holds the arm's joints once the hand is at its carry pose."""
    motion = alone_in(world, 1, "bread", "microwave")
    hinge = world.d.joint(world.env.fixtures["microwave"].name_of("door_hinge"))
    q0 = float(hinge.qpos[0])
    lp, _ = motion._ctx(world)["carry"]
    swing = []

    def off_carry(w):  # how far the hand is from its carry pose, in the base's frame
        bp, bR = motion._base_frame(w)
        swing.append(float(np.linalg.norm((motion._grip_pose(w)[0] - bp) @ bR - lp)))

    motion.observer = off_carry
    try:
        do(world, ("goto", "bread"))
    finally:
        motion.observer = None
    assert abs(float(hinge.qpos[0]) - q0) < 0.05, (q0, float(hinge.qpos[0]))
    assert max(swing) < 0.1, max(swing)
    do(world, ("pickup", "bread"))
    assert world.held == "bread"


def test_a_spoon_lying_across_the_time_machine_is_taken_by_a_hand_turned_along_it(world):
    """bench_pickup --onto time_machine seed 3: the spoon lies across the opening, wider along the
    fingers' line than they open, and from above the hand stopped 0.38 m short under the box's top.
    A hand turned off the box's inward normal (``grasp.side_yaw``) comes in along it and takes it."""
    motion = alone_in(world, 3, "spoon", "time_machine")
    do(world, ("goto", "spoon"))
    side = motion._side_target(world, "spoon", world.env.movable_body_ids["spoon"])
    normal, _ = motion._inward(st.fixture_region(world, "time_machine"))
    assert side is not None and math.degrees(math.acos(min(1.0, float(side[1] @ normal)))) > 4
    do(world, ("pickup", "spoon"))
    assert world.held == "spoon" and motion.grasp_kind == "side"


def test_a_banana_lying_end_on_in_the_time_machine_is_held_though_it_tilts_about_its_far_end(world):
    """bench_pickup --onto time_machine --only banana seed 1: the banana lies along the box's inward
    normal and the side grasp takes its near end, 7 cm from its middle. In the probe lift it tilts
    about its far end: its centre rose 17 of the hand's 31 mm, under the 0.6 the check asked of the
    centre, and every try counted as slipped. The point the pads hold rose 30 mm: that is the check."""
    motion = alone_in(world, 1, "banana", "time_machine")
    do(world, ("goto", "banana"))
    side = motion._side_target(world, "banana", world.env.movable_body_ids["banana"])
    assert side is not None
    centre = st.object_pos(world, "banana")
    assert float(np.linalg.norm((side[0] - centre)[:2])) > 0.05  # taken well off its middle
    do(world, ("pickup", "banana"))
    assert world.held == "banana" and motion.grasp_kind == "side"


def test_a_door_left_ajar_is_opened_all_the_way(world):
    """Table 4 repair_deliver-009 (the suite's scene): the carried close left the time machine's door
    at -0.034 rad. Opened again, the base met the fridge at -1.17 of -1.6 rad, and the side grasp of
    the apple inside stopped short of it, three times. Kinematically the carry from the approach pose
    went 1.21 rad, just over ``articulation.open_far`` (0.75 of the travel, 1.2 rad: from a closed door
    the same carry counted 1.2, just under it, and the door was opened from a start aside to 1.56).
    With 0.8 the start aside is taken from ajar too, and the door opens past 1.4 rad."""
    fixtures = dict(table=11, counter=10, shelf=7, cabinet=8, drawer=3, microwave=5, fridge=0, sink=12)
    fixtures.update(time_machine=1, color_changer=4, fuse_box=2, trash_can=14, lamp=6)
    world.reset(mission_scene(10009, fixtures, {"apple": "color_changer", "banana": "table"}))
    hinge = world.env.fixtures["time_machine"].name_of("door_hinge")
    world.set_joint(hinge, -0.034, pin=False)
    mujoco.mj_forward(world.m, world.d)
    do(world, ("goto", "time_machine"), ("open", "time_machine"))
    assert float(world.d.joint(hinge).qpos[0]) < -1.4
    world.reset(world.spec_path)


def test_a_spoon_lying_on_the_table_is_gripped_with_the_fingertips_pressed_on_the_surface(world):
    """Table 4 color_deliver-012 (the suite's scene): the spoon at the back of the table. Its handle,
    1 cm thick, lies 0.5 to 1.5 cm over the surface; the grip aimed 1.2 cm up stopped there with a
    fingertip on the table and the pads closed over the handle: "the grasp of the spoon slipped", every
    try. The last leg down aimed at the surface (``grasp.grip_height_of``), the pads close on the
    handle and it is held."""
    fixtures = dict(table=9, counter=11, shelf=10, cabinet=3, drawer=6, microwave=5, fridge=2, sink=1)
    fixtures.update(time_machine=0, color_changer=7, fuse_box=8, trash_can=4, lamp=15)
    objects = dict(bowl="time_machine", plate="counter", bottle="color_changer", banana="cabinet", can="sink")
    objects.update(tape="table", spoon="table")
    world.reset(mission_scene(11012, fixtures, objects))
    do(world, ("goto", "spoon"), ("pickup", "spoon"))
    assert world.held == "spoon"
    world.reset(world.spec_path)


def test_a_thing_the_arm_cannot_get_over_the_trash_can_stays_in_the_hand(world):
    """Table 4 pickup_deliver-000: the base stood 0.8 m from the trash can in its corner, and the hand's
    straight way over it met the shelf beside it (link 5): it opened 0.48 m short and the bowl fell
    onto the shelf ("fell beside the trash_can"). Short of the spot (``place.drop_tolerance``), after a
    joint path too, the hand keeps it: ``TargetOutOfRange``, the bowl still held."""
    fixtures = {"table": 4, "counter": 15, "shelf": 5, "cabinet": 10, "drawer": 0, "microwave": 9, "fridge": 8}
    fixtures |= {"sink": 2, "time_machine": 6, "color_changer": 7, "fuse_box": 3, "trash_can": 14, "lamp": 13}
    objects = {"mug": "fridge", "cup": "time_machine", "bowl": "fridge", "apple": "shelf", "banana": "sink"}
    objects |= {"milk": "counter", "cereal": "shelf", "tape": "shelf", "spoon": "table"}
    world.reset(mission_scene(5000, fixtures, objects))
    do(world, ("goto", "fridge"), ("open", "fridge"), ("pickup", "bowl"), ("goto", "trash_can"))
    r = world.execute([("place", "trash_can")])[0]
    assert r.status == "TargetOutOfRange" and "over the trash_can" in r.message, (r.status, r.message)
    assert world.held == "bowl"


def test_a_thing_put_in_an_open_drawer_goes_where_nothing_is_over_it(world):
    """Table 4 insert_in_device-000: the spot nearest ``place.prefer_ahead`` in front of the base is
    at the back of the open drawer's tray, under the drawer's top board: the bottle stood on the
    board, 0.16 m above the spot ("on nothing it can rest on"). A spot in a ``place.open_above``
    fixture needs nothing over the thing, so it goes into the part of the tray pulled out.

    It goes in over the tray's rim (``place.from_above``): in at the spot's height from the front,
    the held thing met the tray's front wall and pushed the free tray shut (insert_in_device-023:
    0.26 m of its 0.32 m travel, the lemon fell on the floor)."""
    fixtures = {"table": 1, "counter": 10, "shelf": 9, "cabinet": 5, "drawer": 4, "microwave": 8, "fridge": 6}
    fixtures |= {"sink": 15, "time_machine": 0, "color_changer": 7, "fuse_box": 2, "trash_can": 14, "lamp": 13}
    objects = {"cup": "drawer", "plate": "sink", "bottle": "counter", "apple": "microwave", "banana": "counter"}
    objects |= {"bread": "cabinet", "can": "cabinet", "milk": "sink", "spoon": "cabinet"}
    world.reset(mission_scene(6000, fixtures, objects))
    put_in_open_drawer(world, "bottle")


def test_a_thing_put_in_a_drawer_goes_in_over_the_rim_where_the_hand_clears_the_walls(world):
    """Table 4 insert_in_device-023: the way into a container went in at the spot's height from in
    front of it; into the drawer that is through the tray's front wall, and the held lemon pushed the
    free tray shut (0.30 -> 0.01 m open) and fell to the floor. It goes in over the rim
    (``place.from_above``); then the palm came down on the tray's side wall 8 cm above a spot 0.1 m
    from it (a plate fills the middle of the tray), so a spot is only taken where the hand, turned a
    quarter if need be, is clear of the walls (``_hand_turn``)."""
    fixtures = {"table": 6, "counter": 9, "shelf": 14, "cabinet": 3, "drawer": 1, "microwave": 5, "fridge": 7}
    fixtures |= {"sink": 11, "time_machine": 2, "color_changer": 4, "fuse_box": 0, "trash_can": 10, "lamp": 8}
    objects = {"cup": "shelf", "cup_2": "counter", "bowl": "shelf", "plate": "drawer", "apple": "shelf"}
    objects |= {"lemon": "counter", "milk": "time_machine", "cereal": "fridge", "tape": "drawer"}
    world.reset(mission_scene(6023, fixtures, objects))
    put_in_open_drawer(world, "lemon")


def test_a_side_grasp_closes_across_the_cups_foot_at_its_centre(world):
    """The side grip of a deep object is moved towards the hand (at most ``side_depth`` of it behind
    the grip); the footed cup is taken across its foot, so that shift closed the fingers 5 cm in front
    of cup_2's foot, on nothing (bench_physics seeds 0, 29, 72, 83). The grip is at the foot's centre."""
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    for yaw in (0.0, 1.0, 2.5):
        inward = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        point = motion._side_point(world, "cup", inward, np.array([-inward[1], inward[0], 0.0]))
        assert np.allclose(point, motion._grasp_target(world, "cup")[0], atol=1e-6)
        assert np.linalg.norm(point[:2] - st.object_pos(world, "cup")[:2]) < 1e-6


def test_a_ball_is_pinched_at_its_equator(world):
    """Flat pads closed ``depth`` below an apple's top touch it above its equator with their lower
    edges and squeeze it down out of the fingers: seed 81's apple rose 17 of the probe lift's 30 mm
    twice and was reported slipped. ``grasp.equator`` balls are pinched at their centre's height."""
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    point, _ = motion._grasp_target(world, "apple")
    assert abs(point[2] - st.object_pos(world, "apple")[2]) < 1e-6


def test_of_the_narrow_sides_the_one_whose_hand_clears_the_neighbours_is_taken(world):
    """Seed 56: a lemon in the sink 9.5 cm from a cup. Its narrowest side put the palm on the cup's
    rim (the hand stopped 5 cm above the lemon, twice); a side up to ``width_slack`` wider whose
    hand footprint is clear of what stands around is taken instead."""
    world.reset(56)
    try:
        motion = world.skills["goto"].motion
        body = world.env.movable_body_ids["lemon"]
        point, u = motion._grasp_target(world, "lemon")
        pts = motion._corners(world, "lemon")
        widths = {
            a: float(np.ptp(pts @ np.array([math.cos(a), math.sin(a), 0.0])))
            for a in np.linspace(0, math.pi, 12, endpoint=False)
        }
        narrowest = min(widths, key=widths.get)
        assert not motion._hand_clear(
            world, point, np.array([math.cos(narrowest), math.sin(narrowest), 0.0]), body, fingers=True
        )
        assert motion._hand_clear(world, point, u, body, fingers=True)
        assert float(np.ptp(pts @ u)) <= min(widths.values()) + motion.pc(world)["grasp"]["width_slack"] + 1e-9
    finally:
        world.reset(world.spec_path)


def test_a_tall_box_on_the_table_is_taken_standing(world):
    """Seed 62: the one joint path from the carry pose to above the cereal box dipped 5 cm below its
    end and the fingers knocked the box over (then "too wide for the gripper"). The path ends at a
    hover ``grasp.hover`` above the pre-grasp pose and goes straight down from there."""
    world.reset(62)
    try:
        do(world, ("goto", "cereal"), ("pickup", "cereal"))
        assert world.held == "cereal"
        up = world.d.xmat[world.env.movable_body_ids["cereal"]].reshape(3, 3)[:, 2]
        assert up[2] > 0.9  # held standing, as it stood: taken from above, not knocked over first
    finally:
        world.reset(world.spec_path)


def test_a_cereal_box_is_gripped_under_its_real_top_not_robosuites_top_site(world):
    """robosuite's top_site is 4.5 cm under the cereal box's top: the grip aimed ``depth_of`` under the
    site went 5.7 cm down the 3 cm box, where the finger links meet its top edges first. It is aimed
    under the collision geometry's top (``grasp.top_of_geoms``)."""
    world.reset(62)
    try:
        motion = world.skills["goto"].motion
        top = float(motion._corners(world, "cereal")[:, 2].max())
        site_top = float(st.object_pos(world, "cereal")[2] + st.object_extent(world, "cereal").top)
        assert top - site_top > 0.04  # the premise: the site is that far under the box's top
        point, _ = motion._grasp_target(world, "cereal")
        assert point[2] == pytest.approx(top - motion.pc(world)["grasp"]["depth_of"]["cereal"], abs=1e-6)
    finally:
        world.reset(world.spec_path)


PICKUP_017 = {  # Table 4 pickup_deliver-017: the cereal at the back of the counter, 0.93 m off the base
    "fixtures": dict(
        table=8,
        counter=1,
        shelf=0,
        cabinet=9,
        drawer=7,
        microwave=2,
        fridge=6,
        sink=15,
        time_machine=4,
        color_changer=10,
        fuse_box=5,
        trash_can=11,
        lamp=3,
    ),
    "objects": dict(
        cup="table",
        cup_2="sink",
        plate="table",
        bottle="color_changer",
        lemon="counter",
        bread="cabinet",
        milk="shelf",
        cereal="counter",
    ),
}


def _far_pad_rise(world, motion, obj: str) -> tuple[np.ndarray, np.ndarray, float]:
    """(grip point, fingers, how much higher the far pad is than the grip) for ``obj`` from where the base stands."""
    point, u = motion._grasp_target(world, obj)
    _, _, _, R = motion._plan(world, point, np.array([0.0, 0.0, -1.0]), obj, fingers=u)
    return point, u, motion.pc(world)["grasp"]["tilt_half"] * abs(float(R[2, 0]))


def test_where_the_ik_tilts_the_hand_the_grip_goes_lower_by_the_far_pads_rise(world):
    """Far out the IK reaches the grip only with the hand tilted (21 degrees at 0.93 m): the far pad came
    down on the top of the 3 cm cereal box beside it (slipped twice, then the box knocked over). The grip
    goes lower by ``grasp.tilt_half`` times the finger axis' rise, and the box is taken; on the table
    (seed 62) the hand tilts less and the grip goes down less."""
    motion = world.skills["goto"].motion
    world.reset(mission_scene(5017, PICKUP_017["fixtures"], PICKUP_017["objects"]))
    try:
        do(world, ("goto", "cereal"))
        point, u, rise = _far_pad_rise(world, motion, "cereal")
        assert rise > 0.04 * math.sin(math.radians(15))  # the premise: the hand tilted that far
        assert point[2] - motion._tilt_lower(world, "cereal", point, u)[2] == pytest.approx(rise, abs=1e-3)
        do(world, ("pickup", "cereal"))
        assert world.held == "cereal"
        world.reset(62)
        do(world, ("goto", "cereal"))
        point, u, near = _far_pad_rise(world, motion, "cereal")
        assert near < rise / 2
        assert point[2] - motion._tilt_lower(world, "cereal", point, u)[2] == pytest.approx(near, abs=1e-3)
    finally:
        world.reset(world.spec_path)


def test_no_hover_where_the_arm_posed_there_meets_the_tap(world):
    """Seed 5: a bottle in the sink under the tap's spout. The hover above the pre-grasp pose put link 7
    on the spout, and the hand came down onto it (slipped twice); where the arm posed at the hover
    touches anything, the one joint path to the pre-grasp pose is taken (it was, before the hover)."""
    world.reset(5)
    try:
        motion = world.skills["goto"].motion
        do(world, ("goto", "bottle"))
        point, u = motion._grasp_target(world, "bottle")
        hover = point + np.array(
            [0.0, 0.0, motion.pc(world)["grasp"]["pre_height"] + motion.pc(world)["grasp"]["hover"]]
        )
        assert motion._posture_hits(world, hover, np.array([0.0, 0.0, -1.0]), "hover", u)
        do(world, ("pickup", "bottle"))
        assert world.held == "bottle"
    finally:
        world.reset(world.spec_path)


def test_bench_physics_compares_two_runs_on_the_seeds_both_have(tmp_path):
    """``--table NEW --against OLD``: per-skill rates side by side over the common seeds, and the steps
    whose success changed; no common seed is a one-line error."""
    import json
    import subprocess
    import sys

    def step(action, target, ok, fast=True):
        status = "ActionSuccessful" if ok else "ObjectNotPickedUp"
        return {
            "action": action,
            "target": target,
            "status": status,
            "message": "held" if ok else "the grasp slipped",
            "seconds": 1.0,
            "control_steps": 10,
            "fast_status": "ActionSuccessful" if fast else "InvalidCommand",
            "fast_seconds": 0.1,
        }

    old, new = tmp_path / "old" / "a.jsonl", tmp_path / "new" / "a.jsonl"
    old.parent.mkdir()
    new.parent.mkdir()

    def run_file(path, *records):
        path.write_text("\n".join(json.dumps(r) for r in records))

    run_file(
        old,
        {"seed": 1, "steps": [step("pickup", "mug", False), step("goto", "table", True)]},
        {"seed": 2, "steps": [step("pickup", "apple", True)]},
    )
    run_file(
        new,
        {"seed": 1, "steps": [step("pickup", "mug", True), step("goto", "table", True)]},
        {"seed": 3, "steps": [step("pickup", "apple", False)]},
    )
    script = [sys.executable, "benchmarks/bench_physics.py", "--table", str(new), "--against", str(old)]
    out = subprocess.run(script, capture_output=True, text=True, check=True).stdout
    assert "1 scenes in both (seeds 1..1)" in out
    assert "| pickup | 0/1 (0%) | 1/1 (100%) |" in out and "| goto | 1/1 (100%) | 1/1 (100%) |" in out
    assert "seed 1 pickup mug: ObjectNotPickedUp (the grasp slipped) -> ActionSuccessful (held)" in out
    assert "Steps whose success changed (1)" in out
    lone = tmp_path / "lone.jsonl"
    run_file(lone, {"seed": 9, "steps": [step("goto", "table", True)]})
    bad = subprocess.run(script[:3] + [str(lone), "--against", str(old)], capture_output=True, text=True)
    assert bad.returncode != 0 and "no seed is in both" in bad.stderr


def test_bread_held_from_above_is_regrasped_on_the_microwave_and_put_in_level(world):
    """A hand pointing down has link 6 0.3 m above the grip: it does not fit into the microwave (0.24 m
    inside), so nothing taken from an open surface went in. The place sets the bread down on the
    microwave's top, takes it again from the side and puts it in level, as it stood."""
    from sim.scene import FixtureSpec, SceneSpec

    spec = SceneSpec.load(world.spec_path)
    spec.fixtures["microwave"] = FixtureSpec(open=True)  # in its default slot
    world.reset(spec)
    motion = world.skills["goto"].motion
    body = world.env.movable_body_ids["bread"]
    stood = world.d.xmat[body].reshape(3, 3)[:, 2].copy()
    do(world, ("goto", "bread"), ("pickup", "bread"))
    assert motion.grasp_kind == "top"
    do(world, ("goto", "microwave"), ("place", "microwave"))
    assert world.held is None and ("inside", "bread", "microwave") in world.predicates()
    assert motion.grasp_kind == "side"
    assert stood @ world.d.xmat[body].reshape(3, 3)[:, 2] > math.cos(math.radians(15))  # as it stood


def test_the_microwave_is_opened_all_the_way_and_the_heated_bread_comes_out_onto_the_table(world):
    """scripts/demo_physics.py's mission. Carried open, the microwave's door stopped at 0.96 of 1.6 rad
    (the base would have met the table beside it), and the base coming back with the bread pushed the
    leaf shut ("place microwave: the microwave is closed"). The arm now opens it alone, all the way,
    and the base goes back where it stood. Out again from the side, the bread is set down level on
    the table in front of the robot (at random 0.98 m out, the level reach was 3 cm short)."""
    world.reset(world.spec_path)
    hinge = world.d.joint(world.env.fixtures["microwave"].name_of("door_hinge"))
    full = float(world.cfg["fixtures"]["microwave"]["open_angle"])
    do(world, ("goto", "microwave"))
    home = np.array(world.base_pose())
    do(world, ("open", "microwave"))
    assert abs(float(hinge.qpos[0])) > 0.9 * full
    assert np.linalg.norm(np.array(world.base_pose())[:2] - home[:2]) < 0.15  # back where it stood
    do(world, ("goto", "counter"), ("pickup", "bread"), ("goto", "microwave"))
    assert abs(float(hinge.qpos[0])) > 0.9 * full  # not pushed on the way back
    do(world, ("place", "microwave"), ("close", "microwave"), ("toggle", "microwave"))
    assert ("heated", "bread") in world.predicates()
    do(world, ("open", "microwave"), ("pickup", "bread"))
    motion = world.skills["goto"].motion
    assert motion.grasp_kind == "side"
    do(world, ("goto", "table"))
    x, y, yaw = world.base_pose()
    ahead = np.array([x, y]) + float(world.cfg["physics"]["place"]["prefer_ahead"]) * np.array(
        [math.cos(yaw), math.sin(yaw)]
    )
    do(world, ("place", "table"))
    body = world.env.movable_body_ids["bread"]
    assert ("on", "bread", "table") in world.predicates()
    # in front of the robot, where it can take it again (at random it went 0.28 m off that point here)
    assert np.linalg.norm(st.object_pos(world, "bread")[:2] - ahead) < 0.2
    assert world.d.xmat[body].reshape(3, 3)[2, 2] > math.cos(math.radians(15))  # standing
    world.reset(world.spec_path)


def test_a_ring_by_the_sink_rim_is_pinched_where_the_hand_clears_the_rim(world):
    """A tape by the sink's front rim (pickup_deliver-009): pinched on the wall nearest the robot, the
    0.2 m hand stopped on the rim 11 cm above the tape. The wall is now one where rays under the
    hand's ends find no rim."""
    from sim.scene import ObjectSpec, SceneSpec

    spec = SceneSpec.load(world.spec_path)
    spec.objects.append(ObjectSpec(id="tape", on="sink", xy=[0.75, 0.0]))
    world.reset(spec)
    do(world, ("goto", "tape"))
    motion = world.skills["goto"].motion
    x, y, _ = world.base_pose()
    p = st.object_pos(world, "tape")
    body = world.env.movable_body_ids["tape"]
    nearest = motion._ring_faces(world, "tape", np.array([x - p[0], y - p[1], 0.0]))[0]
    point, u = motion._grasp_target(world, "tape")
    at_nearest = np.array([*(p + nearest * float(np.linalg.norm((point - p)[:2])))[:2], point[2]])
    assert not motion._hand_clear(world, at_nearest, nearest, body)  # the wall facing the robot: on the rim
    assert motion._hand_clear(world, point, u, body) and float(u @ nearest) < 0.9
    do(world, ("pickup", "tape"))
    assert world.held == "tape"


def test_reach_plans_roll_the_real_base_only_up_to_the_fixture(world):
    """The IK may roll the base along its heading; in physics only as far as the base's real
    footprint box stays out of the fixture in front (the clearance circle allows more)."""
    from sim.physics_motion import footprint_overlap, roll_range

    world.reset(world.spec_path)
    do(world, ("goto", "counter"))
    x, y, yaw = world.base_pose()
    lo, hi = roll_range(world)
    assert 0.0 <= hi < world.base_roll_range()[1] and lo < 0.0  # forward: the counter's front is near
    now = footprint_overlap(world, x, y, yaw)
    ahead = hi + 0.05
    assert footprint_overlap(world, x + ahead * math.cos(yaw), y + ahead * math.sin(yaw), yaw) > now


def test_grasp_out_of_reach_is_target_out_of_range(world):
    world.reset(world.spec_path)
    do(world, ("goto", "counter"))
    x, y, yaw = world.base_pose()
    floor = np.array([x + 0.7 * math.cos(yaw), y + 0.7 * math.sin(yaw), 0.04])  # on the floor before it
    world.set_object_pose("bread", floor)
    arm = world.d.qpos[world._arm_qadr].copy()
    r = world.execute([("pickup", "bread")])[0]
    assert r.status == "TargetOutOfRange" and "cannot reach" in r.message
    assert world.held is None and np.allclose(world.d.qpos[world._arm_qadr], arm, atol=0.05)


def test_slipping_grasp_is_object_not_picked_up(world):
    world.reset(world.spec_path)
    m = world.m
    b = world.env.movable_body_ids["bread"]
    keep = m.body_mass[b], m.body_inertia[b].copy()
    scale = 25.0 / m.body_mass[b]  # a 25 kg loaf: the fingers close on it but friction cannot lift it
    m.body_mass[b] *= scale
    m.body_inertia[b] *= scale
    z0 = float(st_pos(world, "bread")[2])
    try:
        do(world, ("goto", "counter"))
        r = world.execute([("pickup", "bread")])[0]
    finally:
        m.body_mass[b], m.body_inertia[b] = keep
    assert r.status == "ObjectNotPickedUp" and "slipped" in r.message
    assert world.held is None and not world.d.eq_active.any()  # no assist without a lifting two-finger hold
    assert float(st_pos(world, "bread")[2]) < z0 + 0.02  # it stayed down (the fingers slid off it)


def test_toggle_presses_a_button_and_fill_clean_pour(world):
    world.reset(world.spec_path)
    out = do(world, ("goto", "color_changer"), ("toggle", "button_blue"))
    assert "lemon" in out[-1].message and ("colour", "lemon", "blue") in world.predicates()
    do(world, ("goto", "counter"), ("pickup", "mug"), ("goto", "sink"), ("fill", "sink"), ("clean", "sink"))
    p = set(world.predicates())
    assert ("filled", "mug") in p and ("cleaned", "mug") in p and ("holding", "mug") in p


def test_a_button_is_pressed_from_a_stance_where_the_arm_misses_the_neighbour(world):
    """Seed 29: the colour changer beside the time machine. From the approach pose the arm's link 5
    met the time machine's top and the fingertip stopped 11 cm short of the green button ("did not
    push ... in"). The press is made from a pose facing along the button's travel where the arm posed
    at the button touches nothing but the colour changer."""
    world.reset(29)
    try:
        do(world, ("goto", "color_changer"))
        motion = world.skills["goto"].motion
        fx = world.env.fixtures["color_changer"]
        target = world.d.site(fx.name_of("button_green_site")).xpos.copy()
        own = {int(world.env.fixture_body_ids["color_changer"])}
        f = np.array([math.cos(world.base_pose()[2]), math.sin(world.base_pose()[2]), 0.0])
        assert motion._posture_hits(world, target, f, "button", None, ignore=own)  # the time machine
        do(world, ("toggle", "button_green"))
        travel = world.d.xaxis[world.m.joint(fx.name_of("button_green_press")).id]
        yaw = world.base_pose()[2]
        assert math.cos(yaw) * travel[0] + math.sin(yaw) * travel[1] > math.cos(math.radians(35))
    finally:
        world.reset(world.spec_path)


def test_the_lamp_in_a_corner_is_switched_from_a_stance_that_reaches_its_pole_standing(world, tmp_path):
    """Table 4 toggle_device-002 (seed 7002: the lamp in corner slot 12 between the fuse box and the
    fridge): the goto stops 0.28 m short of the approach pose in the corner, the IK rolled the base
    back 2 cm for the point before the pole and the pole was then out of reach ("the arm cannot reach
    the lamp's switch (0.02-0.06 m short)", 4 of toggle_device's 5 failures). Now the base stands: where
    it is if the arm reaches the pole with ``toggle.push`` to spare, else at a stance in front of it."""
    world.reset(layout(tmp_path, 7002, {"lamp": 12, "fuse_box": 6, "fridge": 2, "table": 7}))
    do(world, ("goto", "lamp"), ("toggle", "lamp"))
    assert st.lamp_on(world)


def test_the_tap_is_switched_by_its_lever_from_where_the_base_stands(world):
    """The tap's switch is the lever on its spout, in reach of a base stopped at the sink's front (the
    post's top, 0.54 m behind that front, was 5 cm out of reach in every sink mission of Table 4)."""
    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    do(world, ("goto", "sink"))
    lever = world.m.geom(world.env.fixtures["sink"].name_of("tap_lever")).id
    point = world.target_point("sink")
    assert np.linalg.norm(world.d.geom_xpos[lever] - point) < 1e-6
    touched = []
    near = motion._hand_contact_near
    motion._hand_contact_near = lambda w, p, r: touched.append(near(w, p, r)) or touched[-1]
    try:
        do(world, ("toggle", "sink"))
    finally:
        del motion._hand_contact_near
    assert any(touched) and ("on", "sink") in world.predicates()
    do(world, ("toggle", "sink"))
    assert ("on", "sink") not in world.predicates()


def test_open_follows_the_door_arc(world):
    world.reset(world.spec_path)
    do(world, ("goto", "fridge"), ("open", "fridge"))
    q = float(world.d.joint("fridge_door_hinge").qpos[0])
    assert q < -0.55 and ("open", "fridge") in world.predicates()


def test_a_drawer_is_pulled_open_by_its_knob_and_pushed_shut(world):
    """The tray slides freely (it sat in the chest's boards: 100 N did not move it), the fingers close
    sideways across its knob, the hand level under the top board (on the old flush bar, closed on
    vertically, the upright hand met the board first), and pull it open with the assist; closing
    pushes it with the closed fingertips, nothing welded."""
    world.reset(world.spec_path)
    joint = world.env.fixtures["drawer"].name_of("tray_slide")
    motion = world.skills["goto"].motion
    welds = []
    track = motion._track_base
    motion._track_base = lambda *a, **k: welds.append(bool(world.d.eq_active.any())) or track(*a, **k)
    try:
        do(world, ("goto", "drawer"), ("open", "drawer"))
        opened, pulled = float(world.d.joint(joint).qpos[0]), list(welds)
        welds.clear()
        do(world, ("close", "drawer"))
    finally:
        del motion._track_base
    assert opened > 0.2 and all(pulled) and pulled
    assert float(world.d.joint(joint).qpos[0]) < 0.1 and welds and not any(welds)
    assert ("closed", "drawer") in world.predicates()


def st_pos(world, obj):
    from sim import state as st

    return st.object_pos(world, obj)


def test_a_grasp_at_full_stretch_descends_and_lifts_along_joint_paths(world):
    """An apple towards the counter's back, about 0.9 m from where the base stands (as seed 3's was
    before the layout check redrew the scenes): the OSC sagged 5-12 cm off there and the grasp
    slipped; joint-space paths to IK postures for the descent and the probe lift hold it."""
    from sim import state as st
    from sim.scene import SceneSpec

    spec = SceneSpec.load(world.spec_path)
    for o in spec.objects:
        if o.id == "apple":  # out from under the cup, onto the counter's back half
            o.under, o.on, o.xy = None, "counter", [-0.4, 0.3]
    world.reset(spec)
    assert st.location_of(world, "apple") == ("on", "counter")
    do(world, ("goto", "apple"))
    x, y, _ = world.base_pose()
    p = st_pos(world, "apple")
    assert math.hypot(p[0] - x, p[1] - y) > 0.8  # at full stretch
    do(world, ("pickup", "apple"))
    assert world.held == "apple" and st_pos(world, "apple")[2] > p[2] + 0.05


def test_a_handle_is_aimed_where_the_part_is_now(world, monkeypatch):
    """Closing starts where the door's motion took the robot; driving there nudges the free-swinging
    door, so the handle is aimed at the angle the door has then. Aimed at the angle read before the
    drive, the fingers closed in front of the cabinet's bar (closes in benchmarks/bench_doors.py
    went 0/5 -> 4/5). Here the base is set down where the drive ends, the door is nudged by 0.08 rad,
    and the aim is checked; the grasp itself is not run."""

    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    m, d = world.m, world.d
    bar = next(i for i in range(m.ngeom) if m.geom(i).name == "cabinet_door_handle")
    do(world, ("goto", "cabinet"))
    world.set_joint("cabinet_door_hinge", -1.33, pin=False)
    mujoco.mj_kinematics(m, d)

    def drive_and_nudge(w, pose, *a, **k):  # set down where the door's motion takes the robot, then the nudge
        w.set_base_pose(*pose)
        w.set_joint("cabinet_door_hinge", float(w.d.joint("cabinet_door_hinge").qpos[0]) + 0.08, pin=False)
        mujoco.mj_kinematics(w.m, w.d)

    class Aimed(Exception):
        pass

    aims = []

    def take(w, bodies, point, *a, **k):
        aims.append(float(np.linalg.norm((w.d.geom_xpos[bar] - point)[:2])))
        raise Aimed

    monkeypatch.setattr(motion, "_go", lambda w, pose: None)  # the waypoints round the leaf
    monkeypatch.setattr(motion, "_drive", drive_and_nudge)
    monkeypatch.setattr(motion, "_take", take)
    with pytest.raises(Aimed):
        motion.actuate(world, "cabinet_door_hinge", 0.0, "cabinet_handle")
    assert aims and aims[0] < 0.012, aims
    world.reset(world.spec_path)


def test_the_way_out_of_an_open_door_runs_along_the_leaf_past_its_free_edge(world):
    """Cutting from beside the leaf straight to round its free edge, turning on the way, the carried
    arm swept the edge and swung the door shut by 0.2 rad (fridge seed 1). The route now backs off,
    runs along the leaf with the heading kept to past the free edge, then rounds it; the legs up to
    there keep the base's footprint off the leaf. Geometry only: the base is not driven."""

    from sim.physics_motion import door_segments, footprint_check

    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    ac = world.cfg["physics"]["articulation"]
    world.set_joint("fridge_door_hinge", -1.2, pin=False)
    mujoco.mj_kinematics(world.m, world.d)
    here = motion.carried_approach(world, "fridge_door_hinge", "fridge")
    route = motion._door_route(world, "fridge", world.approach_pose("fridge"), here)
    a, b = next((a, b) for name, a, b in door_segments(world) if name == "fridge")
    along = (b - a) / np.linalg.norm(b - a)
    back, past = route[0], route[1]
    assert back[2] == pytest.approx(here[2]) and past[2] == pytest.approx(here[2])  # heading kept
    assert np.dot(np.array(past[:2]) - b, along) == pytest.approx(ac["pass_edge"], abs=1e-6)
    check = footprint_check(world, here[2])
    for s in np.linspace(0.0, 1.0, 21):  # the leg along the leaf keeps the footprint off it
        x, y = (1 - s) * np.array(back[:2]) + s * np.array(past[:2])
        assert check(float(x), float(y)) != "fridge door", (s, x, y)
    world.reset(world.spec_path)


def test_closing_takes_the_handle_from_a_clear_stance_near_the_carried_pose(world):
    """Where the pose the door's motion gives is inside a neighbour (fridge seed 1: by the time machine)
    close drives to the nearest clear pose behind or beside it, within stance_shift; a clear pose, or
    one only against the fixture being closed, is kept as it is. (Here the fridge's front stands in
    for a neighbour's side: the stance is asked as if for another fixture, the table.)"""
    from sim.physics_motion import footprint_check, footprint_overlap

    world.reset(world.spec_path)
    motion = world.skills["goto"].motion
    shift = world.cfg["physics"]["articulation"]["stance_shift"]
    clear = world.approach_pose("fridge")
    assert motion._stance(world, clear, "fridge") == clear
    x, y, yaw = clear
    inside = (x + 0.15 * math.cos(yaw), y + 0.15 * math.sin(yaw), yaw)  # pushed into the fridge's front
    assert footprint_overlap(world, *inside) > 0 or footprint_check(world, yaw)(inside[0], inside[1]) is not None
    assert motion._stance(world, inside, "fridge") == inside  # its own fixture: the part's motion put it there
    got = motion._stance(world, inside, "table")  # a neighbour's: off it
    assert got != inside and got[2] == yaw
    assert math.hypot(got[0] - inside[0], got[1] - inside[1]) <= shift + 1e-9
    assert footprint_overlap(world, *got) == 0 and footprint_check(world, yaw)(got[0], got[1]) is None


def test_the_fuse_box_lever_is_thrown_from_a_stance_clear_of_the_door_leaf(world):
    """The fuse box door, carried open against a neighbour, stops near 1 rad with its leaf where the
    base stood: the base rolled into the leaf reaching for the lever and missed it by 0.2 m (4 of 5
    lever throws in bench_physics). The lever is now taken from a pose clear of the leaf whose line to
    it passes no leaf, the base standing, and the hand follows its arc up to power."""

    from sim.physics_motion import door_segments, footprint_check, free_near

    world.reset(world.spec_path)
    fx = world.env.fixtures["fuse_box"]
    world.set_joint(fx.name_of("door_hinge"), -1.0, pin=False)
    world.set_joint(fx.name_of("lever_hinge"), fx.joint_specs_local["lever_hinge"].closed)
    mujoco.mj_kinematics(world.m, world.d)
    home = world.approach_pose("fuse_box")
    assert footprint_check(world, home[2])(home[0], home[1]) == "fuse_box door"  # the leaf stands there
    world.skills["goto"].motion._go(world, free_near(world, home))  # where open's way back off it ends
    assert not st.is_powered(world)
    do(world, ("toggle", "lever"))
    assert st.is_powered(world)
    x, y, yaw = world.base_pose()
    assert footprint_check(world, yaw, door_segments(world))(x, y) is None
    world.reset(world.spec_path)


def test_the_fuse_box_door_is_swung_open_by_the_arm_the_base_standing_clear(world):
    """Carried open, the wall box's small door took the base into the wall or a neighbour and stopped
    near 1 rad (0.67 to 1.0 in bench_physics seeds 0, 53, 57), its leaf across the lever. The arm alone
    now opens it (``articulation.arm_only``), the hand turning with the leaf, from a stance clear of
    the leaf wherever it swings; the hand comes back round the free edge (straight back, it swung the
    door from 1.59 to 0.87 rad). The arm pushes it shut too, the closed fingertips on the handle, the
    base standing: carried from fully open, the pose beside the leaf was in the wall (seeds 0, 57)."""
    from sim.physics_motion import door_segments, footprint_check

    world.reset(world.spec_path)
    fx = world.env.fixtures["fuse_box"]
    hinge = world.d.joint(fx.name_of("door_hinge"))
    do(world, ("goto", "fuse_box"), ("open", "fuse_box"))
    spec = fx.joint_specs_local["door_hinge"]
    assert abs(float(hinge.qpos[0]) - spec.open) < 0.1  # all the way open, not stopped at a wall
    x, y, yaw = world.base_pose()
    assert footprint_check(world, yaw, door_segments(world))(x, y) is None
    do(world, ("close", "fuse_box"))
    assert abs(float(hinge.qpos[0]) - spec.closed) < 0.1 and st.is_open(world, "fuse_box") is False
    assert abs(world.base_pose()[2] - yaw) < 0.1  # not carried round with the leaf (1.59 rad)
    world.reset(world.spec_path)


def test_the_base_is_planned_round_a_fixture_its_real_box_would_meet(world):
    """Sideways along the table's front, 0.3 m off it and facing it: the clearance circle (0.35 m
    round a point 0.2 m behind the base) is clear of the table, the 1.0 x 0.5 m footprint box is not
    (a drive planned past a shelf that way met its bottom board with the base's feet: seed 25). The
    planner now goes round; without the box, the straight line."""
    from sim.physics_motion import box_check, plan_path

    world.reset(world.spec_path)
    fx, bid = world.env.fixtures["table"], world.env.fixture_body_ids["table"]
    p, R = world.d.xpos[bid][:2].copy(), world.d.xmat[bid].reshape(3, 3)[:2, :2].copy()
    ex, ey = fx.size[1] / 2, fx.size[0] / 2
    yaw = math.atan2(-R[1, 0], -R[0, 0])  # facing the table

    def at(lx, ly):
        q = p + R @ np.array([lx, ly])
        return (float(q[0]), float(q[1]), yaw)

    start, goal, mid = at(ex + 0.3, -(ey + 0.6)), at(ex + 0.3, ey + 0.6), at(ex + 0.3, 0.0)
    assert world.base_collides(*mid) is None and box_check(world, yaw)(*mid[:2]) == "table"
    assert plan_path(world, start, goal, boxes=False) == [goal]
    way = plan_path(world, start, goal)
    assert len(way) > 1 and way[-1] == goal
    assert all(box_check(world, yaw)(*w[:2]) is None for w in way[:-1])


def test_a_corner_shelf_is_gone_to_where_the_base_clears_the_cabinet_beside_it_and_the_arm_reaches_it(world, tmp_path):
    """Table 4 color_deliver-023: the shelf in the corner slot 15, the cabinet beside it along the wall
    (slot 3). The shelf's approach pose puts the front corner of the base's 1.0 x 0.5 m box into the
    cabinet; the base, carrying the tape from the colour changer, met the cabinet's stand with its feet
    and stopped 0.43 m short ("blocked on the way"). The goto now stands the nearest pose whose box
    clears the cabinet and from where the arm reaches down to the shelf's board, and the tape goes on it."""
    from sim.physics_motion import footprint_overlap

    slots = dict(shelf=15, cabinet=3, color_changer=7, table=2)
    world.reset(layout(tmp_path, 9023, slots, "{id: tape, on: color_changer}"))
    assert footprint_overlap(world, *world.approach_pose("shelf"), skip="shelf") > 0  # in the cabinet
    do(world, ("goto", "tape"), ("pickup", "tape"), ("goto", "shelf"))
    assert footprint_overlap(world, *world.base_pose(), skip="shelf") == 0
    do(world, ("place", "shelf"))
    assert ("on", "tape", "shelf") in world.predicates()
    world.reset(world.spec_path)


def test_a_goto_stopped_short_between_a_corner_shelfs_neighbours_has_arrived_where_the_arm_reaches_the_board(
    world, tmp_path
):
    """Table 4 clean_deliver-001: the shelf in slot 15 between the cabinet (slot 3) and the microwave
    (slot 11), open. No pose whose box clears both reaches the shelf; the base from the sink stopped
    0.42 m short against them and the goto failed, though the arm reached the shelf's board from
    there. A goto stopped short where the arm reaches down to what it is for has arrived."""
    slots = dict(shelf=15, cabinet=3, microwave=11, sink=10, table=2)
    world.reset(layout(tmp_path, 9001, slots, "{id: milk, on: sink}"))
    do(world, ("goto", "microwave"), ("open", "microwave"), ("goto", "milk"), ("pickup", "milk"))
    do(world, ("goto", "shelf"))
    assert math.dist(world.base_pose()[:2], world.approach_pose("shelf")[:2]) > 0.3  # stopped short
    do(world, ("place", "shelf"))
    assert ("on", "milk", "shelf") in world.predicates()
    world.reset(world.spec_path)


def test_a_pose_stood_off_the_neighbours_that_the_base_cannot_reach_gives_way_to_the_one_it_replaced(world):
    """A pose ``clear_of_fixtures`` gave that the base does not reach (here: one with no way to it over the
    floor plan, on the table) gives way to the pose it replaced, driven to as before (Table 4
    fill_deliver-006 at 332e4b6: the moved pose at the corner shelf stalled 0.52 m short with the bowl in
    hand, where the approach pose had been reached and the mission had succeeded)."""
    from sim.skills import Failure

    motion = world.skills["goto"].motion
    for fallback in (False, True):
        world.reset(world.spec_path)
        before = world.approach_pose("counter")
        bid = world.env.fixture_body_ids["table"]
        nowhere = (float(world.d.xpos[bid][0]), float(world.d.xpos[bid][1]), before[2])  # in the table
        motion._off_neighbours = (nowhere, before) if fallback else None
        try:
            motion.drive_to(world, nowhere, "counter")
        except Failure:
            assert not fallback
        if fallback:
            assert math.dist(world.base_pose()[:2], before[:2]) < 0.05
        else:  # stopped at the table, or refused
            assert math.dist(world.base_pose()[:2], before[:2]) > 0.3
    world.reset(world.spec_path)


def test_a_goto_for_a_thing_on_the_floor_is_driven(world):
    """A thing that fell to the floor rests on no fixture: the goto to it (Table 4 repair_deliver-008's milk,
    slipped out of the hand) raised a KeyError at 332e4b6 and took the mission run down with it."""
    world.reset(world.spec_path)
    world.set_object_pose("mug", np.array([0.9, 0.3, 0.05]))
    world.skills["goto"].motion.hold(world, 20)
    assert world.support_fixture("mug") is None
    out = world.execute([("goto", "mug")])[-1]
    assert out.status in ("ActionSuccessful", "UnsupportedNavigation"), out
    world.reset(world.spec_path)


def test_a_door_carried_against_a_neighbour_is_let_go_where_the_base_stops(world, tmp_path):
    """The cabinet beside the sink (bench_physics seed 86's slots): carried open, the base met the
    sink at a third of the way and stalled there while the arm took the door on to 1.27 rad; the
    pose the door's motion gives for that angle was deep in the sink, and close's drive there
    stopped 0.43 m short. The opening now lets go where the base stops (``articulation.lag_stop``)
    once the door is open past ``lag_open`` of its travel, and close takes it from there."""
    world.reset(layout(tmp_path, 86, dict(cabinet=8, sink=7)))
    hinge = world.d.joint(world.env.fixtures["cabinet"].name_of("door_hinge"))
    do(world, ("goto", "cabinet"), ("open", "cabinet"))
    assert st.is_open(world, "cabinet")
    do(world, ("close", "cabinet"))
    assert abs(float(hinge.qpos[0])) < 0.05 and st.is_open(world, "cabinet") is False
    world.reset(world.spec_path)


def test_a_fridge_hinged_beside_a_neighbour_is_carried_open_from_a_start_aside_and_its_viewpoint_sees_in(
    world, tmp_path
):
    """Table 4 pickup_deliver-000 (seed 5000): carried from the approach pose, the fridge's door stopped at
    0.77 rad, where the base would meet the colour changer beside its hinge, the leaf across the front;
    the find's drive back to the fridge's viewpoint (its approach pose, in the leaf's swing) pushed it
    shut, and the bowl was "inside the closed fridge". Started 0.45 m along the leaf, it opens to 1.37
    rad, and the viewpoint is stood clear of the leaf, in sight of the inside."""
    world.reset(
        layout(tmp_path, 5000, {"fridge": 8, "color_changer": 7, "shelf": 5, "trash_can": 14}, "{id: bowl, on: fridge}")
    )
    do(world, ("goto", "fridge"), ("open", "fridge"))
    assert float(world.d.joint("fridge_door_hinge").qpos[0]) < -1.2
    res = world.goto_viewpoint(world.viewpoints()["fridge"])
    assert res.success and ("open", "fridge") in world.predicates()
    assert "bowl" in res.observation.visible
    do(world, ("pickup", "bowl"))


def test_a_goto_for_an_object_in_an_open_fridge_stands_clear_of_the_leaf_where_the_arm_reaches_it(world):
    """Table 4 pickup_deliver-000 (seed 5000) once more: the pickup from where the open left the base
    slipped, and its recovery, ``goto bowl``, stood at the clear pose nearest the approach pose, 0.04 m
    out of the arm's reach, every retry. The goto for an object stands where the IK reaches it. (The
    suite's whole scene: with only the fridge's neighbours the open leaves the base elsewhere.)"""
    from sim.scene import SceneSpec

    slots = dict(table=4, counter=15, shelf=5, cabinet=10, drawer=0, microwave=9, fridge=8, sink=2, time_machine=6)
    slots.update(color_changer=7, fuse_box=3, trash_can=14, lamp=13)
    on = dict(mug="fridge", cup="time_machine", bowl="fridge", apple="shelf", banana="sink", milk="counter")
    on.update(cereal="shelf", tape="shelf", spoon="table")
    scene = {"fixtures": {k: {"slot": v} for k, v in slots.items()}, "powered": True, "seed": 5000}
    world.reset(SceneSpec.from_dict(scene | {"objects": [{"id": k, "on": v} for k, v in on.items()]}))
    do(world, ("goto", "fridge"), ("open", "fridge"))
    approach = world.approach_pose("bowl")
    do(world, ("goto", "bowl"))
    assert ("open", "fridge") in world.predicates()
    assert math.dist(world.base_pose()[:2], approach[:2]) > 0.05  # stood off the leaf's swing
    do(world, ("pickup", "bowl"))
    assert world.held == "bowl"


def test_a_door_carried_open_from_a_start_aside_is_closed_from_where_that_carry_left_the_base(world, tmp_path):
    """Bench seed 12's cabinet (slot 5, the microwave beside its hinge): opened from a start along the
    leaf to 1.38 rad, then closed from the pose the door's motion gives from the approach pose, by the
    microwave: the base stopped 0.39 m short. The close takes it from the start it was opened from."""
    world.reset(
        layout(
            tmp_path,
            12,
            {"cabinet": 5, "microwave": 4, "sink": 6, "time_machine": 3, "color_changer": 7},
            "{id: mug, on: sink}",
        )
    )
    motion = world.skills["goto"].motion
    fx = world.env.fixtures["cabinet"]
    assert (
        motion._open_stance(
            world, fx.name_of("door_hinge"), "cabinet", fx.name_of("handle"), fx.joint_specs_local["door_hinge"].open
        )
        is not None
    )
    do(world, ("goto", "cabinet"), ("open", "cabinet"))
    assert float(world.d.joint("cabinet_door_hinge").qpos[0]) < -1.2
    do(world, ("close", "cabinet"))
    assert ("closed", "cabinet") in world.predicates()


def test_a_door_open_from_the_start_is_pushed_shut_by_the_arm(world):
    """The microwave stands open from the start (fully, 1.6 rad): the pose its door's motion gives
    for that angle is beside the leaf, in no clear spot (the base stopped 0.41 m short of it). The
    arm pushes the leaf shut, as the fuse box's, from a stance clear of its sweep."""
    from sim.scene import FixtureSpec, SceneSpec

    spec = SceneSpec.load(world.spec_path)
    spec.fixtures["microwave"] = FixtureSpec(open=True)
    world.reset(spec)
    hinge = world.d.joint(world.env.fixtures["microwave"].name_of("door_hinge"))
    assert float(hinge.qpos[0]) < -1.5
    do(world, ("goto", "microwave"), ("close", "microwave"))
    assert abs(float(hinge.qpos[0])) < 0.05 and st.is_open(world, "microwave") is False
    world.reset(world.spec_path)


def test_a_door_whose_handle_the_fingers_miss_is_pushed_shut_by_the_arm(world, tmp_path):
    """Seed 9's cabinet, opened by its episode to -1.37 rad (it swings on once let go), the base
    where that left it: closing, one pad met the handle and pushed the free leaf further open, each
    try ("could not take cabinet_handle (no two-finger hold)": seeds 9, 49, 78, 89 at 958717b). The
    arm then pushes it shut from a stance clear of its sweep, as a door open from the start."""
    slots = dict(table=2, counter=15, shelf=6, cabinet=1, drawer=5, microwave=8, fridge=0, sink=9)
    slots.update(time_machine=4, color_changer=7, fuse_box=11, trash_can=10, lamp=13)
    world.reset(layout(tmp_path, 9, slots))
    hinge = world.env.fixtures["cabinet"].name_of("door_hinge")
    world.set_joint(hinge, -1.3716, pin=False)
    world.set_base_pose(0.178, 1.072, 1.571)
    world.skills["goto"].motion.hold(world, 1)  # kinematics and contacts at the new state
    do(world, ("close", "cabinet"))
    assert abs(float(world.d.joint(hinge).qpos[0])) < 0.05 and st.is_open(world, "cabinet") is False
    world.reset(world.spec_path)


def test_a_button_to_the_side_is_pushed_straight_in(world, tmp_path):
    """Seed 24's colour changer, the base where that episode's drive left it (3 cm right of the
    approach pose): one joint path from before the green button to past it arced 3 cm up and 2 cm
    aside, and a finger pressed the panel beside the button ("did not push ... in (0.000 m)"). The
    push now goes straight in, in short legs."""
    world.reset(layout(tmp_path, 24, dict(color_changer=1)))
    do(world, ("goto", "color_changer"))
    world.set_base_pose(0.016, 1.088, 1.571)  # as bench_physics seed 24 arrived, from the table
    world.skills["goto"].motion.hold(world, 10)
    [res] = do(world, ("toggle", "button_green"))
    assert "green" in res.message
    world.reset(world.spec_path)


def test_a_button_is_pushed_along_its_travel_from_a_turned_stance(world, tmp_path):
    """Seed 29's layout, the colour changer beside the time machine, the base where a goto from the
    table leaves it: the arm posed at the green button meets the time machine, the press stance
    turns the base 28 degrees, and the push along the new heading slid the fingertips off the
    button onto the panel. The push now goes along the button's travel (its slide axis)."""
    slots = dict(table=10, counter=9, shelf=2, cabinet=1, drawer=6, microwave=8, fridge=5, sink=0)
    slots.update(time_machine=11, color_changer=15, fuse_box=4, trash_can=7, lamp=13)
    world.reset(layout(tmp_path, 29, slots))
    [_, res] = do(world, ("goto", "color_changer"), ("toggle", "button_green"))
    assert "green" in res.message
    world.reset(world.spec_path)


def test_a_button_out_of_reach_where_the_base_stopped_is_pressed_from_a_stance(world, tmp_path):
    """Seed 0's layout, the base where that episode's drive to the colour changer stopped (8 cm
    short of the approach pose): the red button's pre-press point was 2 cm out of the arm's reach
    ("the arm cannot reach before ..."). The press now drives to a stance it reaches it from."""
    slots = dict(table=4, counter=15, shelf=2, cabinet=0, drawer=9, microwave=1, fridge=10, sink=7)
    slots.update(time_machine=8, color_changer=14, fuse_box=6, trash_can=12, lamp=11)
    world.reset(layout(tmp_path, 0, slots))
    do(world, ("goto", "color_changer"))
    world.set_base_pose(1.254, -1.249, -0.78)  # as bench_physics seed 0 arrived at d25de19
    world.skills["goto"].motion.hold(world, 10)
    [res] = do(world, ("toggle", "button_red"))
    assert "red" in res.message
    world.reset(world.spec_path)


def test_the_agent_frees_its_hand_to_open_a_door_in_physics(world):
    """The physical hand holding the bread cannot take the microwave's handle; the agent sets the
    bread down, opens the door, and takes the bread again."""
    from runtime.agent.agent import ActionPredictor, BeastAgent, load_agent_config

    class Table(ActionPredictor):
        def __init__(self):
            super().__init__(load_agent_config(), bundle="unused")

        def model(self, text):
            return [("goto", "microwave"), ("open", "microwave")], 1.0

    world.reset(world.spec_path)
    do(world, ("goto", "counter"), ("pickup", "bread"))
    agent = BeastAgent.build(world, backend="oracle", use_embeddings=False, explore=False)
    agent.predictor = Table()
    agent.cfg = {**agent.cfg, "initial_look_around": False}
    agent.start()
    turn = agent.handle("open the microwave")
    steps = [(s.action, s.target, s.status) for s in turn.steps]
    assert ("open", "microwave") in world.predicates(), steps
    assert world.held == "bread" and agent.belief.held == "bread", steps
    assert any(s.status == "AlreadyHoldingObject" for s in turn.steps)
    assert any("bread" in s for s in turn.says)


def test_the_agent_tries_a_slipped_grasp_again_then_says_it_slipped(world):
    """A pickup that slips is tried once more from a fresh approach without the user; when that
    slips too, the agent says the object slipped (not "I need to pick something up first")."""
    from runtime.agent.agent import ActionPredictor, BeastAgent, load_agent_config

    class Table(ActionPredictor):
        def __init__(self):
            super().__init__(load_agent_config(), bundle="unused")

        def model(self, text):
            return [("pickup", "bread")], 1.0

    world.reset(world.spec_path)
    m = world.m
    b = world.env.movable_body_ids["bread"]
    geoms = world.contact_geoms["bread"]
    keep = m.body_mass[b], m.body_inertia[b].copy(), m.geom_priority[geoms].copy(), m.geom_friction[geoms].copy()
    scale = 5.0 / m.body_mass[b]  # a heavy, slippery loaf (its friction wins over the pads'): every grasp slips,
    m.body_mass[b] *= scale  # and it stays on the counter (a 25 kg one sinks into it, out of the camera's view)
    m.body_inertia[b] *= scale
    m.geom_priority[geoms] = 5
    m.geom_friction[geoms] = [0.3, 0.005, 0.0001]
    size, world.camera_size = world.camera_size, 96  # the bread is a few pixels at the module's 32
    try:
        do(world, ("goto", "counter"))
        agent = BeastAgent.build(world, backend="oracle", use_embeddings=False, explore=False)
        agent.predictor = Table()
        agent.cfg = {**agent.cfg, "max_recoveries": 1}
        agent.start()  # it looks around first, so it knows where the bread is
        turn = agent.handle("pick up the bread")
    finally:
        m.body_mass[b], m.body_inertia[b], m.geom_priority[geoms], m.geom_friction[geoms] = keep
        world.camera_size = size
    steps = [(s.action, s.target, s.status) for s in turn.steps]
    assert steps.count(("pickup", "bread", "ObjectNotPickedUp")) == 2, (steps, turn.says)
    assert ("goto", "bread", "ActionSuccessful") in steps  # the fresh approach between the two
    said = " ".join(turn.says)
    assert "try" in said.lower() and "slipped" in said and "pick something up first" not in said, turn.says
    assert world.held is None and agent.belief.held is None
