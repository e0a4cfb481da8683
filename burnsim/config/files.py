"""Finding, reading, overriding and writing experiment files (TOML).

Named experiments live in the repository's ``experiments/`` folder, one TOML
file each; ``BURNSIM_EXPERIMENTS`` may point elsewhere. A config is validated
here, at the edge; errors carry the file, the dotted field path, the value
given and what is allowed.
"""

from __future__ import annotations

import hashlib
import json
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import BaseModel, ValidationError

from burnsim.config.experiment import Experiment
from burnsim.errors import BurnsimError, UsageError

DEFAULT_EXPERIMENT = "paper"


def experiments_dir() -> Path:
    """The folder of named experiments: ``$BURNSIM_EXPERIMENTS``, else the repository's
    ``experiments/`` in a source checkout, else the copy installed with the package."""
    env = os.environ.get("BURNSIM_EXPERIMENTS")
    if env:
        return Path(env)
    package = Path(__file__).resolve().parents[1]
    checkout = package.parent / "experiments"
    if checkout.is_dir():
        return checkout
    return package / "_experiments"  # where the wheel puts them


def experiment_names() -> list[str]:
    """Sorted names of the experiments in :func:`experiments_dir`."""
    folder = experiments_dir()
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


@dataclass
class ConfigError(BurnsimError):
    """An experiment that cannot be used; ``problems`` holds one line per error."""

    source: str
    problems: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        return "\n".join(f"{self.source}: {p}" for p in self.problems)


def resolve_path(name_or_path: str | os.PathLike) -> Path:
    """The file of a named experiment, or the path itself when it names a file.

    A bare name (no folder, no ``.toml``) is a named experiment first, so a file or folder
    of that name in the working directory never shadows it (``./name`` reads the file)."""
    text = str(name_or_path)
    path = Path(text)
    as_path = path.suffix == ".toml" or os.sep in text or "/" in text
    if not as_path:
        candidate = experiments_dir() / f"{text}.toml"
        if candidate.is_file():
            return candidate
    if path.is_dir():
        raise ConfigError(text, ["is a directory; give an experiment's TOML file or name"])
    if path.is_file():
        return path
    if as_path:
        raise ConfigError(text, ["no such file"])
    known = ", ".join(experiment_names()) or "(none found)"
    raise ConfigError(text, [f"unknown experiment; known experiments: {known}"])


def read_toml(path: Path) -> dict[str, Any]:
    """The raw table of a TOML file, or a ConfigError saying why it is unreadable."""
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except OSError as exc:
        raise ConfigError(str(path), [f"cannot read file: {exc.strerror}"]) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(str(path), [f"not valid TOML: {exc}"]) from None


def _format_error(error: dict[str, Any], origins: dict[str, str] | None = None) -> str:
    """One line per error: the dotted field, the value, what is allowed, and where the
    value came from when not from the file (``origins``: dotted path -> option)."""
    line = _describe_error(error)
    where = ".".join(str(part) for part in error["loc"])
    for key, origin in (origins or {}).items():
        if where and (where == key or where.startswith(key + ".")):
            return f"{line} (from {origin})"
    return line


def _describe_error(error: dict[str, Any]) -> str:
    where = ".".join(str(part) for part in error["loc"]) or "(experiment)"
    message = error["msg"].removeprefix("Value error, ")
    if error["type"] in ("missing",):
        return f"{where}: required field is missing"
    if error["type"] == "extra_forbidden":
        return f"{where}: unknown field (not allowed here)"
    if not error["loc"]:
        return message
    if error["type"] == "value_error":
        return f"{where}: {message}"
    value = error.get("input")
    shown = json.dumps(value, default=str) if not isinstance(value, dict) else "{...}"
    return f"{where} = {shown}: {message}"


def validate(raw: dict[str, Any], source: str,
             origins: dict[str, str] | None = None) -> Experiment:
    """Validate a raw table into an :class:`Experiment`, or raise ConfigError; an error
    in a field that ``origins`` names says which option gave its value."""
    try:
        return Experiment.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(source, [_format_error(e, origins) for e in exc.errors()]) from None


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``dotted.path=value``; the value is read as TOML, else kept as a string."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError("--set", [f"{text!r}: expected dotted.path=value"])
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    return key.split("."), parsed


def apply_override(raw: dict[str, Any], path: list[str], value: Any) -> None:
    """Set ``raw[path] = value`` in place, creating tables; list items by index."""
    node: Any = raw
    for depth, part in enumerate(path):
        last = depth == len(path) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                dotted = ".".join(path[: depth + 1])
                raise ConfigError("--set", [f"{dotted}: no list item {part} (has {len(node)})"])
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            dotted = ".".join(path[:depth])
            raise ConfigError("--set", [f"{dotted} is a value, not a table"])


def load_raw(name_or_path: str | os.PathLike) -> tuple[dict[str, Any], Path]:
    """The raw table of a named experiment or file, and the file it came from."""
    path = resolve_path(name_or_path)
    return read_toml(path), path


