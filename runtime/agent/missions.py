"""Mission suites for the BEAST agent: a file of missions, a simulated user's utterances, Table 4.

A suite is a JSONL file, one mission per line::

    {"id": "heat_deliver-003", "type": "heat_deliver", "seed": 1203,
     "scene": {...SceneSpec.to_dict()...}        # or "scene_seed": 1203 to sample it
     "goals": [{"predicate": ["heated", "bread"], "holds": true}, ...],
     "utterances": ["go to the bread", "pick it up", "heat it up", "yes", ...]}

``utterances`` are what the user says, in order, answers to the agent's yes/no questions
included. When the agent asks a question the script did not foresee, the user answers with the
mission's ``on_question`` policy (``"yes"``, the default, ``"no"``, or ``"script"``: never answer). :func:`make_suite` samples missions of every type (sim.missions) and writes the
utterances a user who can see the kitchen would say, step by step, with seeded variation in
wording; :func:`run_suite` plays each mission with a fresh agent and counts it a success when
every goal predicate holds (sim.state, read back from MuJoCo) after the user's last utterance.
"""

from __future__ import annotations

import json
import random
import time
from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from runtime.agent.dialog import NO, YES, classify_dialog_act
from sim import state as st
from sim.missions import MISSION_TYPES, Goal, Mission, MissionUnavailable, sample_mission
from sim.objects import instance_symbol
from sim.scene import SceneError, SceneSpec

SUITE_KEYS = ("id", "type", "goals", "utterances")
MAX_AUTO_ANSWERS = 3
#: the paper's mission names (Table 4) for ours; break/scan have no counterpart in this world
PAPER_NAMES = {
    "pickup_deliver": "pickup&deliver",
    "insert_in_device": "insertInDevice",
    "toggle_device": "toggleDevice",
    "heat_deliver": "heat&deliver",
    "chill_deliver": "freeze&deliver",
    "repair_deliver": "repair&deliver",
    "color_deliver": "color&deliver",
    "fill_deliver": "fill&deliver",
    "clean_deliver": "clean&deliver",
    "pour_container": "pourContainer",
    "power_restore": None,
    "find_hidden": None,
}
POWERED = {"microwave", "time_machine", "color_changer", "lamp", "fridge"}


class SuiteError(ValueError):
    """A malformed mission file; one line says where and what."""


