"""RoboEXP exploration (runtime/explore) with the oracle vision backend in the fast-fidelity world.

One World (one compiled env) for the module; every test resets it to the scene it needs.
"""

from __future__ import annotations

import json
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from runtime.explore import world_rules as wr  # noqa: E402
from runtime.explore.acsg import ActionConditionedSceneGraph  # noqa: E402
from runtime.explore.explorer import ExplorationError, Explorer, load_explore_config  # noqa: E402
from runtime.explore.metrics import build_scene, graph_edit_distance, ground_truth_acsg, state_snapshot  # noqa: E402
from runtime.explore.perception import Detection, OracleVision  # noqa: E402
from sim import state as st  # noqa: E402
from sim.ontology import default_ontology  # noqa: E402
from sim.scene import SceneSpec  # noqa: E402


@pytest.fixture(scope="module")
def world():
    from sim.world import World

    return World(0)


class Hintless(OracleVision):
    """Oracle masks without the instance hints: the explorer names nodes itself, as with a learned model."""

    def detect(self, view):
        return [Detection(d.label, d.mask, d.score, None) for d in super().detect(view)]


def explore(world, scene, **rules):
    """Reset to ``scene``, explore it; returns the explorer, the ground truth and the initial state."""
    rw = wr.RuledWorld(world, **rules)
    rw.reset(scene)
    ex = Explorer(rw)
    closed = {f for f in rw.env.fixtures if st.is_open(world, f) is False}
    gt = ground_truth_acsg(rw, ex.perception.ids, closed)
    before = state_snapshot(rw)
    ex.explore()
    return ex, gt, before


def spec(objects):
    return SceneSpec.from_dict({"objects": objects, "seed": 1})


def diff(ex, gt):
    na, ea = ex.graph.structure()
    nb, eb = gt.structure()
    return {"extra": sorted(map(str, (na - nb) | (ea - eb))), "missing": sorted(map(str, (nb - na) | (eb - ea)))}


def test_cup_under_cup_is_explored_depth_first(world):
    ex, gt, before = explore(
        world,
        spec(
            [
                {"id": "cup_2", "on": "table"},
                {"id": "cup", "under": "cup_2"},
                {"id": "apple", "under": "cup"},
            ]
        ),
    )
    g = ex.graph
    assert ("pick:cup_2", "cup", "reveals") in g.edges and ("pick:cup", "apple", "reveals") in g.edges
    assert ("cup", "cup_2", "under") in g.edges and ("apple", "cup", "under") in g.edges
    picks = [t for a, t, s in ex.actions.log if a == "pickup"]
    assert picks == ["cup_2", "cup", "cup", "cup_2"]  # lift outer, lift inner, put inner back, put outer back
    assert graph_edit_distance(g, gt) == 0, diff(ex, gt)
    assert state_snapshot(ex.world) == before


def test_object_in_a_drawer_is_found_and_the_drawer_closed(world):
    ex, gt, before = explore(
        world, spec([{"id": "lemon", "on": "drawer", "xy": [0.45, 0.0]}, {"id": "mug", "on": "table"}])
    )
    assert ("open:drawer", "lemon", "reveals") in ex.graph.edges
    assert ("lemon", "drawer", "inside") in ex.graph.edges
    assert "lemon" in ex.report.found
    assert graph_edit_distance(ex.graph, gt) == 0, diff(ex, gt)
    assert state_snapshot(ex.world) == before and st.is_open(world, "drawer") is False


