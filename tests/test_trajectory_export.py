"""Expert missions, trajectory splits and the LeRobot export (fast fidelity).

One world (one compiled env) per module; the export stage runs in-process on the same cached env.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_DATASETS_OFFLINE", "1")

# lerobot pulls in torch -> triton, whose bundled LLVM segfaults when loaded after Mesa's EGL has
# rendered; importing it at collection time puts it ahead of every render in the session
import lerobot.datasets.lerobot_dataset  # noqa: E402, F401
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from conftest import ROOT, compose_config, run_cli  # noqa: E402

import sim.export_config  # noqa: E402, F401  (registers the structured config)
import sim.state as st  # noqa: E402
from sim.missions import MISSION_TYPES, Goal, Mission, run_expert, sample_mission  # noqa: E402
from sim.ontology import default_ontology  # noqa: E402
from sim.scene import SceneSpec, sample_scene  # noqa: E402
from sim.stage import StageError  # noqa: E402

REPO = "beast-exp/test"
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def world():
    from sim.world import World

    return World(seed=0, camera_size=64)


@pytest.fixture(scope="module")
def episodes(world):
    """One kept expert episode per mission type and seed."""
    out = {}
    for mt in MISSION_TYPES:
        for seed in SEEDS:
            out[mt, seed] = run_expert(world, sample_mission(world, mt, seed))
    return out


def export_cfg(tmp_path, *overrides: str):
    return compose_config(
        "export",
        [f"out_dir={tmp_path / 'ds'}", f"repo_id={REPO}", "camera_size=64", "progress=false", *overrides],
    )


# -- missions -----------------------------------------------------------------------------------
@pytest.mark.parametrize("mission_type", MISSION_TYPES)
def test_expert_succeeds_on_every_mission_type(episodes, mission_type):
    for seed in SEEDS:
        ep = episodes[mission_type, seed]
        assert ep.success, (mission_type, seed, ep.failure, ep.actions)
        assert all(s.status == "ActionSuccessful" for s in ep.steps)
        assert not ep.mission.unmet(ep.predicates_end)
        assert ep.mission.unmet(ep.predicates_start), "the goal must not hold before the expert acts"


def test_expert_restores_power_and_uses_recipes(world):
    m = sample_mission(world, "power_restore", 0)
    assert ("powered",) not in world.predicates()
    ep = run_expert(world, m)
    assert ep.success and ep.actions[0] == ["goto", "fuse_box"]
    assert ep.actions[-2:] == [["toggle", "lever"], ["close", "fuse_box"]]
    heat = next(
        e for s in range(10) if (e := run_expert(world, sample_mission(world, "heat_deliver", s))).success and
        not e.mission.scene.powered
    )  # fmt: skip
    assert heat.actions[0] == ["goto", "fuse_box"] and ["toggle", "lever"] in heat.actions
    assert ["toggle", "microwave"] in heat.actions


def test_sampling_is_deterministic(world):
    a = sample_mission(world, "find_hidden", 5).to_dict()
    b = sample_mission(world, "find_hidden", 5).to_dict()
    assert a == b


_SAMPLE_SCRIPT = """
import json, sys
sys.path.insert(0, sys.argv[1])
from sim.world import World
from sim.missions import run_expert, sample_mission
w = World(seed=0, camera_size=32)
out = []
for seed in (0, 1):
    m = sample_mission(w, "find_hidden", seed)
    out.append([m.to_dict(), run_expert(w, m).actions])
