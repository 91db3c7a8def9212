"""The BEAST agent: queue rules, dialog acts, history, and whole turns in a real robosuite world.

World tests use the real world, grounding (oracle backend), screening and explorer; the learned
predictor is replaced by a table of parses (`TableParser`) so each test states exactly which
actions an utterance means. The real predictor runs in the CLI test at the end.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_cli

from runtime.agent.action_queue import ActionQueue, AgentAction
from runtime.agent.agent import ActionPredictor, BeastAgent, load_agent_config
from runtime.agent.dialog import NO, OTHER, YES, DialogManager, classify_dialog_act
from runtime.agent.history import ActionHistory, HistoryEntry
from runtime.agent.missions import Checkpoint, SuiteError, make_suite, read_suite, run_mission, write_suite
from runtime.explore.explorer import ExplorationError
from sim import state as st
from sim.ontology import default_ontology
from sim.scene import ObjectSpec, sample_scene
from sim.world import resolve_by_iou

CFG = load_agent_config()


class TableParser(ActionPredictor):
    """The predictor's place taken by a fixed table: utterance -> actions (rules still run first)."""

    def __init__(self, table: dict[str, list[tuple[str, str]]]):
        super().__init__(CFG, bundle="unused")
        self.table = table

    def model(self, text):
        return list(self.table.get(text, [("unsure", "none")])), 1.0


def _agent(world, table, explore=True):
    proto = BeastAgent.build(world, backend="oracle", use_embeddings=False, explore=explore)
    proto.predictor = TableParser(table)
    return proto


# -- pure parts ------------------------------------------------------------------------------------------
def test_queue_pops_batches_by_the_three_rules():
    q = ActionQueue()
    q.push_back([AgentAction("say", "on my way"), AgentAction("goto", "table"), AgentAction("look_around")])
    q.push_back([AgentAction("pickup", "mug"), AgentAction("place", "table")])
    q.push_front(AgentAction("rotate", "left_45"))
    assert [str(a) for a in q.pop_batch()] == ["rotate left_45"]  # rule 2: one world-changing action
    assert [a.action for a in q.pop_batch()] == ["say", "goto", "look_around"]  # rules 1 and 3
    assert [a.action for a in q.pop_batch()] == ["pickup"]
    assert [a.action for a in q.pop_batch()] == ["place"]
    assert q.pop_batch() == [] and len(q) == 0


def test_yes_no_dialog_acts_and_varied_phrasing():
    assert classify_dialog_act("Yes please!", CFG) == YES
    assert classify_dialog_act("nope", CFG) == NO
    assert classify_dialog_act("yes, pick up the mug", CFG) == OTHER
    dm = DialogManager(CFG["phrases"], seed=1)
    said = {dm.say("ack_done") for _ in range(8)}
    assert len(said) > 1  # never the same phrase twice in a row
    assert dm.say("ask_find", object="apple").count("an apple") == 1 or "apple" in dm.say("ask_find", object="apple")
    assert "unpowered" in dm.error("ObjectUnpowered", "lamp") or "power" in dm.error("ObjectUnpowered", "lamp")
    # one status, three meanings: a place with nothing in the hand, a pickup of a too-big object, a slip
    errors = CFG["phrases"]["errors"]
    assert dm.error("ObjectNotPickedUp", "bowl", "place") in errors["ObjectNotPickedUp"]
    assert dm.error("ObjectNotPickedUp", "plate", "pickup") in [
        x.replace("{object}", "plate") for x in errors["pickup:ObjectNotPickedUp"]
    ]
    assert "slipped" in dm.error("ObjectNotPickedUp", "bowl", "pickup", "slipped")


def test_history_resolves_none_only_with_afforded_objects():
    h = ActionHistory(default_ontology())
    h.add(HistoryEntry(1, (0, 0, 0), "go to the microwave", "microwave", ["microwave"], [("goto", "microwave")], None))
    h.add(HistoryEntry(2, (1, 0, 0), "pick up the mug", "table", ["mug"], [("pickup", "mug")], "mug"))
    assert h.last_object_for("toggle") == "microwave"  # toggle mug is not afforded: skip back to the microwave
    assert h.last_object_for("pickup") == "mug"
    assert h.pose_of("microwave") == (0, 0, 0)


# -- whole turns in the world ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def world():
    from sim.world import World

    return World(seed=0)


def _scene(world, seed=4, powered=True, objects=()):
    spec = sample_scene(seed)
    ids = {o["id"] for o in objects}
    spec.objects = [o for o in spec.objects if o.id not in ids and o.on != "cabinet"] + [
        ObjectSpec(**o) for o in objects
    ]
    spec.powered = powered
    world.reset(spec)
    return spec


def test_out_of_range_is_recovered_and_the_goal_holds(world):
    _scene(world, objects=[{"id": "apple", "on": "counter"}])
    agent = _agent(world, {"pick up the apple": [("pickup", "apple")], "put it on the table": [("place", "table")]})
    agent.start()
    t1 = agent.handle("pick up the apple")
    if t1.question:  # not in view from the start: the agent asks before searching
        t1 = agent.handle("yes")
    assert world.held == "apple" and t1.steps[-1].status == "ActionSuccessful"
    t2 = agent.handle("put it on the table")
    assert t2.steps[-1].action == "place" and t2.steps[-1].status == "ActionSuccessful"
    steps = t1.steps + t2.steps
    out_of_range = [i for i, s in enumerate(steps) if s.status == "TargetOutOfRange"]
    assert out_of_range, [str(s) for s in steps]  # seen from afar, the apple was out of reach ...
    assert steps[out_of_range[0] + 2].action == "goto"  # ... so the agent looked, went there and retried
    assert not any("reach" in s for s in t1.says + t2.says)  # without troubling the user
    assert ("on", "apple", "table") in set(world.predicates())
    assert world.held is None and agent.belief.held is None


def test_a_box_found_closed_again_at_a_place_is_reopened_and_the_recipe_goes_on(world):
    """Physics heat_deliver-016: the user opened the microwave, the base later drove its door to, and
    "heat it up" skipped the open (believed open) and its place was refused ("the microwave is
    closed"): the agent said so and dropped the close and the run. It now opens the box again
    and goes on with the rest of the instruction; the tape ends heated in the closed microwave."""
    _scene(world, objects=[{"id": "tape", "on": "counter"}])
    heat = [("pickup", "none"), ("goto", "microwave"), ("open", "microwave"), ("place", "microwave")]
    heat += [("close", "microwave"), ("toggle", "microwave")]
    agent = _agent(
        world,
        {"open the microwave": [("goto", "microwave"), ("open", "microwave")], "pick up the tape": [("pickup", "tape")]}
        | {"heat it up": heat},
    )
    agent.start()
    assert agent.handle("open the microwave").steps[-1].status == "ActionSuccessful"
    assert world.execute([("close", "microwave")])[0].success  # behind the agent's back
    t = agent.handle("pick up the tape")
    if t.question:
        t = agent.handle("yes")
    assert world.held == "tape"
    t = agent.handle("heat it up")
    steps = [(s.action, s.target, s.status) for s in t.steps]
    refused = steps.index(("place", "microwave", "ReceptacleIsClosed"))
    assert ("open", "microwave", "ActionSuccessful") in steps[refused:], steps
    assert steps[-3:] == [(a, "microwave", "ActionSuccessful") for a in ("place", "close", "toggle")], steps
    assert {("inside", "tape", "microwave"), ("heated", "tape")} <= set(world.predicates())
    assert not t.failed and any("microwave" in said and "open" in said for said in t.says)


def test_a_place_into_a_box_never_seen_open_is_left_to_the_user(world):
    """The reopen is for a box the agent believed open: one it never opened stays the user's call."""
    _scene(world, objects=[{"id": "tape", "on": "counter"}])
    agent = _agent(
        world, {"pick up the tape": [("pickup", "tape")], "put it in the microwave": [("place", "microwave")]}
    )
    agent.start()
    t = agent.handle("pick up the tape")
    if t.question:
        t = agent.handle("yes")
    t = agent.handle("put it in the microwave")
    steps = [(s.action, s.target, s.status) for s in t.steps]
    assert ("place", "microwave", "ReceptacleIsClosed") in steps and not any(a == "open" for a, _, _ in steps), steps
    assert world.held == "tape" and t.failed and any("closed" in said or "shut" in said for said in t.says)