def test_the_verifier_sweeps_a_door_up_to_its_open_plane_and_no_further():
    """A door's swept region is the quarter disc from the closed face to the open leaf's plane
    (``door_open_angle``, as the world's rule has it). With 0.05 rad more, a mug 4 cm beyond the
    open fridge door (0.6 to 0.65 m from the hinge, seed 9001) was taken for a blocker and moved."""
    import numpy as np

    from runtime.explore.decision import FixtureFrame, swept_region_mask

    cfg = load_explore_config()
    d = cfg["decision"]
    # a fridge facing +x, front face 0.3 m from its centre, 0.7 m wide, handle on the -y side: hinge at +y
    frame = FixtureFrame(
        np.zeros(2),
        np.array([1.0, 0.0]),
        np.array([0.0, 1.0]),
        0.3,
        0.35,
        0.6,
        (0.0, 1.4),
        np.array([0.33, -0.3, 0.9]),
        True,
    )

    def point(r, angle, z=0.8):  # polar about the hinge, angle 0 along the closed leaf
        return np.array([[0.3 + r * np.sin(angle), 0.35 - r * np.cos(angle), z]])

    opened = float(d["door_open_angle"])
    assert swept_region_mask(frame, point(0.6, 0.8), cfg)[0]
    assert swept_region_mask(frame, point(0.6, opened - 0.02), cfg)[0]
    assert not swept_region_mask(frame, point(0.6, opened + 0.027), cfg)[0]  # seed 9001's mug voxels
    assert not swept_region_mask(frame, point(0.9, 0.8), cfg)[0]  # beyond the leaf's reach
    assert not swept_region_mask(frame, point(0.6, 0.8, z=1.6), cfg)[0]  # above the fixture


def test_obstruction_is_moved_first_then_restored(world):
    scene, _ = build_scene("obstruction", 7000, world)
    blocker = next(o.id for o in scene.objects if o.xy == [-0.6, -0.25])
    hidden = next(o.id for o in scene.objects if o.on == "microwave")
    ex, gt, before = explore(world, scene)
    g = ex.graph
    assert (f"pick:{blocker}", "open:microwave", "precondition") in g.edges
    assert (blocker, f"pick:{blocker}", "affords") in g.edges
    assert ("open:microwave", hidden, "reveals") in g.edges
    log = [(a, t) for a, t, s in ex.actions.log if a != "goto"]
    i_pick, i_open = log.index(("pickup", blocker)), log.index(("open", "microwave"))
    i_close = log.index(("close", "microwave"))
    i_back = len(log) - 1 - log[::-1].index(("pickup", blocker))
    assert i_pick < i_open < i_close < i_back  # moved away first, put back after the door closed
    assert not ex.report.failures
    assert graph_edit_distance(g, gt) == 0, diff(ex, gt)
    assert state_snapshot(ex.world) == before


def test_state_restoration_is_complete_in_a_mixed_scene(world):
    ex, gt, before = explore(
        world,
        spec(
            [
                {"id": "tape", "on": "cabinet"},
                {"id": "milk", "on": "fridge"},
                {"id": "spoon", "on": "drawer", "xy": [0.45, 0.3]},
                {"id": "cup", "on": "counter"},
                {"id": "apple", "under": "cup"},
                {"id": "bowl", "on": "shelf"},
            ]
        ),
    )
    after = state_snapshot(ex.world)
    assert after == before
    assert all(st.is_open(world, f) is False for f in default_ontology().group("openable"))
    assert sorted(ex.report.found) == ["apple", "lever", "milk", "spoon", "tape"]
    assert ex.report.interactions == 2 * 6 + 4  # open+close six openables, lift and put back one cup
    assert graph_edit_distance(ex.graph, gt) == 0, diff(ex, gt)


def test_intervention_updates_the_graph_without_rebuilding(world):
    ex, _, _ = explore(
        world, spec([{"id": "tape", "on": "cabinet"}, {"id": "mug", "on": "table"}, {"id": "bowl", "on": "counter"}])
    )
    graph, mug_node, before = ex.graph, ex.graph.objects["mug"], ex.report.interactions
    touched = wr.add_object(ex.world, "spoon", "cabinet")
    wr.remove_object(ex.world, "bowl")
    ex.update(touched)
    assert ex.graph is graph and ex.graph.objects["mug"] is mug_node  # updated in place
    assert ("open:cabinet", "spoon", "reveals") in ex.graph.edges and "bowl" not in ex.graph.objects
    assert ex.report.interactions - before == 2  # only the touched cabinet was re-opened and closed
    gt = ground_truth_acsg(
        ex.world, ex.perception.ids, {f for f in ex.world.env.fixtures if st.is_open(world, f) is False}
    )
    assert graph_edit_distance(ex.graph, gt) == 0, diff(ex, gt)


