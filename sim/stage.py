"""Run a Hydra stage with one-line errors.

Every ``beast-*`` stage is a Hydra app (overrides, ``-m`` multirun, launchers). Hydra reports
a bad override as a multi-line message and a bad value inside the task as a traceback; this
runner first composes the configuration the way Hydra will (each value of a sweep in turn)
and checks it, so that a mistyped key, a value of the wrong type or an absurd setting fails
with one line naming the problem, exit code 2, and before Hydra has created any output
directory. Checks that need the composed config are the stage's ``validate`` function;
problems found while working are :class:`StageError`.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from omegaconf import MISSING, DictConfig, OmegaConf

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
# ${beast_conf_dir:} in a config: the shipped conf/ directory, wherever a command runs from
if not OmegaConf.has_resolver("beast_conf_dir"):
    OmegaConf.register_new_resolver("beast_conf_dir", lambda: str(CONF_DIR))

# Hydra flags that take a value, and flags after which no composition should be attempted.
_VALUE_FLAGS = {"--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd", "--experimental-rerun"}
_INFO_FLAGS = {
    "--help",
    "-h",
    "--hydra-help",
    "--version",
    "--cfg",
    "-c",
    "--info",
    "-i",
    "--shell-completion",
    "-sc",
    "--resolve",
    "-p",
    "--package",
}


@dataclass
class Paths:
    """conf/paths/default.yaml: every output location (structured config of the ``paths`` group)."""

    root: str = MISSING
    conf: str = MISSING
    artifacts: str = MISSING
    data: str = MISSING
    reports: str = MISSING
    runtime: str = MISSING


class StageError(Exception):
    """A problem with a stage's input: printed as one line, exit code 2."""


def _one_line(exc: BaseException) -> str:
    """The most useful single line of a Hydra/OmegaConf error."""
    from omegaconf.errors import OmegaConfBaseException

    chain = []
    e: BaseException | None = exc
    while e is not None:
        chain.append(e)
        e = e.__cause__ or e.__context__
    for e in chain:
        if isinstance(e, OmegaConfBaseException) and "$" not in str(e).splitlines()[0]:
            msg = str(e).splitlines()[0]
            key = getattr(e, "full_key", None)
            if "not in struct" in msg or "Key '" in msg and "not" in msg:
                return f"unknown config key {key or msg}: check the spelling (print the config with --cfg job)"
            return f"{key}: {msg}" if key else msg
    lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
    if not lines:
        return exc.__class__.__name__
    if len(lines) > 1 and lines[1].startswith("Available options"):
        options = []
        for ln in lines[2:]:
            if ln.startswith("Config search path"):
                break
            options.append(ln)
        return f"{lines[0]} (available: {', '.join(options)})"
    return lines[0]


def fail(prog: str, message: str, code: int = 2) -> None:
    print(f"{prog}: error: {message}", file=sys.stderr)
    sys.exit(code)


def _override_variants(overrides: list[str]) -> list[list[str]]:
    """Override lists to check: the first value of every sweep, then each other value in turn."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    base: list[str] = []
    sweeps: list[tuple[int, list[str]]] = []
    for ov in parsed:
        if ov.is_sweep_override():
            try:
                values = list(ov.sweep_string_iterator())
            except Exception:  # glob sweeps and the like: let Hydra judge them
                continue
            prefix = ov.get_key_element()
            sweeps.append((len(base), [f"{prefix}={v}" for v in values]))
            base.append(f"{prefix}={values[0]}")
        else:
            base.append(ov.input_line)
    variants = [base]
    for index, options in sweeps:
        for option in options[1:]:
            variant = list(base)
            variant[index] = option
            variants.append(variant)
    return variants


def precheck(config_name: str, args: list[str], validate: Callable[[DictConfig], None] | None) -> None:
    """Compose ``config_name`` with the command-line overrides and validate; raise StageError."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    overrides: list[str] = []
    skip = False
    for arg in args:
        if skip:
            skip = False
            continue
        if arg in _INFO_FLAGS:
            return
        if arg in _VALUE_FLAGS or arg.split("=")[0] in _VALUE_FLAGS:
            skip = "=" not in arg
            if arg.split("=")[0] in {"--config-name", "-cn", "--config-dir", "-cd", "--config-path", "-cp"}:
                return  # another config than ours: Hydra decides
            continue
        if arg.startswith("-"):
            continue
        key = arg.lstrip("+~").split("=")[0]
        if key.startswith("hydra.") or key.startswith("hydra/") or key == "hydra":
            continue
        overrides.append(arg)
    try:
        variants = _override_variants(overrides)
    except Exception as e:
        raise StageError(f"cannot parse the overrides: {_one_line(e)}") from e
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3", job_name=config_name):
            for variant in variants:
                try:
                    cfg = compose(config_name, overrides=variant)
                    OmegaConf.resolve(cfg)
                except Exception as e:
                    raise StageError(_one_line(e)) from e
                if validate is not None:
                    validate(cfg)
    finally:
        GlobalHydra.instance().clear()


def _write_job_metrics(result: object) -> None:
    """The task's metrics as ``metrics.json`` in the Hydra job's output directory (for sweep summaries)."""
    import json

    from hydra.core.hydra_config import HydraConfig

    from sim.files import atomic_write_text

    if not isinstance(result, dict) or not HydraConfig.initialized():
        return
    out = Path(HydraConfig.get().runtime.output_dir)
    atomic_write_text(out / "metrics.json", json.dumps(result, indent=2, sort_keys=True, default=str) + "\n")


def run_stage(
    prog: str,
    config_name: str,
    task: Callable[[DictConfig], object],
    validate: Callable[[DictConfig], None] | None = None,
) -> None:
    """The body of a ``beast-*`` console script."""
    import hydra

    try:
        precheck(config_name, sys.argv[1:], validate)
    except StageError as e:
        fail(prog, str(e))

    @hydra.main(config_path=str(CONF_DIR), config_name=config_name, version_base="1.3")
    def _main(cfg: DictConfig) -> object:
        try:
            if validate is not None:
                validate(cfg)
            result = task(cfg)
            _write_job_metrics(result)
            return result
        except StageError as e:
            fail(prog, str(e))
        except KeyboardInterrupt:
            fail(prog, "interrupted; nothing partial was kept (outputs are written atomically)", 130)

    sys.argv[0] = prog
    _main()