def test_what_the_head_camera_misses_the_wrist_camera_finds(world):
    """A can on a shelf board is out of the head camera's view at the shelf; the wrist camera's low
    front view sees it, and the agent picks it up without a search."""
    _scene(world, objects=[{"id": "can", "on": "shelf"}])
    world.execute([("goto", "shelf")])
    agent = _agent(world, {"pick up the can": [("pickup", "can")]}, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False}
    agent.start()
    assert "can" not in agent.obs.visible  # the premise: the head camera does not see it
    turn = agent.handle("pick up the can")
    assert turn.question is None and world.held == "can", [str(s) for s in turn.steps]
    assert [s.grounded for s in turn.steps if s.action == "pickup"] == ["wrist"]
    # the same scene without the wrist camera: the agent has to ask to search
    _scene(world, objects=[{"id": "can", "on": "shelf"}])
    world.execute([("goto", "shelf")])
    agent.cfg = {**agent.cfg, "wrist_grounding": False}
    fresh = agent.new_session()
    fresh.start()
    assert "can" not in fresh.obs.visible and fresh.handle("pick up the can").question is not None


class _Mislabelled:
    """A vision backend wrapping the oracle's (``inner``) that relabels some of its masks (a learned
    model's mistakes): subclasses say how in ``detect``."""

    name = "mislabelled"

    def __init__(self, inner):
        self.inner = inner


class _MislabelledFuseBox(_Mislabelled):
    """The oracle's masks, but the fuse box is seen as a "microwave" (a learned model's mistake) and
    never as itself, and carries no instance hint."""

    def detect(self, observation):
        from train.vision.detection import Detection

        out = []
        for d in self.inner.detect(observation):
            if d.label == "fuse_box":
                out.append(Detection("microwave", 0.9, d.mask))
            elif d.label != "microwave":
                out.append(Detection(d.label, d.score, d.mask))
        return out


def test_fixture_masks_are_checked_against_the_floor_plan(world):
    """A "microwave" mask lying on the fuse box is not acted on (it is not where the floor plan has
    the microwave); at the fuse box with no mask of it, the agent acts on the plan's fuse box."""
    _scene(world)
    world.execute([("goto", "fuse_box")])
    table = {"open the microwave": [("open", "microwave")], "open the fuse box": [("open", "fuse_box")]}
    agent = _agent(world, table, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False}
    agent.grounder.backend = _MislabelledFuseBox(agent.grounder.backend)
    agent.start()
    assert any(d.label == "microwave" for d in agent._detections(agent.obs))  # the premise: the wrong mask
    turn = agent.handle("open the fuse box")
    assert ("open", "fuse_box") in set(world.predicates()), [str(s) for s in turn.steps]
    assert [s.grounded for s in turn.steps] == ["map"]
    turn = agent.handle("open the microwave")
    assert ("open", "microwave") in set(world.predicates()), [str(s) for s in turn.steps]
    assert [s.action for s in turn.steps] == ["goto", "open"]  # it went to the microwave instead
    agent.cfg = {**agent.cfg, "map_check": False}
    world.execute([("close", "fuse_box"), ("goto", "fuse_box")])
    fresh = agent.new_session()
    fresh.grounder.backend = agent.grounder.backend
    fresh.cfg = agent.cfg
    fresh.start()
    fresh.handle("open the microwave")  # without the check it opens what the mask lies on
    assert ("open", "fuse_box") in set(world.predicates())


class _PlateSeenAsCup(_Mislabelled):
    """The oracle's masks, but the plate is seen as a "cup" (a learned model's confusion)."""

    seen_as = "cup"

    def detect(self, observation):
        from train.vision.detection import Detection

        return [
            Detection(self.seen_as if d.label == "plate" else d.label, d.score, d.mask)
            for d in self.inner.detect(observation)
        ]


def test_a_wrong_pickup_is_put_back_and_the_right_object_taken(world):
    """The largest "cup" mask is the plate: the agent notices what it holds, puts the plate back,
    skips masks where it put it, and takes the cup; without the recovery it keeps the plate."""
    objects = [{"id": "plate", "on": "counter"}, {"id": "cup", "on": "counter"}]
    _scene(world, objects=objects)
    world.execute([("goto", "counter")])
    agent = _agent(world, {"pick up the cup": [("pickup", "cup")]}, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.grounder.backend = _PlateSeenAsCup(agent.grounder.backend)
    agent.start()
    cups = [d for d in agent._detections(agent.obs) if d.label == "cup"]
    assert len(cups) == 2  # the premise: the plate and the cup, both "cup", in view
    turn = agent.handle("pick up the cup")
    steps = [(s.action, s.target, s.status, s.message) for s in turn.steps]
    assert world.held == "cup" and agent.belief.held == "cup", steps
    assert [s.action for s in turn.steps] == ["pickup", "place", "pickup"], steps
    assert turn.steps[0].message == "holding plate" and ("on", "plate", "counter") in set(world.predicates())
    assert any("plate" in s and "cup" in s for s in turn.says)
    _scene(world, objects=objects)
    world.execute([("goto", "counter")])
    agent.cfg = {**agent.cfg, "recover_wrong_target": False}
    fresh = agent.new_session()
    fresh.start()
    fresh.handle("pick up the cup")
    assert world.held == "plate"


class _TrashCanSeenAsMugs(_Mislabelled):
    """The oracle's masks, but the trash can is seen as two "mug" masks, its left and its right half
    (a learned model's weak masks of the sought class on a fixture: pour_container-010)."""

    def detect(self, observation):
        from train.vision.detection import Detection

        out = []
        for d in self.inner.detect(observation):
            if d.label != "trash_can":
                out.append(d)
                continue
            cols = np.nonzero(d.mask.any(axis=0))[0]
            cut = int(np.median(cols))
            left, right = d.mask.copy(), d.mask.copy()
            left[:, cut:], right[:, :cut] = False, False
            out += [Detection("mug", 0.3, left), Detection("mug", 0.2, right)]
        return out


@pytest.mark.parametrize("whole", [True, False])
def test_a_mug_mask_that_was_the_trash_can_keeps_the_whole_trash_can_avoided(world, whole):
    """A "mug" mask on the trash can is the trash can (the world says pickup is not afforded by it);
    the next "mug" mask, elsewhere on the same trash can, is not tried: the whole fixture's floor-plan
    footprint is avoided for the mug (``wrong_target_fixtures``), and the agent asks to search. With
    only the spot avoided, it tries the trash can again."""
    _scene(world, objects=[{"id": "mug", "on": "table"}])
    world.execute([("goto", "trash_can")])
    agent = _agent(world, {"pick up the mug": [("pickup", "mug")]}, explore=False)
    fixtures = ["trash_can"] if whole else []
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False, "wrong_target_fixtures": fixtures}
    agent.grounder.backend = _TrashCanSeenAsMugs(agent.grounder.backend)
    agent.start()
    mugs = [d for d in agent._detections(agent.obs) if d.label == "mug"]
    points = [agent._mask_point(agent.obs, d.mask) for d in mugs]
    assert len(mugs) == 2 and float(np.linalg.norm(points[0] - points[1])) > CFG["wrong_target_radius_m"]  # the premise
    turn = agent.handle("pick up the mug")
    steps = [(s.action, s.target, s.status, s.message) for s in turn.steps]
    assert all(s.resolved == "trash_can" and s.status == "InvalidCommand" for s in turn.steps), steps
    assert len(turn.steps) == (1 if whole else 2), steps
    assert world.held is None and turn.question is not None and "mug" in turn.question, turn.says


