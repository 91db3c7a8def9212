"""The ontology in code matches ONTOLOGY.md, and a malformed one fails with file and entry."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from sim.ontology import DEFAULT_DIR, OntologyError, load_ontology

ACTIONS = [
    "goto",
    "pickup",
    "place",
    "open",
    "close",
    "toggle",
    "pour",
    "fill",
    "clean",
    "rotate",
    "move",
    "look_around",
    "unsure",
]
FIXTURES = [
    "table",
    "counter",
    "shelf",
    "cabinet",
    "drawer",
    "microwave",
    "fridge",
    "sink",
    "time_machine",
    "color_changer",
    "fuse_box",
    "trash_can",
    "lamp",
]
MOVABLE = [
    "mug",
    "cup",
    "bowl",
    "plate",
    "bottle",
    "apple",
    "lemon",
    "banana",
    "bread",
    "can",
    "milk",
    "cereal",
    "tape",
    "spoon",
]


def test_symbols_verbatim():
    o = load_ontology()
    assert list(o.actions) == ACTIONS
    assert list(o.kinds["fixture"]) == FIXTURES
    assert list(o.kinds["movable"]) == MOVABLE
    assert list(o.kinds["part"]) == ["button", "lever"]
    assert {"none", "previous", "left_45", "left_90", "right_45", "right_90", "around", "forward", "backward"} <= set(
        o.objects
    )


def test_affordance_mask_matches_the_spec():
    o = load_ontology()
    m = o.affordance_mask()
    assert m.shape == (13, len(o.objects)) and m.dtype == np.float32
    a, ob = o.action_index, o.object_index

    def ok(action, obj):
        return m[a[action], ob[obj]] == 1

    assert ok("goto", "previous") and ok("goto", "mug") and ok("goto", "lamp") and not ok("goto", "none")
    assert ok("pickup", "none") and not ok("pickup", "table")
    assert ok("place", "plate") and ok("place", "trash_can") and not ok("place", "lamp")
    assert ok("open", "fuse_box") and not ok("open", "sink")
    assert ok("toggle", "sink") and ok("toggle", "lever") and not ok("toggle", "fridge")
    assert ok("pour", "sink") and not ok("pour", "table")  # "pouring a table" is impossible
    assert ok("fill", "sink") and not ok("fill", "none") and not ok("clean", "mug")
    assert ok("rotate", "around") and not ok("rotate", "forward") and ok("move", "backward")
    assert ok("look_around", "none") and ok("unsure", "none") and m[a["unsure"]].sum() == 1
    # every action has at least one target and every row of the mask agrees with is_afforded
    assert (m.sum(axis=1) > 0).all()
    assert int(m.sum()) == len(o.legal_pairs())


def test_recipes_expand_as_specified():
    o = load_ontology()
    assert o.expand("heat", {"X": "bread"}) == [
        ("pickup", "bread"),
        ("goto", "microwave"),
        ("open", "microwave"),
        ("place", "microwave"),
        ("close", "microwave"),
        ("toggle", "microwave"),
    ]
    assert o.expand("bring_from", {"X": "milk", "R": "fridge"}) == [
        ("goto", "fridge"),
        ("open", "fridge"),
        ("pickup", "milk"),
        ("close", "fridge"),
        ("goto", "previous"),
    ]
    # a pronoun with no antecedent keeps none; "goto none" is dropped
    assert o.expand("pour_into", {"X": "none", "Y": "none"}) == [("pickup", "none"), ("pour", "none")]
    assert o.expand("power_on", {}) == [
        ("goto", "fuse_box"),
        ("open", "fuse_box"),
        ("toggle", "lever"),
        ("close", "fuse_box"),
    ]


def _broken(tmp_path: Path, file: str, edit) -> Path:
    d = tmp_path / "onto"
    shutil.copytree(DEFAULT_DIR, d)
    path = d / f"{file}.yaml"
    data = yaml.safe_load(path.read_text())
    edit(data)
    path.write_text(yaml.safe_dump(data))
    return d


@pytest.mark.parametrize(
    "file,edit,entry,problem",
    [
        (
            "recipes",
            lambda d: d["recipes"]["heat"]["steps"].append(["goto", "oven"]),
            "recipes.heat.steps[6]",
            "unknown symbol or slot 'oven'",
        ),
        (
            "recipes",
            lambda d: d["recipes"]["chill"]["steps"].append(["pour", "table"]),
            "recipes.chill.steps[5]",
            "pour is not afforded",
        ),
        (
            "affordances",
            lambda d: d["affordances"]["pickup"].append("spatula"),
            "affordances.pickup",
            "unknown symbol or group 'spatula'",
        ),
        ("synonyms", lambda d: d["objects"]["mug"].append("tumbler"), "objects.mug", "already maps to 'cup'"),
        ("actions", lambda d: d["actions"][0].pop("meaning"), "actions[goto]", "missing field 'meaning'"),
        ("recipes", lambda d: d["recipes"]["fill"].pop("steps"), "recipes.fill", "missing field 'steps'"),
        ("affordances", lambda d: d["affordances"].pop("clean"), "affordances.clean", "missing"),
    ],
)
def test_malformed_ontology_names_file_entry_and_problem(tmp_path, file, edit, entry, problem):
    d = _broken(tmp_path, file, edit)
    with pytest.raises(OntologyError) as err:
        load_ontology(d)
    assert err.value.file.endswith(f"{file}.yaml")
    assert err.value.entry == entry
    assert problem in err.value.problem
    assert str(err.value).count("\n") == 0


def test_missing_file_and_bad_yaml(tmp_path):
    d = tmp_path / "onto"
    shutil.copytree(DEFAULT_DIR, d)
    (d / "objects.yaml").unlink()
    with pytest.raises(OntologyError, match="objects.yaml: \\(file\\): missing"):
        load_ontology(d)
    shutil.copy(DEFAULT_DIR / "objects.yaml", d / "objects.yaml")
    (d / "recipes.yaml").write_text("recipes: [unclosed")
    with pytest.raises(OntologyError, match="not valid YAML"):
        load_ontology(d)


def test_ontology_module_does_not_import_the_simulator():
    import subprocess
    import sys

    code = "import sys, sim.ontology; sys.exit(int(any(m in sys.modules for m in ('robosuite', 'mujoco', 'torch'))))"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
