"""A mission: what the robot must achieve, over named regions, the case's events and free inputs.

Written in a scenario's ``[mission]`` table (docs/scenarios.md) or built in
the API (:func:`build_mission`).  Its atoms:

* **regions** (``[mission.regions]``, name -> box): true while the robot's
  cell is one of the box's cells (the grid's obstacle rule says which);
* **events** (``[mission.events]``): ``{ obstacle = box }`` is true while an
  obstacle of the case (not a static one) blocks a cell of the box;
  ``{ mover = k, box = box }`` while every cell case-4 mover ``k`` (1 for
  the first ``[[case.movers]]`` table) blocks lies in the box;
* **inputs** (``inputs = ["request", ...]``): booleans the environment
  chooses freely at every step (the robot sees them before it moves);
* **flags** (``[mission.flags]``, name -> ``{ set = formula, clear =
  formula }``): memory the mission keeps, ``f = !clear & (f_before | set)``
  at every step (false before the start); inside ``set`` and ``clear`` a
  flag's name reads its value at the step before;
* the built-in atoms ``goal`` and ``start`` (the robot on the world's goal
  or start cell) and ``hit`` (the robot's cell blocked by an obstacle: only
  a kind whose obstacles may move onto the robot makes it true).

Its objective, as patterns (each a guarantee; all conjoined) or formulas:

========================  ================================  ==========================
key                        meaning                           formula
========================  ================================  ==========================
``reach = [a, ...]``        visit each (in any order)         ``F a``
``avoid = [a, ...]``        never be in any                   ``G !a``
``sequence = [a, b, c]``    visit in this order               ``F (a & F (b & F c))``
``patrol = [a, b]``         visit each infinitely often       ``G F a & G F b``
``respond = [{when, visit}]``  after every ``when``, visit     ``G (when -> F visit)``
``persist = [a]``           eventually stay in                ``F G a``
``finite = [a]``            visit only finitely often         ``F G !a``
``ltl = "..."``             any formula of the fragment       (:mod:`cases.missions.ltl`)
``guarantee = [...]``       GR(1) guarantees (formulas)
``assume = [...]``          GR(1) environment assumptions
========================  ================================  ==========================

With assumptions, the mission is the implication "assumptions ->
guarantees" in slugs' strict sense (:mod:`cases.missions.compile`).

>>> from cases import get_world
>>> m = build_mission(get_world("paper-2d"), regions={"a": [[0, 1], [0, 1]], "b": [[9, 10], [7, 8]]},
...                   patrol=["a", "b"])
>>> [str(g) for g in m.guarantees]
['G (F a)', 'G (F b)']
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from abstraction import InputError, check_box
from cases.missions.ltl import Formula, parse_ltl

__all__ = ["Mission", "EventSpec", "FlagSpec", "build_mission", "parse_mission", "BUILTIN_ATOMS", "MissionError",
           "MISSION_KEYS"]

#: Atoms every mission may read.
BUILTIN_ATOMS = ("goal", "start", "hit")
#: The most free inputs a mission may have (2^k valuations are enumerated at every step).
MAX_INPUTS = 12
#: The keys of a ``[mission]`` table.
MISSION_KEYS = frozenset({"regions", "events", "inputs", "flags", "reach", "avoid", "sequence", "patrol", "respond",
                          "persist", "finite", "ltl", "guarantee", "assume"})
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class MissionError(InputError):
    """A mission that is malformed, or that the translation cannot handle exactly; the message names the part."""


@dataclass(frozen=True)
class EventSpec:
    """An environment event atom.

    Attributes
    ----------
    what : {"obstacle", "mover"}
        An obstacle on a cell of the box, or a mover inside the box.
    box : float[ndim, 2]
        The box.
    mover : int
        For ``"mover"``: which one (0-based; the TOML writes it 1-based).
    """

    what: str
    box: np.ndarray = field(repr=False)
    mover: int = -1


@dataclass(frozen=True)
class FlagSpec:
    """A flag the mission keeps: ``f = !clear & (f_before | set)``.

    Attributes
    ----------
    set, clear : Formula
        State formulas (a flag's name inside reads its value at the step before).
    """

    set: Formula
    clear: Formula


@dataclass(frozen=True, eq=False)
class Mission:
    """A mission (module docstring): atoms and the assumption / guarantee formulas.

    Attributes
    ----------
    regions : dict of str to float[ndim, 2]
        Region atoms.
    events : dict of str to EventSpec
        Event atoms.
    inputs : tuple of str
        Free environment inputs.
    flags : dict of str to FlagSpec
        Flags, in the order written.
    guarantees : tuple of Formula
        What the robot must achieve (conjoined).
    assumptions : tuple of Formula
        What the environment is assumed to do (conjoined; empty: nothing).
    text : str
        A one-line summary, for reports.
    """

    regions: dict[str, np.ndarray]
    events: dict[str, EventSpec]
    inputs: tuple[str, ...]
    flags: dict[str, FlagSpec]
    guarantees: tuple[Formula, ...]
    assumptions: tuple[Formula, ...] = ()
    text: str = ""

    @property
    def atom_names(self) -> tuple[str, ...]:
        """Every atom a formula may read: regions, events, inputs, flags, then the built-in ones."""
        return (*self.regions, *self.events, *self.inputs, *self.flags, *BUILTIN_ATOMS)

    def to_json(self) -> dict[str, Any]:
        """The mission as JSON (formulas as text; boxes as lists).

        Returns
        -------
        dict
        """
        return {"regions": {k: v.tolist() for k, v in self.regions.items()},
                "events": {k: ({"obstacle": e.box.tolist()} if e.what == "obstacle" else
                               {"mover": e.mover + 1, "box": e.box.tolist()}) for k, e in self.events.items()},
                "inputs": list(self.inputs),
                "flags": {k: {"set": str(f.set), "clear": str(f.clear)} for k, f in self.flags.items()},
                "assume": [str(a) for a in self.assumptions], "guarantee": [str(g) for g in self.guarantees]}


def _box(value: Any, ndim: int, where: str) -> np.ndarray:
    try:
        return check_box(value, ndim, where)
    except InputError as exc:
        raise MissionError(str(exc)) from None


def _names(value: Any, where: str) -> list[str]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not value or not all(isinstance(v, str) for v in value):
        raise MissionError(f"{where} must be an atom's name or a non-empty list of names, got {value!r}")
    return list(value)


def _formulas(value: Any, where: str) -> list[Formula]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise MissionError(f"{where} must be a formula or a list of formulas (strings), got {value!r}")
    return [parse_ltl(v, f"{where}[{i}]" if len(value) > 1 else where) for i, v in enumerate(value)]


def build_mission(world, *, regions: Mapping[str, Any] | None = None, events: Mapping[str, Any] | None = None,
                  inputs: Sequence[str] = (), flags: Mapping[str, Any] | None = None,
                  reach: Any = None, avoid: Any = None, sequence: Any = None, patrol: Any = None,
                  respond: Any = None, persist: Any = None, finite: Any = None, ltl: Any = None,
                  guarantee: Any = None, assume: Any = None, n_movers: int | None = None,
                  where: str = "mission") -> Mission:
    """Build and validate a mission on ``world`` (module docstring for every key).

    Parameters
    ----------
    world : World
        The world the boxes are checked against.
    regions : mapping of str to box, optional
        Region atoms.
    events : mapping of str to dict, optional
        Event atoms: ``{"obstacle": box}`` or ``{"mover": k, "box": box}`` (k from 1).
    inputs : sequence of str
        Free environment inputs.
    flags : mapping of str to dict, optional
        ``{"set": formula, "clear": formula}`` each (``clear`` defaults to ``"false"``).
    reach, avoid, sequence, patrol, persist, finite : str or list of str, optional
        The patterns over atom names.
    respond : list of dict, optional
        ``{"when": formula, "visit": formula}`` each.
    ltl, guarantee : str or list of str, optional
        Guarantee formulas.
    assume : str or list of str, optional
        Assumption formulas.
    n_movers : int, optional
        The case's movers (checks ``mover = k``).
    where : str
        The prefix of messages.

    Returns
    -------
    Mission

    Raises
    ------
    MissionError
        Naming the field: a bad box or name, an unknown atom, no objective.

    Examples
    --------
    >>> from cases import get_world
    >>> m = build_mission(get_world("paper-2d"), regions={"a": [[0, 1], [0, 1]]}, inputs=["request"],
    ...                   respond=[{"when": "request", "visit": "a"}])
    >>> str(m.guarantees[0])
    'G (request -> (F a))'
    """
    ndim = world.grid.ndim
    seen: dict[str, str] = {}

    def name_ok(name: Any, field_name: str) -> str:
        if not isinstance(name, str) or not _NAME.match(name):
            raise MissionError(f"{field_name}: {name!r} is not a name (letters, digits and _, not starting "
                               "with a digit)")
        if name in ("true", "false", "U") or set(name) <= {"G", "F", "X"}:
            raise MissionError(f"{field_name}: {name!r} is reserved by the formula syntax")
        if name in BUILTIN_ATOMS:
            raise MissionError(f"{field_name}: {name!r} is a built-in atom ({', '.join(BUILTIN_ATOMS)})")
        if name in seen:
            raise MissionError(f"{field_name}: {name!r} is already the name of {seen[name]}")
        seen[name] = field_name
        return name

    def table(value: Any, field_name: str) -> Mapping[str, Any]:
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            raise MissionError(f"{field_name} must be a table, got {value!r}")
        return value

    region_boxes = {name_ok(k, f"{where}.regions.{k}"): _box(v, ndim, f"{where}.regions.{k}")
                    for k, v in table(regions, f"{where}.regions").items()}
    for k, box in region_boxes.items():
        if not world.grid.blocked_by_boxes([box]).any():
            raise MissionError(f"{where}.regions.{k} {box.tolist()} covers no cell of X (it must overlap a cell with "
                               "positive length on every axis)")
    event_specs: dict[str, EventSpec] = {}
    for k, v in table(events, f"{where}.events").items():
        at = f"{where}.events.{k}"
        name_ok(k, at)
        if not isinstance(v, Mapping):
            raise MissionError(f"{at} must be a table: {{ obstacle = box }} or {{ mover = k, box = box }}")
        if set(v) == {"obstacle"}:
            event_specs[k] = EventSpec("obstacle", _box(v["obstacle"], ndim, f"{at}.obstacle"))
        elif set(v) == {"mover", "box"}:
            k_mover = v["mover"]
            if not isinstance(k_mover, int) or isinstance(k_mover, bool) or k_mover < 1:
                raise MissionError(f"{at}.mover must be a mover's number, 1 for the first, got {k_mover!r}")
            if n_movers is not None and k_mover > n_movers:
                raise MissionError(f"{at}.mover is {k_mover}, but the case has {n_movers} mover(s)")
            event_specs[k] = EventSpec("mover", _box(v["box"], ndim, f"{at}.box"), k_mover - 1)
        else:
            raise MissionError(f"{at} must be {{ obstacle = box }} or {{ mover = k, box = box }}, got keys "
                               f"{sorted(v)}")
    if isinstance(inputs, str) or not isinstance(inputs, (list, tuple)):
        raise MissionError(f"{where}.inputs must be a list of names, got {inputs!r}")
    input_names = tuple(name_ok(n, f"{where}.inputs") for n in inputs)
    if len(input_names) > MAX_INPUTS:
        raise MissionError(f"{where}.inputs: {len(input_names)} inputs make {2 ** len(input_names):,} valuations a "
                           f"step; at most {MAX_INPUTS} are taken")
    flag_specs: dict[str, FlagSpec] = {}
    for k, v in table(flags, f"{where}.flags").items():
        at = f"{where}.flags.{k}"
        name_ok(k, at)
        if not isinstance(v, Mapping) or "set" not in v or set(v) - {"set", "clear"}:
            raise MissionError(f"{at} must be {{ set = formula, clear = formula }} (clear is optional)")
        flag_specs[k] = FlagSpec(_formulas(v["set"], f"{at}.set")[0], _formulas(v.get("clear", "false"),
                                                                                  f"{at}.clear")[0])
    guarantees: list[Formula] = []
    summary: list[str] = []
    for name in _names(reach, f"{where}.reach") if reach is not None else []:
        guarantees.append(parse_ltl(f"F {name}", f"{where}.reach"))
    for name in _names(avoid, f"{where}.avoid") if avoid is not None else []:
        guarantees.append(parse_ltl(f"G !{name}", f"{where}.avoid"))
    if sequence is not None:
        names = _names(sequence, f"{where}.sequence")
        text = names[-1]
        for name in reversed(names[:-1]):
            text = f"{name} & F ({text})"
        guarantees.append(parse_ltl(f"F ({text})", f"{where}.sequence"))
    for name in _names(patrol, f"{where}.patrol") if patrol is not None else []:
        guarantees.append(parse_ltl(f"G F {name}", f"{where}.patrol"))
    if respond is not None:
        if isinstance(respond, Mapping):
            respond = [respond]
        if not isinstance(respond, (list, tuple)) or not respond:
            raise MissionError(f"{where}.respond must be a list of {{ when = formula, visit = formula }} tables")
        for i, r in enumerate(respond):
            at = f"{where}.respond[{i}]"
            if not isinstance(r, Mapping) or set(r) != {"when", "visit"}:
                raise MissionError(f"{at} must be {{ when = formula, visit = formula }}")
            when = _formulas(r["when"], f"{at}.when")[0]
            visit = _formulas(r["visit"], f"{at}.visit")[0]
            guarantees.append(Formula("G", (Formula("->", (when, Formula("F", (visit,)))),)))
    for name in _names(persist, f"{where}.persist") if persist is not None else []:
        guarantees.append(parse_ltl(f"F G {name}", f"{where}.persist"))
    for name in _names(finite, f"{where}.finite") if finite is not None else []:
        guarantees.append(parse_ltl(f"F G !{name}", f"{where}.finite"))
    if ltl is not None:
        guarantees.extend(_formulas(ltl, f"{where}.ltl"))
    if guarantee is not None:
        guarantees.extend(_formulas(guarantee, f"{where}.guarantee"))
    assumptions = _formulas(assume, f"{where}.assume") if assume is not None else []
    if not guarantees:
        raise MissionError(f"{where} has no objective: give reach, avoid, sequence, patrol, respond, persist, "
                           "finite, ltl or guarantee")
    known = set(seen) | set(BUILTIN_ATOMS)
    named = [(f"{where}.flags.{k}", f.set) for k, f in flag_specs.items()] + \
            [(f"{where}.flags.{k}", f.clear) for k, f in flag_specs.items()] + \
            [(where, g) for g in guarantees] + [(f"{where}.assume", a) for a in assumptions]
    for at, formula in named:
        unknown = sorted(formula.atoms() - known)
        if unknown:
            raise MissionError(f"{at}: unknown atom {unknown[0]!r} in {str(formula)!r}; the mission's atoms are "
                               f"{', '.join(sorted(known))}")
    for k, f in flag_specs.items():
        for part in (f.set, f.clear):
            if part.is_temporal():
                raise MissionError(f"{where}.flags.{k}: set and clear are state formulas (no G, F, X, U), got "
                                   f"{str(part)!r}")
    summary = [str(g) for g in guarantees]
    text = " & ".join(summary) if not assumptions else \
        f"({' & '.join(str(a) for a in assumptions)}) -> ({' & '.join(summary)})"
    return Mission(region_boxes, event_specs, input_names, flag_specs, tuple(guarantees), tuple(assumptions), text)


def parse_mission(table: Any, world, *, n_movers: int | None = None, source: str = "<toml>") -> Mission:
    """A mission from a scenario's ``[mission]`` table.

    Parameters
    ----------
    table : dict
        The table as ``tomllib`` reads it.
    world : World
        The scenario's world.
    n_movers : int, optional
        The case's movers.
    source : str
        The file, for messages.

    Returns
    -------
    Mission

    Raises
    ------
    MissionError
        Naming the file and the field.

    Examples
    --------
    >>> from cases import get_world
    >>> parse_mission({"regions": {"a": [[0, 1], [0, 1]]}, "reach": "a"}, get_world("paper-2d")).text
    'F a'
    """
    if not isinstance(table, Mapping):
        raise MissionError(f"{source}: [mission] must be a table")
    unknown = sorted(set(table) - MISSION_KEYS)
    if unknown:
        raise MissionError(f"{source}: mission has unknown key(s) {unknown}; expected {sorted(MISSION_KEYS)}")
    try:
        return build_mission(world, n_movers=n_movers, **{k: table[k] for k in table})
    except InputError as exc:
        raise MissionError(f"{source}: {exc}") from None