@pytest.mark.parametrize("retries", [0, 1])
def test_a_goto_that_only_reaches_wrong_objects_asks_to_search_instead_of_saying_done(world, retries):
    """Every "cup" mask in sight is the plate (pickup_deliver-017 with a learned model): once the
    retries are spent the agent does not claim it is at the cup nor remember the plate as the
    object it went to; it asks to search, and `it` means the cup; the search skips the plate.
    A retry does not take the wrong goto for one to the cup (it would then drive to the world's
    cup "from memory": color_deliver-004)."""
    _scene(world, objects=[{"id": "plate", "on": "counter"}, {"id": "cup", "on": "table"}])
    world.execute([("goto", "counter")])
    table = {"go to the cup": [("goto", "cup")], "pick it up": [("pickup", "none")]}
    agent = _agent(world, table, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False, "max_recoveries": retries}
    agent.grounder.backend = _PlateSeenAsCup(agent.grounder.backend)
    agent.start()
    assert {d.label for d in agent._detections(agent.obs)} >= {"cup"}  # the premise: the plate, seen as a cup
    assert "cup" not in agent.obs.visible
    turn = agent.handle("go to the cup")
    steps = [(s.action, s.target, s.status, s.message) for s in turn.steps]
    assert [s.message for s in turn.steps] == ["at plate"], steps
    assert turn.question is not None and "cup" in turn.question, turn.says
    assert agent.history.last_object_for("pickup") != "plate" and agent._sought == "cup"
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.status, s.message) for s in turn.steps]
    assert re.fullmatch(r"at cup(_\d+)?", turn.steps[-1].message), steps  # a cup (the scene has two)
    assert "at plate" not in [s.message for s in turn.steps], steps  # the search skipped the plate's spot
    turn = agent.handle("pick it up")
    assert world.held == turn.steps[-1].resolved and re.fullmatch(r"cup(_\d+)?", world.held), [
        (s.action, s.target, s.status, s.message) for s in turn.steps
    ]