# -- the simulated user ---------------------------------------------------------------------------------
class UserScript:
    """Utterances for a mission, as a user who sees the kitchen would say them (seeded wording)."""

    def __init__(self, world: Any, mission: Mission, rng: random.Random):
        self.w, self.m, self.rng = world, mission, rng
        self.lines: list[str] = []

    def say(self, *options: str) -> None:
        self.lines.append(self.rng.choice(options))

    def name(self, inst: str | None, colour: bool = True) -> str:
        if inst is None:
            return "it"
        sym = instance_symbol(inst).replace("_", " ")
        c = st.colour_of(self.w, inst) if colour and inst in self.w.env.movables else None
        same = [o for o in self.w.active if instance_symbol(o) == instance_symbol(inst) and o != inst]
        if c and (same or self.rng.random() < 0.3):
            return f"{c} {sym}"
        return sym

    def power_first(self, devices: Iterable[str]) -> None:
        if not self.m.scene.powered and POWERED & set(devices):
            self.say("restore the power", "turn the power back on", "flip the breaker")

    def clear(self, device: str) -> None:
        """A single-slot device holding something else: take it out first."""
        held = [o for o in st.contents(self.w, device) if o != self.m.target]
        cap = self.w.cfg["capacity"].get(device)
        if not held or cap is None or len(held) < cap:
            return
        self.say(f"go to the {device.replace('_', ' ')}")
        if device in self.w.onto.group("openable"):
            self.say(f"open the {device.replace('_', ' ')}")
        self.say(f"pick up the {self.name(held[0])}")
        self.say("put it on the counter", "put it down on the counter")

    def fetch(self) -> None:
        x, rel, src = self.m.target, self.m.source_relation, self.m.source
        xn = self.name(x)
        if rel == "inside" and src in self.w.env.fixtures:
            s = src.replace("_", " ")
            self.say(f"go to the {s}")
            if st.is_open(self.w, src) is False:
                self.say(f"open the {s}", "open it")
            self.say(f"pick up the {xn}", f"take the {xn}")
        elif rel == "under" and src is not None:
            self.say(f"pick up the {self.name(src)}", f"lift the {self.name(src)}")
            self.say("put it down on the counter", "put it on the counter", "put it on the shelf")
            self.say(f"pick up the {xn}")
        else:
            if self.rng.random() < 0.5:
                self.say(f"go to the {xn}")
                self.say("pick it up", f"pick up the {xn}", "grab it")
            else:
                self.say(f"pick up the {xn}", f"grab the {xn}")

    def deliver(self) -> None:
        r = self.m.destination
        if r is None:
            return
        if r == "trash_can":
            self.say("throw it away", "put it in the trash can")
            return
        rn = self.name(r, colour=False)
        self.say(f"put it on the {rn}", f"put it down on the {rn}", f"place it on the {rn}")

    def take_out(self, device: str) -> None:
        d = device.replace("_", " ")
        self.say(f"open the {d}")
        self.say(f"pick up the {self.name(self.m.target)}", f"grab the {self.name(self.m.target)}")

    def script(self) -> list[str]:
        m, t = self.m, self.m.type
        if t == "pickup_deliver":
            self.fetch()
            self.deliver()
        elif t == "insert_in_device":
            self.power_first(())
            self.clear(m.device)
            self.fetch()
            d = m.device.replace("_", " ")
            self.say(f"go to the {d}")
            self.say(f"open the {d}", "open it")
            self.say(f"put it in the {d}", f"place it in the {d}")
            self.say(f"close the {d}", "close it")
        elif t == "toggle_device":
            self.power_first([m.device])
            if m.device == "lamp":
                self.say("turn on the lamp", "switch on the light", "turn the lamp on")
            else:
                self.say("go to the sink")
                self.say("turn on the sink", "turn the sink on")
        elif t in ("heat_deliver", "chill_deliver", "repair_deliver"):
            self.power_first([m.device])
            self.clear(m.device)
            self.fetch()
            if t == "heat_deliver":
                self.say("heat it up", "warm it up", "heat it in the microwave")
            elif t == "chill_deliver":
                self.say("chill it", "cool it down", "put it in the fridge to chill")
            else:
                self.say("repair it", "fix it")
            self.take_out(m.device)
            self.deliver()
        elif t == "color_deliver":
            self.power_first(["color_changer"])
            self.clear("color_changer")
            self.fetch()
            self.say(f"paint it {m.colour}", f"make it {m.colour}")
            self.say("pick it up", f"pick up the {instance_symbol(m.target).replace('_', ' ')}")
            self.deliver()
        elif t in ("fill_deliver", "clean_deliver"):
            self.fetch()
            if t == "fill_deliver":
                self.say("fill it with water", "fill it up at the sink")
            else:
                self.say("wash it", "clean it", "rinse it")
            self.deliver()
        elif t == "pour_container":
            self.fetch()
            if not self.w.devices.has(m.target, "filled"):
                self.say("fill it with water")
            self.say(f"pour it into the {self.name(m.destination)}")
        elif t == "power_restore":
            if self.rng.random() < 0.5:
                self.say("restore the power", "turn the power back on")
            else:
                self.say("go to the fuse box")
                self.say("open it", "open the fuse box")
                self.say("flip the lever", "toggle the lever")
                self.say("close the fuse box", "close it")
        elif t == "find_hidden":
            self.say(f"go to the {self.name(m.target)}", f"find the {self.name(m.target)}")
            self.say("yes")
            self.say("pick it up", f"pick up the {self.name(m.target)}")
            self.deliver()
        return self.lines