def test_acsg_json_round_trip_and_png(world, tmp_path):
    ex, _, _ = explore(world, spec([{"id": "cup", "on": "table"}, {"id": "lemon", "under": "cup"}]))
    text = json.dumps(ex.graph.to_dict())
    back = ActionConditionedSceneGraph.from_dict(json.loads(text))
    assert back == ex.graph and back.to_dict() == ex.graph.to_dict()
    path = ex.graph.save(tmp_path / "acsg.json")
    assert ActionConditionedSceneGraph.load(path) == ex.graph
    png = ex.graph.render_png(tmp_path / "acsg.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_retrieval_plan_validates_and_executes(world):
    scene, _ = build_scene("obstruction", 7001, world)
    hidden = next(o.id for o in scene.objects if o.on == "microwave")
    ex, _, _ = explore(world, scene)
    plan = ex.retrieval_plan(hidden)
    assert default_ontology().validate_sequence(plan) is None, plan
    assert plan[:2] == [("goto", plan[1][1]), ("pickup", plan[1][1])] and ("open", "microwave") in plan
    assert plan[-1] == ("pickup", hidden)
    results = ex.world.execute(plan)
    assert [r.status for r in results] == ["ActionSuccessful"] * len(plan), [
        (r.action, r.target, r.message) for r in results
    ]
    assert world.held == hidden


def test_retrieval_plan_takes_the_colour_asked_for(world):
    """ "the green cup": the plan goes for the green one (hidden in the cabinet), not the first cup."""
    ex, _, _ = explore(
        world,
        spec([{"id": "cup", "on": "table", "colour": "red"}, {"id": "cup_2", "on": "cabinet", "colour": "green"}]),
    )
    assert ex.colour_of("cup") == "red" and ex.colour_of("cup_2") == "green" and ex.tracks_instances
    assert (
        ex.graph.to_dict()["objects"][
            [o.id for o in sorted(ex.graph.objects.values(), key=lambda o: o.id)].index("cup_2")
        ]["attrs"]["colour"]
        == "green"
    )
    green = ex.retrieval_plan("cup", instances=True, colour="green")
    assert green[-1] == ("pickup", "cup_2") and ("open", "cabinet") in green
    assert ex.retrieval_plan("cup", instances=True, colour="red")[-1] == ("pickup", "cup")
    assert ex.retrieval_plan("cup", instances=True, colour="blue")[-1] == ("pickup", "cup")  # none blue: the first


def test_a_cover_known_only_as_under_is_lifted_in_the_plan(world):
    """A learned graph can lose the lift that revealed an object (the cup's node vanished and came
    back): the ``under`` relation alone puts the lift of the cover into the retrieval plan."""
    ex, _, _ = explore(world, spec([{"id": "cup", "on": "table"}, {"id": "lemon", "under": "cup"}]))
    full = ex.retrieval_plan("lemon")
    assert ex.graph.out("lemon", "under") == ["cup"] and full[:2] == [("goto", "cup"), ("pickup", "cup")]
    ex.graph.remove_action("pick:cup")
    assert ex.graph.out("lemon", "under") == ["cup"] and ex.graph.retrieval_actions("lemon") == []
    assert ex.retrieval_plan("lemon") == full
    results = ex.world.execute(full)
    assert [r.status for r in results] == ["ActionSuccessful"] * len(full), [(r.action, r.message) for r in results]


def test_a_lifted_object_is_never_left_in_the_hand(world):
    """A learned graph names supports itself (its plate_2 is not the world's), and idle space can run out:
    either way the object goes back where it was taken from and the gripper ends empty."""
    import copy

    import numpy as np

    from runtime.explore.action_stack import ActionModule

    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup", "on": "counter"}]))
    origin = wr.object_pose(rw, "cup")[0]
    am = ActionModule(rw, load_explore_config())
    assert am.pick_to_idle("cup", "plate_2").ok and "cup" in am.moved
    assert am.pick_back("cup").ok
    assert world.held is None and float(np.linalg.norm(wr.object_pose(rw, "cup")[0] - origin)) < 0.02
    cfg = copy.deepcopy(load_explore_config())
    cfg["actions"]["idle_receptacles"] = []
    full = ActionModule(rw, cfg).pick_to_idle("cup", "counter")
    assert not full.ok and full.status == "ReceptacleIsFull"
    assert world.held is None and float(np.linalg.norm(wr.object_pose(rw, "cup")[0] - origin)) < 0.02


def test_a_pick_back_drives_to_where_the_object_was_taken_when_its_support_is_wrong(world):
    """A learned graph's support can be wrong (clean_deliver-000: a can taken from the sink, its support
    said to be the counter it was then set down on as idle space): the pick-back does not put it back
    from where it stands, 2 m off (a kinematic put-back across the room), but drives to the fixture
    at the spot it was grasped and puts it back from there."""
    import math

    import numpy as np

    from runtime.explore.action_stack import ActionModule

    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "can", "on": "sink"}]))
    origin = wr.object_pose(rw, "can")[0]
    am = ActionModule(rw, load_explore_config())
    assert am.pick_to_idle("can", "counter").ok and am.moved["can"].idle == "counter"
    x, y, _ = world.base_pose()
    reach = world.cfg["robot"]["reach"]
    assert math.hypot(origin[0] - x, origin[1] - y) > reach  # the premise: the spot is out of reach
    assert am.pick_back("can").ok and world.held is None
    x, y, _ = world.base_pose()
    assert math.hypot(origin[0] - x, origin[1] - y) <= reach, am.log
    assert ("goto", "sink", "ActionSuccessful") in am.log
    assert float(np.linalg.norm(wr.object_pose(rw, "can")[0] - origin)) < 0.02


