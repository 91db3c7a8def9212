"""The BEAST agent: one user utterance in, what the agent says and does in the world out.

::

    agent = BeastAgent.build(world, bundle_dir="artifacts/runtime", backend="oracle")
    turn = agent.start()                      # greeting, a first look around
    turn = agent.handle("heat the bread")     # screening, dialog act, parse, queue, ground, execute
    turn.says, [str(s) for s in turn.steps]

For each utterance (BEAST paper, Section 3): a yes/no answer is recognised by rules and updates the
state (permission to search); anything else is screened (ASR fixes, harm, out of domain,
truncation), then parsed: explicit navigation without objects and "go back to the X" by rules
(conf/runtime/agent.yaml), the rest by the trained predictor. The actions go to the back of the
:class:`ActionQueue`; batches are popped by the paper's three rules and each world-changing
action is grounded on the latest observation (the vision backend's masks, the colour filter and
spatial references of runtime/grounding.py) and executed with ``World.execute``, the target given
as a binary mask the world resolves with the Arena policy. An object the head camera does not show
(a can on a shelf board) is looked for with the wrist camera first (the explorer's scan and front
views from where the robot stands), its mask resolved by the same policy on that render.

Secondary modules: ``none`` from the action history; belief checks before acting ("I'm already
holding the bowl, so I can't pick up the apple"); ``TargetOutOfRange`` recovered by going to the
target and retrying; every other status explained in words; the find behaviour (ask permission,
then, when exploration is on, build the RoboEXP scene graph and follow its retrieval plan to a
hidden object, otherwise visit the static viewpoints nearest first, looking around at each).
The agent never reads the simulator's ground truth for decisions: only observations, statuses,
the held object (as Arena's metadata gives it) and its own memory.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import yaml

from runtime.agent.action_queue import SAY, ActionQueue, AgentAction
from runtime.agent.dialog import NO, YES, DialogManager, classify_dialog_act, normalise
from runtime.agent.history import ActionHistory, Belief, HistoryEntry, Pose
from runtime.grounding import Grounder, Referring, load_vision_config, parse_referring
from runtime.screening import Screener
from sim.objects import device_of, instance_symbol
from sim.ontology import Ontology, default_ontology
from sim.skills import SLIPPED
from sim.world import resolve_by_iou

CONF_DIR = Path(__file__).resolve().parents[2] / "conf" / "runtime"
DEFAULT_CONFIG = CONF_DIR / "agent.yaml"
VIEWPOINT = "<viewpoint>"
#: actions that need an object grounded in the image (the paper: "object interaction actions")
INTERACTIONS = ("goto", "pickup", "place", "open", "close", "toggle", "pour", "fill", "clean")
PART_FIXTURE = {"button": "color_changer", "lever": "fuse_box"}


def load_agent_config(path: str | Path | None = None) -> dict[str, Any]:
    return yaml.safe_load(Path(path or DEFAULT_CONFIG).read_text())


# -- action prediction ------------------------------------------------------------------------------
class ActionPredictor:
    """Explicit navigation by rules, everything else by the trained predictor of the runtime bundle."""

    def __init__(self, cfg: dict[str, Any], bundle_dir: str | Path | None = None, bundle: Any = None):
        self.rules = [(re.compile(r["pattern"]), [tuple(a) for a in r["actions"]]) for r in cfg["navigation"]]
        self.go_back = re.compile(cfg["go_back_pattern"])
        self.threshold = cfg.get("parse_threshold")
        self._bundle_dir, self._bundle = bundle_dir, bundle

    @property
    def bundle(self) -> Any:
        if self._bundle is None:
            from train.bundle import load_bundle

            self._bundle = load_bundle(self._bundle_dir or "artifacts/runtime")
        return self._bundle

    def rule(self, text: str) -> list[tuple[str, str]] | None:
        for pattern, actions in self.rules:
            if pattern.match(text):
                return list(actions)
        return None

    def model(self, text: str) -> tuple[list[tuple[str, str]], float]:
        from train.predictor.evaluation import predict

        b = self.bundle
        parse = predict(b.model, b.processor, [text], threshold=self.threshold)[0]
        return [tuple(a) for a in parse.actions], float(parse.confidence)


# -- what a turn did ----------------------------------------------------------------------------------
@dataclass
class StepLog:
    action: str
    target: str  # the symbol the agent meant
    grounded: str  # mask | wrist | symbol | memory | instance | viewpoint | none
    status: str
    message: str = ""
    resolved: str | None = None  # the instance the world acted on

    def __str__(self) -> str:
        return f"{self.action} {self.target} [{self.grounded}] -> {self.status}"


@dataclass
class Turn:
    utterance: str
    verdict: str = ""  # the screening verdict, or yes / no
    actions: list[tuple[str, str]] = field(default_factory=list)  # what was parsed
    says: list[str] = field(default_factory=list)
    steps: list[StepLog] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    question: str | None = None  # a pending yes/no question, when the turn ends with one
    failed: bool = False  # an action failed and was explained (no "done!" then)
    timing: dict[str, float] = field(default_factory=lambda: {"parse_ms": 0.0, "ground_ms": 0.0, "execute_ms": 0.0})

    def to_json(self) -> dict[str, Any]:
        return {
            "utterance": self.utterance,
            "verdict": self.verdict,
            "actions": [list(a) for a in self.actions],
            "says": self.says,
            "steps": [s.__dict__ for s in self.steps],
            "question": self.question,
            "timing": {k: round(v, 2) for k, v in self.timing.items()},
        }


class _Stop(Exception):
    """Stop working through the queue and wait for the user."""


# -- the agent -----------------------------------------------------------------------------------------


def _sets_aside(steps: list[AgentAction]) -> bool:
    """Whether ``steps`` start with a retrieval plan's set-aside of what it lifted: goto R, place R."""
    return (
        len(steps) >= 2
        and all(r.origin == "plan" for r in steps[:2])
        and (steps[0].action, steps[1].action) == ("goto", "place")
        and steps[0].target == steps[1].target
    )


