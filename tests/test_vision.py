"""Vision: rendered dataset, Mask R-CNN training and resume, Arena/COCO metrics, grounding, bad input.

One tiny dataset (3 scenes, 64 px) per module; metric tests use hand-made masks with known answers.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torchvision.models.detection  # noqa: E402, F401  (before mujoco renders: the other order segfaults here)

from eval.vision_metrics import GroundTruth, arena_metrics, arena_resolve, coco_metrics  # noqa: E402
from runtime.grounding import (  # noqa: E402
    ColourTable,
    Grounder,
    OracleBackend,
    choose_mask,
    detect_colour,
    parse_colour,
    parse_referring,
    resolve_spatial,
)
from train.vision.detection import Detection, VisionInputError  # noqa: E402


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    from train.vision.render_dataset import RenderSettings, render_dataset

    out = tmp_path_factory.mktemp("vision") / "data"
    summary = render_dataset(out, [0, 1, 2], RenderSettings(image_size=64, goto_views=3), progress=False)
    return out, summary


def test_split_is_by_scene_without_leaks(dataset):
    from train.vision.render_dataset import load_index, split_scenes

    root, summary = dataset
    index = load_index(root)
    scenes = [set(v) for v in index["splits"].values()]
    assert sum(len(s) for s in scenes) == 3 and len(set().union(*scenes)) == 3
    for e in index["frames"]:
        assert e["scene"] in index["splits"][e["split"]]
    assert all(summary["frames"][s] > 0 for s in ("train", "val", "test"))
    big = split_scenes(list(range(50)), {"train": 0.8, "val": 0.1, "test": 0.1})
    assert sorted(sum(big.values(), [])) == list(range(50)) and len(big["test"]) == 5


def test_dataset_has_masks_classes_and_handles(dataset):
    from train.vision.render_dataset import load_index, load_split

    root, summary = dataset
    index = load_index(root)
    assert "handle" in index["classes"] and index["handles"]
    assert sum(summary["instances_per_class"]["handle"].values()) > 0
    assert {"start", "look_1", "goto", "wrist_scan", "wrist_front"} <= set(summary["views"])
    # the explorer's wrist camera: one scan and one front view at every goto viewpoint, robot hidden
    assert summary["views"]["wrist_scan"] == summary["views"]["goto"] == summary["views"]["wrist_front"]
    wrist = [e for e in index["frames"] if e["view"].startswith("wrist_")]
    assert all(e["instances"] for e in wrist)
    frames, classes = load_split(root, "train")
    fr = frames[0]
    assert fr.rgb.shape == (64, 64, 3) and fr.instance.shape == (64, 64) and fr.depth.shape == (64, 64)
    for iid, cls in fr.classes.items():
        assert cls in classes and fr.mask_of(iid).sum() >= 4


def _train_cfg(root, tmp_path, **trainer):
    from conftest import THREADS
    from hydra import compose, initialize_config_dir

    import train.vision.config  # noqa: F401
    from sim.stage import CONF_DIR

    overrides = [
        f"data_dir={root}",
        f"out_dir={tmp_path / 'model'}",
        f"runtime_dir={tmp_path / 'runtime'}",
        "model.image_size=64",
        "progress=false",
        "trainer.batch_size=2",
        "trainer.checkpoint_every_steps=1",
        "trainer.log_every_steps=1",
        f"trainer.num_threads={THREADS}",
    ] + [f"trainer.{k}={v}" for k, v in trainer.items()]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose("train_vision", overrides=overrides)


def test_training_writes_a_checkpoint_and_resumes(dataset, tmp_path):
    _train_and_package(dataset, tmp_path)


def _train_and_package(dataset, tmp_path):
    import torch

    from train.vision.configuration_maskrcnn import ClassListMismatch
    from train.vision.modeling_maskrcnn import VisionModel
    from train.vision.training import package_vision, train_vision

    root, _ = dataset
    first = train_vision(_train_cfg(root, tmp_path, steps=2, debug_stop_after_steps=1))
    assert first["steps"] == 1 and not first["finished"]
    second = train_vision(_train_cfg(root, tmp_path, steps=2))
    assert second["resumed_from_step"] == 1 and second["steps"] == 2 and second["finished"]
    model_dir = tmp_path / "model"
    assert (model_dir / "model.safetensors").is_file() and (model_dir / "config.json").is_file()
    model = VisionModel.from_pretrained(model_dir)
    dets = model.predict(np.zeros((64, 64, 3), np.uint8))
    assert isinstance(dets, list) and len(dets) == 1
    with pytest.raises(ClassListMismatch, match="classes"):
        VisionModel.from_pretrained(model_dir, class_names=["mug", "cup"])
    with pytest.raises(VisionInputError, match="shape"):
        model.predict(np.zeros((64, 64), np.uint8))
    # a threshold drops boxes before the mask head: the same detections as filtering afterwards
    from train.vision.render_dataset import load_split

    rgb = load_split(root, "train")[0][0].rgb
    every = model.predict(rgb, score_threshold=0.0)[0]
    assert every, "a 2-step model still scores some boxes above 0"
    thr = sorted(d.score for d in every)[len(every) // 2]
    above = model.predict(rgb, score_threshold=thr)[0]
    kept = [d for d in every if d.score >= thr]
    assert [(d.label, round(d.score, 6)) for d in above] == [(d.label, round(d.score, 6)) for d in kept]
    assert all((a.mask == k.mask).mean() > 0.99 for a, k in zip(above, kept, strict=True))
    assert model.net.roi_heads.score_thresh == model.config.eval_score_threshold  # restored
    # a proposal cap: the box and mask heads see at most that many regions, for that call only
    seen: list[int] = []
    hook = model.net.roi_heads.register_forward_pre_hook(lambda _m, a: seen.append(len(a[1][0])))
    model.predict(rgb, score_threshold=0.0, proposals=5)
    model.predict(rgb, score_threshold=0.0)
    hook.remove()
    assert seen[0] <= 5 < seen[1], seen
    with pytest.raises(ValueError, match="positive"):
        model.predict(rgb, proposals=0)
    rt = package_vision(model_dir, tmp_path / "runtime")
    assert (rt / "manifest.json").is_file() and (rt / "model.safetensors").is_file()
    # half precision on disk (weights kept in a repository): half the bytes, loaded as float32,
    # detecting the same things at the same scores to half precision
    small = package_vision(model_dir, tmp_path / "runtime16", dtype="float16")
    assert (small / "model.safetensors").stat().st_size < 0.6 * (rt / "model.safetensors").stat().st_size
    reloaded = VisionModel.from_pretrained(small)
    assert all(p.dtype == torch.float32 for p in reloaded.parameters())
    ref, got = model.predict(rgb, score_threshold=0.0)[0], reloaded.predict(rgb, score_threshold=0.0)[0]
    best = [{d.label: d.score for d in sorted(ds, key=lambda d: d.score)} for ds in (ref, got)]
    labels = sorted(set(best[0]) | set(best[1]))
    assert labels and np.allclose([best[0].get(k, 0) for k in labels], [best[1].get(k, 0) for k in labels], atol=1e-2)
    with pytest.raises(ValueError, match="float16"):
        package_vision(model_dir, tmp_path / "runtime8", dtype="int8")
    assert not (tmp_path / "runtime8").exists()
    return rt


def test_training_can_start_from_an_earlier_checkpoint(dataset, tmp_path):
    """init_from: the weights of an earlier run (fine-tuning on new data); a mismatch is a clear error."""
    import torch

    from sim.stage import StageError
    from train.vision.modeling_maskrcnn import VisionModel
    from train.vision.training import train_vision

    root, _ = dataset
    train_vision(_train_cfg(root, tmp_path / "a", steps=1))
    earlier = dict(VisionModel.from_pretrained(tmp_path / "a" / "model").named_parameters())
    cfg = _train_cfg(root, tmp_path / "b", steps=1, lr=0.0)
    cfg.init_from, cfg.seed = str(tmp_path / "a" / "model"), 1  # another seed: a fresh init would differ
    train_vision(cfg)
    later = dict(VisionModel.from_pretrained(tmp_path / "b" / "model").named_parameters())
    # lr 0: exactly the earlier weights (batch-norm running statistics, buffers, do move in a step)
    assert earlier.keys() == later.keys() and all(torch.equal(earlier[k], later[k]) for k in earlier)
    with pytest.raises(StageError, match="holds a run with other settings"):  # resuming it with other settings
        train_vision(_train_cfg(root, tmp_path / "a", steps=3))
    cfg = _train_cfg(root, tmp_path / "c", steps=1)
    cfg.init_from = str(tmp_path / "nothing")
    with pytest.raises(StageError, match="has no model.safetensors"):
        train_vision(cfg)


def test_vision_weights_go_into_the_runtime_bundle(dataset, tmp_path, tiny_bundle):
    import shutil

    from train.bundle import BundleError, add_vision, load_bundle, verify_bundle

    rt = _train_and_package(dataset, tmp_path)
    bundle = shutil.copytree(tiny_bundle, tmp_path / "bundle")
    assert load_bundle(bundle, load_encoder=False).vision_dir is None
    add_vision(bundle, rt)
    files = verify_bundle(bundle)["files"]
    assert "vision/model.safetensors" in files and "predictor/model.safetensors" in files
    loaded = load_bundle(bundle, load_encoder=False)
    assert loaded.vision_dir == bundle / "vision"
    (bundle / "vision" / "model.safetensors").write_bytes(b"damaged")
    with pytest.raises(BundleError, match="corrupt"):
        verify_bundle(bundle)
    with pytest.raises(BundleError, match="beast-train-vision"):
        add_vision(tiny_bundle, tmp_path / "nothing")


# -- metrics on hand-made masks ---------------------------------------------------------------------
def _counter_apple():
    """A 20x20 counter (instance 0) with a 2x2 apple (instance 1) on it."""
    inst = np.zeros((20, 20), np.int32)
    inst[9:11, 9:11] = 1
    gt = GroundTruth(inst, ["counter", "apple"], {"counter": "counter", "apple": "apple"})
    counter, apple = inst == 0, inst == 1
    hit = np.zeros((20, 20), bool)
    hit[8:13, 8:12] = True  # 20 px: the apple and 16 px of counter around it
    return gt, counter, apple, hit


def test_arena_policy_and_confusion_on_hand_made_masks():
    gt, counter, apple, hit = _counter_apple()
    assert arena_resolve(hit, gt)[0] == "apple"  # the artefact: IoU 4/20 with the apple, 16/396 with the counter
    preds = [[Detection("counter", 0.9, counter), Detection("counter", 0.8, hit), Detection("apple", 0.9, apple)]]
    m = arena_metrics(preds, [gt], ["counter", "apple"], score_threshold=0.5)
    assert m["precision"] == {"counter": 0.5, "apple": 1.0}
    assert m["recall"] == {"counter": 1.0, "apple": 1.0}
    assert m["arena_mAP"] == pytest.approx(0.75) and m["arena_mAR"] == pytest.approx(1.0)
    conf = m["confusion"]
    assert conf["cols"] == ["counter", "apple", "none"]
    assert conf["counts"] == [[1, 1, 0], [0, 1, 0]]
    assert conf["normalised"][0] == [0.5, 0.5, 0.0]
    assert m["artefact"]["count"] == 1
    low = arena_metrics([[Detection("apple", 0.3, apple)]], [gt], ["counter", "apple"], score_threshold=0.5)
    assert low["predictions"] == 0 and low["arena_mAP"] == 0.0  # below the operating point: not acted on


def test_threshold_sweep_trades_precision_for_recall():
    """At a low threshold the low-confidence wrong counter mask counts; above it only the right ones."""
    from eval.vision_metrics import threshold_sweep

    gt, counter, apple, hit = _counter_apple()
    preds = [[Detection("counter", 0.9, counter), Detection("counter", 0.4, hit), Detection("apple", 0.6, apple)]]
    sweep = threshold_sweep(preds, [gt], ["counter", "apple"], [0.3, 0.5, 0.7])
    assert [r["arena_mAP"] for r in sweep] == [pytest.approx(0.75), pytest.approx(1.0), pytest.approx(0.5)]
    assert [r["arena_mAR"] for r in sweep] == [pytest.approx(1.0), pytest.approx(1.0), pytest.approx(0.5)]


def test_repeat_factor_sampling_favours_frames_with_rare_classes():
    from types import SimpleNamespace

    from train.vision.training import repeat_factors

    frames = [SimpleNamespace(classes={"t": "table"}) for _ in range(9)]
    frames.append(SimpleNamespace(classes={"t": "table", "s": "spoon"}))
    w = repeat_factors(frames, 0.4)
    assert w[:9].tolist() == [1.0] * 9  # table in every frame: f = 1 > t
    assert w[9] == pytest.approx(2.0)  # spoon in 1 of 10 frames: sqrt(0.4 / 0.1)
    assert repeat_factors(frames, 0.0).tolist() == [1.0] * 10


def test_coco_ap_trivial_and_swapped():
    gt, counter, apple, _ = _counter_apple()
    perfect = coco_metrics(
        [[Detection("counter", 0.9, counter), Detection("apple", 0.8, apple)]], [gt], ["counter", "apple"]
    )
    assert perfect["mAP"] == pytest.approx(1.0) and perfect["mAR"] == pytest.approx(1.0)
    assert perfect["per_class_AP"] == {"counter": pytest.approx(1.0), "apple": pytest.approx(1.0)}
    swapped = coco_metrics(
        [[Detection("apple", 0.9, counter), Detection("counter", 0.8, apple)]], [gt], ["counter", "apple"]
    )
    assert swapped["mAP"] == 0.0 and swapped["mAR"] == 0.0
    half = np.zeros_like(apple)
    half[9:11, 9] = True  # IoU 0.5 with the apple: a hit at 0.50 only
    partial = coco_metrics([[Detection("apple", 0.9, half)]], [gt], ["counter", "apple"])
    assert partial["per_class_AP50"]["apple"] == pytest.approx(1.0)
    assert partial["per_class_AP"]["apple"] == pytest.approx(0.1)
    assert partial["per_class_AP"]["counter"] == 0.0  # ground truth, no prediction


# -- grounding -----------------------------------------------------------------------------------------
def test_colour_detection_on_rendered_objects_of_known_colour():
    from sim.scene import SceneSpec
    from sim.world import World

    spec = SceneSpec.from_dict(
        {
            "fixtures": {"table": {"slot": 1, "colour": "brown"}},
            "objects": [
                {"id": "bowl", "on": "table", "colour": "blue"},
                {"id": "plate", "on": "table", "colour": "green"},
                {"id": "mug", "on": "table", "colour": "red"},
                {"id": "tape", "on": "table", "colour": "yellow"},
            ],
        }
    )
    world = World(spec, camera_size=96)
    world.execute([("goto", "table")])
    obs = world.observe(size=96)
    table = ColourTable.load()
    checked = []
    for oid, colour in {"bowl": "blue", "plate": "green", "mug": "red", "tape": "yellow", "table": "brown"}.items():
        if oid in obs.visible and obs.mask_of(oid).sum() >= 15:
            assert detect_colour(obs.rgb, obs.mask_of(oid), table) == colour, oid
            checked.append((oid, colour))
    assert len(checked) >= 3
    oid, colour = checked[0]
    dets = OracleBackend().detect(obs)
    pick = Grounder(OracleBackend()).ground(obs, oid, f"pick up the {colour} {oid}", detections=dets)
    assert pick.found and pick.detection.instance == oid and pick.colour == colour
    other = "pink"
    none = Grounder(OracleBackend()).ground(obs, oid, f"pick up the {other} {oid}", detections=dets)
    assert not none.found and f"{other} {oid}" in none.reason


def _synthetic_scene():
    """Three mugs (left near, middle far, right mid) and a plate under the right one; depth per mask."""
    h = w = 40
    depth = np.full((h, w), 3.0, np.float32)
    masks = {}
    for name, (r0, c0, d) in {"a": (20, 2, 1.0), "b": (10, 17, 2.5), "c": (18, 30, 1.8)}.items():
        m = np.zeros((h, w), bool)
        m[r0 : r0 + 6, c0 : c0 + 6] = True
        masks[name], depth[m] = m, d
    plate = np.zeros((h, w), bool)
    plate[23:27, 27:39] = True
    dets = [Detection("mug", 0.9, masks[k], k) for k in "abc"] + [Detection("plate", 0.9, plate, "plate")]
    return dets, depth


def test_colour_of_shaded_surfaces():
    """A white cabinet mostly in shade is white (its lit faces say so); a lit gray one stays gray;
    a dark brown shelf is brown, not black (it is still saturated)."""
    import cv2

    table = ColourTable.load()

    def patch(*hsv_fractions):
        rows = [np.tile(np.array(hsv, np.uint8), (round(100 * f), 1)) for hsv, f in hsv_fractions]
        hsv = np.concatenate(rows)[:100].reshape(10, 10, 3)
        return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB), np.ones((10, 10), bool)

    assert detect_colour(*patch(((0, 0, 100), 0.7), ((0, 0, 240), 0.3)), table) == "white"
    assert detect_colour(*patch(((0, 0, 100), 0.7), ((0, 0, 160), 0.3)), table) == "gray"
    assert detect_colour(*patch(((0, 0, 20), 1.0)), table) == "black"
    assert detect_colour(*patch(((15, 187, 45), 1.0)), table) == "brown"


def test_referring_expressions_on_a_synthetic_scene():
    dets, depth = _synthetic_scene()
    mugs = [d for d in dets if d.label == "mug"]

    def pick(text):
        return resolve_spatial(mugs, parse_referring(text), dets, depth).instance

    assert pick("the mug furthest from you") == "b"
    assert pick("the closest mug") == "a"
    assert pick("the left cup") == "a"
    assert pick("grab the mug on the right") == "c"
    assert parse_referring("the one on the plate").anchor == "plate"
    assert pick("the one on the plate") == "c"
    assert parse_referring("put it in the trash can") == parse_referring("the mug in the trash_can")
    assert parse_colour("Pick up the GREY mug", ColourTable.load().names) == "gray"
    assert choose_mask(dets, "mug", 0.5).area == 36  # all equal: the first largest
    assert choose_mask(dets, "mug", 0.95) is None  # below the confidence threshold


def test_grounder_falls_back_to_the_best_weak_mask_of_the_asked_for_class():
    class Obs:
        rgb = np.zeros((16, 16, 3), np.uint8)

    def box(r0, c0, n):
        m = np.zeros((16, 16), bool)
        m[r0 : r0 + n, c0 : c0 + n] = True
        return m

    small, big, other = box(0, 0, 2), box(4, 4, 6), box(10, 10, 4)
    weak = [Detection("bread", 0.3, small), Detection("bread", 0.27, big), Detection("lemon", 0.6, other)]
    strict = Grounder(OracleBackend())  # the paper's rule: nothing below 0.5
    assert not strict.ground(Obs(), "bread", detections=weak).found
    lenient = Grounder(OracleBackend(), fallback_threshold=0.25)
    res = lenient.ground(Obs(), "bread", detections=weak)
    assert res.detection is weak[0] and res.candidates == [weak[0]] and res.reason.startswith("fallback")
    assert not lenient.ground(Obs(), "bread", detections=[Detection("bread", 0.2, big)]).found  # below both
    confident = [*weak, Detection("bread", 0.9, other)]  # a confident mask: the paper's rule, no fallback
    assert lenient.ground(Obs(), "bread", detections=confident).detection is confident[-1]
    assert Grounder.from_config().fallback_threshold == 0.1  # conf/runtime/vision.yaml


def test_bad_input_gives_clear_errors_or_empty_results():
    gt, counter, _, _ = _counter_apple()
    with pytest.raises(VisionInputError, match="does not match"):
        arena_resolve(np.ones((5, 5), bool), gt)
    with pytest.raises(VisionInputError, match="shape"):
        arena_metrics([[Detection("counter", 0.9, np.ones((3, 3), bool))]], [gt], ["counter"])

    class Obs:
        rgb = np.zeros((0, 0, 3), np.uint8)
        instance = np.zeros((0, 0), np.int32)
        instance_ids: list[str] = []

    with pytest.raises(VisionInputError, match="RGB image"):
        Grounder(OracleBackend()).ground(Obs(), "mug")
    Obs.rgb, Obs.instance = np.zeros((8, 8, 3), np.uint8), np.full((8, 8), -1, np.int32)
    assert OracleBackend().detect(Obs()) == []
    res = Grounder(OracleBackend()).ground(Obs(), "mug", "the mug furthest from you")
    assert not res.found and "no confident mug" in res.reason
    assert detect_colour(np.zeros((8, 8, 3), np.uint8), np.zeros((8, 8), bool)) is None
    empty = arena_metrics([[]], [GroundTruth(np.full((4, 4), -1), [], {})], ["mug"])
    assert empty["arena_mAP"] == 0.0 and empty["predictions"] == 0
    assert coco_metrics([[]], [GroundTruth(np.full((4, 4), -1), [], {})], ["mug"])["mAP"] == 0.0
    # the runtime's proposal cap (conf/runtime/vision.yaml `proposals`) is checked where it is read
    from train.vision.modeling_maskrcnn import proposal_count

    assert proposal_count(None) is None and proposal_count(300) == 300 and proposal_count(300.0) == 300
    for bad in (0, -5, 2.5, "300", True):
        with pytest.raises(ValueError, match="positive whole count"):
            proposal_count(bad)


def test_a_frame_without_instances_gives_empty_targets():
    """Frames where nothing is in view (a wall) are legal training samples: empty boxes and masks."""
    from train.vision.processor_maskrcnn import targets_from_instances

    t = targets_from_instances(np.full((8, 8), -1), [], {}, ["apple"], 4)
    assert t["boxes"].shape == (0, 4) and t["labels"].shape == (0,) and tuple(t["masks"].shape) == (0, 8, 8)


def test_train_vision_refuses_an_unknown_package_dtype(dataset, tmp_path):
    """One line, exit code 2, nothing written (float32 and float16 are the two ways to store weights)."""
    from conftest import ROOT, run_cli

    root, _ = dataset
    out = tmp_path / "model"
    res = run_cli(["-m", "train.vision.cli", f"data_dir={root}", f"out_dir={out}", "package_dtype=int8"], ROOT)
    last = res.stderr.strip().splitlines()[-1]
    assert res.returncode == 2 and last == "beast-train-vision: error: package_dtype=int8: use float32 or float16"
    assert not out.exists() and not (tmp_path / "model_state").exists()