# -- suites -------------------------------------------------------------------------------------------------
def make_suite(
    world: Any,
    per_type: int,
    seed: int = 0,
    types: Iterable[str] = MISSION_TYPES,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """``per_type`` missions of every type; scenes from seeds ``seed + 100 * k + i``."""
    rows = []
    for k, mtype in enumerate(types):
        made, tries = 0, 0
        while made < per_type and tries < per_type * 4:
            mseed = seed + 1000 * k + tries
            tries += 1
            try:
                m = sample_mission(world, mtype, mseed)
            except MissionUnavailable:
                continue
            rng = random.Random(f"{mtype}-{mseed}")
            lines = UserScript(world, m, rng).script()
            rows.append(
                {
                    "id": f"{mtype}-{made:03d}",
                    "type": mtype,
                    "seed": mseed,
                    "scene": m.scene.to_dict(),
                    "goals": [{"predicate": list(g.predicate), "holds": g.holds} for g in m.goals],
                    "utterances": lines,
                    "target": m.target,
                    "destination": m.destination,
                }
            )
            made += 1
        if progress:
            progress(f"{mtype}: {made} missions")
    return rows


def write_suite(rows: list[dict[str, Any]], path: str | Path) -> Path:
    from sim.files import atomic_write_text

    return atomic_write_text(Path(path), "".join(json.dumps(r) + "\n" for r in rows))


def read_suite(path: str | Path) -> list[dict[str, Any]]:
    from sim.files import read_jsonl

    p = Path(path)
    if not p.is_file():
        raise SuiteError(f"{p}: no such mission file; make one with `beast missions --make-suite {p} --per-type 3`")
    try:
        rows = read_jsonl(p)
    except ValueError as e:
        raise SuiteError(str(e)) from None
    out = []
    for i, row in rows:
        if not isinstance(row, dict):
            raise SuiteError(f"{p} line {i}: a mission must be a JSON object")
        missing = [k for k in SUITE_KEYS if k not in row]
        if missing:
            raise SuiteError(f"{p} line {i}: missing {missing}; see `beast missions --help` for the format")
        if "scene" not in row and "scene_seed" not in row:
            raise SuiteError(f'{p} line {i}: give a scene spec ("scene") or a seed ("scene_seed")')
        if row["type"] not in MISSION_TYPES:
            raise SuiteError(f"{p} line {i}: unknown mission type {row['type']!r}; use one of {list(MISSION_TYPES)}")
        if not isinstance(row["utterances"], list) or not all(isinstance(u, str) for u in row["utterances"]):
            raise SuiteError(f"{p} line {i}: utterances must be a list of strings")
        try:
            if "scene" in row:
                SceneSpec.from_dict(row["scene"])
            goals = [Goal(tuple(g["predicate"]), bool(g.get("holds", True))) for g in row["goals"]]
        except (SceneError, KeyError, TypeError) as e:
            raise SuiteError(f"{p} line {i}: {e}") from None
        out.append({**row, "_goals": goals})
    return out


def run_mission(agent_factory: Callable[[], Any], world: Any, row: dict[str, Any]) -> dict[str, Any]:
    """Reset the world to the mission's scene, play the user's utterances, check the goals."""
    scene = SceneSpec.from_dict(row["scene"]) if "scene" in row else int(row["scene_seed"])
    world.reset(scene)
    t0 = time.perf_counter()
    agent = agent_factory()
    transcript = [agent.start().to_json()]
    goals: list[Goal] = row["_goals"]
    success, timing = False, defaultdict(float)
    script = list(row["utterances"])
    answer, auto = row.get("on_question", "yes"), 0
    while script:
        turn = agent.handle(script.pop(0))
        transcript.append(turn.to_json())
        for k, v in turn.timing.items():
            timing[k] += v
        # a question the script did not foresee: the user answers by the mission's policy
        if turn.question and answer in ("yes", "no") and auto < MAX_AUTO_ANSWERS:
            if not script or classify_dialog_act(script[0], agent.cfg) not in (YES, NO):
                script.insert(0, answer)
                auto += 1
        have = set(world.predicates())
        if all(g.met(have) for g in goals):
            success = True
            break
    have = set(world.predicates())
    unmet = [list(g.predicate) for g in goals if not g.met(have)]
    held_claim = agent.belief.held
    held_true = instance_symbol(world.held) if world.held else None
    return {
        "id": row["id"],
        "type": row["type"],
        "success": success and not unmet,
        "unmet": unmet,
        "utterances": len(transcript) - 1,
        "seconds": time.perf_counter() - t0,
        "timing": dict(timing),
        "belief_consistent": held_claim == held_true,
        "notes": list(getattr(agent, "notes", [])),  # what went wrong inside the agent (exploration, recoveries)
        "transcript": transcript,
    }


class Checkpoint:
    """Finished missions kept beside the output while a suite runs, so a stopped run loses nothing.

    Every result is appended (and flushed to disk) to ``.<out>.partial.jsonl`` as soon as its mission
    ends; the first line says what run it belongs to (the suite's path and content hash, backend,
    fidelity, vision weights, exploration). Paths are recorded but not compared: the suite is matched by
    its content hash and the vision weights by theirs (``vision``, the ``weights_id`` that runs and reports
    use), so a checkpoint kept in the repository resumes from another checkout or machine. ``--resume``
    takes the finished missions from it and runs only the rest; the file is removed once the output
    directory is written.
    """

    #: recorded for the reader, never compared: where the files were on the machine that wrote it
    PATHS = ("suite", "vision_dir")

    def __init__(self, out: str | Path, run: dict[str, Any]):
        out = Path(out)
        self.path = out.with_name(f".{out.name}.partial.jsonl")
        self.run = run
        self._fh: Any = None

    @staticmethod
    def describe(suite: str | Path, **settings: Any) -> dict[str, Any]:
        """The run a checkpoint belongs to: the suite file (path and sha256) and the given settings."""
        import hashlib

        p = Path(suite)
        return {"suite": str(p.resolve()), "suite_sha256": hashlib.sha256(p.read_bytes()).hexdigest(), **settings}

    @staticmethod
    def read(path: str | Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
        """(the run it belongs to, the results) of the checkpoint file at ``path``; a torn last line is dropped."""
        path = Path(path)
        lines = [x for x in path.read_text().splitlines() if x.strip()]
        rows = []
        for i, line in enumerate(lines):
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                if i == len(lines) - 1:  # the run was stopped while writing it: that mission runs again
                    break
                raise SuiteError(f"{path} line {i + 1}: not valid JSON; delete the file to start over") from None
        if not rows or not isinstance(rows[0], dict) or "run" not in rows[0]:
            raise SuiteError(f"{path}: not a mission checkpoint; delete it to start over")
        return rows[0]["run"], rows[1:]

    def done(self) -> list[dict[str, Any]]:
        """The results already in the checkpoint (none when there is none); a torn last line is dropped."""
        if not self.path.is_file():
            return []
        have, rows = self.read(self.path)
        # the suite and the weights are known by their content: the same files under another path (a new
        # checkout) still resume
        if have.get("vision_dir") and "vision" not in have and self.run.get("vision"):
            raise SuiteError(
                f"{self.path} names its vision weights by path only ({have['vision_dir']}), as checkpoints did "
                f"before they named them by content; if it ran with these weights, add "
                f'"vision": "{self.run["vision"]}" to its first line, or delete the file to start over'
            )
        differ = sorted(k for k in set(have) | set(self.run) if k not in self.PATHS and have.get(k) != self.run.get(k))
        if differ:
            k = differ[0]
            raise SuiteError(
                f"{self.path} is from another run ({k}: {have.get(k)!r}, now {self.run.get(k)!r}); "
                "run it with the same settings, or delete the file to start over"
            )
        return rows

    def open(self, keep: list[dict[str, Any]]) -> None:
        """Start the checkpoint afresh with ``keep`` (the results taken over from an earlier run)."""
        from sim.files import atomic_write_text

        atomic_write_text(self.path, "".join(json.dumps(r) + "\n" for r in [{"run": self.run}, *keep]))
        self._fh = self.path.open("a")

    def add(self, result: dict[str, Any]) -> None:
        import os

        self._fh.write(json.dumps(result) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self, remove: bool) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
        if remove:
            self.path.unlink(missing_ok=True)


def summarise(results: list[dict[str, Any]], backend: str, fidelity: str) -> dict[str, Any]:
    by_type: dict[str, dict[str, Any]] = {}
    for t in MISSION_TYPES:
        rs = [r for r in results if r["type"] == t]
        if rs:
            ok = sum(r["success"] for r in rs)
            by_type[t] = {"n": len(rs), "success": ok, "rate": ok / len(rs)}
    n = len(results)
    utt = sum(r["utterances"] for r in results) or 1

    def mean(key: str) -> float:
        return sum(r["timing"].get(key, 0.0) for r in results) / utt

    return {
        "backend": backend,
        "fidelity": fidelity,
        "n": n,
        "success_rate": sum(r["success"] for r in results) / n if n else 0.0,
        "by_type": by_type,
        "belief_consistent": all(r["belief_consistent"] for r in results),
        "timing": {
            "mission_s_mean": sum(r["seconds"] for r in results) / n if n else 0.0,
            "parse_ms_mean": mean("parse_ms"),
            "ground_ms_mean": mean("ground_ms"),
            "execute_ms_mean": mean("execute_ms"),
        },
    }


def table4(summaries: list[dict[str, Any]], paper: dict[str, Any] | None = None) -> str:
    """Markdown in the layout of the paper's Table 4: success (%) per mission type, one column per run."""
    paper = paper or {}
    cols = [f"{s['backend']} / {s['fidelity']}" for s in summaries]
    head = (
        "| Mission type | paper name | "
        + " | ".join(cols)
        + (" | BEAST (paper) | VL w/ QA (paper) |" if paper else " |")
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for t in MISSION_TYPES:
        cells = []
        for s in summaries:
            b = s["by_type"].get(t)
            cells.append(f"{100 * b['rate']:.1f} ({b['success']}/{b['n']})" if b else "-")
        row = f"| {t} | {PAPER_NAMES[t] or '-'} | " + " | ".join(cells) + " |"
        if paper:
            p = paper.get("by_type", {}).get(PAPER_NAMES[t] or "", {})
            row += f" {p.get('beast', '-')} | {p.get('vl_qa', '-')} |"
        lines.append(row)
    overall = " | ".join(f"**{100 * s['success_rate']:.1f}** ({s['n']})" for s in summaries)
    row = f"| Overall | | {overall} |"
    if paper:
        row += f" {paper.get('beast', '-')} | {paper.get('arena_vl_baseline', '-')} |"
    lines.append(row)
    return "\n".join(lines) + "\n"