def load_experiment(
    name_or_path: str | os.PathLike,
    overrides: list[str] | None = None,
    *,
    seed: int | None = None,
    steps: int | None = None,
) -> Experiment:
    """Load, override and validate an experiment.

    ``overrides`` are ``dotted.path=value`` strings applied before validation (a
    ``steps`` or ``duration`` among them replaces the file's other one); ``seed`` and
    ``steps`` replace those fields (``steps`` drops ``duration``).
    Relative mask paths are made relative to the experiment file, or to the
    working directory for a path given in ``overrides``.
    """
    if isinstance(overrides, str | bytes) or not (
            overrides is None or all(isinstance(text, str) for text in overrides)):
        raise UsageError(f"overrides = {overrides!r}: must be a list of 'dotted.path=value' "
                         "strings")
    raw, path = load_raw(name_or_path)
    _resolve_mask_paths(raw, path.parent)
    origins: dict[str, str] = {}
    for text in overrides or []:
        dotted, value = parse_override(text)
        apply_override(raw, dotted, value)
        origins[".".join(dotted)] = f"--set {text}"
    # The run's length is one of steps or duration: setting one replaces the file's other.
    for given, other in (("steps", "duration"), ("duration", "steps")):
        if given in origins and other not in origins:
            raw.pop(other, None)
    _resolve_mask_paths(raw, Path.cwd())
    if seed is not None:
        _replace(raw, origins, "--seed", seed, ("seed",))
    if steps is not None:
        _replace(raw, origins, "--steps", steps, ("steps", "duration"))
    return validate(raw, str(path), origins)


def _replace(raw: dict[str, Any], origins: dict[str, str], option: str, value: Any,
             fields: tuple[str, ...]) -> None:
    """``option`` sets ``fields[0]`` to ``value`` and drops the other ``fields``; a
    ``--set`` of any of them as well is an error, not silently overridden."""
    for key in fields:
        if key in origins:
            raise ConfigError(option, [f"{key}: also given with {origins[key]}; "
                                       f"{option} replaces it, give one or the other"])
        raw.pop(key, None)
    raw[fields[0]] = value
    origins[fields[0]] = f"{option} {value}"


def check_inputs(config: Experiment, source: str) -> None:
    """What a run needs besides a valid config: the mask images it reads, and the memory
    it will take on this machine. A ConfigError naming the field for each problem, so
    that ``validate`` refuses what ``run`` would."""
    from burnsim.config.masks import load_mask
    from burnsim.config.resources import memory_problem
    from burnsim.errors import BurnsimError

    cells = config.sheet.cells
    problems = []
    memory = memory_problem(config)
    if memory is not None:
        problems.append(f"{memory[0]}: {memory[1]}")
    for k, mask in enumerate(config.ignition.masks):
        try:
            load_mask(mask.path, cells, cells, mask.threshold)
        except BurnsimError as exc:
            problems.append(f"ignition.masks.{k}.path: {exc}")
    if problems:
        raise ConfigError(source, problems)


def _resolve_mask_paths(raw: dict[str, Any], folder: Path) -> None:
    """Make relative ``ignition.masks[].path`` values relative to ``folder``."""
    ignition = raw.get("ignition")
    masks = ignition.get("masks", []) if isinstance(ignition, dict) else []
    for mask in masks if isinstance(masks, list) else []:
        if isinstance(mask, dict) and isinstance(mask.get("path"), str):
            if not Path(mask["path"]).is_absolute():
                mask["path"] = str((folder / mask["path"]).resolve())


def to_toml(config: Experiment) -> str:
    """The fully resolved config as TOML (every default written out); the fields left
    unset (TOML has no null) follow as comments, each with what unset means."""
    text = tomli_w.dumps(config.model_dump(mode="json", exclude_none=True))
    unset = unset_fields(config)
    if unset:
        text += "\n# Unset (no value), and what that means:\n" + "".join(
            f"#   {path}: {meaning}\n" for path, meaning in unset)
    return text


def unset_fields(model: BaseModel, prefix: str = "") -> list[tuple[str, str]]:
    """(dotted path, description) of every field of ``model`` whose value is None,
    sections and list items included."""
    found = []
    for name, info in type(model).model_fields.items():
        value, path = getattr(model, name), f"{prefix}{name}"
        if value is None:
            found.append((path, info.description or "unset"))
        elif isinstance(value, BaseModel):
            found += unset_fields(value, f"{path}.")
        elif isinstance(value, list):
            for k, item in enumerate(value):
                if isinstance(item, BaseModel):
                    found += unset_fields(item, f"{path}.{k}.")
    return found


def config_json(config: Experiment) -> str:
    """Canonical JSON of the resolved config (sorted keys), the input of its hash."""
    return json.dumps(config.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))


def config_hash(config: Experiment) -> str:
    """SHA-256 of :func:`config_json`, first 16 hex digits."""
    return hashlib.sha256(config_json(config).encode()).hexdigest()[:16]