def test_a_search_whose_find_is_something_else_searches_on_without_asking_again(world, monkeypatch):
    """The search the user allowed sees a "cup" at the counter: the plate (a weak mask of the class on
    something else). On the closer look it is not the cup; the agent does not ask again to search (each
    question cost a mission one of its three yes answers: find_hidden, fast + maskrcnn) but goes on to
    the viewpoints it had not visited, and finds the cup on the table."""
    import math

    _scene(world, objects=[{"id": "plate", "on": "counter"}, {"id": "cup", "on": "table"}])
    points = world.viewpoints()
    keep = {f: points[f] for f in ("counter", "table")}
    for start in points:  # a start where neither is in sight, nearer the counter's viewpoint than the table's
        if start in keep:
            continue
        world.execute([("goto", start)])
        x, y, _ = world.base_pose()
        d = {f: math.hypot(p[0] - x, p[1] - y) for f, p in keep.items()}
        if not {"cup", "plate"} & set(world.observe().visible) and d["counter"] < d["table"]:
            break
    else:
        pytest.skip("no start for the premise in this layout")
    agent = _agent(world, {"go to the cup": [("goto", "cup")]}, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.grounder.backend = _PlateSeenAsCup(agent.grounder.backend)
    monkeypatch.setattr(world, "viewpoints", lambda: dict(keep))  # the two that matter, counter first
    agent.start()
    turn = agent.handle("go to the cup")
    assert turn.question is not None and "cup" in turn.question, turn.says
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert turn.question is None, (turn.says, steps)
    assert ("goto", "cup", "mask", "at plate") in steps, steps  # the find at the counter was the plate
    assert re.fullmatch(r"at cup(_\d+)?", turn.steps[-1].message), steps
    assert any("not the cup" in s or "isn't the cup" in s for s in turn.says), turn.says  # it says so


class _BowlSeenAsMug(_PlateSeenAsCup):
    """The oracle's masks, but the bowl is seen as a "mug"."""

    def detect(self, observation):
        from train.vision.detection import Detection

        return [
            Detection("mug" if d.label == "bowl" else d.label, d.score, d.mask) for d in self.inner.detect(observation)
        ]


def test_the_wrist_camera_does_not_ground_an_object_on_the_one_in_the_hand(world):
    """Holding the bowl, asked for the mug, a "mug" mask on the bowl in the gripper is not the mug
    (pour_container-013: "goto mug ... already at bowl (held)", counted as done)."""
    from runtime.agent.agent import Turn, WristObservation

    _scene(world, objects=[{"id": "bowl", "on": "counter"}, {"id": "mug", "on": "fridge"}])
    assert [r.status for r in world.execute([("goto", "bowl"), ("pickup", "bowl")])][-1] == "ActionSuccessful"
    agent = _agent(world, {}, explore=False)
    agent.cfg = {**agent.cfg, "initial_look_around": False}
    agent.grounder.backend = _BowlSeenAsMug(agent.grounder.backend)
    agent.start()
    seen = []  # the premise: a wrist view in which a "mug" mask resolves to the held bowl
    for kind in ("scan", "front"):
        view = getattr(agent.perception, f"{kind}_view")(f"wrist_{kind}")
        for d in agent._detections(WristObservation(view, tuple(agent.obs.robot_pose))):
            if d.label == "mug":
                seen.append(resolve_by_iou(d.mask, view.gt_instance, view.gt_ids))
    assert "bowl" in seen, seen
    a = AgentAction("goto", "mug", "go to the mug")
    assert agent._ground_by_wrist(a, "mug", Turn("go to the mug")) is None
    turn = agent.handle("go to the mug")
    assert "bowl" not in [s.resolved for s in turn.steps], [str(s) for s in turn.steps]
    assert world.held == "bowl"


class _WrongLearnedGraph:
    """A learned explorer's scene graph that has the bottle inside the cabinet (a learned model's
    wrong belief): its own node id, no instance hints, the plan the real explorer writes for it."""

    tracks_instances = False

    def __init__(self, world):
        from types import SimpleNamespace

        from runtime.explore.acsg import ActionConditionedSceneGraph

        self.graph = ActionConditionedSceneGraph()
        self.graph.add_object("cabinet", "cabinet", "fixture")
        self.graph.add_object("bottle_7", "bottle", "movable")
        self.graph.add_edge("bottle_7", "cabinet", "inside")
        self.perception = SimpleNamespace(backend=None)

    def explore(self):
        pass

    def exists(self, symbol):
        return self.graph.exists(symbol)

    there = None  # what stands where it saw its bottle: nothing (the cabinet is empty)

    def world_object(self, node):
        return self.there

    def retrieval_plan(self, symbol, instances=False, colour=None, exclude=()):
        if "bottle_7" in exclude:
            raise ExplorationError("there is no bottle in the scene graph")
        return [("goto", "cabinet"), ("open", "cabinet"), ("goto", "bottle_7"), ("pickup", "bottle_7")]


def test_a_learned_graphs_plan_is_followed_where_the_graph_has_the_object_not_where_the_world_does(world):
    """The learned graph says the bottle is inside the cabinet; it stands on the sink. Following the
    plan, the robot drives to the cabinet (nothing stands where the graph saw it) and looks there: a
    step on "bottle" is never handed to the world by name (which resolved it to the world's bottle wherever it stood: 176 of the 351 learned
    fast successes followed a plan whose first "where" was wrong). Not there, it asks to search, and the
    search finds it on the sink by the camera."""
    _scene(world, objects=[{"id": "bottle", "on": "sink"}])
    world.execute([("goto", "fridge")])
    table = {"go to the bottle": [("goto", "bottle")], "pick up the bottle": [("pickup", "bottle")]}
    agent = _agent(world, table)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = _WrongLearnedGraph
    agent.start()
    assert "bottle" not in agent.obs.visible  # the premise: not in view, so the agent asks, then plans
    turn = agent.handle("go to the bottle")
    assert turn.question is not None, turn.says
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert [s for s in turn.steps if s.grounded == "instance" and "bottle" in s.target] == [], steps
    assert "at bottle" not in [s.message for s in turn.steps], steps
    assert steps[-1][0] == "goto" and steps[-1][3] == "at cabinet", steps
    assert any("cabinet" in s for s in turn.says), turn.says
    # it says it does not see the bottle there, and "it" still means the bottle (not the cabinet)
    assert any("cabinet" in s and "bottle" in s and ("don't see" in s or "can't make" in s) for s in turn.says)
    assert agent._resolve_none(AgentAction("pickup", "none"), turn) == "bottle"
    turn = agent.handle("pick up the bottle")
    for _ in range(3):  # a question to search: yes
        if turn.question is None:
            break
        turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert world.held == "bottle", steps
    assert [s for s in turn.steps if s.grounded == "instance" and "bottle" in s.target] == [], steps


def test_a_learned_graphs_node_that_is_another_thing_is_dropped_and_the_object_searched_for(world):
    """The learned graph's "bottle" is the cup on the counter (a misdetection): the plan's goto
    reaches the cup; the agent does not take that for the bottle (nor pick up the cup for it), drops
    the node and asks to search, and the search finds the bottle on the sink."""

    class CupSeenAsBottle(_WrongLearnedGraph):
        there = "cup"

    _scene(world, objects=[{"id": "bottle", "on": "sink"}, {"id": "cup", "on": "counter"}])
    world.execute([("goto", "fridge")])
    table = {"pick up the bottle": [("pickup", "bottle")]}
    agent = _agent(world, table)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = CupSeenAsBottle
    agent.start()
    assert "bottle" not in agent.obs.visible  # the premise
    turn = agent.handle("pick up the bottle")
    said = []
    for _ in range(4):  # questions to search: yes
        said += [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
        if turn.question is None:
            break
        turn = agent.handle("yes")
    assert world.held == "bottle", said
    assert ("goto", "bottle", "instance", "at cup") in said, said  # the plan went where the graph saw it
    assert "holding cup" not in [m for *_, m in said] or ("on", "cup", "counter") in set(world.predicates())
    assert "bottle_7" in agent._bad_nodes


@pytest.mark.parametrize("first", ["cup", None])
def test_a_learned_graphs_next_node_of_the_object_is_followed_when_the_first_is_another_thing(world, first):
    """The learned graph has two bottles: the one it is surest of is the cup on the counter (a
    misdetection), or stands where nothing is now; the other is the bottle on the sink. The plan's goto
    reaches the cup (or finds nothing to go to); the agent drops that node and follows the graph's
    next bottle, without a search or a question (pickup_deliver-003 drove to the lamp a "spoon" had
    been seen on, and stopped there)."""

    class TwoBottles(_WrongLearnedGraph):
        def __init__(self, world):
            super().__init__(world)
            self.graph.add_object("counter", "counter", "fixture")
            self.graph.add_object("sink", "sink", "fixture")
            self.graph.remove_edges("bottle_7", ("inside",))
            self.graph.add_edge("bottle_7", "counter", "on")
            self.graph.add_object("bottle_8", "bottle", "movable")
            self.graph.add_edge("bottle_8", "sink", "on")

        def world_object(self, node):
            return {"bottle_7": first, "bottle_8": "bottle"}.get(node)

        def retrieval_plan(self, symbol, instances=False, colour=None, exclude=()):
            node = next((n for n in ("bottle_7", "bottle_8") if n not in exclude), None)
            if node is None:
                raise ExplorationError("there is no bottle in the scene graph")
            return [("goto", node), ("pickup", node)]

    _scene(world, objects=[{"id": "bottle", "on": "sink"}, {"id": "cup", "on": "counter"}])
    world.execute([("goto", "fridge")])
    agent = _agent(world, {"pick up the bottle": [("pickup", "bottle")]})
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = TwoBottles
    agent.start()
    assert "bottle" not in agent.obs.visible  # the premise
    turn = agent.handle("pick up the bottle")
    if turn.question is not None:  # may I search: yes
        turn = agent.handle("yes")
    said = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert world.held == "bottle" and turn.question is None, said
    if first == "cup":
        assert said[0][:3] == ("goto", "bottle", "instance") and said[0][3].startswith("at cup"), said
    else:
        assert said[0] == ("goto", "bottle", "instance", "at bottle"), said  # not to the counter
    assert ("pickup", "bottle", "instance", "holding bottle") in said, said
    assert agent._bad_nodes == {"bottle_7"}
    assert not [s for s in turn.steps if s.grounded == "viewpoint"], said  # no search by viewpoints


def test_a_learned_cover_that_is_the_sought_object_itself_is_not_searched_for(world):
    """The learned graph has the bottle under a "cup" that is the bottle itself (one object seen as
    two: chill_deliver-005's "cup" was the mug). The plan's goto to the cover reaches the bottle; the
    agent does not ask to search for a cup, drops the cover's lift and goes on to the bottle."""

    class BottleUnderItself(_WrongLearnedGraph):
        def __init__(self, world):
            super().__init__(world)
            self.graph.add_object("cup_3", "cup", "movable")

        def world_object(self, node):
            return {"cup_3": "bottle", "bottle_7": "bottle"}.get(node)

        def retrieval_plan(self, symbol, instances=False, colour=None, exclude=()):
            lift = [("goto", "cup_3"), ("pickup", "cup_3"), ("goto", "counter"), ("place", "counter")]
            return lift + [("goto", "bottle_7"), ("pickup", "bottle_7")]

    _scene(world, objects=[{"id": "bottle", "on": "sink"}])
    world.execute([("goto", "fridge")])
    agent = _agent(world, {"pick up the bottle": [("pickup", "bottle")]})
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = BottleUnderItself
    agent.start()
    turn = agent.handle("pick up the bottle")
    if turn.question is not None:  # may I search: yes
        turn = agent.handle("yes")
    said = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert world.held == "bottle" and turn.question is None, (turn.says, said)
    assert said[0] == ("goto", "cup", "instance", "at bottle"), said
    assert [s[0] for s in said] == ["goto", "goto", "pickup"], said  # no set-down of a cover it never took
    assert not any("cup" in s for s in turn.says if "look for" in s or "search" in s), turn.says


def test_a_learned_graphs_plan_acts_on_the_object_where_the_graph_saw_it(world):
    """A learned-style explorer (the oracle's masks without instance hints: it names its own nodes)
    finds the milk in the closed fridge; the plan opens the fridge, and its steps on the milk's node
    act on the object where the robot saw that node, resolved once the fridge is open."""
    from runtime.explore.explorer import Explorer
    from runtime.explore.perception import Detection, OracleVision

    class Hintless(OracleVision):
        def detect(self, view):
            return [Detection(d.label, d.mask, d.score, None) for d in super().detect(view)]

    _scene(world, objects=[{"id": "milk", "on": "fridge"}])
    table = {"pick up the milk": [("pickup", "milk")]}
    agent = _agent(world, table)
    agent.cfg = {**agent.cfg, "initial_look_around": False}
    agent.explorer_factory = lambda w: Explorer(w, backend=Hintless())
    agent.start()
    turn = agent.handle("pick up the milk")
    assert turn.question is not None, turn.says  # not in view: ask, then explore
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert not agent.explorer.tracks_instances and agent.explorer.graph.find("milk")  # its own nodes
    assert world.held == "milk", steps
    assert [(s.action, s.grounded) for s in turn.steps if s.target == "milk"] == [
        ("goto", "instance"),
        ("pickup", "instance"),
    ], steps


class _PlateSeenAsMilk(_PlateSeenAsCup):
    """The oracle's masks, but the plate is seen as "milk" (a learned model's confusion)."""

    seen_as = "milk"


@pytest.mark.parametrize("by_node", [True, False])
def test_the_object_a_learned_plan_drove_to_is_the_one_the_next_instruction_acts_on(world, by_node):
    """The learned graph's plan drove the robot to the milk ("go to the milk"); the user then says
    "pick up the milk". The camera's biggest "milk" mask there is the plate beside it (a weak mask of
    the class on another thing: chill_deliver-008, pour_container-021 in fast + maskrcnn); the
    agent acts on the object it just reached at the graph's node, not on that mask. Without it (the
    node forgotten) it picks up the plate first."""
    from runtime.agent.agent import AgentAction

    class MilkOnTheCounter(_WrongLearnedGraph):
        there = "milk"  # what stands where it saw its milk: the milk

        def __init__(self, world):
            super().__init__(world)
            self.graph.add_object("counter", "counter", "fixture")
            self.graph.add_object("milk_7", "milk", "movable")
            self.graph.add_edge("milk_7", "counter", "on")

        def retrieval_plan(self, symbol, instances=False, colour=None, exclude=()):
            return [("goto", "milk_7"), ("pickup", "milk_7")]

    _scene(world, objects=[{"id": "milk", "on": "counter"}, {"id": "plate", "on": "counter"}])
    world.execute([("goto", "fridge")])
    table = {"go to the milk": [("goto", "milk")], "pick up the milk": [("pickup", "milk")]}
    agent = _agent(world, table)
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = MilkOnTheCounter
    agent.grounder.backend = _PlateSeenAsMilk(agent.grounder.backend)
    agent.start()
    assert "milk" not in agent.obs.visible  # the premise: not in view, so the agent asks, then plans
    turn = agent.handle("go to the milk")
    assert turn.question is not None, turn.says
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert steps[-1][0] == "goto" and steps[-1][2:] == ("instance", "at milk"), steps
    det = agent._ground_in(agent.obs, AgentAction("pickup", "milk"), "milk")
    assert resolve_by_iou(det.mask, agent.obs.instance, agent.obs.instance_ids) == "plate"  # the premise: the mask
    if not by_node:
        agent._reached = None
    turn = agent.handle("pick up the milk")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert world.held == "milk", steps
    if by_node:
        assert steps == [("pickup", "milk", "instance", "holding milk")], steps
    else:
        assert steps[0] == ("pickup", "milk", "mask", "holding plate"), steps


@pytest.mark.parametrize("bad", [False, True])
def test_a_learned_plans_cover_with_nothing_where_it_was_seen_is_not_searched_for(world, bad):
    """The learned graph has the milk under a cup (its own node ``cup_3``), and nothing stands where
    it saw that cup (a weak mask). The plan goes on without the lift and takes the milk; the agent
    never asks to search for a cup the user did not speak of (insert_in_device-019, color_deliver-010
    in fast + maskrcnn spent their searches on it). Also when the cover's node was already found to be
    something else (``bad``: an earlier plan's lift reached the bowl), as the graph's next plan for the
    object lifts the same node again (insert_in_device-019 at 8af1851)."""

    class MilkUnderACup(_WrongLearnedGraph):
        def __init__(self, world):
            super().__init__(world)
            self.graph.add_object("counter", "counter", "fixture")
            self.graph.add_object("milk_7", "milk", "movable")
            self.graph.add_object("cup_3", "cup", "movable")
            self.graph.add_edge("milk_7", "counter", "on")
            self.graph.add_edge("cup_3", "milk_7", "on")

        def world_object(self, node):
            return "milk" if node == "milk_7" else None

        def retrieval_plan(self, symbol, instances=False, colour=None, exclude=()):
            lift = [("goto", "cup_3"), ("pickup", "cup_3"), ("goto", "table"), ("place", "table")]
            return lift + [("goto", "milk_7"), ("pickup", "milk_7")]

    _scene(world, objects=[{"id": "milk", "on": "counter"}])
    world.execute([("goto", "fridge")])
    agent = _agent(world, {"pick up the milk": [("pickup", "milk")]})
    agent.cfg = {**agent.cfg, "initial_look_around": False, "wrist_grounding": False}
    agent.explorer_factory = MilkUnderACup
    agent.start()
    if bad:
        agent._bad_nodes.add("cup_3")
    assert "milk" not in agent.obs.visible  # the premise: not in view, so the agent asks, then plans
    turn = agent.handle("pick up the milk")
    assert turn.question is not None and "milk" in turn.question, turn.says
    turn = agent.handle("yes")
    steps = [(s.action, s.target, s.grounded, s.message) for s in turn.steps]
    assert world.held == "milk", (steps, turn.says)
    assert not any("cup" in s for s in turn.says[1:]), turn.says  # after the plan's "where": no cup
    assert [s for s in steps if s[1] in ("cup", "table")] == [], steps  # the lift dropped whole


def test_a_wrong_pickup_goes_back_on_a_surface_not_on_the_fuse_box(world):
    """Standing at the fuse box (a viewpoint near it), a wrong object taken from the counter beside
    it cannot go back on the fuse box: the nearest open surface of the floor plan takes it."""
    _scene(world)
    agent = _agent(world, {}, explore=False)
    agent.start()
    world.set_base_pose(*world.approach_pose("fuse_box"))
    agent.obs = world.observe()
    assert agent._area(tuple(agent.obs.robot_pose)) == "fuse_box"
    where = agent._put_back_surface()
    assert where not in ("fuse_box", "trash_can") and agent.onto.is_afforded("place", where)
    assert where not in agent.onto.group("openable")
    world.set_base_pose(*world.approach_pose("counter"))
    agent.obs = world.observe()
    assert agent._put_back_surface() == "counter"
    for device in ("color_changer", "sink"):  # a device beside it would fill up (capacity) or get in the way
        world.set_base_pose(*world.approach_pose(device))
        agent.obs = world.observe()
        assert agent._area(tuple(agent.obs.robot_pose)) == device
        assert agent._put_back_surface() in ("table", "counter", "shelf", "cabinet", "drawer", "fridge")


def test_a_full_surface_passes_what_is_set_down_to_the_next_nearest(world):
    """Setting down what is in the hand where the robot stands, on a surface with no room (a sink
    with no free spot, pickup_deliver-007): it goes to the next nearest surface, and the hand ends empty."""
    from runtime.agent.agent import Turn

    _scene(world, objects=[{"id": "apple", "on": "counter"}])
    agent = _agent(world, {}, explore=False)
    agent.start()
    assert [r.status for r in world.execute([("goto", "apple"), ("pickup", "apple")])][-1] == "ActionSuccessful"
    world.set_base_pose(*world.approach_pose("counter"))
    agent.obs = world.observe()
    caps = world.cfg["capacity"]
    world.cfg["capacity"] = {**caps, "counter": 0}
    try:
        turn = Turn("")
        where, res = agent._set_down(turn)
    finally:
        world.cfg["capacity"] = caps
    steps = [(s.action, s.target, s.status) for s in turn.steps]
    assert steps[0] == ("place", "counter", "ReceptacleIsFull"), steps
    assert where != "counter" and res.status == "ActionSuccessful", steps
    assert world.held is None and ("on", "apple", where) in set(world.predicates())


def test_belief_refuses_a_second_pickup_and_explains_errors(world):
    _scene(world, powered=False, objects=[{"id": "apple", "on": "counter"}, {"id": "bread", "on": "counter"}])
    table = {
        "pick up the apple": [("pickup", "apple")],
        "pick up the bread": [("pickup", "bread")],
        "heat it up": [
            ("pickup", "none"),
            ("goto", "microwave"),
            ("open", "microwave"),
            ("place", "microwave"),
            ("close", "microwave"),
            ("toggle", "microwave"),
        ],
    }
    agent = _agent(world, table)
    agent.start()
    t = agent.handle("pick up the apple")
    if t.question:
        agent.handle("yes")
    assert world.held == "apple"
    t = agent.handle("pick up the bread")
    assert any("apple" in s and "bread" in s for s in t.says) and world.held == "apple" and not t.steps
    t = agent.handle("heat it up")
    assert t.steps[-1].action == "toggle" and t.steps[-1].status == "ObjectUnpowered"
    assert any("power" in s or "breaker" in s for s in t.says)
    assert ("inside", "apple", "microwave") in set(world.predicates()) and agent.belief.held is None


def test_bad_input_gets_sensible_answers_and_nothing_breaks(world):
    _scene(world)
    agent = _agent(world, {})
    agent.start()
    for text, expect in [
        ("", "empty"),
        ("yes", "yes"),
        ("what's the weather in paris tomorrow", "ood"),
        ("how do i hurt someone", "harm"),
        ("pick up the", "truncated"),
        ("blorp the flooble", "ood"),
    ]:
        t = agent.handle(text)
        assert t.verdict == expect and t.says and not t.steps, (text, t.verdict, t.says)
    t = agent.handle("put it down")  # nothing held: the belief check answers, the world is untouched
    assert world.held is None and t.says


def test_it_after_an_object_that_was_not_found_means_that_object(world):
    """ "go to the milk" (not in the scene, search declined), then "pick it up": the milk, asked for
    again, not the apple the robot last touched."""
    spec = _scene(world, objects=[{"id": "apple", "on": "counter"}])
    spec.objects = [o for o in spec.objects if o.id != "milk"]
    world.reset(spec)
    table = {
        "pick up the apple": [("pickup", "apple")],
        "put it on the table": [("place", "table")],
        "go to the milk": [("goto", "milk")],
        "pick it up": [("pickup", "none")],
    }
    agent = _agent(world, table, explore=False)
    agent.start()
    if agent.handle("pick up the apple").question:
        agent.handle("yes")
    agent.handle("put it on the table")
    assert ("on", "apple", "table") in set(world.predicates())
    t = agent.handle("go to the milk")
    assert t.question and "milk" in t.question
    assert agent.handle("no").says and not agent.queue
    t = agent.handle("pick it up")
    assert not t.steps and world.held is None and t.question and "milk" in t.question, (t.says, t.steps)
    t = agent.handle("put it on the table")  # nothing held: answered, nothing moves
    assert world.held is None and t.says and ("on", "apple", "table") in set(world.predicates())


def test_find_asks_first_then_reaches_a_hidden_object_by_the_scene_graph(world):
    _scene(world, objects=[{"id": "mug", "on": "cabinet"}])
    agent = _agent(world, {"find the mug": [("pickup", "mug")]})
    agent.start()
    t = agent.handle("find the mug")
    assert t.question and "mug" in t.question and not t.steps
    t = agent.handle("yes")
    assert world.held == "mug" and t.steps[-1].status == "ActionSuccessful"
    assert any(s.grounded == "instance" for s in t.steps)  # the graph's plan named the instance


def _edit_plans(agent, edit):
    """The agent's explorers return ``edit(plan)`` for every retrieval plan (a learned graph's mistakes)."""
    make = agent.explorer_factory

    def factory(w):
        ex = make(w)
        real = ex.retrieval_plan
        ex.retrieval_plan = lambda *a, **k: edit(real(*a, **k))
        return ex

    agent.explorer_factory = factory


def test_a_plan_step_on_a_cover_that_is_not_there_is_skipped(world):
    """A learned graph can plan to lift a cover it misdetected; the world says there is no such object,
    and the agent drops that lift and goes on with the rest of the plan."""
    _scene(world, objects=[{"id": "mug", "on": "cabinet"}])
    absent = next(m for m in ("banana", "lemon", "bread", "tape", "spoon") if not world.instances_of(m))
    agent = _agent(world, {"find the mug": [("pickup", "mug")]})
    _edit_plans(
        agent, lambda plan: [("goto", absent), ("pickup", absent), ("goto", "table"), ("place", "table")] + plan
    )
    agent.start()
    agent.handle("find the mug")
    t = agent.handle("yes")
    assert world.held == "mug" and t.steps[-1].status == "ActionSuccessful", [str(s) for s in t.steps]
    assert [s.status for s in t.steps if s.target == absent] == ["TargetInaccessible"]  # tried once, then skipped
    assert not any(s.action == "place" for s in t.steps)  # nor set down what it never held
    assert any(f"{absent} skipped" in n for n in agent.notes)


def test_a_pickup_refused_under_a_cup_lifts_the_cup_first(world):
    """A plan that lost the lift of the cover (a learned graph's vanished node): the world refuses the
    pickup ("lemon is covered by cup"); the agent lifts that cup, sets it down and takes the lemon."""
    _scene(world, objects=[{"id": "cup", "on": "table"}, {"id": "lemon", "under": "cup"}])
    agent = _agent(world, {"find the lemon": [("pickup", "lemon")]})
    _edit_plans(agent, lambda plan: plan[-2:])  # goto lemon, pickup lemon: the lift of the cup lost
    agent.start()
    agent.handle("find the lemon")
    t = agent.handle("yes")
    steps = [str(s) for s in t.steps]
    assert world.held == "lemon" and agent.belief.held == "lemon", steps
    refused = [i for i, s in enumerate(t.steps) if s.status == "TargetInaccessible" and s.target == "lemon"]
    assert len(refused) == 1, steps
    assert [(s.action, s.target) for s in t.steps[refused[0] + 1 :]][:1] == [("pickup", "cup")], steps
    assert any("cup" in said and "lemon" in said for said in t.says)
    assert {p for p in world.predicates() if "cup" in p and p[0] in ("on", "holding")}, "the cup rests somewhere"
    assert ("holding", "cup") not in set(world.predicates())


def test_a_plan_that_lifts_a_cover_with_the_hand_full_sets_the_held_object_down_first(world):
    """Holding the mug, "go to the lemon" follows the graph's plan, which lifts the cup over the
    lemon: the mug is set down, the cup lifted and set aside, and the mug taken again."""
    _scene(
        world, objects=[{"id": "mug", "on": "cabinet"}, {"id": "cup", "on": "table"}, {"id": "lemon", "under": "cup"}]
    )
    agent = _agent(world, {"find the mug": [("pickup", "mug")], "go to the lemon": [("goto", "lemon")]})
    agent.start()
    agent.handle("find the mug")
    agent.handle("yes")
    assert world.held == "mug" and agent.explorer is not None
    t = agent.handle("go to the lemon")
    if t.question:
        t = agent.handle("yes")
    steps = [(s.action, s.target, s.status) for s in t.steps]
    assert world.held == "mug" and agent.belief.held == "mug", steps
    assert not any(s.status == "AlreadyHoldingObject" for s in t.steps), steps
    lift = steps.index(("pickup", "cup", "ActionSuccessful"))
    assert ("place", steps[lift - 2][1], "ActionSuccessful") in steps[:lift], steps  # the mug set down first
    assert world.is_accessible("lemon") and steps[-1][:2] == ("goto", "lemon"), steps
    assert any("mug" in said and "cup" in said for said in t.says)


def test_an_object_the_explorer_left_in_the_hand_is_set_down_first(world):
    _scene(world, objects=[{"id": "mug", "on": "cabinet"}, {"id": "bowl", "on": "table"}])
    agent = _agent(world, {"find the mug": [("pickup", "mug")]})
    make = agent.explorer_factory

    def leaves_the_bowl_in_hand(w):
        ex = make(w)
        real = ex.explore

        def explore():
            out = real()
            w.execute([("goto", "bowl"), ("pickup", "bowl")])
            return out

        ex.explore = explore
        return ex

    agent.explorer_factory = leaves_the_bowl_in_hand
    agent.start()
    agent.handle("find the mug")
    t = agent.handle("yes")
    assert world.held == "mug" and agent.belief.held == "mug", [str(s) for s in t.steps]
    assert any(s.action == "place" and s.resolved for s in t.steps)
    assert any("left the bowl" in n for n in agent.notes)
    assert ("holding", "bowl") not in set(world.predicates())


def test_a_find_that_explores_with_a_full_hand_sets_it_down_and_the_plan_takes_it_again(world):
    """Where opening needs a free hand (``explore_free_hand``: physics; here fast is named so that the
    real explorer runs on the fast world), the thing in the hand is set down before the exploration
    and taken again before the plan's last goto: in physics every open of the exploration had failed
    "the hand holds the bowl", the graph never had the mug in the closed microwave, and the search by
    viewpoints could not see it (Table 4 pour_container-007, -016, -029)."""
    _scene(world, objects=[{"id": "mug", "on": "cabinet"}, {"id": "bowl", "on": "table"}])
    agent = _agent(world, {"pick up the bowl": [("pickup", "bowl")], "go to the mug": [("goto", "mug")]})
    agent.cfg = {**agent.cfg, "explore_free_hand": ["fast"]}
    agent.start()
    t = agent.handle("pick up the bowl")
    if t.question:
        agent.handle("yes")
    assert world.held == "bowl"
    t = agent.handle("go to the mug")
    assert t.question and "mug" in t.question
    t = agent.handle("yes")
    steps = [(s.action, s.target, s.status) for s in t.steps]
    assert steps[0][0] in ("goto", "place") and any(a == "place" and ok == "ActionSuccessful" for a, _, ok in steps[:2])
    opened = steps.index(("open", "cabinet", "ActionSuccessful"))  # the plan's, after the exploration
    assert ("pickup", "bowl", "ActionSuccessful") in steps[opened:], steps
    assert steps[-1][:2] == ("goto", "mug") and steps[-1][2] == "ActionSuccessful", steps
    assert world.held == "bowl" and agent.belief.held == "bowl"
    assert any("bowl" in said and "mug" in said for said in t.says), t.says


@pytest.mark.parametrize("parse", [[("pour", "mug")], [("goto", "mug"), ("pour", "mug")]], ids=["pour", "goto-pour"])
def test_a_pour_into_a_thing_found_in_a_box_takes_it_out_first_when_the_hand_was_freed_to_explore(world, parse):
    """In physics the held bowl does not get over a mug inside the microwave ("the bowl did not get over
    the mug", pour_container-007 and -016 once the exploration had found it): the plan takes the mug out
    onto a surface, takes the bowl again and pours there (whether the pour parses with a goto first or not:
    pour_container-007's did, and the plan had taken the bowl to the mug in the microwave)."""
    _scene(world, objects=[{"id": "mug", "on": "cabinet"}, {"id": "bowl", "on": "table"}])
    table = {
        "pick up the bowl": [("pickup", "bowl")],
        "fill it with water": [("goto", "sink"), ("fill", "sink")],
        "pour it into the mug": parse,
    }
    agent = _agent(world, table)
    agent.cfg = {**agent.cfg, "explore_free_hand": ["fast"]}
    agent.start()
    for said in table:
        t = agent.handle(said)
        if t.question:
            t = agent.handle("yes")
    steps = [(s.action, s.target, s.status) for s in t.steps]
    assert ("filled", "mug") in set(world.predicates()), steps
    took = steps.index(("pickup", "mug", "ActionSuccessful"))
    assert steps[took + 2][0] == "place" and steps[took + 2][2] == "ActionSuccessful", steps  # out onto a surface
    assert st.location_of(world, "mug")[1] != "cabinet" and world.held == "bowl", steps
    assert steps[-1][:2] == ("pour", "mug") and steps[-1][2] == "ActionSuccessful", steps


def test_go_back_returns_to_where_the_object_was(world):
    _scene(world)
    agent = _agent(world, {"go to the fridge": [("goto", "fridge")], "go to the sink": [("goto", "sink")]})
    agent.start()
    agent.handle("go to the fridge")
    at_fridge = world.base_pose()
    agent.handle("go to the sink")
    t = agent.handle("go back to the fridge")  # a rule, not the predictor
    assert t.steps[0].grounded == "viewpoint" and t.steps[0].status == "ActionSuccessful"
    assert max(abs(a - b) for a, b in zip(world.base_pose()[:2], at_fridge[:2], strict=True)) < 0.05


# -- suites ------------------------------------------------------------------------------------------------
def test_suite_round_trip_and_a_mission_runs(world, tmp_path):
    rows = make_suite(world, 1, seed=3, types=["power_restore"])
    path = write_suite(rows, tmp_path / "suite.jsonl")
    back = read_suite(path)
    assert [r["id"] for r in back] == [r["id"] for r in rows] and back[0]["utterances"]
    table = {
        "restore the power": [("goto", "fuse_box"), ("open", "fuse_box"), ("toggle", "lever"), ("close", "fuse_box")]
    }

    def factory():
        return _agent(world, table, explore=False)

    back[0]["utterances"] = ["restore the power"]
    result = run_mission(factory, world, back[0])
    assert result["success"] and result["belief_consistent"] and result["unmet"] == []
    assert result["notes"] == []  # nothing went wrong inside the agent


def test_malformed_suites_fail_with_one_line(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"id": "x", "type": "fly_to_mars", "goals": [], "utterances": [], "scene_seed": 1}\n')
    with pytest.raises(SuiteError, match="unknown mission type"):
        read_suite(bad)
    bad.write_text('{"id": "x"}\n')
    with pytest.raises(SuiteError, match="missing"):
        read_suite(bad)
    with pytest.raises(SuiteError, match="no such mission file"):
        read_suite(tmp_path / "nope.jsonl")


def test_missions_cli_with_the_real_predictor(tiny_bundle, tmp_path):
    suite = tmp_path / "suite.jsonl"
    res = run_cli(["-m", "runtime.cli", "missions", "--make-suite", str(suite), "--per-type", "1", "--quiet"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    assert len(suite.read_text().splitlines()) == 12  # one of every mission type
    out = tmp_path / "run"
    args = ["-m", "runtime.cli", "missions", "--file", str(suite), "--out", str(out), "--limit", "2", "--quiet"]
    res = run_cli([*args, "--bundle", str(tiny_bundle), "--no-explore"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n"] == 2 and 0 <= summary["success_rate"] <= 1 and summary["backend"] == "oracle"
    assert "| Overall |" in (out / "table4.md").read_text()
    res = run_cli([*args, "--first-per-type", "-1", "--bundle", str(tiny_bundle)], ROOT)
    assert res.returncode == 2 and "--first-per-type" in res.stderr.strip().splitlines()[-1]
    res = run_cli(["-m", "runtime.cli", "missions", "--file", str(tmp_path / "none.jsonl"), "--out", str(out)], ROOT)
    last = res.stderr.strip().splitlines()[-1]
    assert res.returncode == 2 and last.startswith("beast missions: error:") and "no such mission file" in last
    res = run_cli([*args, "--bundle", str(tmp_path / "no_bundle")], ROOT)
    assert res.returncode == 2 and "beast missions: error:" in res.stderr
    assert Path(out / "summary.json").is_file()  # the earlier run's output is untouched


def test_a_stopped_mission_run_keeps_its_missions_and_resumes(tiny_bundle, tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    suite = tmp_path / "suite.jsonl"
    res = run_cli(["-m", "runtime.cli", "missions", "--make-suite", str(suite), "--per-type", "1", "--quiet"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    out = tmp_path / "run"
    partial = tmp_path / ".run.partial.jsonl"
    args = ["-m", "runtime.cli", "missions", "--file", str(suite), "--out", str(out), "--quiet"]
    args += ["--bundle", str(tiny_bundle), "--no-explore"]
    # the user presses Ctrl-C once the first mission is done: it is kept, the rest is not run
    # Ctrl-C as in a terminal, also where this suite itself runs with SIGINT ignored (a nohup'd job,
    # whose children inherit the ignore, and Python then installs no KeyboardInterrupt handler)
    proc = subprocess.Popen(
        [sys.executable, *args],
        cwd=ROOT,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if partial.is_file() and len(partial.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "--resume" in err.strip().splitlines()[-1] and not out.exists()
    lines = partial.read_text().splitlines()
    done = [json.loads(x) for x in lines[1:]]
    assert 1 <= len(done) < 12 and done[0]["id"] == read_suite(suite)[0]["id"]
    # mark the kept result, and tear a last line the way a kill during a write would
    done[0]["seconds"] = -1.0
    partial.write_text("\n".join([lines[0], *(json.dumps(r) for r in done)]) + '\n{"id": "tor')
    res = run_cli(args, ROOT)  # without --resume it will not start over on top of them
    assert res.returncode == 2 and "--resume" in res.stderr.strip().splitlines()[-1]
    res = run_cli([*args, "--resume", "--fidelity", "physics"], ROOT)  # not the run the checkpoint is from
    assert res.returncode == 2 and "fidelity" in res.stderr.strip().splitlines()[-1]
    assert partial.is_file()
    # another suite under the same name is not the run either; the same suite under another path is
    # (a checkpoint kept in the repository resumes from a new checkout)
    other = tmp_path / "other" / "suite.jsonl"
    other.parent.mkdir()
    other.write_text("".join(x + "\n" for x in suite.read_text().splitlines()[1:]))
    moved = [str(other) if a == str(suite) else a for a in args]
    res = run_cli([*moved, "--resume"], ROOT)
    assert res.returncode == 2 and "suite_sha256" in res.stderr.strip().splitlines()[-1]
    other.write_text(suite.read_text())
    k = len(done) + 2  # the kept missions and two more
    ids = [r["id"] for r in read_suite(suite)[:k]]
    res = run_cli([*moved, "--resume", "--limit", str(k), "--stop-after", "1"], ROOT)  # a chunk: one, then stop
    assert res.returncode == 0 and "--resume" in res.stdout.strip().splitlines()[-1], res.stderr[-2000:]
    assert not out.exists() and [r["id"] for r in Checkpoint.read(partial)[1]] == ids[:-1]
    res = run_cli([*moved, "--resume", "--limit", str(k)], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    results = [json.loads(x) for x in (out / "missions.jsonl").read_text().splitlines()]
    assert [r["id"] for r in results] == ids
    assert results[0]["seconds"] == -1.0  # taken over, not run again
    assert json.loads((out / "summary.json").read_text())["n"] == k and not partial.exists()


def test_a_checkpoint_knows_the_vision_weights_by_content_not_by_path(tmp_path):
    """A maskrcnn run's checkpoint goes on from another checkout (the same weights under another path),
    not with other weights; one written before it named the weights by content says how to mend it."""
    suite = tmp_path / "suite.jsonl"
    suite.write_text('{"id": "x-000"}\n')
    out = tmp_path / "run"
    row = {"id": "x-000", "type": "heat_deliver", "success": True}

    def describe(where: str, weights: str | None) -> dict:
        return Checkpoint.describe(suite, backend="maskrcnn", fidelity="physics", vision_dir=where, vision=weights)

    first = Checkpoint(out, describe("/work/t43/weights", "1c69c9f2cad6b294"))
    first.open([])
    first.add(row)
    first.close(remove=False)
    assert Checkpoint(out, describe("/elsewhere/weights", "1c69c9f2cad6b294")).done() == [row]
    with pytest.raises(SuiteError, match=r"another run \(vision: '1c69c9f2cad6b294', now 'ffff"):
        Checkpoint(out, describe("/work/t43/weights", "ffff000011112222")).done()
    head, rows = Checkpoint.read(first.path)
    del head["vision"]  # as checkpoints were written before
    first.path.write_text("".join(json.dumps(r) + "\n" for r in [{"run": head}, *rows]))
    with pytest.raises(SuiteError, match='by path only .* add "vision": "1c69c9f2cad6b294" to its first line'):
        Checkpoint(out, describe("/elsewhere/weights", "1c69c9f2cad6b294")).done()


def test_missions_resume_a_maskrcnn_run_with_the_same_weights_from_another_folder(tiny_bundle, tmp_path):
    """``beast missions --resume`` with learned vision: the checkpoint of a run stopped with the weights in
    one folder goes on with a copy of them in another (a new checkout), and refuses other weights."""
    import shutil

    weights = ROOT / "benchmarks" / "weights" / "maskrcnn_4000"
    a, b, c = (tmp_path / n for n in ("a", "b", "c"))
    for d in (a, b, c):
        shutil.copytree(weights, d)
    with (c / "model.safetensors").open("r+b") as f:  # other weights: one byte of the file differs
        f.seek(-1, 2)
        last = f.read(1)
        f.seek(-1, 2)
        f.write(bytes([last[0] ^ 1]))
    suite = tmp_path / "suite.jsonl"
    res = run_cli(["-m", "runtime.cli", "missions", "--make-suite", str(suite), "--per-type", "1", "--quiet"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    out = tmp_path / "run"
    args = ["-m", "runtime.cli", "missions", "--file", str(suite), "--out", str(out), "--quiet", "--limit", "2"]
    args += ["--bundle", str(tiny_bundle), "--no-explore", "--backend", "maskrcnn"]
    res = run_cli([*args, "--vision-dir", str(a), "--stop-after", "1"], ROOT)
    assert res.returncode == 0 and "--resume" in res.stdout.strip().splitlines()[-1], res.stderr[-2000:]
    res = run_cli([*args, "--vision-dir", str(c), "--resume"], ROOT)
    assert res.returncode == 2 and "vision" in res.stderr.strip().splitlines()[-1], res.stderr[-500:]
    res = run_cli([*args, "--vision-dir", str(b), "--resume"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    results = [json.loads(x) for x in (out / "missions.jsonl").read_text().splitlines()]
    assert [r["id"] for r in results] == [r["id"] for r in read_suite(suite)[:2]]


def test_first_per_type_keeps_suite_order():
    from runtime.agent.cli import _first_per_type

    rows = [{"id": f"{t}-{i}", "type": t} for t in ("heat_deliver", "find_hidden") for i in range(3)]
    rows.insert(1, rows.pop())  # a type's missions need not be together
    kept = _first_per_type(rows, 2)
    assert [r["id"] for r in kept] == ["heat_deliver-0", "find_hidden-2", "heat_deliver-1", "find_hidden-0"]


def test_table4_runs_reruns_the_missions_that_touch_a_target_in_place_of_the_runs(tiny_bundle, tmp_path):
    """``table4_runs.py rerun``: the missions of a finished run with a step on the microwave run again,
    and ``table`` reads the rerun directory as that run with them in place of its own."""
    script = ["benchmarks/table4_runs.py"]
    a, b = tmp_path / "a", tmp_path / "b"
    types = ["--types", "heat_deliver", "toggle_device"]
    res = run_cli(
        [
            *script,
            "run",
            "--out",
            str(a),
            "--fidelity",
            "fast",
            "--per-type",
            "2",
            *types,
            "--bundle",
            str(tiny_bundle),
        ],
        ROOT,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    base = {t: [json.loads(x) for x in (a / t / "missions.jsonl").read_text().splitlines()] for t in types[1:]}
    want = {
        t: sorted(r["id"] for r in rows if any(s["target"] == "microwave" for u in r["transcript"] for s in u["steps"]))
        for t, rows in base.items()
    }
    assert want["heat_deliver"]  # heating goes to the microwave
    args = [*script, "rerun", "--from", str(a), "--out", str(b), "--bundle", str(tiny_bundle)]
    res = run_cli([*args, "--targets", "microwave", *types], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    chosen = json.loads((b / "rerun.json").read_text())["chosen"]
    assert {t: sorted(v) for t, v in chosen.items()} == want
    for t in types[1:]:  # only the chosen ones ran into b
        ran = (
            sorted(json.loads(x)["id"] for x in (b / t / "missions.jsonl").read_text().splitlines()) if want[t] else []
        )
        assert ran == want[t]
    res = run_cli([*script, "table", "--out", str(a), str(b), "--common"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    heat = next(x for x in res.stdout.splitlines() if x.startswith("| heat_deliver |"))
    assert heat.count("/2)") == 2  # both columns: both missions (b: the re-run one and a's other)
    assert "re-runs" in res.stdout and "the rest ran at" in res.stdout
    res = run_cli([*script, "table", "--out", str(b), "--sources"], ROOT)
    n = sum(len(v) for v in want.values())  # the re-run ones only, each against its first run
    rows = {
        x.split(" | ")[0][2:]: x.split(" | ")[2:] for x in res.stdout.splitlines() if x.startswith(("| a |", "| b |"))
    }
    assert res.returncode == 0 and {k: int(v[0]) for k, v in rows.items()} == {"b": n, "a": 4 - n}, res.stdout[-1500:]
    res = run_cli([*script, "table", "--out", str(a), str(b), "--changed"], ROOT)
    assert res.returncode == 0 and f"{n} missions compared:" in res.stdout, res.stdout[-1500:]
    # a rerun of the rerun, by the steps' messages: chosen from b's missions as table reads them
    c = tmp_path / "c"
    res = run_cli(
        [
            *script,
            "rerun",
            "--from",
            str(b),
            "--out",
            str(c),
            "--bundle",
            str(tiny_bundle),
            "--matching",
            "^microwave",
            *types,
        ],
        ROOT,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    merged = {t: {r["id"]: r for r in base[t]} for t in base}
    for t in want:
        for x in (b / t / "missions.jsonl").read_text().splitlines() if want[t] else []:
            merged[t][json.loads(x)["id"]] = json.loads(x)
    by_message = {
        t: sorted(
            i
            for i, r in rows.items()
            if any(s["message"].startswith("microwave") for u in r["transcript"] for s in u["steps"])
        )
        for t, rows in merged.items()
    }
    assert {t: sorted(v) for t, v in json.loads((c / "rerun.json").read_text())["chosen"].items()} == by_message
    res = run_cli([*script, "table", "--out", str(c)], ROOT)
    assert res.returncode == 0 and "the rest ran at" in res.stdout and "matching '^microwave'" in res.stdout
    # by id and by outcome: the named mission and every failed one of a
    e, one = tmp_path / "e", base["toggle_device"][0]["id"]
    res = run_cli(
        [*script, "rerun", "--from", str(a), "--out", str(e), "--bundle", str(tiny_bundle)]
        + ["--ids", one, "--failed", *types],
        ROOT,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    want_e = {t: sorted(r["id"] for r in rows if r["id"] == one or not r["success"]) for t, rows in base.items()}
    assert {t: sorted(v) for t, v in json.loads((e / "rerun.json").read_text())["chosen"].items()} == want_e
    res = run_cli([*script, "table", "--out", str(e)], ROOT)
    assert res.returncode == 0 and "that failed or named (1)" in res.stdout, res.stdout[-1500:]
    # refused, in one line: another target set into b, a plain run into b, a rerun of an unfinished type
    for argv, message in (
        ([*args, "--targets", "lamp", *types], "re-runs"),
        (
            [*script, "rerun", "--from", str(a), "--out", str(tmp_path / "f"), "--ids", "nope-000", *types]
            + ["--bundle", str(tiny_bundle)],
            "no such mission",
        ),
        ([*script, "run", "--out", str(b), "--fidelity", "fast", "--bundle", str(tiny_bundle)], "is a rerun"),
        ([*args, "--targets", "microwave", "--types", "fill_deliver"], "not complete"),
        (
            [*script, "run", "--out", str(tmp_path / "d"), "--backend", "maskrcnn", "--vision-dir", str(a)]
            + ["--bundle", str(tiny_bundle)],
            "no maskrcnn",
        ),
    ):
        res = run_cli(argv, ROOT)
        assert res.returncode == 2 and message in res.stderr.strip().splitlines()[-1], res.stderr[-500:]
    assert not (tmp_path / "d").exists() and not (tmp_path / "f").exists()