class BeastAgent:
    def __init__(
        self,
        world: Any,
        predictor: ActionPredictor,
        grounder: Grounder,
        screener: Screener,
        cfg: dict[str, Any] | None = None,
        onto: Ontology | None = None,
        explorer_factory: Any = None,
        record_frames: bool = False,
        perception: Any = None,
    ):
        self.world, self.predictor, self.grounder, self.screener = world, predictor, grounder, screener
        self.cfg = cfg or load_agent_config()
        self.onto = onto or default_ontology()
        self.dialog = DialogManager(self.cfg["phrases"], int(self.cfg["seed"]))
        self.queue = ActionQueue()
        self.history = ActionHistory(self.onto)
        self.belief = Belief()
        self.explorer_factory = explorer_factory
        self.explorer: Any = None
        self.record_frames = record_frames
        self.pending: dict[str, Any] | None = None  # a yes/no question waiting for its answer
        self.timestep = 0
        self.turns = 0
        self._last_tip = -(10**6)
        self.obs: Any = None
        self._dets: tuple[Any, list] = (None, [])  # (observation, its detections): one forward pass per frame
        self._turn: Turn | None = None
        self.colours = list(self.onto.attributes["colours"])
        self.perception = perception
        self._colour_of: dict[str, str] = {}  # the colour last said of an object, for pronouns
        self._instance_of: dict[tuple[str, str], str] = {}  # (symbol, colour) -> instance the world named
        self._grounded: tuple[Any, np.ndarray] | None = None  # (observation, mask) of the last mask chosen
        self._avoid: dict[str, list[tuple[np.ndarray, float]]] = {}  # symbol -> (point, radius): another object
        self._avoid_ids: dict[str, set[str]] = {}  # symbol -> instances the world named when asked for it
        self._avoid_fixtures: dict[str, set[str]] = {}  # symbol -> fixtures whose whole footprint a mask of it avoids
        self._bad_nodes: set[str] = set()  # learned graph nodes whose object turned out to be another class
        # a learned graph's node the robot just drove to and found the object at: (symbol, node, colour,
        # pose); the user's next action on that object, from there, acts on it (not on a fresh mask)
        self._reached: tuple[str, str, str | None, Pose] | None = None
        # the object last asked for that no action has reached since (not seen, search declined or
        # failed): "pick it up" right after "go to the milk" means the milk, not the last thing touched
        self._sought: str | None = None
        self.notes: list[str] = []  # what went wrong inside the agent (for transcripts and people)

    @classmethod
    def build(
        cls,
        world: Any,
        bundle_dir: str | Path | None = None,
        backend: str | None = None,
        vision_dir: str | Path | None = None,
        cfg: dict[str, Any] | None = None,
        explore: bool | None = None,
        use_embeddings: bool = True,
        record_frames: bool = False,
    ) -> BeastAgent:
        """An agent with the bundle's predictor, the named vision backend and, when asked, exploration."""
        cfg = cfg or load_agent_config()
        overrides: dict[str, Any] = {}
        if backend:
            overrides["backend"] = backend
        if vision_dir:
            overrides["checkpoint_dir"] = str(vision_dir)
        grounder = Grounder.from_config(CONF_DIR / cfg["vision"], **overrides)
        explore = cfg["explore_on_find"] if explore is None else explore
        from runtime.explore.explorer import Explorer, load_explore_config
        from runtime.explore.perception import Perception

        name = grounder.backend.name
        ckpt = str(vision_dir or load_vision_config(CONF_DIR / cfg["vision"])["checkpoint_dir"])
        ecfg = load_explore_config(overrides={"vision": {"backend": name, "checkpoint_dir": ckpt}})
        perception = Perception(world, ecfg)  # the wrist camera, for looking into opened containers
        factory = (lambda w: Explorer(w, ecfg, backend=perception.backend)) if explore else None

        return cls(
            world,
            ActionPredictor(cfg, bundle_dir),
            grounder,
            Screener(use_embeddings=use_embeddings),
            cfg,
            explorer_factory=factory,
            record_frames=record_frames,
            perception=perception,
        )

    def new_session(self) -> BeastAgent:
        """A fresh agent (empty queue, history, belief) sharing this one's predictor, vision and screener."""
        return BeastAgent(
            self.world,
            self.predictor,
            self.grounder,
            self.screener,
            self.cfg,
            self.onto,
            explorer_factory=self.explorer_factory,
            record_frames=self.record_frames,
            perception=self.perception,
        )

    # -- sessions -----------------------------------------------------------------------------------
    def start(self) -> Turn:
        """Greet the user and take a first look (a new session in the current world)."""
        turn = self._new_turn("")
        self.obs = self.world.observe()
        self._remember(self.obs)
        turn.says.append(self.dialog.say("greeting"))
        if self.cfg["initial_look_around"]:
            self.queue.push_back(AgentAction("look_around", origin="rules"))
            self._work(turn)
        return self._end_turn(turn)

    def handle(self, utterance: str) -> Turn:
        """One user utterance: the agent's answer and everything it did."""
        if self.obs is None:
            self.obs = self.world.observe()
        turn = self._new_turn(utterance)
        t0 = time.perf_counter()
        act = classify_dialog_act(utterance, self.cfg)
        if act in (YES, NO):
            turn.verdict = act
            self._answer(act == YES, turn)
            return self._end_turn(turn)
        if not normalise(utterance):
            turn.verdict = "empty"
            turn.says.append(self.dialog.say("empty"))
            return self._end_turn(turn)
        screened = self.screener.screen(utterance)
        turn.verdict = screened.verdict
        if screened.verdict != "in_domain":
            key = {"harm": "harm", "ood": "ood", "truncated": "repeat"}[screened.verdict]
            turn.says.append(self.dialog.say(key))
            return self._end_turn(turn)
        text = _keep_punctuation(utterance, screened.text)  # "the apple, no, the bread": the comma matters
        if self.pending is not None:  # a new instruction instead of an answer: the question lapses
            self.pending = None
            self.queue.clear()
        if re.search(r"^(stop|cancel|never mind|forget it)\b", text):
            self.queue.clear()
            turn.says.append(self.dialog.say("stopped"))
            return self._end_turn(turn)
        actions = self._predict(text, turn)
        turn.timing["parse_ms"] += (time.perf_counter() - t0) * 1000
        turn.actions = [(a.action, a.target) for a in actions]
        if any(a.action == "unsure" for a in actions):
            turn.says.append(self.dialog.say("unsure_action"))
            return self._end_turn(turn)
        self.queue.push_back(actions)
        self._work(turn)
        return self._end_turn(turn)

    def _new_turn(self, utterance: str) -> Turn:
        self._turn = Turn(utterance)
        self.turns += 1
        return self._turn

    def _end_turn(self, turn: Turn) -> Turn:
        if self.pending is not None:
            turn.question = self.pending["question"]
        elif turn.steps and not self.queue and not turn.failed:
            turn.says.append(self.dialog.say("ack_done"))
            known = [s for s in self.history.interacted() if s in self.onto.kinds["fixture"]]
            if known and self.turns - self._last_tip >= int(self.cfg["tip_every_turns"]):
                self._last_tip = self.turns
                turn.says.append(self.dialog.say("tip_go_back", example=self.dialog.rng.choice(known)))
        self._turn = None
        return turn

    # -- prediction ---------------------------------------------------------------------------------
    def _predict(self, text: str, turn: Turn) -> list[AgentAction]:
        m = self.predictor.go_back.match(text)
        if m:
            sym = self._symbol_of(m.group("object"))
            if sym is not None:
                return self._go_back(sym, text, turn)
        rule = self.predictor.rule(text)
        if rule is not None:
            return [AgentAction(a, o, text, origin="rules") for a, o in rule]
        pairs, _conf = self.predictor.model(text)
        out, named = [], set()
        for a, o in pairs:
            colour = self._colour_for(text, o)
            act = AgentAction(a, o, text, colour, origin="predictor")
            # a spatial reference belongs to the first action on its object ("pick up the mug on the left")
            act.meta["referring"] = o not in named and a in ("goto", "pickup", "toggle", "open")
            act.meta["single"] = len(pairs) == 1
            named.add(o)
            out.append(act)
        return out

    def _symbol_of(self, phrase: str) -> str | None:
        phrase = phrase.strip()
        for sym, forms in self.onto.object_synonyms.items():
            if any(re.search(rf"\b{re.escape(f)}\b", phrase) for f in forms):
                return sym
        return None

    def _colour_for(self, text: str, symbol: str) -> str | None:
        """The colour said of ``symbol`` ("the red mug"); for ``button`` the colour asked for ("paint it red")."""
        words = re.findall(r"[a-z]+", text.lower())
        words = ["gray" if w == "grey" else w for w in words]
        attached: dict[int, str] = {}
        for sym, forms in self.onto.object_synonyms.items():
            for f in forms:
                fw = f.split()
                for i in range(len(words) - len(fw) + 1):
                    if words[i : i + len(fw)] == fw:
                        j = i - 1
                        while j >= 0 and words[j] in ("big", "small", "large", "little", "tiny", "dark", "light"):
                            j -= 1
                        if j >= 0 and words[j] in self.colours:
                            attached[j] = sym
        if symbol == "button":
            free = [w for i, w in enumerate(words) if w in self.colours and i not in attached]
            return free[-1] if free else None
        for i, sym in attached.items():
            if sym == symbol:
                return words[i]
        return None

    def _go_back(self, sym: str, text: str, turn: Turn) -> list[AgentAction]:
        pose = self.history.pose_of(sym)
        if pose is None and sym in self.belief.seen:
            pose = self.belief.seen[sym].pose
        if pose is None:
            turn.says.append(self.dialog.say("not_in_world", object=sym))
            return [AgentAction("goto", sym, text, origin="rules")]
        return [
            AgentAction("goto", VIEWPOINT, text, origin="history", meta={"pose": pose}),
            AgentAction("goto", sym, text, origin="history"),
        ]

    # -- yes / no -----------------------------------------------------------------------------------
    def _answer(self, yes: bool, turn: Turn) -> None:
        q, self.pending = self.pending, None
        if q is None:
            turn.says.append(self.dialog.say("yes_no_nothing_asked"))
            return
        if q["type"] == "find":
            if not yes:
                self.queue.clear()
                turn.says.append(self.dialog.say("find_declined"))
                return
            try:
                self._find(q["action"], turn)
            except _Stop:
                return
            self._work(turn)

    # -- the queue ----------------------------------------------------------------------------------
    def _work(self, turn: Turn) -> None:
        batches = 0
        try:
            while self.queue and batches < int(self.cfg["max_batches_per_utterance"]):
                self._run_batch(self.queue.pop_batch(), turn)
                batches += 1
        except _Stop:
            pass

    def _run_batch(self, batch: list[AgentAction], turn: Turn) -> None:
        done: list[tuple[str, str]] = []
        objects: list[str] = []
        try:
            for a in batch:
                if a.action == SAY:
                    turn.says.append(a.target)
                    continue
                resolved = self._do(a, turn)
                if resolved is not None:
                    done.append((a.action, resolved))
                    objects.append(resolved)
        finally:
            if self.belief.held:
                objects.append(self.belief.held)
            if done:
                # a goto that ended at the fixture where the object was seen, not at the object: "it"
                # is still the object (clean_deliver-001: "grab it" -> "Which object do you mean?")
                self._sought = next((x.meta["in_lieu_of"] for x in batch if "in_lieu_of" in x.meta), None)
                self.timestep += 1
                pose = tuple(self.obs.robot_pose) if self.obs is not None else (0.0, 0.0, 0.0)
                self.history.add(
                    HistoryEntry(
                        self.timestep, pose, batch[0].instruction, self._area(pose), objects, done, self.belief.held
                    )
                )

    def _area(self, pose: Pose) -> str | None:
        best, dist = None, float("inf")
        for name, (x, y, _) in self.world.viewpoints().items():
            d = math.hypot(x - pose[0], y - pose[1])
            if d < dist:
                best, dist = name, d
        return best

    # -- one action ---------------------------------------------------------------------------------
    def _do(self, a: AgentAction, turn: Turn) -> str | None:
        """Ground and execute one action; the symbol acted on, or None when it was skipped."""
        if a.action == "look_around":
            res = self._execute(a, "none", "none", turn)
            for k, view in enumerate(res.observation.views if res.observation is not None else []):
                self._remember(view, view=k)
            return None
        if a.target == VIEWPOINT:
            res = self._timed_execute(turn, lambda: self.world.goto_viewpoint(a.meta["pose"]))
            self._log(turn, a, "viewpoint", res)
            if not res.success:
                turn.says.append(self.dialog.error(res.status, "there"))
                self._stop()
            return None
        if a.target == "none" and a.action in INTERACTIONS:
            resolved = self._resolve_none(a, turn)
            if resolved is None:
                return None
            a.target, a.meta["from_none"] = resolved, True
            a.colour = a.colour or self._colour_of.get(resolved)  # "pick it up": the red cup it meant before
        if not self._belief_allows(a, turn):
            return None
        target, how = self._ground(a, turn)
        if how == "deferred":
            return None
        placed = self.belief.held
        self._grounded = None if how not in ("mask", "wrist") else self._grounded
        res = self._execute(a, target, how, turn)
        if self._wrong_target(a, how, res, turn):
            return None
        if res.success:
            sym = instance_symbol(res.resolved) if res.resolved else a.target
            if a.colour and sym == instance_symbol(a.target):
                self._colour_of[sym] = a.colour
                if res.resolved:  # the metadata names the instance acted on: remember which one is the red cup
                    self._instance_of[(sym, a.colour)] = res.resolved
            if a.action == "goto":
                reached = "node" in a.meta and sym == instance_symbol(a.target) and self.obs is not None
                self._reached = (sym, a.meta["node"], a.colour, tuple(self.obs.robot_pose)) if reached else None
            if a.action in ("open", "close"):
                self.belief.open[sym] = a.action == "open"
                if a.action == "open":
                    self._look_inside(sym)
            elif a.action == "pickup":
                self.belief.contents.pop(sym, None)
            elif a.action == "place" and placed is not None:
                self.belief.contents[placed] = sym
            return sym
        self._handle_error(a, res, turn)
        return None

    def _wrong_target(self, a: AgentAction, how: str, res: Any, turn: Turn) -> bool:
        """The world acted on another object than the one asked for (a learned mask of the wrong
        thing): remember where that mask was, undo a wrong pickup by putting it back, and try the
        action again without it. False when the target was right (or nothing can be done)."""
        asked = instance_symbol(a.target)
        got = instance_symbol(res.resolved) if res.resolved else None
        if how == "instance" and "node" in a.meta and got not in (None, asked):
            return self._wrong_node(a, got, res, turn)
        if (
            how not in ("mask", "wrist")
            or got is None
            or got == asked
            or asked not in self.onto.kinds["movable"]
            or self._grounded is None
            or not self.cfg.get("recover_wrong_target", False)
        ):
            return False
        obs, mask = self._grounded
        point = self._mask_point(obs, mask)
        self._avoid_ids.setdefault(asked, set()).add(res.resolved)
        put_back = a.action == "pickup" and res.success
        if put_back:  # holding the wrong thing: put it back where it was taken
            self._put_back_wrong(got, asked, turn)
            point = self.world.target_point(res.resolved)  # where the hand let it go
        if point is not None:  # a mask's centre may lie anywhere on the object: its size counts
            r = float(self.cfg.get("wrong_target_radius_m", 0.08)) + self.world.object_radius(res.resolved)
            self._avoid.setdefault(asked, []).append((np.asarray(point, float), r))
            if res.resolved in self.cfg.get("wrong_target_fixtures", ()):
                self._avoid_fixtures.setdefault(asked, set()).add(res.resolved)
        if point is None or a.retries >= int(self.cfg["max_recoveries"]):
            if put_back:  # the wrong object is back: this pickup did not happen
                turn.says.append(self.dialog.say("find_failed", object=asked))
                turn.failed = True
                self._stop(clear=True)
            if a.action == "goto" and res.success and point is not None:
                # every mask of it so far lay on something else: it is not in sight (the robot stands at
                # the wrong object, which must not count as what the user meant): ask to search, as when
                # no mask is seen, with those spots avoided (pickup_deliver-017, fast + maskrcnn); a
                # search that found it searches on
                if self._search_on(a, asked, turn):
                    return True
                self._ask_find(a, asked, turn)
            return False
        a.retries += 1
        self.queue.push_front(a)
        return True

    def _wrong_node(self, a: AgentAction, got: str, res: Any, turn: Turn) -> bool:
        """A learned graph's node was another thing (its "cereal" is the can: a misdetection): the node
        is not used again, a wrong pickup is put back, and the step is grounded again the way the
        user's own actions are (a mask, the wrist camera, else a search). False when not recovering."""
        if not self.cfg.get("recover_wrong_target", False) or a.meta["node"] in self._bad_nodes:
            return False
        asked, node = instance_symbol(a.target), a.meta["node"]
        self._bad_nodes.add(node)
        self._avoid_ids.setdefault(asked, set()).add(res.resolved)
        if a.action == "pickup" and res.success:
            self._put_back_wrong(got, asked, turn)
        if a.meta.get("plan_for") not in (None, asked):
            # a cover the plan lifts on the way (a "cup" that is the sought mug itself, or nothing over
            # it): not something to search for; the plan goes on without its lift
            self._drop_node_steps(node)
            return True
        if not self._next_node(a, turn):
            self.queue.push_front(a)
        return True

    def _next_node(self, a: AgentAction, turn: Turn) -> bool:
        """The plan's node of the asked-for object was something else: follow the graph's next node of
        it (``retrieval_plan`` past the bad ones, most confident first) in place of what was left of the
        plan for the old one, up to ``find.plan_nodes`` nodes in all. False when the node was a cover on
        the way, no node is left, or enough were tried: the step is then grounded the user's way."""
        old, symbol = a.meta["node"], instance_symbol(a.target)
        tried = int(a.meta.get("nodes_tried", 1))
        if a.meta.get("plan_for") != symbol or tried >= int(self.cfg["find"].get("plan_nodes", 3)):
            return False
        try:
            plan = self.explorer.retrieval_plan(symbol, instances=True, colour=a.colour, exclude=self._bad_nodes)
        except Exception:  # noqa: BLE001  (no other node of it)
            return False
        rest = self._drop_node_steps(old)
        node = plan[-1][1]
        self._say_plan(node, symbol, turn)
        steps = self._plan_steps(plan, a, symbol)
        if a.action != "pickup" and not any(q.action == "pickup" for q in rest):
            steps = steps[:-1]  # the old plan went there and no further: so does this one
        for step in steps:
            step.meta["nodes_tried"] = tried + 1
        self.queue.push_front(steps)
        return True

    def _drop_node_steps(self, node: str) -> list[AgentAction]:
        """Take out of the queue the plan's steps on a learned graph's ``node`` and the set-down of its
        lift (``lift_of``); the steps taken."""
        return self.queue.remove(lambda q: q.meta.get("node") == node or q.meta.get("lift_of") == node)

    def _put_back_wrong(self, got: str, asked: str, turn: Turn) -> None:
        """Holding ``got`` where ``asked`` was meant: say so and set it down (``_set_down``); stop the
        instruction when it cannot be set down."""
        turn.says.append(self.dialog.say("wrong_object", held=got, object=asked))
        here, back = self._set_down(turn)
        if not back.success:
            turn.says.append(self.dialog.error(back.status, here))
            turn.failed = True
            self._stop(clear=True)

    def _set_down(self, turn: Turn) -> tuple[str, Any]:
        """Put what is in the hand on ``_put_back_surface`` (driving there first unless the robot
        stands at it: at a fuse box or lamp it is the nearest surface); a full one (a sink with no
        free spot) passes it on to the next nearest, up to ``set_down_tries``. (where, the place's result)."""
        tried: list[str] = []
        while True:
            here = self._put_back_surface(exclude=tried)
            if here != self._area(tuple(self.obs.robot_pose)):
                went = self._timed_execute(turn, lambda here=here: self.world.execute([("goto", here)])[-1])
                self._log(turn, AgentAction("goto", here, origin="recovery"), "map", went)
            back = self._timed_execute(turn, lambda here=here: self.world.execute([("place", here)])[-1])
            self._log(turn, AgentAction("place", here, origin="recovery"), "map", back)
            tried.append(here)
            if back.success or back.status != "ReceptacleIsFull" or len(tried) >= int(self.cfg["set_down_tries"]):
                return here, back
            self.obs = self.world.observe()

    def _put_back_surface(self, exclude: Iterable[str] = ()) -> str:
        """Where a wrong pickup goes back: the fixture the robot stands at when things can be put on
        it, else the nearest open surface on the floor plan (place-able and not a closable box; one
        of ``set_down_surfaces`` while one is left); never a device of ``set_down_avoid`` (a bread
        left on the color changer fills it), nor one of ``exclude`` (found full) while another is left."""
        here = self._area(tuple(self.obs.robot_pose))
        closable = set(self.onto.group("openable"))
        skip, avoid = set(exclude), set(self.cfg["set_down_avoid"])

        def fits(f: str | None, open_ok: bool) -> bool:
            shut = f in closable and not (open_ok and self.belief.open.get(f, False))
            ok = f is not None and f not in skip and f not in avoid and self.onto.is_afforded("place", f)
            return ok and not shut

        if fits(here, open_ok=True):  # an open fridge it took the wrong milk from takes it back
            return here
        x, y, _ = self.obs.robot_pose
        ok = [f for f in self.world.fixture_map() if fits(f, open_ok=False)]
        low = [f for f in ok if f in self.cfg["set_down_surfaces"]]  # work surfaces first: not up on the shelf
        return self.world.nearest_fixture(x, y, among=low or ok) or here or "table"

    def _resolve_none(self, a: AgentAction, turn: Turn) -> str | None:
        held = self.belief.held
        if a.action == "pickup" and held is not None:
            return held  # "heat it": the held object (the belief check then skips the pickup)
        if a.action in ("fill", "clean"):
            return "sink"  # the only thing they afford
        if self._sought is not None and self._sought != held and self.onto.is_afforded(a.action, self._sought):
            return self._sought
        sym = self.history.last_object_for(a.action, exclude={held} if held else None)
        if sym is None and a.action in ("pickup", "goto", "toggle", "open", "close"):
            self.pending = None
            turn.says.append(self.dialog.say("no_object_for_none", action=a.action))
            self._stop(clear=True)
        return sym or "none"  # place/pour none: the world picks the nearest afforded receptacle in reach

    def _belief_allows(self, a: AgentAction, turn: Turn) -> bool:
        held = self.belief.held
        if a.action == "pickup":
            if held is not None and held == a.target:
                if not a.meta.get("from_none") or a.meta.get("single"):  # not for "heat it" (pickup none, ...)
                    turn.says.append(self.dialog.say("already_have", object=held))
                return False  # already holding it: nothing to do
            if held is not None and self._lift_with_full_hand(a, held, turn):
                return False
            if held is not None:
                turn.says.append(self.dialog.say("already_holding", held=held, object=a.target))
                self._stop(clear=True)
        if a.action in ("place", "pour", "fill", "clean") and held is None:
            turn.says.append(self.dialog.say("not_holding"))
            self._stop(clear=True)
        if a.action in ("open", "close") and self.belief.open.get(a.target) is (a.action == "open"):
            turn.says.append(
                self.dialog.say("already_open" if a.action == "open" else "already_closed", object=a.target)
            )
            return False
        return True

    def _stop(self, clear: bool = False) -> NoReturn:
        """Stop and listen; ``clear``: the rest of the instruction is dropped (something went wrong)."""
        if clear:
            self.queue.clear()
            if self._turn is not None:
                self._turn.failed = True
        raise _Stop()

    # -- grounding ----------------------------------------------------------------------------------
    def _detections(self, obs: Any) -> list:
        if self._dets[0] is not obs:  # the object, not id(): a freed frame's id can be reused by the next
            self._dets = (obs, self.grounder.backend.detect(obs))
        return self._dets[1]

    def _remember(self, obs: Any, view: int = 0) -> None:
        thr = self.grounder.score_threshold
        labels = sorted({d.label for d in self._detections(obs) if d.score >= thr})
        self.belief.see(labels, tuple(obs.robot_pose), self.timestep, view)

    def _ground_in(self, obs: Any, a: AgentAction, symbol: str) -> Any:
        ref = parse_referring(a.instruction) if a.meta.get("referring") else Referring()
        if ref.anchor == symbol:
            ref = Referring()
        dets = self._detections(obs)
        # not cached: a reset world may put fixtures in other slots
        footprint = self.world.fixture_map().get(symbol) if self.cfg.get("map_check", False) else None
        if footprint is not None:
            dets = [d for d in dets if d.label != symbol or self._on_map(obs, d.mask, footprint)]
        if self._avoid.get(symbol):
            dets = [d for d in dets if d.label != symbol or not self._avoided(obs, d.mask, symbol)]
        res = self.grounder.ground(obs, symbol, a.instruction, dets, colour=a.colour, referring=ref)
        det = res.detection
        if not res.found and ref.relation is not None and res.candidates:  # the reference did not hold: any of them
            det = max(res.candidates, key=lambda d: d.area)
        if det is not None:
            self._grounded = (obs, det.mask)
        return det

    def _mask_point(self, obs: Any, mask: np.ndarray) -> np.ndarray | None:
        """The median of a mask's depth-back-projected pixels (world frame), or None without depth."""
        from sim.camera import backproject

        depth = getattr(obs, "depth", None)
        if depth is None or mask.shape != depth.shape:
            return None
        pts = backproject(depth, obs.K, obs.T_world_cam, mask)
        return np.median(pts, axis=0) if len(pts) else None

    def _avoided(self, obs: Any, mask: np.ndarray, symbol: str) -> bool:
        """Whether a mask lies where a mask of ``symbol`` turned out to be another object: near that
        spot, or anywhere over the floor-plan footprint (plus ``wrong_target_radius_m``, as for a
        movable's size) of a ``wrong_target_fixtures`` fixture."""
        p = self._mask_point(obs, mask)
        if p is None:
            return False
        if any(float(np.linalg.norm(p - q)) <= r for q, r in self._avoid[symbol]):
            return True
        fixtures = self._avoid_fixtures.get(symbol)
        if not fixtures:
            return False
        plan, margin = self.world.fixture_map(), float(self.cfg.get("wrong_target_radius_m", 0.08))
        return any(
            math.hypot(p[0] - plan[f][0], p[1] - plan[f][1]) <= plan[f][2] + margin for f in fixtures if f in plan
        )

    def _ground(self, a: AgentAction, turn: Turn) -> tuple[Any, str]:
        """(target for World.execute, how it was grounded); ``deferred`` when other actions must come first."""
        sym = a.target
        if a.action not in INTERACTIONS or sym in ("none", "previous") or sym in self.onto.kinds["direction"]:
            return sym, "symbol"
        symbol = instance_symbol(sym)
        if a.origin == "plan" and "node" in a.meta and (planned := self._ground_plan_node(a, turn)) is not None:
            return planned
        if (reached := self._reached_object(a, symbol)) is not None:
            return reached, "instance"
        t0 = time.perf_counter()
        det = self._ground_in(self.obs, a, symbol) if a.origin != "plan" or sym == symbol else None
        turn.timing["ground_ms"] += (time.perf_counter() - t0) * 1000
        if det is not None:
            return det.mask, "mask"
        if a.origin == "plan" and "node" not in a.meta:
            return sym, "instance"  # the agent's own scene graph names the instance (cup_2)
        here = tuple(self.obs.robot_pose)
        fixture = symbol if symbol in self.onto.kinds["fixture"] else PART_FIXTURE.get(symbol)
        if fixture is not None:
            if a.action == "goto":
                return fixture, "symbol"  # fixtures are on the map (static viewpoints): no mask needed to drive there
            if symbol in PART_FIXTURE and self._area(here) == fixture:
                # a part of the fixture in front of the robot (the lever inside the fuse box, a button)
                return (f"button_{a.colour}" if symbol == "button" and a.colour else symbol), "memory"
            if symbol == fixture and self._area(here) == fixture and self.cfg.get("map_fixtures", False):
                # standing at the fixture the floor plan puts here, but no mask of it (too close, or the
                # model missed it): act on the map's fixture, as goto does
                return fixture, "map"
            if a.retries < int(self.cfg["max_recoveries"]):
                a.retries += 1
                self.queue.push_front([AgentAction("goto", fixture, a.instruction, origin="recovery"), a])
                return None, "deferred"
            turn.says.append(self.dialog.error("TargetInaccessible", symbol))
            self._stop(clear=True)
        if symbol in self.onto.kinds["movable"] and (iid := self._ground_by_wrist(a, symbol, turn)) is not None:
            return iid, "wrist"
        inside = self.belief.contents.get(symbol)
        known = self._instance_of.get((symbol, a.colour), symbol) if a.colour else symbol
        if inside is not None and self._area(here) == inside:
            return known, "memory"  # seen or put inside by the agent: out of the camera's view, not out of mind
        if self._just_went_to(symbol, here):
            return known, "memory"  # it drove to the object it saw a moment ago: it is in front of the robot
        if self.explorer is not None and self._plan_from_graph(a, symbol, turn):
            return None, "deferred"  # the scene graph knows where it is hidden: follow its plan
        seen = self.history.pose_of(symbol) or (self.belief.seen[symbol].pose if symbol in self.belief.seen else None)
        if seen is not None and a.retries < int(self.cfg["max_recoveries"]) and _far(seen, here):
            a.retries += 1
            self.queue.push_front(
                [AgentAction("goto", VIEWPOINT, a.instruction, origin="history", meta={"pose": seen}), a]
            )
            return None, "deferred"
        if self._search_on(a, symbol, turn):
            return None, "deferred"  # found by a search that has viewpoints left: not it, search on
        # never seen, or not where it was: ask to search (the paper's find)
        self._ask_find(a, symbol, turn)

    def _reached_object(self, a: AgentAction, symbol: str) -> str | None:
        """The object at the learned graph's node of ``symbol`` that the robot drove to and found it
        at, while it still stands there: the user's next action on it ("pick up the apple" after
        "go to the apple", the pour into the bowl a plan drove to) acts on that one, as the plan's own
        steps do (``Explorer.world_object``), not on a fresh mask of the class, which may lie on the
        thing beside it (chill_deliver-008: the wrist's "apple" was the bread; pour_container-021:
        poured into the cup beside the bowl). The node is tagged on the action, so an object found to
        be something else (the world says what it acted on) drops the node (``_wrong_node``)."""
        if self._reached is None or a.origin == "plan" or self.explorer is None or self.obs is None:
            return None
        sym, node, colour, pose = self._reached
        if sym != symbol or (a.colour is not None and a.colour != colour) or node in self._bad_nodes:
            return None
        if _far(pose, tuple(self.obs.robot_pose)):
            return None
        obj = self.explorer.world_object(node)
        if obj is None:
            return None  # nothing stands there now (taken away): grounded the usual way
        a.meta["node"] = node
        return obj

    def _ask_find(self, a: AgentAction, symbol: str, turn: Turn) -> NoReturn:
        """Ask permission to search for ``symbol`` (the paper's find); a yes runs ``a`` once it is found."""
        self._sought = symbol
        self.pending = {"type": "find", "action": a, "question": self.dialog.say("ask_find", object=symbol)}
        turn.says.append(self.pending["question"])
        self._stop()

    def _on_map(self, obs: Any, mask: np.ndarray, footprint: tuple[float, float, float]) -> bool:
        """Whether a fixture's mask lies where the floor plan has it: the median of its
        back-projected pixels within the fixture's ``footprint`` ((x, y, radius), World.fixture_map)
        plus ``map_check_margin_m``. A mask over another fixture (a microwave mask on the fuse box)
        is not acted on."""
        p = self._mask_point(obs, mask)
        if p is None:
            return True  # nothing to check against
        x, y, r = footprint
        return math.hypot(p[0] - x, p[1] - y) <= r + float(self.cfg.get("map_check_margin_m", 0.3))

    def _ground_by_wrist(self, a: AgentAction, symbol: str, turn: Turn) -> str | None:
        """The head camera shows no mask of ``symbol``: look with the wrist camera from here (the
        explorer's scan and front views: over the top, and low into open fronts and under boards).

        A mask found there is resolved the way the environment resolves the head camera's (the
        Arena policy: the instance of that render with the highest IoU), so the agent still acts
        on what it saw, never on ground truth it looked up.
        """
        if self.perception is None or not self.cfg.get("wrist_grounding", False):
            return None
        t0 = time.perf_counter()
        known = set(self.world.instance_ids)
        try:
            for kind in ("scan", "front"):
                view = getattr(self.perception, f"{kind}_view")(f"wrist_{kind}")
                obs = WristObservation(view, tuple(self.obs.robot_pose))
                det = self._ground_in(obs, a, symbol)
                if det is None:
                    continue
                iid = resolve_by_iou(det.mask, view.gt_instance, view.gt_ids)
                iid = device_of(iid) if iid is not None else None  # a start button is its device's, as for head masks
                if iid in self._avoid_ids.get(symbol, ()):
                    continue  # the world named this one when it was asked for the symbol before
                if iid is not None and iid == self.world.held:
                    continue  # the object in the gripper fills the wrist view: never what is sought
                if iid is not None and iid in known:
                    return iid
            return None
        finally:
            turn.timing["ground_ms"] += (time.perf_counter() - t0) * 1000

    def _just_went_to(self, symbol: str, here: Pose) -> bool:
        turn = self._turn
        for step in reversed(turn.steps if turn else []):
            if step.action == "goto" and step.status == "ActionSuccessful":
                went = step.grounded in ("mask", "instance") and instance_symbol(step.target) == symbol
                # a mask of it that lay on another object (the world went to the mug) is not it
                went = went and (step.resolved is None or instance_symbol(step.resolved) == symbol)
                return went and not _far(self.obs.robot_pose, here)
        return False

    def _look_inside(self, fixture: str) -> None:
        """After opening a container: a wrist-camera view into it (the head camera cannot see inside)."""
        if self.perception is None:
            return
        w = self.world
        view = self.perception.inside_view(fixture, f"inspect_{fixture}")
        if view is None:
            return
        movables = set(self.onto.kinds["movable"])
        for det in self.perception.backend.detect(view):
            if det.label in movables:
                self.belief.contents[det.label] = fixture
                self.belief.see([det.label], tuple(w.base_pose()), self.timestep)

    # -- execution ----------------------------------------------------------------------------------
    def _timed_execute(self, turn: Turn, fn: Any) -> Any:
        t0 = time.perf_counter()
        res = fn()
        turn.timing["execute_ms"] += (time.perf_counter() - t0) * 1000
        if res.observation is not None:
            self.obs = res.observation
            self._remember(self.obs)
        self.belief.held = instance_symbol(res.held) if res.held else None
        if self.record_frames and self.obs is not None:
            turn.frames.append(self.obs.rgb)
        return res

    def _execute(self, a: AgentAction, target: Any, how: str, turn: Turn) -> Any:
        if a.action == "goto" and a.origin != "recovery" and how != "none":
            far = how == "symbol" and a.target in self.onto.kinds["fixture"]
            if far and self.dialog.rng.random() < 0.5:
                turn.says.append(self.dialog.say("filler_travel"))
        res = self._timed_execute(turn, lambda: self.world.execute([(a.action, target)])[-1])
        self._log(turn, a, how, res)
        return res

    def _log(self, turn: Turn, a: AgentAction, how: str, res: Any) -> None:
        turn.steps.append(StepLog(a.action, a.target, how, res.status, res.message, res.resolved))

    def _handle_error(self, a: AgentAction, res: Any, turn: Turn) -> None:
        sym = instance_symbol(res.resolved) if res.resolved else instance_symbol(a.target)
        if (
            res.status == "TargetOutOfRange"
            and self.cfg["recover_out_of_range"]
            and a.retries < int(self.cfg["max_recoveries"])
        ):
            a.retries += 1
            goto = AgentAction("goto", a.target, a.instruction, a.colour, origin="recovery", meta=dict(a.meta))
            self.queue.push_front([AgentAction("look_around", origin="recovery"), goto, a])
            return
        if self._regrasp(a, res, turn):
            return
        if self._skip_absent_cover(a, res):
            return
        if self._free_hand(a, res, turn):
            return
        if self._lift_cover(a, res, turn):
            return
        if res.status == "ReceptacleIsClosed" and res.resolved:
            box = self._closed_box(a, res)
            if box:
                believed_open = self.belief.open.get(box, False)
                self.belief.open[box] = False
                sym = box
                searching = a.origin == "plan" or a.meta.get("searched")
                if searching and a.retries < int(self.cfg["max_recoveries"]):
                    # a search (or its own retrieval plan) found it in a closed box (a learned graph's
                    # guess of where it was may be wrong): the world names the box, so open it and take it
                    a.retries += 1
                    fix = [
                        AgentAction("goto", box, a.instruction, origin="recovery"),
                        AgentAction("open", box, a.instruction, origin="recovery"),
                    ]
                    self.queue.push_front([*fix, a])
                    return
                if believed_open and self._reopen(a, box, turn):
                    return
        turn.says.append(self.dialog.error(res.status, sym, a.action, SLIPPED if SLIPPED in res.message else None))
        turn.failed = True
        self._stop(clear=True)

    def _reopen(self, a: AgentAction, box: str, turn: Turn) -> bool:
        """A place into a box that is closed though the agent believed it open (physics: the base
        drove the door to, heat_deliver-016): open it again and place, the rest of the instruction
        (close, toggle) then goes on; with a full hand the open sets the object down first. A box
        the agent never saw open is the user's to open (the error says so)."""
        if (
            a.action != "place"
            or instance_symbol(str(a.target)) != box
            or not self.cfg.get("reopen_to_place", True)
            or a.retries >= int(self.cfg["max_recoveries"])
        ):
            return False
        a.retries += 1
        turn.says.append(self.dialog.say("reopen", object=box))
        self.queue.push_front(
            [
                AgentAction("open", box, a.instruction, origin="recovery"),
                AgentAction("goto", box, a.instruction, origin="recovery"),
                a,
            ]
        )
        return True

    def _regrasp(self, a: AgentAction, res: Any, turn: Turn) -> bool:
        """A grasp that slipped (physics: no two-finger hold, or out on the way up) is tried again
        from a fresh approach, without the user; an object too wide for the fingers is not."""
        slipped = SLIPPED in res.message
        if not (a.action == "pickup" and res.status == "ObjectNotPickedUp" and slipped and res.resolved):
            return False
        if not self.cfg.get("regrasp_slipped", True) or a.retries >= int(self.cfg["max_recoveries"]):
            return False
        a.retries += 1
        turn.says.append(self.dialog.say("regrasp", object=instance_symbol(res.resolved)))
        goto = AgentAction("goto", a.target, a.instruction, a.colour, origin="recovery", meta=dict(a.meta))
        self.queue.push_front([goto, a])
        return True

    def _free_hand(self, a: AgentAction, res: Any, turn: Turn) -> bool:
        """In physics the hand that holds something cannot take a handle or press a switch
        (``AlreadyHoldingObject``): set the object down on the nearest surface, do the action, and
        take the object again (the object the recipe carries, e.g. into the microwave)."""
        held = self.world.held
        if (
            res.status != "AlreadyHoldingObject"
            or a.action not in ("open", "close", "toggle")
            or held is None
            or a.retries >= int(self.cfg["max_recoveries"])
        ):
            return False
        a.retries += 1
        where = self._put_back_surface()
        turn.says.append(
            self.dialog.say(
                "free_hand",
                held=instance_symbol(held),
                action=a.action,
                object=instance_symbol(a.target) if isinstance(a.target, str) else "it",
            )
        )
        steps = [
            AgentAction("goto", where, a.instruction, origin="recovery"),
            AgentAction("place", where, a.instruction, origin="recovery"),
            AgentAction(
                "goto", PART_FIXTURE.get(instance_symbol(str(a.target)), a.target), a.instruction, origin="recovery"
            ),
            a,
            AgentAction("goto", held, a.instruction, origin="plan"),
            AgentAction("pickup", held, a.instruction, origin="plan"),
        ]
        self.queue.push_front(steps)
        return True

    def _lift_cover(self, a: AgentAction, res: Any, turn: Turn) -> bool:
        """A pickup refused because a cup covers the object ("lemon is covered by cup_2"): lift the cup
        the world names, set it down beside, and take the object (a learned graph can lose the lift
        that revealed it, and a mask-grounded plan can lift another cup)."""
        m = re.search(r"is covered by (\w+)", res.message)
        if (
            a.action != "pickup"
            or res.status != "TargetInaccessible"
            or m is None
            or self.world.held is not None
            or a.retries >= int(self.cfg["max_recoveries"])
        ):
            return False
        a.retries += 1
        cover, where = m.group(1), self._put_back_surface()
        obj = instance_symbol(res.resolved) if res.resolved else instance_symbol(str(a.target))
        turn.says.append(self.dialog.say("lift_cover", object=obj, cover=instance_symbol(cover)))
        steps = [
            AgentAction("pickup", cover, a.instruction, origin="plan"),  # the world's name: grounded as that instance
            AgentAction("goto", where, a.instruction, origin="recovery"),
            AgentAction("place", where, a.instruction, origin="recovery"),
            AgentAction("goto", a.target, a.instruction, a.colour, origin=a.origin, meta=dict(a.meta)),
            a,
        ]
        self.queue.push_front(steps)
        return True

    def _lift_with_full_hand(self, a: AgentAction, held: str, turn: Turn) -> bool:
        """A retrieval plan lifts a cover or blocker while the hand holds something ("pour it into
        the bowl" with the bowl under a cup, pour_container-011): set the held object down, lift and
        set aside the cover as planned, then take the held object again and go on with the plan."""
        goal = a.meta.get("plan_for")
        if (
            a.origin != "plan"
            or goal in (None, instance_symbol(str(a.target)))
            or a.retries >= int(self.cfg["max_recoveries"])
        ):
            return False
        a.retries += 1
        aside = (
            [self.queue.pop(), self.queue.pop()] if _sets_aside(list(self.queue)) else []
        )  # where the plan puts the cover
        where = self._put_back_surface()
        cover = instance_symbol(str(a.target))
        turn.says.append(self.dialog.say("free_hand", held=instance_symbol(held), action="lift", object=cover))
        meta = {"plan_for": goal}
        self.queue.push_front(
            [
                AgentAction("goto", where, a.instruction, origin="recovery"),
                AgentAction("place", where, a.instruction, origin="recovery"),
                AgentAction("goto", a.target, a.instruction, origin="plan", meta=dict(meta)),
                a,
                *aside,
                AgentAction("goto", held, a.instruction, origin="plan", meta=dict(meta)),
                AgentAction("pickup", held, a.instruction, origin="plan", meta=dict(meta)),
            ]
        )
        return True

    def _skip_absent_cover(self, a: AgentAction, res: Any) -> bool:
        """A retrieval-plan step on a class the world says is not in the scene, other than the object
        sought (a learned graph's misdetected cover or blocker, find_hidden-013's banana): drop that
        lift (goto X, pickup X, then its goto/place to idle space) and go on with the rest of the plan."""
        goal = a.meta.get("plan_for")
        sym = instance_symbol(a.target)
        if a.origin != "plan" or goal in (None, sym) or res.status != "TargetInaccessible":
            return False
        if "in this scene" not in res.message:
            return False
        rest = list(self.queue)
        k = 0
        if a.action == "goto" and rest and rest[0].origin == "plan" and instance_symbol(rest[0].target) == sym:
            k = 1  # its pickup
        if _sets_aside(rest[k:]):
            k += 2  # where it would have been set down
        for _ in range(k):
            self.queue.pop()
        self.notes.append(f"plan step {a.action} {a.target} skipped: {res.message}")
        return True

    @staticmethod
    def _closed_box(a: AgentAction, res: Any) -> str | None:
        m = re.search(r"closed (\w+)|the (\w+) is closed", res.message)
        return (m.group(1) or m.group(2)) if m else None

    # -- find ---------------------------------------------------------------------------------------
    def _find(self, a: AgentAction, turn: Turn) -> None:
        symbol = instance_symbol(a.target)
        a.meta["searched"] = True  # the user let it search: opening a box the object is in is part of that
        if self.explorer_factory is not None:
            try:
                if self._find_by_exploring(a, symbol, turn):
                    return
            except _Stop:
                raise
            except Exception as e:  # noqa: BLE001  (exploration failed: search the paper's way instead)
                self.explorer, self.explorer_factory = None, None
                self.notes.append(f"exploration failed ({e.__class__.__name__}: {e}); searching by viewpoints")
                self.obs = self.world.observe()
        self._find_by_viewpoints(a, symbol, turn)

    def _find_by_exploring(self, a: AgentAction, symbol: str, turn: Turn) -> bool:
        """RoboEXP: explore (opening and lifting, then restoring), then follow the graph's retrieval plan."""
        t0 = time.perf_counter()
        carried = self._free_hand_to_explore(symbol, turn) if self.explorer is None else None
        if self.explorer is None:
            try:
                self.explorer = self.explorer_factory(self.world)
                self._explore(symbol)
            except Exception:
                if carried is not None:
                    self._take_again(carried, turn)
                raise
        turn.timing["execute_ms"] += (time.perf_counter() - t0) * 1000
        self.belief.open.clear()  # the explorer restored what it opened; the agent re-learns the rest
        self.obs = self.world.observe()
        held = self.world.held
        if held is not None and self.belief.held is None:
            # the explorer restores what it lifts; should it ever come back holding something, that
            # is not what the user asked for: set it down before following the plan
            where, res = self._set_down(turn)
            self.notes.append(f"the explorer left the {held} in the hand: set down on the {where} ({res.status})")
        planned = self._plan_from_graph(a, symbol, turn, carried)
        if carried is not None and not planned:
            self._take_again(carried, turn)  # searched for by viewpoints, the thing in hand goes along
        return planned

    def _free_hand_to_explore(self, symbol: str, turn: Turn) -> str | None:
        """Where the hand must be free to open things (``explore_free_hand``), set down what it holds
        before exploring; the thing set down (None: nothing, or it stays in the hand)."""
        held = self.world.held
        if held is None or getattr(self.world, "fidelity", "fast") not in self.cfg.get("explore_free_hand", []):
            return None
        turn.says.append(self.dialog.say("free_hand", held=instance_symbol(held), action="search for", object=symbol))
        where, res = self._set_down(turn)
        if not res.success:
            self.notes.append(
                f"could not set the {held} down on the {where} to explore ({res.status}): exploring with it"
            )
            return None
        return held

    def _take_again(self, held: str, turn: Turn) -> None:
        """Take ``held`` again from where it was set down to free the hand (it stays there if that fails)."""
        for act in ("goto", "pickup"):
            res = self._timed_execute(turn, lambda act=act: self.world.execute([(act, held)])[-1])
            self._log(turn, AgentAction(act, held, origin="recovery"), "memory", res)
            if not res.success:
                self.notes.append(f"could not take the {held} again after exploring: {act} {res.status}")
                return

    def _explore(self, symbol: str) -> None:
        """Build the scene graph (the explorer acts and restores what it changed)."""
        # the learned backend (shared with the explorer) keeps what we look for at the fallback score
        backend = self.explorer.perception.backend
        focus = self.grounder.fallback_threshold is not None and hasattr(backend, "focus")
        if focus:
            backend.focus = {symbol: self.grounder.fallback_threshold}
        try:
            self.explorer.explore()
        finally:
            if focus:
                backend.focus = {}

    def _plan_from_graph(self, a: AgentAction, symbol: str, turn: Turn, carried: str | None = None) -> bool:
        """Follow the graph's retrieval plan for ``symbol``, then ``a``; ``carried``: set down to free the
        hand for exploring, taken again before the plan's last goto (unless ``a`` takes ``symbol``)."""
        if a.origin == "plan" or a.meta.get("planned") or not self.explorer.exists(symbol):
            return False
        a.meta["planned"] = True
        try:
            plan = self.explorer.retrieval_plan(symbol, instances=True, colour=a.colour, exclude=self._bad_nodes)
        except Exception:  # noqa: BLE001  (a part or fixture: no plan to follow)
            return False
        node = plan[-1][1]
        self._say_plan(node, symbol, turn)
        steps = full = self._plan_steps(plan, a, symbol)  # trimmed by slicing below, ``full`` stays whole
        if a.action == "goto":
            steps = steps[:-1]  # the plan ends with goto X, pickup X: the user asked to go there
        elif a.action != "pickup":
            steps = steps[:-2] + [self._plan_step("goto", node, a, symbol), a]
        if carried is not None and a.action != "pickup":
            take = [AgentAction(act, carried, a.instruction, origin="plan") for act in ("goto", "pickup")]
            # "pour it into the mug" parses as pour mug, or as goto mug then pour mug
            pours = a.action == "pour" or (
                a.action == "goto"
                and any(q.action == "pour" and instance_symbol(str(q.target)) == symbol for q in list(self.queue)[:1])
            )
            if pours and self._in_box(node):
                # the held thing does not get over one inside a box ("the bowl did not get over the mug" in
                # the microwave, pour_container-007, -016): the plan takes it out onto a surface first
                where = self._put_back_surface()
                out = [AgentAction(act, where, a.instruction, origin="recovery") for act in ("goto", "place")]
                # the thing is moved: a learned graph's node (``_plan_step``) no longer says where it is
                dest = node if self.explorer.tracks_instances else symbol
                last = [AgentAction("goto", dest, a.instruction, a.colour, "plan")] + (
                    [a] if a.action == "pour" else []
                )
                steps = [*full, *out, *take, *last]
            else:
                k = len(steps) - (1 if a.action == "goto" else 2)
                steps = steps[:k] + take + steps[k:]
        self.queue.push_front(steps)
        return True

    def _in_box(self, node: str) -> bool:
        """Whether the graph has ``node`` inside a fixture that opens (a microwave, a cabinet)."""
        where = self.explorer.graph.support_of(node)
        return where is not None and where[0] == "inside" and instance_symbol(where[1]) in self.onto.group("openable")

    def _say_plan(self, node: str, symbol: str, turn: Turn) -> None:
        """Tell the user where the graph has ``symbol`` (its ``node``) before following the plan."""
        where = self.explorer.graph.support_of(node)
        where_text = f"{where[0]} the {where[1]}".replace("_", " ") if where else "somewhere out of sight"
        turn.says.append(self.dialog.say("find_plan", object=symbol, where=where_text))

    def _plan_steps(self, plan: list[tuple[str, str]], a: AgentAction, symbol: str) -> list[AgentAction]:
        """A retrieval plan's steps as agent actions; the set-down after a cover's pickup (``goto``,
        ``place`` on the idle receptacle) is tagged with the cover's node (``lift_of``), so a cover
        found to be something else goes with its whole lift."""
        steps, lifting = [], None
        for act, tgt in plan:
            step = self._plan_step(act, tgt, a, symbol)
            if lifting is not None and "node" not in step.meta:
                step.meta["lift_of"] = lifting
                lifting = None if act == "place" else lifting
            if act == "pickup" and "node" in step.meta and tgt != plan[-1][1]:
                lifting = tgt
            steps.append(step)
        return steps

    def _plan_step(self, act: str, node: str, a: AgentAction, symbol: str) -> AgentAction:
        """One retrieval-plan step as an agent action: on the world's instance for an oracle graph's
        node (``cup_2``); on a learned graph's movable node, resolved when the step runs
        (``_ground_plan_node``), never by handing the world the class name."""
        sym = instance_symbol(node)
        colour = a.colour if sym == symbol else None
        meta: dict[str, Any] = {"plan_for": symbol}
        if self.explorer.tracks_instances or sym not in self.onto.kinds["movable"]:
            return AgentAction(
                act, node if self.explorer.tracks_instances else sym, a.instruction, colour, "plan", meta=meta
            )
        return AgentAction(act, sym, a.instruction, colour, "plan", meta={**meta, "node": node})

    def _ground_plan_node(self, a: AgentAction, turn: Turn) -> tuple[str, str] | None:
        """A learned graph's plan step on one of its movables (its ``bottle_7``): the object where the
        robot saw the node (``Explorer.world_object``, the resolution the explorer's own actions
        use; resolved now, after the plan's earlier steps opened what hid it). With nothing there
        (the bottle "inside the cabinet" stands on the sink), a ``goto`` drives to the fixture the
        graph has it on or in (else the one nearest where it was seen); any other step is grounded
        like the user's own actions (None). Handing the world the class name instead let it resolve
        the name to its own instance wherever that stood (176 of the 351 learned `fast` successes at
        c36c8b7 followed a plan whose first "where" was wrong)."""
        node = a.meta["node"]
        cover = a.meta.get("plan_for") not in (None, instance_symbol(a.target))
        if node in self._bad_nodes and not cover:
            return None
        obj = self.explorer.world_object(node) if self.explorer is not None and node not in self._bad_nodes else None
        if obj is not None:
            return obj, "instance"
        if cover:
            # a cover the plan lifts on the way, with nothing where the graph saw it (or found to be
            # something else already, in an earlier plan): the plan goes on without its lift, and the
            # cover is never searched for (insert_in_device-019 asked to search for a "cup" the user
            # never spoke of, and spent the search on it)
            self._bad_nodes.add(node)
            self._drop_node_steps(node)
            return None, "deferred"
        if a.meta.get("plan_for") == instance_symbol(a.target) and self.explorer is not None:
            # nothing stands where the graph saw the asked-for object, now that the plan opened what
            # hid it: the graph's next node of it, if it has one (pickup_deliver-003: a "spoon" seen
            # on the lamp)
            self._bad_nodes.add(node)
            if self._next_node(a, turn):
                return None, "deferred"
            self._bad_nodes.discard(node)
        if a.action == "goto" and self.explorer is not None:
            fixture = self._graph_fixture(node)
            if fixture is not None:
                if a.meta.get("plan_for") == instance_symbol(a.target):
                    # at the fixture in place of the object: say so, and "it" still means the object
                    a.meta["in_lieu_of"] = instance_symbol(a.target)
                    where = fixture.replace("_", " ")
                    turn.says.append(self.dialog.say("plan_not_there", object=a.meta["in_lieu_of"], where=where))
                return fixture, "symbol"
        return None

    def _graph_fixture(self, node: str) -> str | None:
        """The fixture a learned graph has ``node`` on or in (through what it stands on), else the fixture
        of the floor plan nearest where the node was seen; None when neither is known."""
        graph, seen = self.explorer.graph, set()
        cur: str | None = node
        while cur is not None and cur not in seen:
            seen.add(cur)
            obj = graph.objects.get(cur)
            if obj is not None and obj.kind == "fixture" and obj.label in self.world.env.fixtures:
                return obj.label
            sup = graph.support_of(cur)
            cur = sup[1] if sup else None
        memory = getattr(self.explorer, "memory", None)
        if memory is None or node not in getattr(memory, "nodes", {}):
            return None
        c = memory.centroid(node)
        return self.world.nearest_fixture(float(c[0]), float(c[1]))

    def _find_by_viewpoints(
        self, a: AgentAction, symbol: str, turn: Turn, points: dict[str, Pose] | None = None, visited: int = 0
    ) -> None:
        """The paper's find: static viewpoints, nearest first, a look around at each. What it finds
        runs ``a`` again; the viewpoints not yet visited go with it (``search_left``) so that, should
        the find turn out to be something else, the search goes on (``_search_on``)."""
        points = dict(self.world.viewpoints()) if points is None else dict(points)
        here = tuple(self.obs.robot_pose)
        while points and visited < int(self.cfg["find"]["max_viewpoints"]):
            name = min(points, key=lambda n: math.hypot(points[n][0] - here[0], points[n][1] - here[1]))
            pose = points.pop(name)
            visited += 1
            if visited % int(self.cfg["find"]["filler_every"]) == 0:
                turn.says.append(self.dialog.say("filler_search"))
            res = self._timed_execute(turn, lambda pose=pose: self.world.goto_viewpoint(pose))
            self._log(turn, AgentAction("goto", VIEWPOINT), "viewpoint", res)
            if not res.success:
                continue
            here = tuple(res.robot_pose)
            look = self._execute(AgentAction("look_around", origin="find"), "none", "none", turn)
            views = look.observation.views if look.observation is not None else []
            seen = []
            for k, view in enumerate(views):
                self._remember(view, view=k)
                if self._ground_in(view, a, symbol) is not None:
                    seen.append(k)
            if not seen and symbol in self.onto.kinds["movable"] and self._ground_by_wrist(a, symbol, turn):
                seen = [0]  # the wrist camera sees it ahead, where the head camera did not
            for k in seen[:1]:
                x, y, yaw = here
                if k:
                    face = (x, y, yaw + k * math.pi / 2)
                    res = self._timed_execute(turn, lambda face=face: self.world.goto_viewpoint(face))
                    self._log(turn, AgentAction("goto", VIEWPOINT), "viewpoint", res)
                turn.says.append(self.dialog.say("find_found", object=symbol))
                a.retries = 0
                a.meta["search_left"] = (points, visited)
                self.queue.push_front(a)
                return
        turn.says.append(self.dialog.say("find_failed", object=symbol))
        self._stop(clear=True)

    def _search_on(self, a: AgentAction, symbol: str, turn: Turn) -> bool:
        """What a search the user allowed found was not it (a weak mask of the class on something else,
        gone on a closer look): search the viewpoints it had not visited yet instead of asking again.
        False when ``a`` does not come from a search with viewpoints left."""
        left = a.meta.pop("search_left", None)
        if not left or not left[0]:
            return False
        turn.says.append(self.dialog.say("search_on", object=symbol))
        self._find_by_viewpoints(a, symbol, turn, *left)
        return True


@dataclass
class WristObservation:
    """A wrist-camera view in the shape grounding expects of an observation."""

    view: Any
    robot_pose: tuple

    def __post_init__(self) -> None:
        v = self.view
        self.rgb, self.depth, self.K, self.T_world_cam = v.rgb, v.depth, v.K, v.T_world_cam
        self.instance, self.instance_ids = v.gt_instance, v.gt_ids  # for the oracle backend only


def _keep_punctuation(raw: str, corrected: str) -> str:
    """The utterance, lower case, with screening's ASR fixes but its punctuation kept."""
    tokens, fixed = raw.lower().split(), corrected.split()
    cores = [re.sub(r"[^\w'-]", "", t) for t in tokens]
    if len([c for c in cores if c]) != len(fixed):
        return corrected
    it = iter(fixed)
    out = [t.replace(c, next(it)) if c else t for t, c in zip(tokens, cores, strict=True)]
    return " ".join(out)


def _far(a: Pose, b: Pose, tol: float = 0.05) -> bool:
    return math.hypot(a[0] - b[0], a[1] - b[1]) > tol or abs(math.remainder(a[2] - b[2], 2 * math.pi)) > 0.1