print(json.dumps(out, sort_keys=True))
"""


def test_missions_do_not_depend_on_the_string_hash_seed():
    """Scene 0 nests a lemon under a cup under a cup: which cup "covers" the lemon, and so the mission
    and the expert's plan, once followed the process's set order (hash seeds 2 and 3 differed from 0)."""
    runs = {}
    for hash_seed in ("0", "2", "3"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        p = subprocess.run([sys.executable, "-c", _SAMPLE_SCRIPT, str(ROOT)], env=env, capture_output=True, text=True)
        assert p.returncode == 0, p.stderr[-2000:]
        runs[hash_seed] = p.stdout.strip().splitlines()[-1]
    assert runs["2"] == runs["0"] and runs["3"] == runs["0"]


def test_the_expert_lifts_nested_cups_outermost_first(world):
    """An apple under a cup under a cup: the covering cup is the inner one, and the expert lifts the
    outer, then the inner, then takes the apple (taking the apple first, as a sorted list of what
    the outer cup covers would, fails: "apple is covered by cup")."""
    d = sample_scene(0).to_dict()
    by_id = {o["id"]: o for o in d["objects"]}
    assert by_id["lemon"]["under"] == "cup" and by_id["cup"]["under"] == "cup_2", "scene 0 changed: pick another"
    by_id["lemon"]["id"] = "apple"
    spec = SceneSpec.from_dict(d)
    world.reset(spec)
    assert st.covering_cup(world, "apple") == "cup" and st.covering_cup(world, "cup") == "cup_2"
    m = Mission("find_hidden", 0, spec, goals=[Goal(("on", "apple", "table"))], target="apple", destination="table")
    ep = run_expert(world, m)
    assert ep.success, ep.failure
    assert [s.target for s in ep.steps[:6]] == ["cup_2", "cup_2", "shelf", "cup", "shelf", "apple"]


# -- trajectory rows and splits ------------------------------------------------------------------
@pytest.fixture(scope="module")
def rows(episodes):
    from augment.trajectory import InstructionWriter, episode_rows, load_phrases

    writer = InstructionWriter(default_ontology(), load_phrases())
    return [r for ep in episodes.values() for r in episode_rows(writer, ep)]


def test_trajectory_rows_validate_against_the_ontology(rows):
    onto = default_ontology()
    assert len(rows) == len(MISSION_TYPES) * len(SEEDS) * 3
    for row in rows:
        assert onto.validate_sequence(row["actions"]) is None, row
        assert row["category"] == "trajectory" and row["instruction"].strip() and not row["asr"]
        assert set(row) == {"instruction", "actions", "category", "template", "asr", "meta"}
    styles = {json.loads(r["meta"])["style"] for r in rows}
    assert styles == {"goal", "high_level", "step_by_step"}
    goal = [r["instruction"] for r in rows if json.loads(r["meta"])["style"] == "goal"]
    assert any("should" in g for g in goal)


def test_trajectory_wording_is_not_the_augmentation_templates(rows):
    import yaml

    templates = yaml.safe_load((ROOT / "conf" / "grammar" / "templates.yaml").read_text())
    blob = json.dumps(templates)
    assert all(not r["template"].startswith(tuple(templates)) for r in rows)
    assert "should be warm" not in blob


def test_splits_by_scene_seed_do_not_leak(rows):
    from augment.trajectory import split_rows

    splits = split_rows(rows * 1, val_fraction=0.5)
    seeds = {s: {json.loads(r["meta"])["scene_seed"] for r in rs} for s, rs in splits.items()}
    assert not seeds["trajectory_train"] & seeds["trajectory_val"]
    assert sum(len(v) for v in splits.values()) == len(rows)


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_writing_trajectory_splits_keeps_the_other_splits(rows, tmp_path):
    from datasets import load_from_disk

    from augment.trajectory import split_rows, write_trajectory_splits

    data = tmp_path / "data"
    res = run_cli(["-m", "augment.cli", "experiment=small", f"out_dir={data}", "progress=false"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    before = load_from_disk(str(data / "hf"))
    sizes = {k: v.num_rows for k, v in before.items()}
    firsts = {k: v[0] for k, v in before.items()}
    digests = {p.name: _digest(p) for p in data.glob("*.jsonl")}
    write_trajectory_splits(data, split_rows(rows, 0.3))
    after = load_from_disk(str(data / "hf"))
    assert {k: after[k].num_rows for k in sizes} == sizes
    assert {k: after[k][0] for k in sizes} == firsts
    assert {p: _digest(data / p) for p in digests} == digests
    n = after["trajectory_train"].num_rows + after["trajectory_val"].num_rows
    assert n == len(rows) and after["trajectory_train"].features == after["train"].features
    lines = (data / "trajectory_val.jsonl").read_text().splitlines()
    assert len(lines) == after["trajectory_val"].num_rows
    assert not [p for p in data.iterdir() if p.name.startswith(".")], "no temporary directory left behind"
    write_trajectory_splits(data, split_rows(rows[:6], 0.3))  # a second write replaces, never appends
    assert load_from_disk(str(data / "hf"))["trajectory_train"].num_rows <= 6


# -- LeRobot export ---------------------------------------------------------------------------------
def _record(world, mission_type: str, seed: int):
    from sim.export_lerobot import EpisodeRecorder
    from sim.missions import describe

    rec = EpisodeRecorder(world, 64)
    m = sample_mission(world, mission_type, seed)
    ep = run_expert(world, m, rec)
    assert ep.success
    return rec.take(describe(m), {"mission": mission_type})


def _features(world, use_videos=False):
    from sim.export_lerobot import action_layout, features_for

    return features_for("beast_head", 64, action_layout(world)[0], use_videos)


def test_lerobot_round_trip_keeps_frames_actions_and_tasks(world, tmp_path):
    import torch

    from sim.export_lerobot import LeRobotWriter, decode_depth, load_exported

    recorded = [
        _record(world, "pickup_deliver", 0),
        _record(world, "toggle_device", 1),
        _record(world, "fill_deliver", 2),
    ]
    writer = LeRobotWriter(tmp_path / "ds", REPO, _features(world), fps=5)
    for ep in recorded:
        writer.add(ep)
    writer.close()
    ds = load_exported(tmp_path / "ds", REPO)
    assert ds.num_episodes == 3 and ds.num_frames == sum(len(e.frames) for e in recorded)
    assert list(ds.meta.episodes["length"]) == [len(e.frames) for e in recorded]
    frames = [f for e in recorded for f in e.frames]
    tasks = [e.task for e in recorded for _ in e.frames]
    loader = torch.utils.data.DataLoader(ds, batch_size=5, shuffle=False)
    seen = 0
    for batch in loader:
        for j in range(len(batch["index"])):
            f = frames[seen]
            img = (batch["observation.images.beast_head"][j] * 255).round().to(torch.uint8).permute(1, 2, 0).numpy()
            assert np.array_equal(img, f.rgb)
            assert np.array_equal(decode_depth(batch["observation.depth.beast_head"][j].numpy()), decode_depth(f.depth))
            assert np.allclose(batch["action"][j].numpy(), f.action) and np.allclose(
                batch["observation.state"][j], f.state
            )
            assert batch["task"][j] == tasks[seen]
            assert batch["symbolic.action"][j] == f.symbolic_action and batch["symbolic.status"][j] == f.status
            seen += 1
    assert seen == len(frames)
    assert bool(ds[len(recorded[0].frames) - 1]["next.done"]) and not bool(ds[0]["next.done"])


def test_export_stage_chunks_merge_and_video(world, tmp_path):
    import av

    from sim.export_cli import export
    from sim.export_lerobot import load_exported

    summary = export(export_cfg(tmp_path, "episodes=3", "chunk_episodes=2", "use_videos=true"), world)
    out = tmp_path / "ds"
    assert summary["episodes"] == 3 and not (tmp_path / "ds.parts").exists()
    manifest = json.loads((out / "beast_manifest.json").read_text())["episodes"]
    ds = load_exported(out, REPO)
    assert ds.num_episodes == 3 and list(ds.meta.episodes["length"]) == [e["length"] for e in manifest]
    assert [e["mission"] for e in manifest] == list(MISSION_TYPES[:3])
    assert list(ds.meta.video_keys) == ["observation.images.beast_head"]
    assert ds.hf_dataset[0]["task_index"] == 0 and ds.meta.tasks.index[0] == manifest[0]["task"]
    # lerobot 0.4.4 decodes video through torchcodec or torchvision.io.VideoReader, and neither exists
    # here (torchvision 0.29 dropped VideoReader); decode the files with PyAV to check the frames
    n = 0
    for mp4 in sorted((out / "videos").rglob("*.mp4")):
        with av.open(str(mp4)) as container:
            for frame in container.decode(video=0):
                assert frame.to_ndarray(format="rgb24").shape == (64, 64, 3)
                n += 1
    assert n == sum(e["length"] for e in manifest)


def test_interrupted_export_resumes_without_corrupting_chunks(world, tmp_path, monkeypatch):
    import sim.export_cli as cli
    from sim.export_lerobot import load_exported

    real = cli.record_chunk
    calls = {"n": 0}

    def interrupted(cfg, world, chunk, parts, types, bar):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(cfg, world, chunk, parts, types, bar)

    monkeypatch.setattr(cli, "record_chunk", interrupted)
    cfg = export_cfg(tmp_path, "episodes=2", "chunk_episodes=1")
    with pytest.raises(KeyboardInterrupt):
        cli.export(cfg, world)
    parts = tmp_path / "ds.parts"
    assert (parts / "chunk-000000").is_dir() and not (tmp_path / "ds").exists()
    assert not list(parts.glob(".chunk-*")), "the interrupted chunk's temporary directory is removed"
    load_exported(parts / "chunk-000000", REPO)  # the finished chunk is whole
    monkeypatch.setattr(cli, "record_chunk", real)
    with pytest.raises(StageError, match="resume=true"):
        cli.export(cfg, world)
    summary = cli.export(export_cfg(tmp_path, "episodes=2", "chunk_episodes=1", "resume=true"), world)
    assert summary["episodes_recorded"] == 1 and load_exported(tmp_path / "ds", REPO).num_episodes == 2


def test_sharded_export_merges(world, tmp_path):
    from sim.export_cli import export
    from sim.export_lerobot import load_exported

    for k in (0, 1):
        export(export_cfg(tmp_path, "episodes=2", "chunk_episodes=1", "num_shards=2", f"shard={k}"), world)
    assert not (tmp_path / "ds").exists()
    export(export_cfg(tmp_path, "mode=merge", "episodes=2", "chunk_episodes=1", "num_shards=2"))
    ds = load_exported(tmp_path / "ds", REPO)
    assert ds.num_episodes == 2 and ds.meta.total_tasks >= 1


# -- bad input -------------------------------------------------------------------------------------
def test_existing_out_dir_is_a_one_line_error(tmp_path):
    (tmp_path / "ds").mkdir()
    res = run_cli(["-m", "sim.export_cli", f"out_dir={tmp_path / 'ds'}", "episodes=1"], cwd=tmp_path)
    assert res.returncode == 2
    err = [ln for ln in res.stderr.strip().splitlines() if not ln.startswith("[robosuite")]
    assert len(err) == 1 and "overwrite=true" in err[0], res.stderr


def test_wrong_shape_and_empty_episodes_fail_clearly(world, tmp_path):
    from sim.export_lerobot import ExportError, LeRobotWriter, RecordedEpisode

    ep = _record(world, "toggle_device", 0)
    writer = LeRobotWriter(tmp_path / "ds", REPO, _features(world), fps=5)
    bad = RecordedEpisode(ep.task, [*ep.frames])
    bad.frames[0] = type(ep.frames[0])(**{**ep.frames[0].__dict__, "state": ep.frames[0].state[:11]})
    with pytest.raises(ExportError, match=r"observation.state has shape \(11,\), expected \(12,\)") as e:
        writer.add(bad)
    assert "\n" not in str(e.value)
    with pytest.raises(ExportError, match="no frames"):
        writer.add(RecordedEpisode("do nothing", []))
    writer.add(ep)  # a good episode after the bad ones is still written
    writer.close()
    from sim.export_lerobot import load_exported

    assert load_exported(tmp_path / "ds", REPO).num_episodes == 1


def test_other_format_version_fails_clearly(world, tmp_path):
    from sim.export_lerobot import ExportError, LeRobotWriter, load_exported, merge_datasets

    writer = LeRobotWriter(tmp_path / "ds", REPO, _features(world), fps=5)
    writer.add(_record(world, "power_restore", 0))
    writer.close()
    old = tmp_path / "old"
    shutil.copytree(tmp_path / "ds", old)
    info = json.loads((old / "meta" / "info.json").read_text())
    info["codebase_version"] = "v2.1"
    (old / "meta" / "info.json").write_text(json.dumps(info))
    with pytest.raises(ExportError, match="format v2.1") as e:
        load_exported(old, REPO)
    assert "\n" not in str(e.value)
    with pytest.raises(ExportError, match="v2.1"):
        merge_datasets([tmp_path / "ds", old], tmp_path / "merged", REPO)
    assert not (tmp_path / "merged").exists()
    with pytest.raises(ExportError, match="not a finished LeRobot dataset"):
        load_exported(tmp_path / "nothing", REPO)
