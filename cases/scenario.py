"""Worlds and scenarios from TOML files (stdlib ``tomllib``).

Schema (DESIGN.md): a ``[world]`` table with ``bounds``, ``start``, ``goal``
(required), ``h`` (default 0.2), ``obstacles`` and ``name``; an optional
``[case]`` table with ``kind``, ``period``, ``schedule``, ``region``,
``count``, ``max_total`` and ``[[case.movers]]``.  Boxes are per axis
``[lo, hi]`` pairs.  Every error names the field.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from abstraction import InputError
from cases.builtin import WORLDS, get_world, paper_case
from cases.kinds import case_kind_names, get_case_kind
from cases.parameters import build_case_spec
from cases.spec import CaseSpec
from cases.world import World, build_world

__all__ = ["Scenario", "load_scenario", "parse_scenario", "resolve_scenario", "scenario_mission", "load_mission"]

_WORLD_KEYS = {"name", "bounds", "h", "start", "goal", "obstacles", "corner_cutting", "obstacle_rule"}
_CASE_KEYS = {"kind", "period", "schedule", "region", "count", "max_total", "movers"}


@dataclass(frozen=True, eq=False)
class Scenario:
    """A world, (optionally) the case written beside it, and (optionally) a ``[drone]`` table.

    The drone table is kept as written (key -> value): the drone model lives
    in ``otg_games`` (``otg_games.drone.model.DroneParams.from_table`` validates it).
    The ``[mission]`` table is validated on reading and kept as written
    (:func:`scenario_mission` builds it on the world the run uses).
    """

    world: World
    case: CaseSpec | None
    drone: dict[str, Any] | None = None
    mission_table: dict[str, Any] | None = None


def parse_scenario(data: dict[str, Any], source: str = "<toml>") -> Scenario:
    """Build a scenario from parsed TOML data.

    Parameters
    ----------
    data : dict
        ``{"world": {...}, "case": {...}}`` as ``tomllib`` reads it.
    source : str
        Where it came from, for messages.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        Naming the source and the field.

    Examples
    --------
    >>> sc = parse_scenario({"world": {"bounds": [[0, 4], [0, 4]], "h": 0.5,
    ...                                "start": [0.2, 0.2], "goal": [3.8, 3.8]},
    ...                      "case": {"kind": "3", "count": 2}})
    >>> sc.world.grid.shape, sc.case.kind, sc.case.count
    ((4, 4), '3', 2)
    """
    unknown_top = set(data) - {"world", "case", "drone", "mission"}
    if unknown_top:
        raise InputError(f"{source}: unknown table(s) {sorted(unknown_top)}; expected [world], [case], [mission] "
                         f"and [drone] (see {SCHEMA_DOC})")
    if "drone" in data and not isinstance(data["drone"], dict):
        raise InputError(f"{source}: [drone] must be a table")
    if "world" not in data or not isinstance(data["world"], dict):
        raise InputError(f"{source}: missing the [world] table")
    w = data["world"]
    unknown = set(w) - _WORLD_KEYS
    if unknown:
        raise InputError(f"{source}: world has unknown key(s) {sorted(unknown)}; expected {sorted(_WORLD_KEYS)} "
                         f"(see {SCHEMA_DOC})")
    for key in ("bounds", "start", "goal"):
        if key not in w:
            raise InputError(f"{source}: world.{key} is required")
    for key, value in w.items():
        _check_type(value, _WORLD_TYPES[key], f"{source}: world.{key}")
    try:
        world = build_world(
            bounds=w["bounds"], h=w.get("h", 0.2), start=w["start"], goal=w["goal"],
            obstacles=w.get("obstacles", []), name=w.get("name", Path(source).stem),
            corner_cutting=w.get("corner_cutting", False), obstacle_rule=w.get("obstacle_rule", "overlap"),
        )
    except InputError as exc:
        raise InputError(f"{source}: world.{exc}") from None
    case = None
    if "case" in data:
        c = data["case"]
        if not isinstance(c, dict):
            raise InputError(f"{source}: [case] must be a table")
        unknown = set(c) - _CASE_KEYS
        if unknown:
            raise InputError(f"{source}: case has unknown key(s) {sorted(unknown)}; expected {sorted(_CASE_KEYS)} "
                             f"(see {SCHEMA_DOC})")
        if "kind" not in c:
            raise InputError(f"{source}: case.kind is required")
        for key, value in c.items():
            _check_type(value, _CASE_TYPES[key], f"{source}: case.{key}")
        try:
            case = build_case_spec(
                world, c["kind"], period=c.get("period", 1), schedule=c.get("schedule", "constant"),
                region=c.get("region"), count=c.get("count", 3), max_total=c.get("max_total", 12),
                movers=c.get("movers", ()),
            )
        except InputError as exc:
            raise InputError(f"{source}: {exc}") from None
        _check_applies(c, case.kind, source)
    mission_table = None
    if "mission" in data:
        from cases.missions.spec import parse_mission

        parse_mission(data["mission"], world, n_movers=None if case is None else len(case.movers), source=source)
        mission_table = dict(data["mission"])
    return Scenario(world=world, case=case, drone=dict(data["drone"]) if "drone" in data else None,
                    mission_table=mission_table)


def scenario_mission(world_or_toml: str | os.PathLike, world: World, spec: CaseSpec | None):
    """The ``[mission]`` of a scenario file, built on ``world`` (None for a built-in world or a file without one).

    Parameters
    ----------
    world_or_toml : str or os.PathLike
        What :func:`resolve_scenario` was given.
    world : World
        The world the run uses.
    spec : CaseSpec or None
        The case (its movers are the mover events' range).

    Returns
    -------
    Mission or None
    """
    from cases.missions.spec import parse_mission

    name = os.fspath(world_or_toml)
    if name in WORLDS or not Path(name).is_file():
        return None
    table = load_scenario(name).mission_table
    if table is None:
        return None
    return parse_mission(table, world, n_movers=None if spec is None else len(spec.movers), source=name)


def load_mission(path: str | os.PathLike, world: World, spec: CaseSpec | None):
    """A mission from a TOML file holding a ``[mission]`` table (``otg ... --mission FILE``).

    Parameters
    ----------
    path : path-like
        The file: a ``[mission]`` table and nothing else.
    world : World
        The world the mission is written for.
    spec : CaseSpec or None
        The case.

    Returns
    -------
    Mission

    Raises
    ------
    InputError
        When the file cannot be read, has other tables, or the mission is bad.
    """
    from cases.missions.spec import parse_mission

    path = Path(path)
    try:
        data = tomllib.loads(path.read_bytes().decode("utf-8-sig"))
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: malformed TOML: {exc}") from None
    other = sorted(set(data) - {"mission"})
    if other or "mission" not in data:
        raise InputError(f"{path}: a mission file holds one [mission] table" +
                         (f"; it also has {other} (a scenario belongs in WORLD_OR_TOML)" if other else ""))
    return parse_mission(data["mission"], world, n_movers=None if spec is None else len(spec.movers),
                         source=str(path))


#: The type of every key, as the schema (docs/scenarios.md) writes it: "number" is a TOML integer or float
#: (never a string or a boolean), "box" a list of [lo, hi] number pairs, "point" a list of numbers.
_WORLD_TYPES = {"name": "string", "bounds": "box", "h": "number", "start": "point", "goal": "point",
                "obstacles": "boxes", "corner_cutting": "boolean", "obstacle_rule": "string"}
_CASE_TYPES = {"kind": "string", "period": "integer", "schedule": "string", "region": "box", "count": "integer",
               "max_total": "integer", "movers": "movers"}
_MOVER_TYPES = {"box": "box", "region": "box", "step": "point"}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_type(value: Any, shape: str, where: str) -> None:
    """Refuse a value of the wrong TOML type (a number written as a string, a boolean as a coordinate, ...)."""
    def wrong(expected: str) -> InputError:
        got = type(value).__name__ if not isinstance(value, list) else "a list of another shape"
        return InputError(f"{where} must be {expected}, got {value!r} ({got})" if not isinstance(value, list)
                          else f"{where} must be {expected}, got {got}")

    if shape == "string":
        if not isinstance(value, str):
            raise wrong("a string")
    elif shape == "boolean":
        if not isinstance(value, bool):
            raise wrong("true or false")
    elif shape == "integer":
        if not (isinstance(value, int) and not isinstance(value, bool)):
            raise wrong("a whole number")
    elif shape == "number":
        if not _is_number(value):
            raise wrong("a number")
    elif shape == "point":
        if not (isinstance(value, list) and value):
            raise wrong("a list of numbers")
        for i, x in enumerate(value):
            if not _is_number(x):
                raise InputError(f"{where}[{i}] must be a number, got {x!r} ({type(x).__name__})")
    elif shape == "box":
        if not (isinstance(value, list) and value and all(
                isinstance(pair, list) and len(pair) == 2 and all(_is_number(x) for x in pair) for pair in value)):
            raise wrong("a box: one [lo, hi] pair of numbers per axis")
    elif shape == "boxes":
        if not isinstance(value, list):
            raise wrong("a list of boxes")
        for i, box in enumerate(value):
            _check_type(box, "box", f"{where}[{i}]")
    elif shape == "movers":
        if not isinstance(value, list) or not all(isinstance(m, dict) for m in value):
            raise wrong("a list of [[case.movers]] tables")
        for i, mover in enumerate(value):
            for key, item in mover.items():
                if key in _MOVER_TYPES:  # unknown keys are refused by the case's own check, with the expected ones
                    _check_type(item, _MOVER_TYPES[key], f"{where}[{i}].{key}")


_GENERIC_CASE_KEYS = {"kind", "period", "schedule"}
#: Where the schema is written down (every key, type, unit, default, and an example per kind).
SCHEMA_DOC = "docs/scenarios.md in the otg-games repository"


def _check_applies(given: dict, kind: str, source: str, prefix: str = "case.") -> None:
    """Refuse a case parameter the kind does not read (it would be ignored silently)."""
    if kind not in case_kind_names():
        return  # build_case_spec names the unknown kind
    reads = get_case_kind(kind).parameters
    extra = sorted(k for k in given if given[k] is not None and k not in _GENERIC_CASE_KEYS and k not in reads)
    if extra:
        what = ", ".join(sorted(reads)) if reads else "no parameter beyond period and schedule"
        raise InputError(f"{source}: {prefix}{extra[0]} does not apply to {get_case_kind(kind).title} "
                         f"(it reads {what})")


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read a world (and optional case) from a TOML file.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        When the file is missing, is not valid TOML, or a field is wrong.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8-sig"))  # a byte-order mark is accepted
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: malformed TOML: {exc}") from None
    except RecursionError:  # tomllib parses nested arrays and tables recursively
        raise InputError(f"{path}: nested too deeply to be a scenario (arrays or tables thousands of levels "
                         "deep)") from None
    try:
        return parse_scenario(data, source=str(path))
    except RecursionError:
        raise InputError(f"{path}: nested too deeply to be a scenario") from None


def resolve_scenario(world_or_toml: str | os.PathLike, kind: str | None = None, **options: Any
                     ) -> tuple[World, CaseSpec]:
    """A built-in world name or a TOML path, plus the case to run on it.

    ``kind`` overrides the file's case kind (the case table's parameters are
    kept); without either, the case is ``static``.  Built-in worlds take the
    paper's parameters (:func:`cases.paper_case`).

    Parameters
    ----------
    world_or_toml : str or os.PathLike
        A built-in world's name or a TOML scenario's path.
    kind : str, optional
        The case kind (default: the file's, or static).
    **options
        period, schedule, count, max_total: override what the file or the
        paper says (None keeps it); corner_cutting, obstacle_rule: the
        grid's rules (None keeps the file's, or the defaults).

    Returns
    -------
    world : World
    case : CaseSpec

    Raises
    ------
    InputError
        For an unknown world, an unreadable file or a bad field.
    """
    def refuse_inapplicable(run_kind: str) -> None:
        _check_applies({k: v for k, v in options.items() if k in ("count", "max_total")}, run_kind, "options",
                       prefix="")

    rules = {"corner_cutting": options.pop("corner_cutting", None), "obstacle_rule": options.pop("obstacle_rule", None)}
    if not isinstance(world_or_toml, (str, os.PathLike)):
        raise InputError(f"expected a built-in world's name or a TOML file's path, got {world_or_toml!r}")
    world_or_toml = os.fspath(world_or_toml)  # a pathlib.Path names a file as a string does
    if world_or_toml in WORLDS:
        world = get_world(world_or_toml).with_rules(**rules)
        refuse_inapplicable(kind or "static")
        return world, paper_case(kind or "static", world, **options)
    if not world_or_toml.endswith(".toml") and not Path(world_or_toml).exists():
        raise InputError(
            f"unknown world {world_or_toml!r}: not a built-in world ({', '.join(WORLDS)}) nor a TOML file"
        )
    scenario = load_scenario(world_or_toml)
    world = scenario.world.with_rules(**rules)
    base = scenario.case
    if base is not None and world is not scenario.world:  # validated again under the new rules
        base = build_case_spec(world, base.kind, period=base.period, schedule=base.schedule, region=base.region,
                               count=base.count, max_total=base.max_total, movers=base.movers)
    refuse_inapplicable(kind or ("static" if base is None else base.kind))
    if base is None or (kind is not None and kind != base.kind):
        params: dict[str, Any] = {}
        if base is not None:
            params = {"period": base.period, "schedule": base.schedule, "region": base.region,
                      "count": base.count, "max_total": base.max_total, "movers": base.movers}
        params.update({k: v for k, v in options.items() if v is not None})
        return world, build_case_spec(world, kind or "static", **params)
    params = {k: v for k, v in options.items() if v is not None}
    if params:
        return world, build_case_spec(world, base.kind, period=params.get("period", base.period),
                                      schedule=params.get("schedule", base.schedule), region=base.region,
                                      count=params.get("count", base.count),
                                      max_total=params.get("max_total", base.max_total), movers=base.movers)
    return world, base