def test_nothing_hidden_ends_cleanly(world):
    ex, gt, before = explore(world, spec([{"id": "mug", "on": "table"}, {"id": "bread", "on": "counter"}]))
    found = [f for f in ex.report.found if f != "lever"]
    assert found == [] and not ex.report.failures
    assert graph_edit_distance(ex.graph, gt) == 0, diff(ex, gt)
    assert state_snapshot(ex.world) == before


def test_a_target_that_does_not_exist(world):
    ex, _, _ = explore(world, spec([{"id": "mug", "on": "table"}]))
    assert ex.exists("mug") and not ex.exists("spoon")
    with pytest.raises(ExplorationError, match="no spoon"):
        ex.retrieval_plan("spoon")


def test_stuck_door_ends_with_an_accurate_graph_and_says_so(world):
    ex, gt, before = explore(
        world, spec([{"id": "tape", "on": "cabinet"}, {"id": "lemon", "on": "fridge"}]), stuck={"cabinet"}
    )
    assert any("open the cabinet" in f and "stuck" in f for f in ex.report.failures), ex.report.failures
    assert ex.graph.actions["open:cabinet"].status == "failed"
    assert "tape" not in ex.graph.objects and "lemon" in ex.graph.objects
    na, ea = ex.graph.structure()
    nb, eb = gt.structure()
    assert na <= nb and ea <= eb  # nothing wrong in the graph, only what is behind the stuck door is missing
    assert (nb - na) == {("object", "tape", "tape")}
    assert state_snapshot(ex.world) == before


def test_object_that_slips_from_the_gripper(world):
    ex, gt, before = explore(
        world, spec([{"id": "cup", "on": "table"}, {"id": "tape", "under": "cup"}]), slippery={"cup"}
    )
    assert any("move the cup" in f and "slipped" in f for f in ex.report.failures), ex.report.failures
    assert ex.graph.actions["pick:cup"].status == "failed" and "tape" not in ex.graph.objects
    na, ea = ex.graph.structure()
    nb, eb = gt.structure()
    assert na <= nb and ea <= eb and (nb - na) == {("object", "tape", "tape")}
    assert state_snapshot(ex.world) == before


