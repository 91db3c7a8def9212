"""Physics-fidelity skills over seeded scenes: success, failure modes, wall time, control steps, ratio to fast.

    python benchmarks/bench_physics.py [--scenes 10] [--first-seed 0 | --seeds S ...] [--out RUN.jsonl]
    python benchmarks/bench_physics.py --table RUN_A.jsonl RUN_B.jsonl ...
    python benchmarks/bench_physics.py --table NEW.jsonl ... --against OLD.jsonl ...

``--out``: one JSON line per finished scene (its steps, physics and fast); a scene already in the
file is skipped, so a stopped run resumes, and two runs on disjoint seeds (one per core) are merged
with ``--table``, which prints the same table from the files without simulating anything.
``--against``: the same rates side by side for two runs (two commits) on the seeds both have, and
every step whose status changed between them.

For each seeded scene it runs one episode in which every skill is attempted in a state where it
is possible (the Skill's own preconditions hold): goto a fixture, rotate, move, goto/pickup an
accessible object on a surface, place it on the table or counter, fill/clean/pour when it holds
liquid (mug, cup, bowl), toggle the colour changer's button (after the fuse box lever if the
scene is unpowered), open and close one openable. A step whose setup failed (no object held) is
skipped, not counted. The same action sequence is then replayed in ``fast`` fidelity: a step that fast also
refuses (its precondition fails, e.g. a turn that would hit a fixture) is not a physics failure,
so the table gives the physics success rate over the steps fast succeeded in, and how often both
fidelities returned the same status. Prints Markdown: per skill, attempts, successes, those rates,
mean wall time, mean control steps, fast wall time and the ratio, then the failure modes
(status: message) per skill.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.scene import load_scene_config, override_config  # noqa: E402
from sim.world import World  # noqa: E402

LIQUID = ("mug", "cup", "bowl")  # fill, clean and pour need one of these held


def on_open_surfaces(world: World) -> list[str]:
    """Accessible objects resting on a fixture that is not a container, sorted by name."""
    return [
        o
        for o in sorted(world.active)
        if world.is_accessible(o)
        and (loc := st.location_of(world, o)) is not None
        and loc[1] in world.env.fixtures
        and loc[1] not in st.CONTAINERS
    ]


def episode(world: World, rng: np.random.Generator, log: list) -> None:
    """One attempt of every skill on the physics world; ``log`` gets (action, target, result, steps)."""
    motion = world.skills["goto"].motion

    def run(action: str, target: str) -> bool:
        s0 = motion.steps
        r = world.execute([(action, target)])[0]
        log.append((action, target, r, motion.steps - s0))
        return r.success

    fixtures = sorted(f for f in world.env.fixtures if f not in ("lamp", "fuse_box"))
    run("goto", str(rng.choice(fixtures)))
    run("rotate", str(rng.choice(["left_90", "right_90", "left_45"])))
    run("move", "backward")
    # pickup: an accessible object resting on an open surface
    free = on_open_surfaces(world)
    obj = str(rng.choice(free)) if free else None
    if obj is not None and run("goto", obj) and run("pickup", obj):
        if instance_symbol(obj) in LIQUID and run("goto", "sink"):
            run("fill", "sink")
            run("clean", "sink")
            bowls = [b for b in world.active if instance_symbol(b) == "bowl" and b != obj]
            run("pour", "sink" if not bowls else bowls[0])
        dest = "table" if st.location_of(world, obj) != ("on", "table") else "counter"
        if world.held == obj and run("goto", dest):
            run("place", dest)
    # toggle: power first if needed (opens the fuse box and throws the lever), then a button
    if not st.is_powered(world) and run("goto", "fuse_box") and run("open", "fuse_box"):
        run("toggle", "lever")
    if st.is_powered(world) and run("goto", "color_changer"):
        run("toggle", str(rng.choice(["button_red", "button_green", "button_blue"])))
    box = str(rng.choice([b for b in ("cabinet", "fridge", "microwave", "drawer") if b in world.env.fixtures]))
    if run("goto", box) and run("open", box):
        run("close", box)


def replay_fast(world: World, seed: int, actions: list[tuple[str, str]]) -> list:
    world.reset(seed)
    return [world.execute([a])[0] for a in actions]


def add_overrides(ap: argparse.ArgumentParser, example: str = "physics.control_every=2") -> None:
    """``--set KEY=VALUE ...``: overrides of the scene config (conf/scene/default.yaml)."""
    ap.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE", help=f"scene config overrides ({example})")


def scene_config(ap: argparse.ArgumentParser, args: argparse.Namespace) -> dict:
    """The scene config with ``args.set`` applied; an unknown key is the parser's one-line error."""
    try:
        return override_config(load_scene_config(), args.set)
    except ValueError as e:
        ap.error(str(e))


