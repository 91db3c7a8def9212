"""The symbolic world: actions, objects, affordances, recipes and the lexicon.

Loads ``conf/ontology/*.yaml`` (the machine-readable copy of ONTOLOGY.md), validates it and
builds the action x object affordance mask. Only the standard library, PyYAML and numpy are
imported here, so the language side can use the ontology without the simulator.

A malformed file fails at load with an :class:`OntologyError` naming the file, the entry and
what is wrong.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

#: The ontology that ships with the repository.
DEFAULT_DIR = Path(__file__).resolve().parent.parent / "conf" / "ontology"

FILES = ("actions", "objects", "affordances", "recipes", "synonyms", "attributes", "asr")
OBJECT_KINDS = ("fixture", "part", "movable", "special", "direction")


class OntologyError(ValueError):
    """A malformed ontology file: says which file, which entry and what is wrong."""

    def __init__(self, file: str | Path, entry: str, problem: str):
        self.file, self.entry, self.problem = str(file), entry, problem
        super().__init__(f"{file}: {entry}: {problem}")


@dataclass(frozen=True)
class Recipe:
    """An implicit multi-step intent: slot placeholders and the steps they expand to."""

    name: str
    slots: dict[str, tuple[str, ...]]  # placeholder -> symbols it may take
    steps: tuple[tuple[str, str], ...]  # (action, symbol or placeholder)


@dataclass(frozen=True)
class Ontology:
    directory: Path
    actions: tuple[str, ...]
    objects: tuple[str, ...]
    kinds: dict[str, tuple[str, ...]]  # fixture/part/movable/special/direction -> symbols
    groups: dict[str, tuple[str, ...]]  # resolved to symbols
    affordances: dict[str, frozenset[str]]
    recipes: dict[str, Recipe]
    object_synonyms: dict[str, tuple[str, ...]]
    verbs: dict[str, tuple[str, ...]]
    recipe_verbs: dict[str, tuple[str, ...]]
    attributes: dict[str, Any]
    asr_confusions: dict[str, tuple[str, ...]]
    fillers: tuple[str, ...]
    action_index: dict[str, int] = field(repr=False)
    object_index: dict[str, int] = field(repr=False)

    # -- queries --------------------------------------------------------------------------
    def kind_of(self, symbol: str) -> str:
        for kind, members in self.kinds.items():
            if symbol in members:
                return kind
        raise KeyError(symbol)

    def group(self, name: str) -> tuple[str, ...]:
        return self.groups[name] if name in self.groups else self.kinds[name]

    def is_afforded(self, action: str, obj: str) -> bool:
        return obj in self.affordances.get(action, ())

    def affordance_mask(self, dtype: Any = np.float32) -> np.ndarray:
        """``[n_actions, n_objects]`` array: 1 where the pair is possible, 0 elsewhere."""
        mask = np.zeros((len(self.actions), len(self.objects)), dtype=dtype)
        for action, objs in self.affordances.items():
            for obj in objs:
                mask[self.action_index[action], self.object_index[obj]] = 1
        return mask

    def legal_pairs(self) -> list[tuple[str, str]]:
        return [(a, o) for a in self.actions for o in self.objects if self.is_afforded(a, o)]

    def expand(self, recipe: str, bindings: dict[str, str]) -> list[tuple[str, str]]:
        """The action sequence of ``recipe`` with its slots bound (``none`` allowed).

        A step whose object is ``none`` but whose action does not afford ``none`` (``goto
        none``) is dropped: there is nowhere to drive to until the runtime resolves it.
        """
        spec = self.recipes[recipe]
        missing = set(spec.slots) - set(bindings)
        if missing:
            raise ValueError(f"recipe {recipe!r} needs slots {sorted(missing)}")
        out = []
        for action, target in spec.steps:
            obj = bindings.get(target, target)
            if obj == "none" and not self.is_afforded(action, "none"):
                continue
            out.append((action, obj))
        return out

    def validate_sequence(self, actions: list[tuple[str, str]] | list[list[str]]) -> str | None:
        """None if every pair is a known, afforded pair; otherwise what is wrong."""
        for step in actions:
            if len(step) != 2:
                return f"step {list(step)!r} is not an [action, object] pair"
            action, obj = step
            if action not in self.action_index:
                return f"unknown action {action!r}"
            if obj not in self.object_index:
                return f"unknown object {obj!r}"
            if not self.is_afforded(action, obj):
                return f"impossible pair ({action}, {obj}): not afforded in affordances.yaml"
        return None


# -- loading ------------------------------------------------------------------------------
def _read(directory: Path, name: str) -> dict[str, Any]:
    path = directory / f"{name}.yaml"
    if not path.is_file():
        raise OntologyError(path, "(file)", "missing; every ontology file must exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise OntologyError(path, "(file)", f"not valid YAML ({e.__class__.__name__}: {e})") from e
    if not isinstance(data, dict):
        raise OntologyError(path, "(file)", "must be a mapping at the top level")
    return data


def _need(data: dict, key: str, path: Path, entry: str, typ: type | tuple[type, ...]) -> Any:
    if key not in data:
        raise OntologyError(path, entry, f"missing field {key!r}")
    value = data[key]
    if not isinstance(value, typ):
        names = typ.__name__ if isinstance(typ, type) else "/".join(t.__name__ for t in typ)
        raise OntologyError(path, entry, f"field {key!r} must be a {names}, got {value!r}")
    return value


def _names(values: Any, path: Path, entry: str) -> tuple[str, ...]:
    if not isinstance(values, list) or not all(isinstance(v, str) and v for v in values):
        raise OntologyError(path, entry, f"must be a list of names, got {values!r}")
    return tuple(values)


def load_ontology(directory: str | Path | None = None) -> Ontology:
    """Load and validate the ontology in ``directory`` (default: the shipped one)."""
    d = Path(directory) if directory is not None else DEFAULT_DIR
    if not d.is_dir():
        raise OntologyError(d, "(directory)", "not a directory of ontology YAML files")
    raw = {name: _read(d, name) for name in FILES}
    p = {name: d / f"{name}.yaml" for name in FILES}

    # actions
    actions: list[str] = []
    for i, entry in enumerate(_need(raw["actions"], "actions", p["actions"], "actions", list)):
        where = f"actions[{i}]"
        if not isinstance(entry, dict):
            raise OntologyError(p["actions"], where, "must be a mapping with name and meaning")
        name = _need(entry, "name", p["actions"], where, str)
        _need(entry, "meaning", p["actions"], f"actions[{name}]", str)
        if name in actions:
            raise OntologyError(p["actions"], f"actions[{name}]", "duplicate action")
        actions.append(name)

    # objects and groups
    objs_raw = _need(raw["objects"], "objects", p["objects"], "objects", dict)
    kinds: dict[str, tuple[str, ...]] = {}
    for kind in OBJECT_KINDS:
        kinds[kind] = _names(_need(objs_raw, kind, p["objects"], "objects", list), p["objects"], f"objects.{kind}")
    unknown_kinds = set(objs_raw) - set(OBJECT_KINDS)
    if unknown_kinds:
        raise OntologyError(p["objects"], "objects", f"unknown kinds {sorted(unknown_kinds)}; use {list(OBJECT_KINDS)}")
    objects: list[str] = []
    for kind in OBJECT_KINDS:
        for sym in kinds[kind]:
            if sym in objects:
                raise OntologyError(p["objects"], f"objects.{kind}.{sym}", "symbol listed twice")
            if sym in actions:
                raise OntologyError(p["objects"], f"objects.{kind}.{sym}", "same name as an action")
            objects.append(sym)
    symbols = set(objects)

    def resolve(names: tuple[str, ...], path: Path, entry: str, groups_so_far: dict) -> tuple[str, ...]:
        out: list[str] = []
        for n in names:
            if n in symbols:
                members: tuple[str, ...] = (n,)
            elif n in groups_so_far:
                members = groups_so_far[n]
            elif n in kinds:
                members = kinds[n]
            else:
                raise OntologyError(path, entry, f"unknown symbol or group {n!r}")
            out.extend(m for m in members if m not in out)
        return tuple(out)

    groups: dict[str, tuple[str, ...]] = {}
    for gname, members in (raw["objects"].get("groups") or {}).items():
        entry = f"groups.{gname}"
        if gname in symbols or gname in kinds:
            raise OntologyError(p["objects"], entry, "group name clashes with a symbol or kind")
        groups[gname] = resolve(_names(members, p["objects"], entry), p["objects"], entry, groups)

    # affordances
    aff_raw = _need(raw["affordances"], "affordances", p["affordances"], "affordances", dict)
    affordances: dict[str, frozenset[str]] = {}
    for action, targets in aff_raw.items():
        entry = f"affordances.{action}"
        if action not in actions:
            raise OntologyError(p["affordances"], entry, f"unknown action {action!r}")
        affordances[action] = frozenset(
            resolve(_names(targets, p["affordances"], entry), p["affordances"], entry, groups)
        )
    for action in actions:
        if action not in affordances:
            raise OntologyError(p["affordances"], f"affordances.{action}", "missing: every action needs its targets")

    # recipes
    recipes: dict[str, Recipe] = {}
    for rname, spec in _need(raw["recipes"], "recipes", p["recipes"], "recipes", dict).items():
        entry = f"recipes.{rname}"
        if not isinstance(spec, dict):
            raise OntologyError(p["recipes"], entry, "must be a mapping with slots and steps")
        slots_raw = _need(spec, "slots", p["recipes"], entry, dict)
        slots = {}
        for slot, allowed in slots_raw.items():
            if slot in symbols:
                raise OntologyError(
                    p["recipes"], f"{entry}.slots.{slot}", "a placeholder may not be named like a symbol"
                )
            allowed_names = (
                (allowed,) if isinstance(allowed, str) else _names(allowed, p["recipes"], f"{entry}.slots.{slot}")
            )
            slots[slot] = resolve(allowed_names, p["recipes"], f"{entry}.slots.{slot}", groups)
        steps = []
        for j, step in enumerate(_need(spec, "steps", p["recipes"], entry, list)):
            where = f"{entry}.steps[{j}]"
            if not (isinstance(step, list) and len(step) == 2 and all(isinstance(s, str) for s in step)):
                raise OntologyError(p["recipes"], where, f"must be [action, object], got {step!r}")
            action, target = step
            if action not in actions:
                raise OntologyError(p["recipes"], where, f"unknown action {action!r}")
            candidates = slots[target] if target in slots else (target,)
            if target not in slots and target not in symbols:
                raise OntologyError(p["recipes"], where, f"unknown symbol or slot {target!r}")
            bad = [c for c in candidates if c not in affordances[action]]
            if bad:
                raise OntologyError(p["recipes"], where, f"{action} is not afforded for {bad}")
            steps.append((action, target))
        if not steps:
            raise OntologyError(p["recipes"], entry, "has no steps")
        recipes[rname] = Recipe(rname, slots, tuple(steps))

    # lexicon
    syn_path = p["synonyms"]
    obj_syn_raw = _need(raw["synonyms"], "objects", syn_path, "objects", dict)
    object_synonyms: dict[str, tuple[str, ...]] = {}
    seen: dict[str, str] = {}
    for sym, forms in obj_syn_raw.items():
        entry = f"objects.{sym}"
        if sym not in symbols:
            raise OntologyError(syn_path, entry, f"unknown object {sym!r}")
        forms_t = _names(forms, syn_path, entry)
        for form in forms_t:
            if form in seen and seen[form] != sym:
                raise OntologyError(syn_path, entry, f"synonym {form!r} already maps to {seen[form]!r}")
            seen[form] = sym
        object_synonyms[sym] = forms_t
    for sym in kinds["fixture"] + kinds["part"] + kinds["movable"]:
        if sym not in object_synonyms:
            raise OntologyError(syn_path, f"objects.{sym}", "missing: every nameable object needs synonyms")
    verbs = {
        k: _names(v, syn_path, f"verbs.{k}")
        for k, v in _need(raw["synonyms"], "verbs", syn_path, "verbs", dict).items()
    }
    vseen: dict[str, str] = {}
    for key, forms in verbs.items():
        for form in forms:
            if form in vseen and vseen[form] != key:
                raise OntologyError(syn_path, f"verbs.{key}", f"verb {form!r} already listed under {vseen[form]!r}")
            vseen[form] = key
    recipe_verbs = {}
    for k, v in _need(raw["synonyms"], "recipe_verbs", syn_path, "recipe_verbs", dict).items():
        if k not in recipes:
            raise OntologyError(syn_path, f"recipe_verbs.{k}", f"unknown recipe {k!r}")
        recipe_verbs[k] = _names(v, syn_path, f"recipe_verbs.{k}")

    attributes = raw["attributes"]
    att_path = p["attributes"]
    colours = _names(_need(attributes, "colours", att_path, "colours", list), att_path, "colours")
    for sym, cols in (attributes.get("object_colours") or {}).items():
        if sym not in symbols:
            raise OntologyError(att_path, f"object_colours.{sym}", f"unknown object {sym!r}")
        for c in _names(cols, att_path, f"object_colours.{sym}"):
            if c not in colours:
                raise OntologyError(att_path, f"object_colours.{sym}", f"colour {c!r} is not in colours")
    _names(_need(attributes, "sizes", att_path, "sizes", list), att_path, "sizes")
    for direction, phrases in _need(attributes, "robot_relative", att_path, "robot_relative", dict).items():
        if direction is not None and direction not in kinds["direction"]:
            raise OntologyError(att_path, f"robot_relative.{direction}", "must be a direction symbol or null")
        _names(phrases, att_path, f"robot_relative.{direction}")
    _names(_need(attributes, "object_relative", att_path, "object_relative", list), att_path, "object_relative")

    asr_raw = _need(raw["asr"], "confusions", p["asr"], "confusions", dict)
    asr = {k: _names(v, p["asr"], f"confusions.{k}") for k, v in asr_raw.items()}
    fillers = _names(_need(raw["asr"], "fillers", p["asr"], "fillers", list), p["asr"], "fillers")

    return Ontology(
        directory=d,
        actions=tuple(actions),
        objects=tuple(objects),
        kinds=kinds,
        groups=groups,
        affordances=affordances,
        recipes=recipes,
        object_synonyms=object_synonyms,
        verbs=verbs,
        recipe_verbs=recipe_verbs,
        attributes=attributes,
        asr_confusions=asr,
        fillers=fillers,
        action_index={a: i for i, a in enumerate(actions)},
        object_index={o: i for i, o in enumerate(objects)},
    )


@functools.lru_cache(maxsize=8)
def default_ontology() -> Ontology:
    """The shipped ontology, loaded once per process."""
    return load_ontology(DEFAULT_DIR)