def test_llm_decision_is_off_unless_configured_and_caches(tmp_path, monkeypatch):
    from runtime.explore import decision

    cfg = load_explore_config()
    assert cfg["decision"]["llm"]["url"] is None
    assert decision.make_decision(cfg).name == "commonsense"
    with pytest.raises(ValueError, match="url"):
        decision.make_decision(cfg, "llm")
    calls = []

    class Reply:
        def __enter__(self):
            return self

        def __exit__(self, *a):
            return False

        def read(self):
            return json.dumps({"choices": [{"message": {"content": "[Analysis]: no bottom; \n\n [Final Answer]: 2"}}]})

    def fake_urlopen(req, timeout):
        calls.append(json.loads(req.data))
        return Reply()

    monkeypatch.setattr(decision.urllib.request, "urlopen", fake_urlopen)
    cfg = load_explore_config(
        overrides={"decision": {"backend": "llm", "llm": {"url": "http://llm.invalid/v1", "cache_dir": str(tmp_path)}}}
    )
    llm = decision.make_decision(cfg)
    g = ActionConditionedSceneGraph()
    g.add_object("cup", "cup", "movable")

    class Mem:  # the proposer only needs centroids for the surrounding objects
        nodes = {"cup": None}

        @staticmethod
        def centroid(_n):
            import numpy as np

            return np.zeros(3)

    assert llm.propose("cup", g, Mem()).skill == "pick"
    assert llm.propose("cup", g, Mem()).skill == "pick"
    assert len(calls) == 1  # the second answer came from the disk cache
    assert calls[0]["messages"][0]["content"].startswith("You are an assistant tasked with aiding")


def test_cli_writes_outputs_and_rejects_bad_input(world, tmp_path, capsys):
    from runtime.explore.cli import explore_main

    scene = tmp_path / "scene.yaml"
    SceneSpec.from_dict({"objects": [{"id": "cup", "on": "table"}, {"id": "tape", "under": "cup"}]}).save(scene)
    assert explore_main(["--scene", str(scene), "--out", str(tmp_path / "out"), "--quiet"], world=world) == 0
    out = tmp_path / "out"
    for name in ("acsg.json", "acsg.png", "metrics.json", "ground_truth.json"):
        assert (out / name).is_file(), name
    assert any((out / "frames").iterdir())
    metrics = json.loads((out / "metrics.json").read_text())
    gt = json.loads((out / "ground_truth.json").read_text())
    acsg = json.loads((out / "acsg.json").read_text())
    assert metrics["success"] and metrics["state_recovery"] == 1.0, (acsg, gt)
    capsys.readouterr()
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects: [{id: dragon, on: table}]\n")
    for argv in (
        ["--scene", str(bad), "--out", str(tmp_path / "x")],
        ["--seed", "1", "--scene", str(scene), "--out", "x"],
        ["--scene", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "x")],
        ["--seed", "2"],
    ):
        with pytest.raises(SystemExit) as e:
            code = explore_main(argv, world=world)
            raise SystemExit(code)
        assert e.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("beast explore: error:"), err