def scene_record(seed: int, log: list, fast: list) -> dict:
    """One scene's steps as plain data (what ``--out`` writes and ``--table`` reads)."""
    return {
        "seed": seed,
        "steps": [
            {
                "action": a,
                "target": t,
                "status": r.status,
                "message": r.message,
                "seconds": r.seconds,
                "control_steps": n,
                "fast_status": rf.status,
                "fast_seconds": rf.seconds,
            }
            for (a, t, r, n), rf in zip(log, fast, strict=True)
        ],
    }


def read_records(paths: list[str]) -> list[dict]:
    """Scene records from ``--out`` files, one per seed (a seed in two files is an error)."""
    out: dict[int, dict] = {}
    for path in paths:
        for n, line in enumerate(Path(path).read_text().splitlines(), 1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError as e:
                raise SystemExit(f"{path}:{n}: not a scene record ({e}); was the file written by --out?") from e
            if rec["seed"] in out:
                raise SystemExit(f"{path}:{n}: seed {rec['seed']} is in two of the files; pass runs on disjoint seeds")
            out[rec["seed"]] = rec
    return [out[k] for k in sorted(out)]


def print_table(records: list[dict], header: str) -> None:
    tried, ok, secs, steps, fast_secs = Counter(), Counter(), defaultdict(list), defaultdict(list), defaultdict(list)
    possible, ok_possible, same = Counter(), Counter(), Counter()
    modes: dict[str, Counter] = defaultdict(Counter)
    for rec in records:
        for x in rec["steps"]:
            action, success = x["action"], x["status"] == "ActionSuccessful"
            tried[action] += 1
            ok[action] += success
            secs[action].append(x["seconds"])
            steps[action].append(x["control_steps"])
            fast_secs[action].append(x["fast_seconds"])
            same[action] += x["status"] == x["fast_status"]
            if not success:
                modes[action][f"{x['status']}: {x['message'].split('(')[0].strip()}"] += 1
            if x["fast_status"] == "ActionSuccessful":
                possible[action] += 1
                ok_possible[action] += success
    print(header + "\n")
    print(
        "| skill | attempts | success | fast succeeded | physics success where fast did | same status as fast "
        "| wall s (mean) | control steps (mean) | fast wall s | physics / fast |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for action in SKILLS:
        if not tried[action]:
            continue
        ps, fs = float(np.mean(secs[action])), float(np.mean(fast_secs[action])) if fast_secs[action] else float("nan")
        rate = f"{ok_possible[action]}/{possible[action]} ({ok_possible[action] / max(possible[action], 1):.0%})"
        print(
            f"| {action} | {tried[action]} | {ok[action]} | {possible[action]} | {rate} | {same[action]}/{tried[action]} "
            f"| {ps:.2f} | {np.mean(steps[action]):.0f} | {fs:.3f} | {ps / fs:.0f}x |"
        )
    print("\nFailure modes:\n")
    for action, c in modes.items():
        for mode, n in c.most_common():
            print(f"- {action}: {n} x {mode}")


SKILLS = ("goto", "rotate", "move", "pickup", "place", "fill", "clean", "pour", "toggle", "open", "close")


def where_fast_did(records: list[dict]) -> dict[str, tuple[int, int]]:
    """Per skill: (physics successes, steps) over the steps that fast fidelity succeeded in."""
    out: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    for rec in records:
        for x in rec["steps"]:
            if x["fast_status"] == "ActionSuccessful":
                out[x["action"]][0] += x["status"] == "ActionSuccessful"
                out[x["action"]][1] += 1
    return {k: (v[0], v[1]) for k, v in out.items()}


def step_keys(rec: dict) -> dict[tuple[str, str, int], dict]:
    """A scene's steps keyed by (action, target, how many times that pair came before)."""
    seen: Counter = Counter()
    out = {}
    for x in rec["steps"]:
        key = (x["action"], x["target"])
        out[(*key, seen[key])] = x
        seen[key] += 1
    return out


def print_comparison(new: list[dict], old: list[dict], new_name: str, old_name: str) -> None:
    """Physics success where fast succeeded, per skill, for two runs on the seeds both have, and the
    steps (same seed, action and target) whose status changed."""
    old_by = {r["seed"]: r for r in old}
    common = [r["seed"] for r in new if r["seed"] in old_by]
    if not common:
        raise SystemExit(f"no seed is in both {new_name} and {old_name}; compare runs over the same seeds")
    new_c = [r for r in new if r["seed"] in old_by]
    old_c = [old_by[s] for s in common]
    a, b = where_fast_did(new_c), where_fast_did(old_c)
    print(f"Physics success where fast succeeded, {len(common)} scenes in both ({seed_range(new_c)})\n")
    print(f"| skill | {old_name} | {new_name} |")
    print("|---|---|---|")
    for action in SKILLS:
        cells = [
            f"{k}/{n} ({k / max(n, 1):.0%})" if n else "-" for k, n in (b.get(action, (0, 0)), a.get(action, (0, 0)))
        ]
        if any(c != "-" for c in cells):
            print(f"| {action} | {cells[0]} | {cells[1]} |")
    changed = []
    for rec_new, rec_old in zip(new_c, old_c, strict=True):
        before = step_keys(rec_old)
        for key, x in step_keys(rec_new).items():
            y = before.get(key)
            if y is not None and (x["status"] == "ActionSuccessful") != (y["status"] == "ActionSuccessful"):
                changed.append(
                    f"- seed {rec_new['seed']} {key[0]} {key[1]}: {y['status']} ({y['message']}) -> "
                    f"{x['status']} ({x['message']})"
                )
    print(f"\nSteps whose success changed ({len(changed)}):\n")
    print("\n".join(changed) if changed else "(none)")


def seed_range(records: list[dict]) -> str:
    seeds = [r["seed"] for r in records]
    if not seeds:
        return "no scenes"
    contiguous = seeds == list(range(seeds[0], seeds[-1] + 1))
    return f"seeds {seeds[0]}..{seeds[-1]}" if contiguous else f"seeds {', '.join(map(str, seeds))}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument(
        "--seeds", type=int, nargs="+", metavar="SEED", help="run these seeds instead (--scenes, --first-seed ignored)"
    )
    ap.add_argument("--out", help="append one JSON line per scene here; scenes already in it are skipped")
    ap.add_argument("--table", nargs="+", metavar="RUN.jsonl", help="print the table from --out files and exit")
    ap.add_argument(
        "--against",
        nargs="+",
        metavar="OLD.jsonl",
        help="with --table: compare with this run (another commit) on the seeds both have",
    )
    add_overrides(ap)
    args = ap.parse_args()
    if args.against and not args.table:
        ap.error("--against compares with the run given by --table; pass --table NEW.jsonl ... too")
    if args.table:
        missing = [p for p in args.table + (args.against or []) if not Path(p).is_file()]
        if missing:
            ap.error(f"no such run file: {', '.join(missing)}")
        records = read_records(args.table)
        if args.against:
            name = lambda paths: str(Path(paths[0]).parent.name or paths[0])  # noqa: E731
            print_comparison(records, read_records(args.against), name(args.table), name(args.against))
            return
        print_table(
            records,
            f"Physics fidelity, {len(records)} seeded scenes ({seed_range(records)}), from {', '.join(args.table)}",
        )
        return
    cfg = scene_config(ap, args)
    done = {r["seed"]: r for r in read_records([args.out])} if args.out and Path(args.out).is_file() else {}
    wanted = args.seeds or list(range(args.first_seed, args.first_seed + args.scenes))
    seeds = [s for s in wanted if s not in done]
    t0 = time.perf_counter()
    phys = World(wanted[0], fidelity="physics", config=cfg)
    fast = World(wanted[0], fidelity="fast", config=cfg)
    records = [done[s] for s in wanted if s in done]
    for seed in seeds:
        phys.reset(seed)
        log: list = []
        episode(phys, np.random.default_rng(seed), log)
        rec = scene_record(seed, log, replay_fast(fast, seed, [(a, t) for a, t, _, _ in log]))
        records.append(rec)
        if args.out:  # a whole line per scene: a run stopped mid-scene loses only that scene
            with open(args.out, "a") as f:
                f.write(json.dumps(rec) + "\n")
        print(
            f"seed {seed}: {sum(x['status'] == 'ActionSuccessful' for x in rec['steps'])}/{len(log)} ok",
            file=sys.stderr,
            flush=True,
        )
    total = time.perf_counter() - t0
    records.sort(key=lambda r: r["seed"])
    print_table(
        records,
        f"Physics fidelity, {len(records)} seeded scenes ({seed_range(records)}), "
        f"{platform.processor() or platform.machine()}, {total:.0f} s in all"
        + (f" ({len(done)} scenes read from {args.out})" if done else ""),
    )


if __name__ == "__main__":
    main()
