"""``beast``: the plain command line for people and scripts (DESIGN.md).

    beast parse "heat the bread" "turn left"      one JSON object per line
    beast parse --file instructions.jsonl         lines with "instruction" (or "utterance")
    beast screen "pick up the ball"               ASR-corrected text and a verdict
    beast screen --file utterances.jsonl
    beast explore --seed 3 --out /tmp/explore        RoboEXP: the ACSG (JSON, PNG), frames, metrics
    beast chat | beast demo | beast missions          the BEAST agent (runtime/agent/cli.py)

Bad input (a missing file, a malformed line, no bundle) is one line on stderr and exit 2.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

from sim.files import read_jsonl

DEFAULT_BUNDLE = Path(os.environ.get("BEAST_ARTIFACTS", "artifacts")) / "runtime"


class InputError(Exception):
    """Bad command-line input: one line, exit 2."""


def read_texts(args: argparse.Namespace, key: str) -> list[str]:
    """Texts from the positional arguments or from ``--file`` (JSONL with ``key``)."""
    if args.file and args.text:
        raise InputError("give texts or --file, not both")
    if not args.file:
        if not args.text:
            raise InputError(f"nothing to {args.command}: give one or more texts, or --file F.jsonl")
        return list(args.text)
    path = Path(args.file)
    try:
        rows = read_jsonl(path)
    except FileNotFoundError as e:
        raise InputError(f"--file {e}") from e
    except ValueError as e:
        raise InputError(str(e)) from e
    texts = []
    for i, row in rows:
        value = row.get(key, row.get("instruction", row.get("utterance"))) if isinstance(row, dict) else None
        if not isinstance(value, str):
            raise InputError(f'{path} line {i}: needs a string field "{key}"')
        texts.append(value)
    return texts


def parse_command(args: argparse.Namespace) -> None:
    from train.bundle import BundleError, load_bundle
    from train.predictor.evaluation import predict

    texts = read_texts(args, "instruction")
    try:
        bundle = load_bundle(args.bundle)
    except BundleError as e:
        raise InputError(str(e)) from e
    if args.threads:
        import torch

        torch.set_num_threads(args.threads)
    # text with no word at all cannot name an action: unsure, without running the model
    wordy = [i for i, t in enumerate(texts) if re.search(r"\w", t)]
    parses = predict(
        bundle.model,
        bundle.processor,
        [texts[i] for i in wordy],
        decode=args.decode,
        beam_size=args.beam_size,
        threshold=args.threshold,
    )
    by_index = dict(zip(wordy, parses, strict=True))
    for i, text in enumerate(texts):
        p = by_index.get(i)
        actions = [list(a) for a in p.actions] if p else [["unsure", "none"]]
        print(json.dumps({"instruction": text, "actions": actions, "confidence": round(p.confidence, 6) if p else 0.0}))


def screen_command(args: argparse.Namespace) -> None:
    from runtime.screening import Screener

    texts = read_texts(args, "utterance")
    screener = Screener(use_embeddings=not args.no_embeddings)
    for text in texts:
        print(json.dumps(screener.screen(text).to_json()))


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="beast", description="BEAST: parse and screen instructions")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("parse", help="instructions -> action sequences (JSON lines)")
    p.add_argument("text", nargs="*")
    p.add_argument("--file", help='JSONL file with an "instruction" per line')
    p.add_argument("--bundle", default=str(DEFAULT_BUNDLE), help="runtime bundle directory (default %(default)s)")
    p.add_argument("--decode", choices=["greedy", "beam"], default="greedy")
    p.add_argument("--beam-size", type=int, default=4)
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="confidence below which the parse is `unsure none` (default: the bundle's)",
    )
    p.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    p.set_defaults(func=parse_command)
    s = sub.add_parser("screen", help="utterances -> verdict and ASR-corrected text (JSON lines)")
    s.add_argument("text", nargs="*")
    s.add_argument("--file", help='JSONL file with an "utterance" per line')
    s.add_argument("--no-embeddings", action="store_true", help="word lists only (no encoder)")
    s.set_defaults(func=screen_command)
    sub.add_parser(
        "explore", help="RoboEXP: explore a scene and build its action-conditioned scene graph", add_help=False
    )
    sub.add_parser("chat", help="talk to the BEAST agent in a robosuite kitchen", add_help=False)
    sub.add_parser("demo", help="a scripted session with the agent -> MP4/GIF and a transcript", add_help=False)
    sub.add_parser("missions", help="run a mission suite and report success per type (Table 4)", add_help=False)
    return ap


def main(argv: list[str] | None = None) -> None:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
    os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["explore"]:  # RoboEXP exploration has its own options (beast explore --help)
        from runtime.explore.cli import explore_main

        sys.exit(explore_main(argv[1:]))
    if argv[:1] and argv[0] in ("chat", "demo", "missions"):  # the BEAST agent (beast chat --help)
        from runtime.agent.cli import agent_main

        sys.exit(agent_main(argv[0], argv[1:]))
    args = build_parser().parse_args(argv)
    try:
        if getattr(args, "beam_size", 1) < 1:
            raise InputError("--beam-size must be at least 1")
        if getattr(args, "threshold", None) is not None and not 0 <= args.threshold <= 1:
            raise InputError("--threshold must be between 0 and 1")
        args.func(args)
    except InputError as e:
        print(f"beast {args.command}: error: {e}", file=sys.stderr)
        sys.exit(2)
    except BrokenPipeError:  # `beast parse ... | head`
        sys.exit(0)


if __name__ == "__main__":
    main()