def test_beast_explore_command(tmp_path):
    """`beast explore` as a user runs it: the ACSG as JSON and PNG plus metrics; bad input is one line."""
    from conftest import run_cli

    out = tmp_path / "ex"
    res = run_cli(
        ["-m", "runtime.cli", "explore", "--seed", "3", "--out", str(out), "--no-frames", "--quiet"], cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert (out / "acsg.json").is_file() and (out / "acsg.png").stat().st_size > 1000
    assert '"ged"' in (out / "metrics.json").read_text()
    bad = run_cli(
        ["-m", "runtime.cli", "explore", "--scene", str(tmp_path / "nope.yaml"), "--out", str(out)], cwd=tmp_path
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_beast_eval_runs_the_exploration_suites(tmp_path):
    """`beast-eval predictor=false explore.enabled=true`: the suites' metrics, tables and a plot; bad input is one line."""
    from conftest import run_cli

    out = tmp_path / "ev"
    out.mkdir()
    (out / "keep.txt").write_text("written before\n")  # files already there stay
    args = ["-m", "eval.cli", "predictor=false", "explore.enabled=true", "explore.size=1", "progress=false"]
    res = run_cli(
        [*args, "explore.suites=[recursive,obstruction]", f"out={out}"],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    result = json.loads((out / "exploration.json").read_text())
    assert set(result) == {"recursive", "obstruction", "scenes"}
    assert len(result["scenes"]) == 4  # two suites, two methods, one scene each
    for suite in ("recursive", "obstruction"):
        assert result[suite]["commonsense"]["success"] == 1.0 and result[suite]["commonsense"]["median_ged"] == 0
        assert result[suite]["naive"]["actions_per_minimum"] > result[suite]["commonsense"]["actions_per_minimum"]
    assert (out / "exploration.png").stat().st_size > 1000 and (out / "keep.txt").is_file()
    assert (
        "### obstruction" in res.stdout
        and "![exploration per suite](exploration.png)" in (out / "exploration.md").read_text()
    )
    for bad, message in (
        (["explore.suites=[kitchen_sink]"], "explore.suites names unknown suites ['kitchen_sink']"),
        (["explore.enabled=false"], "nothing to evaluate"),
        (["explore.backend=maskrcnn", f"explore.vision_dir={tmp_path / 'none'}"], "needs trained weights"),
        (["explore.methods=[llm]"], "explore.llm_url is empty"),
    ):
        res = run_cli(
            [*args, *bad, f"out={tmp_path / 'bad'}"], cwd=tmp_path, env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")}
        )
        assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert message in res.stderr, res.stderr
        assert not (tmp_path / "bad").exists()


def test_a_learned_backends_own_node_ids_are_aligned_before_scoring(world):
    """Without instance hints (a learned backend) nodes are `handle_2`, not `drawer_handle`: the
    metrics match them to the ground truth by label and position first, so the GED measures the
    graph, not the naming."""
    from runtime.explore.metrics import align_to_ground_truth, score

    scene, _ = build_scene("drawers", 8000, world)
    rw = wr.RuledWorld(world)
    rw.reset(scene)
    ex = Explorer(rw, backend=Hintless(8))
    closed = {f for f in rw.env.fixtures if st.is_open(world, f) is False}
    gt = ground_truth_acsg(rw, ex.perception.ids, closed)
    before = state_snapshot(rw)
    ex.explore()
    aligned = align_to_ground_truth(ex, gt, 0.5)
    assert not ex.tracks_instances  # the agent grounds a plan's steps by mask, not by these ids
    assert {"drawer_handle", "cabinet_handle", "button_red"} <= set(aligned.objects)
    assert "handle" not in aligned.objects and "handle" in ex.graph.objects  # renamed, the explorer's own untouched
    raw = graph_edit_distance(ex.graph, gt)
    m = score(ex, gt, before, state_snapshot(rw), closed)
    assert m.ged == graph_edit_distance(aligned, gt) < raw / 4
    assert m.object_recovery == 1.0 and m.state_recovery == 1.0


def test_a_learned_node_is_acted_on_as_the_object_where_it_was_seen(world):
    """Without hints the explorer names the world's cup_2 `cup` (its first cup); there is no `cup` in
    the world, so the robot points at where it saw it and the world resolves cup_2 there."""
    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup_2", "on": "table"}, {"id": "apple", "under": "cup_2"}]))
    before = state_snapshot(rw)
    ex = Explorer(rw, backend=Hintless(8))
    ex.explore()
    assert "cup" in ex.graph.objects and "cup_2" not in ex.graph.objects
    assert ("pick:cup", "apple", "reveals") in ex.graph.edges, ex.report.failures
    assert [t for a, t, s in ex.actions.log if a == "pickup" and s == "ActionSuccessful"] == ["cup", "cup"]
    assert world.held is None and state_snapshot(rw) == before


def test_a_second_learned_node_of_the_lifted_object_moves_with_it(world):
    """A learned model can see one object as two (the cup also as a mug). Lifting `cup` moves the
    world's cup_2, and its twin `mug` moves with it: the look at the emptied spot must not carve the
    mug away as gone (insert_in_device-027 lost its mug that way, and searched by viewpoints)."""

    class SeesTheCupTwice(Hintless):
        def detect(self, view):
            dets = super().detect(view)
            return dets + [Detection("mug", d.mask, d.score * 0.9, None) for d in dets if d.label == "cup"]

    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup_2", "on": "table"}, {"id": "apple", "under": "cup_2"}]))
    said = []
    ex = Explorer(rw, backend=SeesTheCupTwice(8), progress=said.append)
    ex.explore()
    assert "mug" in ex.graph.objects and ("pick:cup", "apple", "reveals") in ex.graph.edges, said
    assert not [m for m in said if "mug is gone" in m], said
    assert world.held is None


def test_a_learned_node_never_resolves_to_what_the_camera_cannot_see(world):
    """A learned node is resolved to the world's movable nearest where it was seen, but never to one
    inside a shut box or under a cup (find_hidden-016: bowls seen by the fridge became its cup_2)."""
    rw = wr.RuledWorld(world)
    objects = [{"id": "plate", "on": "counter"}, {"id": "mug", "on": "fridge"}]
    rw.reset(spec([*objects, {"id": "cup", "on": "table"}, {"id": "lemon", "under": "cup"}]))
    ex = Explorer(rw, backend=Hintless(8))
    rw.execute([("goto", "counter")])
    ex.perceive([ex.perception.scan_view("counter")])
    assert "plate" in ex.memory.nodes and ex._object_at("plate") == "plate"
    real = ex.memory.centroid

    def seen_at(obj):  # the learned plate node, as if its voxels lay where obj is
        at = st.object_pos(world, obj)
        ex.memory.centroid = lambda n: at if n == "plate" else real(n)

    seen_at("mug")
    assert st.is_open(world, "fridge") is False and ex._object_at("plate") is None
    seen_at("lemon")
    assert ex._object_at("plate") == "cup"  # the cup over it, not the lemon it hides
    assert [r.status for r in rw.execute([("goto", "fridge"), ("open", "fridge")])][-1] == "ActionSuccessful"
    seen_at("mug")
    assert ex._object_at("plate") == "mug"  # in the open fridge it can be seen


def test_a_lift_looks_under_the_object_when_the_box_it_is_said_to_be_in_is_shut(world):
    """A learned graph can put a cup on the counter "inside" the cabinet next to it; the cabinet's
    joint says it is shut, so the look after the lift goes to the spot, where the apple is."""
    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup_2", "on": "table"}, {"id": "apple", "under": "cup_2"}]))
    ex = Explorer(rw, backend=Hintless(8))
    real = ex.graph.support_of
    ex.graph.support_of = lambda n: ("inside", "cabinet") if n == "cup" else real(n)
    ex.explore()
    assert st.is_open(world, "cabinet") is False
    assert ("pick:cup", "apple", "reveals") in ex.graph.edges, ex.report.failures


def test_a_learned_fixture_mask_far_from_the_floor_plans_fixture_is_not_fused_into_it(world):
    """A kitchen has one of each fixture, so every learned mask of a label fuses into one node. A
    "cabinet" mask on the microwave across the room stretched the cabinet over it (find_hidden-000: the
    learned cabinet, fridge, microwave and table each spanned the 4.4 m room, and everything was
    "inside the cabinet"). Only the points where the floor plan has the cabinet count; the mug in the
    microwave is inside the microwave."""

    class CallsTheMicrowaveACabinet(Hintless):
        def detect(self, view):
            dets = super().detect(view)
            return dets + [Detection("cabinet", d.mask, 0.6, None) for d in dets if d.label == "microwave"]

    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "mug", "on": "microwave"}]))
    ex = Explorer(rw, backend=CallsTheMicrowaveACabinet(8))
    plan = world.fixture_map()
    for f in ("microwave", "cabinet"):
        rw.execute([("goto", f)])
        ex.perceive([ex.perception.scan_view(f"scan_{f}")])
    assert "cabinet" in ex.memory.nodes and "microwave" in ex.memory.nodes
    x, y, r = plan["cabinet"]
    pts = ex.memory.points("cabinet")
    far = np.hypot(pts[:, 0] - x, pts[:, 1] - y) > 1.5 * r + ex.memory.size
    assert not far.any(), f"{far.sum()} cabinet voxels far from the floor plan's cabinet"
    mx, my, _ = plan["microwave"]
    assert not ex.memory.footprint("cabinet").contains_xy(np.array([[mx, my, 0.0]]))[0]
    rw.execute([("goto", "microwave"), ("open", "microwave")])
    ex.memory.set_articulated("microwave", True)
    ex.perceive([ex.perception.inside_view("microwave", "inspect_microwave")])
    mugs = ex.graph.find("mug")
    assert mugs and ex.graph.support_of(mugs[0]) == ("inside", "microwave"), [ex.graph.support_of(m) for m in mugs]


