"""Decision: the action proposer and the action verifier, behind one interface.

- :class:`CommonsenseDecision` (default, no network): affordances from the ontology (an
  openable fixture is opened through its handle), "no bottom" objects (the cup) may cover
  something and are lifted; the verifier intersects a door's swept volume or a drawer's pull
  path, estimated from the memory's geometry of the fixture and its handle, with every other
  object's voxels.
- :class:`NaiveDecision`: the baseline that opens and lifts everything and verifies nothing.
- :class:`LLMDecision`: an OpenAI-compatible chat endpoint with the paper's two prompts
  (text only: the query object and the surrounding objects by name), responses cached on disk;
  used only when ``decision.llm.url`` is configured.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from sim.ontology import default_ontology

if TYPE_CHECKING:  # pragma: no cover
    from runtime.explore.acsg import ActionConditionedSceneGraph
    from runtime.explore.memory import VoxelMap


@dataclass
class Proposal:
    skill: str  # open | pick | none
    target: str  # the node acted on (the fixture for open)
    source: str  # the node the action hangs from (the handle for open)
    reason: str = ""


class DecisionModule(Protocol):
    name: str

    def propose(self, node: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> Proposal: ...

    def verify(self, action: str, target: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> list[str]: ...


# -- geometry of a fixture from memory -----------------------------------------------------------
@dataclass
class FixtureFrame:
    """A fixture's footprint rectangle and front, estimated from its voxels and its handle's."""

    centre: np.ndarray  # (2,) footprint centre
    normal: np.ndarray  # (2,) front direction (unit)
    lateral: np.ndarray  # (2,) along the front face (unit)
    face: float  # front-face coordinate along ``normal`` (relative to centre)
    half_lateral: float
    depth: float
    z: tuple[float, float]
    handle: np.ndarray  # (3,) handle centroid
    revolute: bool  # door (vertical handle) or drawer (horizontal handle)

    def local(self, p: np.ndarray) -> np.ndarray:
        """(forward of the face, lateral, z) coordinates of world points."""
        q = np.asarray(p)[:, :2] - self.centre
        return np.stack([q @ self.normal - self.face, q @ self.lateral, np.asarray(p)[:, 2]], axis=1)


def handle_of(fixture: str, graph: ActionConditionedSceneGraph) -> str | None:
    parts = [p for p in graph.into(fixture, "belongs_to") if graph.objects[p].label == "handle"]
    return parts[0] if parts else None


def fixture_frame(fixture: str, handle: str, memory: VoxelMap) -> FixtureFrame:
    pts = memory.points(fixture, static_only=True)
    hp = memory.points(handle)
    xy = pts[:, :2]
    fp = memory.footprint(fixture)
    axes = [fp.axes[0], fp.axes[1]]
    centre = fp.centre
    h = hp.mean(axis=0)
    cands = [(s * ax, i) for i, ax in enumerate(axes) for s in (1.0, -1.0)]
    # the front is the side the handle sticks out of (a partly seen body makes the centre unreliable)
    normal, i = max(cands, key=lambda c: float(h[:2] @ c[0] - (xy @ c[0]).max()))
    lateral = np.array([-normal[1], normal[0]])
    half = fp.half
    hl = hp[:, :2] - centre
    lat_ext = float(np.ptp(hl @ lateral)) if len(hp) > 1 else 0.0
    z_ext = float(np.ptp(hp[:, 2])) if len(hp) > 1 else 0.0
    if len(hp) >= 5:  # principal direction of the handle (PCA): vertical -> door, horizontal -> drawer
        c = np.cov((hp - h).T)
        w, vec = np.linalg.eigh(c)
        revolute = abs(vec[2, -1]) > 0.7
    else:
        revolute = z_ext >= lat_ext
    return FixtureFrame(
        centre,
        normal,
        lateral,
        float(half[i]),
        float(half[1 - i]),
        float(2 * half[i]),
        (float(pts[:, 2].min()), float(pts[:, 2].max())),
        h,
        bool(revolute),
    )


def swept_region_mask(frame: FixtureFrame, points: np.ndarray, cfg: dict[str, Any]) -> np.ndarray:
    """Which ``points`` lie in the door's swept volume or the drawer's pull path."""
    d = cfg["decision"]
    loc = frame.local(points)
    fwd, lat, z = loc[:, 0], loc[:, 1], loc[:, 2]
    margin = float(d["lateral_margin"])
    hz = float(frame.handle[2])
    if frame.revolute:
        h_lat = float((frame.handle[:2] - frame.centre) @ frame.lateral)
        hinge = -frame.half_lateral if h_lat > 0 else frame.half_lateral
        side = 1.0 if h_lat > 0 else -1.0
        radius = abs(h_lat - hinge) + float(d["door_margin"])
        b = (lat - hinge) * side
        ang = np.arctan2(fwd, b)
        r = np.hypot(fwd, b)
        in_z = (z >= frame.z[0]) & (z <= frame.z[1])
        # past the fully open leaf: a distance beyond its plane, not an angle (0.05 rad took a mug 4 cm
        # beyond the open fridge door, 0.65 m from the hinge, for a blocker: obstruction seed 9001)
        past = float(d["door_past_open"]) / np.maximum(r, 1e-6)
        return (fwd >= -0.01) & (r <= radius) & (ang >= -0.05) & (ang <= float(d["door_open_angle"]) + past) & in_z
    in_z = (z >= hz - float(d["drawer_below_handle"])) & (z <= hz + float(d["drawer_above_handle"]))
    return (fwd >= -0.01) & (fwd <= float(d["drawer_travel"])) & (np.abs(lat) <= frame.half_lateral + margin) & in_z


# -- implementations ----------------------------------------------------------------------------------
class CommonsenseDecision:
    name = "commonsense"

    def __init__(self, cfg: dict[str, Any]):
        self.cfg = cfg
        onto = default_ontology()
        self.openable = set(onto.group("openable"))
        self.no_bottom = set(onto.group("no_bottom"))
        self.movable = set(onto.kinds["movable"])

    def propose(self, node: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> Proposal:
        o = graph.objects[node]
        if o.label == "handle":
            parent = graph.out(node, "belongs_to")
            if parent and graph.objects[parent[0]].label in self.openable:
                return Proposal("open", parent[0], node, "a handle opens a door or drawer that can store things")
            return Proposal("none", node, node, "a handle of nothing openable")
        if o.kind == "fixture" and o.label in self.openable and handle_of(node, graph) is None:
            return Proposal("open", node, node, "an openable fixture can store things inside")
        if o.label in self.no_bottom:
            return Proposal("pick", node, node, "it has no bottom and may cover something")
        return Proposal("none", node, node, "nothing can hide in or under it")

    def verify(self, action: str, target: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> list[str]:
        if action != "open" or target not in memory.nodes:
            return []
        handle = handle_of(target, graph)
        if handle is None or handle not in memory.nodes:
            return []
        frame = fixture_frame(target, handle, memory)
        out = []
        for nid, n in memory.nodes.items():  # contents lie behind the front face, outside the swept volume
            if n.kind != "movable" or nid not in graph.objects:
                continue
            hits = int(swept_region_mask(frame, memory.points(nid), self.cfg).sum())
            if hits >= int(self.cfg["decision"]["min_blocking_points"]):
                out.append(nid)
        return sorted(out)


class NaiveDecision(CommonsenseDecision):
    """Opens every openable fixture and lifts every movable object; checks nothing first."""

    name = "naive"

    def propose(self, node: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> Proposal:
        o = graph.objects[node]
        if o.kind == "movable":
            return Proposal("pick", node, node, "lift everything")
        return super().propose(node, graph, memory)

    def verify(self, action: str, target: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> list[str]:
        return []


PROPOSER_SYSTEM = (
    "You are an assistant tasked with aiding in the construction of a complete scene graph for a tabletop "
    "environment. The objective is to identify all objects hidden from the current observation in the tabletop "
    "setting. Your role involves selecting appropriate actions or opting not to take any action based on "
    "commonsense knowledge in response to queries with current observations. Your responses will guide a robot "
    "in efficiently exploring the environment. Approach each step thoughtfully, and analyze the fundamental "
    "problem deeply, considering the potential vagueness or inaccuracy in the queries. Adhere to the provided "
    "formats in your instructions."
)
PROPOSER_USER = (
    "Analyze and provide your final answer for each new query object/part category, considering the given "
    "surrounding objects and observations in the tabletop scene from different viewpoints. The query "
    "object/part will be enclosed in a green bounding box, though it may not always be fully accurate. Format "
    'your responses as follows: "[Analysis]: <your reasoning process>; \\n\\n [Final Answer]: <skill>". Be '
    "comprehensive and avoid repeating my question. Choose from three skills: 1. Open the doors or drawers. 2. "
    "Pick up / Open the top object. 3. No action. The primary goal is to select an action that has the potential "
    "to reveal hidden objects. The secondary goal is to act efficiently, performing only necessary actions to "
    "uncover hidden objects. For example, if an object contains doors or drawers and can potentially store "
    'something inside, opt for the first skill "Open the doors or drawers". If an object has no bottom side and '
    'can potentially cover something beneath it, choose the second skill " Pick up / Open the top object"; '
    'otherwise, select the third skill "No action" to ensure efficiency.'
)
VERIFIER_SYSTEM = (
    "You are an assistant tasked with evaluating the feasibility of actions within a tabletop environment. Your "
    "role is to select suitable objects that could obstruct open actions based on queries and current "
    "observations. Provide guidance for a robot's planning process. Approach each step thoughtfully, analyzing "
    "the underlying problem thoroughly while considering potential vagueness or inaccuracy in the queries. "
    "Follow the provided formats in your instructions."
)
VERIFIER_USER = (
    "Provide an analysis and your final answer each time I present a new query object/part category, the list "
    "of surrounding objects you need to consider and observations of the corresponding in the tabletop scene "
    "from different viewpoints. The query object/part is enclosed in a green bounding box, which may not always "
    'be fully accurate. Present your reasoning process and final answer in the format "[Analysis]: <your '
    'reasoning process>; \\n\\n [Final Answer]: <list of objects>". Be comprehensive and avoid repeating my '
    "question. Use the given list of surrounding objects, maintaining the provided names. Only consider the "
    "surrounding objects in the given list. The objective is to identify all objects that could potentially "
    "block open actions. If an object obstructs the door or drawer from opening, include it in the final list "
    "of objects. Analyze the action movement and identify the blocking objects."
)
ACK = (
    "Got it. I will output the reasoning process step-by-step, explain why I choose the {what} but not others and "
    "follow the output format."
)


class LLMDecision(CommonsenseDecision):
    """The paper's proposer and verifier prompts sent to an OpenAI-compatible ``/chat/completions``."""

    name = "llm"

    def __init__(self, cfg: dict[str, Any]):
        super().__init__(cfg)
        llm = cfg["decision"]["llm"]
        if not llm.get("url"):
            raise ValueError("decision.backend=llm needs decision.llm.url (an OpenAI-compatible endpoint)")
        self.url = str(llm["url"]).rstrip("/") + "/chat/completions"
        self.model = str(llm["model"])
        self.cache = Path(llm["cache_dir"])
        self.timeout = float(llm["timeout_s"])
        self.temperature = float(llm["temperature"])
        self.api_key = os.environ.get(str(llm.get("api_key_env") or ""), "")

    def _chat(self, system: str, user: str, what: str, query: str) -> str:
        body = {
            "model": self.model,
            "temperature": self.temperature,
            "messages": [
                {"role": "system", "content": system},
                {"role": "user", "content": user},
                {"role": "assistant", "content": ACK.format(what=what)},
                {"role": "user", "content": query},
            ],
        }
        key = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
        path = self.cache / f"{key}.json"
        if path.exists():
            return json.loads(path.read_text())["content"]
        req = urllib.request.Request(
            self.url, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}
        )
        if self.api_key:
            req.add_header("Authorization", f"Bearer {self.api_key}")
        with urllib.request.urlopen(req, timeout=self.timeout) as resp:  # noqa: S310 (configured URL)
            content = json.loads(resp.read())["choices"][0]["message"]["content"]
        from sim.files import atomic_write_json

        atomic_write_json(path, {"request": body, "content": content})
        return content

    @staticmethod
    def _final(text: str) -> str:
        m = re.search(r"\[Final Answer\]:\s*(.*)", text, re.S | re.I)
        return (m.group(1) if m else text).strip()

    def _surroundings(self, node: str, graph: ActionConditionedSceneGraph, memory: VoxelMap, radius: float = 1.2):
        c = memory.centroid(node)
        return sorted(
            n
            for n in graph.objects
            if n != node and n in memory.nodes and float(np.linalg.norm(memory.centroid(n)[:2] - c[:2])) < radius
        )

    def propose(self, node: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> Proposal:
        base = super().propose(node, graph, memory)
        o = graph.objects[node]
        query = f"[Query Object]: {o.label} ({node}); surrounding objects: {', '.join(self._surroundings(node, graph, memory))}"
        answer = self._final(self._chat(PROPOSER_SYSTEM, PROPOSER_USER, "skill", query)).lower()
        if answer.startswith("1") or "open" in answer:
            if base.skill == "open":
                return Proposal("open", base.target, base.source, "llm: open")
            return Proposal("none", node, node, "llm said open, but nothing here opens")
        if answer.startswith("2") or "pick" in answer:
            return Proposal("pick", node, node, "llm: pick up the top object")
        return Proposal("none", node, node, "llm: no action")

    def verify(self, action: str, target: str, graph: ActionConditionedSceneGraph, memory: VoxelMap) -> list[str]:
        if action != "open" or target not in memory.nodes:
            return []
        near = [n for n in self._surroundings(target, graph, memory) if graph.objects[n].kind == "movable"]
        if not near:
            return []
        query = (
            f"[Query Object]: {graph.objects[target].label} ({target}) to open; surrounding objects: {', '.join(near)}"
        )
        answer = self._final(self._chat(VERIFIER_SYSTEM, VERIFIER_USER, "object", query))
        return sorted(n for n in near if re.search(rf"\b{re.escape(n)}\b", answer))


def make_decision(cfg: dict[str, Any], name: str | None = None) -> DecisionModule:
    name = name or cfg["decision"]["backend"]
    if name == "commonsense":
        return CommonsenseDecision(cfg)
    if name == "naive":
        return NaiveDecision(cfg)
    if name == "llm":
        return LLMDecision(cfg)
    raise ValueError(f"unknown decision backend {name!r}; choose commonsense, naive or llm")
