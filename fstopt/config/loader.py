"""Reading scenario files: safe YAML, ``--set`` overrides, one validation pass."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Mapping

import yaml
from pydantic import ValidationError

from .errors import InputError, format_validation_error
from .scenario import Scenario


def read_yaml(path: str | Path) -> dict:
    """A YAML mapping from ``path``, with errors that name the file and line."""
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", source=path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"not valid YAML{where}: {problem}", source=path) from None
    if data is None:
        raise InputError("the file is empty", source=path)
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of keys at the top level, got {type(data).__name__}", source=path)
    return data


def set_path(data: dict, path: str, value: Any) -> dict:
    """A copy of ``data`` with the dotted ``path`` (``track.fastener.stiffness``) set to ``value``.

    Missing intermediate mappings are created, so a path into a preset becomes an
    override of that preset. List items are addressed by index (``train.cars.0.kind``).
    """
    out = copy.deepcopy(data)
    keys = path.split(".")
    node: Any = out
    for i, key in enumerate(keys[:-1]):
        if isinstance(node, list):
            node = node[_index(key, path, node)]
            continue
        nxt = node.get(key)
        if isinstance(nxt, str) and not isinstance(keys[i + 1], int):
            nxt = {"preset": nxt}  # "track: seed_fst" is short for {preset: seed_fst}
            node[key] = nxt
        if nxt is None:
            nxt = {}
            node[key] = nxt
        if not isinstance(nxt, (dict, list)):
            raise InputError(f"--set {path}: {'.'.join(keys[: i + 1])!r} is a value, not a section")
        node = nxt
    last = keys[-1]
    if isinstance(node, list):
        node[_index(last, path, node)] = value
    else:
        node[last] = value
    return out


def _index(key: str, path: str, items: list) -> int:
    try:
        idx = int(key)
        items[idx]
    except (ValueError, IndexError):
        raise InputError(f"--set {path}: {key!r} is not an index of a list of {len(items)}") from None
    return idx


def parse_set_options(pairs: list[str] | None) -> dict[str, Any]:
    """``["train.speed=140 km/h", "seed=3"]`` -> a mapping; values are read as YAML scalars."""
    out: dict[str, Any] = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise InputError(f"--set expects path=value, got {pair!r}")
        key, raw = pair.split("=", 1)
        try:
            out[key.strip()] = yaml.safe_load(raw)
        except yaml.YAMLError:
            out[key.strip()] = raw
    return out


def scenario_from_dict(
    data: Mapping[str, Any], *, set: Mapping[str, Any] | None = None, source: str | Path | None = None
) -> Scenario:
    """Validate a raw mapping (plus overrides) into a :class:`Scenario`."""
    raw = dict(data)
    for key, value in (set or {}).items():
        raw = set_path(raw, key, value)
    try:
        scenario = Scenario.model_validate(raw)
    except ValidationError as exc:
        raise format_validation_error(exc, Scenario, source=source) from None
    if scenario.compare:
        try:
            scenario.compared()  # refuse a bad comparison before any work starts
        except InputError as exc:
            raise InputError(f"{source}: {exc}" if source else str(exc)) from None
    return scenario


def load_scenario(path: str | Path, set: Mapping[str, Any] | None = None) -> Scenario:
    """Read and validate a scenario file.

    Parameters
    ----------
    path
        YAML scenario file.
    set
        Overrides by dotted path, e.g. ``{"train.speed": "140 km/h"}``.

    Returns
    -------
    Scenario
        Validated, every quantity in SI.
    """
    return scenario_from_dict(read_yaml(path), set=set, source=path)