def test_retrieval_plan_takes_the_most_confident_node_and_not_one_found_to_be_something_else(world):
    """A learned detector's weak masks of the class on other things make extra nodes; the plan goes
    for the one perception was surest of, and past one the agent found to be something else."""
    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup", "on": "table"}, {"id": "cup_2", "on": "counter"}]))
    ex = Explorer(rw, backend=Hintless(8))
    for f in ("table", "counter"):
        rw.execute([("goto", f)])
        ex.perceive([ex.perception.scan_view(f"scan_{f}")])
    cups = sorted(ex.graph.find("cup"))
    assert len(cups) == 2, cups
    ex.memory.nodes[cups[0]].score, ex.memory.nodes[cups[1]].score = 0.2, 0.7
    assert ex.retrieval_plan("cup", instances=True)[-1] == ("pickup", cups[1])
    assert ex.retrieval_plan("cup", instances=True, exclude={cups[1]})[-1] == ("pickup", cups[0])
    with pytest.raises(ExplorationError, match="no cup"):
        ex.retrieval_plan("cup", instances=True, exclude=set(cups))


def test_a_learned_node_with_nothing_where_it_was_seen_is_never_handed_to_the_world_by_its_id(world):
    """The explorer names the counter's cup_2 `cup` (its first cup); the world has a `cup` of its own
    on the table. With nothing left where the node was seen, its id handed to the world was resolved
    to the table's cup: a lift of an object the robot never saw there. It is nothing to act on."""
    rw = wr.RuledWorld(world)
    rw.reset(spec([{"id": "cup", "on": "table"}, {"id": "cup_2", "on": "counter"}]))
    ex = Explorer(rw, backend=Hintless(8))
    rw.execute([("goto", "counter")])
    ex.perceive([ex.perception.scan_view("scan_counter")])
    assert "cup" in ex.memory.nodes and ex.world_object("cup") == "cup_2"
    ex._targets.clear()
    ex.memory.centroid = lambda n: np.array([0.0, 0.0, 3.0])  # nothing is where it was seen now
    before = state_snapshot(rw)
    res = ex.actions.pick_to_idle("cup", "counter")
    assert not res.ok and res.status == "TargetInaccessible", res
    with pytest.raises(KeyError):
        ex._world_target("cup")
    assert ex.actions._run([("goto", "cup"), ("pickup", "cup")]).status == "TargetInaccessible"
    assert world.held is None and state_snapshot(rw) == before
