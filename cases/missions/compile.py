"""A mission compiled into a deterministic monitor and the sets of a GR(1) (or co-Büchi / parity) condition.

Every top-level conjunct of the guarantees and assumptions must take one
of these shapes (``p``, ``q``, ``p_i`` are state formulas: atoms and
boolean operators only); anything else is refused with the conjunct and
the part that does not fit, never approximated:

======================  =====================================  ==========================================
shape                    read as                                compiled to
======================  =====================================  ==========================================
``p``                    holds at the start                     an initial condition
``G p``                  always                                 a safety condition, every step
``G psi``, ``X`` in psi  a step rule (``X`` over state          a safety condition on consecutive steps
                         formulas, not nested)                  (the monitor keeps the atoms read now)
``G F p``                infinitely often                       a justice set
``F p``                  eventually                             a "seen" bit; justice: seen
``F (p1 & F (p2 ...))``  in this order                          a counter; justice: counter at the end
``p U q``                ``p`` until ``q``                      a three-state monitor; justice: done
``G (p -> F q)``         respond                                a "pending" bit; justice: not pending
``F G p``                persistence (guarantees only)          a co-Büchi set (the robot's)
======================  =====================================  ==========================================

A formula ``A -> B`` given alone is split: the conjuncts of ``A`` are
assumptions, those of ``B`` guarantees.  Semantics of the implication
(slugs' strict realizability): the robot wins a play on which an
assumption's safety or initial condition fails (from that step on it is
free), or on which some assumption's justice holds only finitely often;
otherwise every guarantee must hold, and a guarantee's safety condition
must not fail before an assumption's does (at the same step, the
environment's failure counts first).  ``F G`` guarantees are solved alone (co-Büchi),
beside ``G F`` guarantees (parity with a counter), or under ``G F``
assumptions (the environment's generalized Büchi condition, as parity), and
all three together (a Streett condition: parity on two nested counters).

The **monitor** is one deterministic automaton, a mixed-radix product of
components, read once per step on the letter of that step (the atoms'
values after the robot's move and the environment's change):

* ``started`` (2): whether a letter was read (initial conditions hold on the first);
* the inputs' valuation (``2^k``): what the environment chose this step
  (kept only when a justice or persistence set reads an input);
* every flag (2 each) and every internal monitor ("seen", "pending", sequence counters, until);
* ``memo`` (``2^r``): the atoms the step rules read at the step before.

:class:`CompiledMission.read` is vectorised over many (state, letter) pairs.

>>> from cases import get_world
>>> from cases.missions.spec import build_mission
>>> m = build_mission(get_world("paper-2d"), regions={"a": [[0, 1], [0, 1]], "b": [[9, 10], [7, 8]]},
...                   sequence=["a", "b"], avoid=["hit"])
>>> c = compile_mission(m)
>>> c.n_states, len(c.guarantee_justice), c.guarantee_safety
(6, 1, ['G !hit'])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cases.missions.ltl import Formula, conjuncts
from cases.missions.spec import Mission, MissionError

__all__ = ["CompiledMission", "compile_mission", "evaluate", "Monitor"]

#: The most states the monitor may have (its state is one int64 and the product multiplies by it).
MAX_MONITOR_STATES = 1 << 40


def evaluate(formula: Formula, atoms: dict[str, np.ndarray], m: int) -> np.ndarray:
    """A state formula's value on ``m`` letters.

    Parameters
    ----------
    formula : Formula
        A formula without temporal operators.
    atoms : dict of str to bool[m]
        Every atom's value.
    m : int
        Letters.

    Returns
    -------
    bool[m]

    Examples
    --------
    >>> from cases.missions.ltl import parse_ltl
    >>> evaluate(parse_ltl("a -> !b"), {"a": np.array([True, True]), "b": np.array([True, False])}, 2).tolist()
    [False, True]
    """
    op = formula.op
    if op == "atom":
        return atoms[formula.name]
    if op == "true":
        return np.ones(m, dtype=bool)
    if op == "false":
        return np.zeros(m, dtype=bool)
    if op == "!":
        return ~evaluate(formula.args[0], atoms, m)
    a = evaluate(formula.args[0], atoms, m)
    b = evaluate(formula.args[1], atoms, m)
    if op == "&":
        return a & b
    if op == "|":
        return a | b
    if op == "->":
        return ~a | b
    if op == "<->":
        return a == b
    raise MissionError(f"{str(formula)!r} is not a state formula")  # a caller's bug: shapes are checked first


@dataclass(frozen=True)
class Monitor:
    """One internal monitor: its kind, formulas and range.

    Attributes
    ----------
    shape : {"seen", "pending", "sequence", "until"}
    parts : tuple of Formula
        seen: (p,); pending: (when, visit); sequence: (p1, ..., pk); until: (p, q).
    size : int
        Its states.
    """

    shape: str
    parts: tuple[Formula, ...]
    size: int

    def step(self, state: np.ndarray, atoms: dict[str, np.ndarray], m: int) -> np.ndarray:
        """The state after one letter.

        Parameters
        ----------
        state : int64[m]
            The state before.
        atoms : dict of str to bool[m]
            The letter.
        m : int
            Letters.

        Returns
        -------
        int64[m]
        """
        v = [evaluate(p, atoms, m) for p in self.parts]
        if self.shape == "seen":
            return (state.astype(bool) | v[0]).astype(np.int64)
        if self.shape == "pending":
            return (~v[1] & (state.astype(bool) | v[0])).astype(np.int64)
        if self.shape == "sequence":
            out = state.copy()
            for k in range(len(v)):  # several steps of the sequence may hold at once
                out = np.where((out == k) & v[k], k + 1, out)
            return out
        # until: 0 waiting, 1 done, 2 failed
        return np.where(state == 0, np.where(v[1], 1, np.where(v[0], 0, 2)), state)

    def accepting(self, state: np.ndarray) -> np.ndarray:
        """bool: the justice set of the monitor's conjunct.

        Parameters
        ----------
        state : int64[m]
            States after a letter.

        Returns
        -------
        bool[m]
        """
        if self.shape == "seen":
            return state == 1
        if self.shape == "pending":
            return state == 0
        if self.shape == "sequence":
            return state == self.size - 1
        return state == 1


@dataclass(eq=False)
class CompiledMission:
    """The monitor and the condition's sets (module docstring).

    Attributes
    ----------
    mission : Mission
    base_atoms : list of str
        The atoms read off the game's vertices (regions, events, built-in).
    inputs : list of str
    flags : list of str
    monitors : list of Monitor
    memo_atoms : list of str
        What the step rules read at the step before.
    assumption_init, guarantee_init : list of Formula
    assumption_now, guarantee_now : list of Formula
        Safety on every letter.
    assumption_next, guarantee_next : list of Formula
        Step rules: ``X`` marks what is read on the new letter.
    assumption_justice, guarantee_justice : list of (str, int or Formula)
        ``("formula", f)`` a state formula, ``("monitor", k)`` monitor ``k`` accepting.
    guarantee_persist : list of Formula
        ``F G p`` guarantees (their conjunction is one co-Büchi condition).
    """

    mission: Mission
    base_atoms: list[str]
    inputs: list[str]
    flags: list[str]
    monitors: list[Monitor] = field(default_factory=list)
    memo_atoms: list[str] = field(default_factory=list)
    assumption_init: list[Formula] = field(default_factory=list)
    guarantee_init: list[Formula] = field(default_factory=list)
    assumption_now: list[Formula] = field(default_factory=list)
    guarantee_now: list[Formula] = field(default_factory=list)
    assumption_next: list[Formula] = field(default_factory=list)
    guarantee_next: list[Formula] = field(default_factory=list)
    assumption_justice: list[tuple[str, object]] = field(default_factory=list)
    guarantee_justice: list[tuple[str, object]] = field(default_factory=list)
    guarantee_persist: list[Formula] = field(default_factory=list)

    # ---------------------------------------------------------------- the state's mixed radix
    @property
    def inputs_kept(self) -> bool:
        """Whether the state keeps the inputs' valuation: only when a justice or persistence set reads an input.

        Safety and the monitors read the inputs while the letter is read;
        keeping a valuation nothing reads later would double the product
        for nothing.
        """
        if not self.inputs:
            return False
        read_later: set[str] = set()
        for how, what in self.assumption_justice + self.guarantee_justice:
            if how == "formula":
                read_later |= what.atoms()
        for f in self.guarantee_persist:
            read_later |= f.atoms()
        return bool(read_later & set(self.inputs))

    @property
    def radix(self) -> list[int]:
        """The range of every component: started, inputs (when kept), flags, monitors, memo."""
        return [2, (1 << len(self.inputs)) if self.inputs_kept else 1, *([2] * len(self.flags)),
                *(mon.size for mon in self.monitors), 1 << len(self.memo_atoms)]

    @property
    def n_states(self) -> int:
        """The monitor's states (the product of the radix)."""
        return math.prod(self.radix)  # exact (a Python int): checked against MAX_MONITOR_STATES before use

    @property
    def guarantee_safety(self) -> list[str]:
        """Every guarantee safety condition, as text."""
        return [f"G {f}" for f in self.guarantee_now] + [f"G ({f})" for f in self.guarantee_next]

    def decode(self, q: np.ndarray) -> list[np.ndarray]:
        """Every component of states ``q``.

        Parameters
        ----------
        q : int64[m]
            States.

        Returns
        -------
        list of int64[m]
        """
        out, rest = [], np.asarray(q, dtype=np.int64)
        for r in self.radix:
            out.append(rest % r)
            rest = rest // r
        return out

    def encode(self, parts: list[np.ndarray]) -> np.ndarray:
        """The states of components (the inverse of :meth:`decode`).

        Parameters
        ----------
        parts : list of int64[m]
            One per component.

        Returns
        -------
        int64[m]
        """
        q = np.zeros_like(np.asarray(parts[0], dtype=np.int64))
        scale = 1
        for part, r in zip(parts, self.radix):
            q = q + np.asarray(part, dtype=np.int64) * scale
            scale *= r
        return q

    @property
    def initial_state(self) -> int:
        """The state before the first letter (nothing read, every flag and monitor at 0)."""
        return 0

    def atoms_of(self, q: np.ndarray, base: np.ndarray) -> dict[str, np.ndarray]:
        """Every atom's value on letters whose state after reading is ``q``.

        Parameters
        ----------
        q : int64[m]
            States after the letter.
        base : bool[m, n_base]
            The base atoms of the letter.

        Returns
        -------
        dict of str to bool[m]
        """
        parts = self.decode(q)
        atoms = {name: base[:, k] for k, name in enumerate(self.base_atoms)}
        if self.inputs_kept:
            for k, name in enumerate(self.inputs):
                atoms[name] = ((parts[1] >> k) & 1).astype(bool)
        for k, name in enumerate(self.flags):
            atoms[name] = parts[2 + k].astype(bool)
        return atoms

    def read(self, q: np.ndarray, base: np.ndarray, inputs: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Read one letter from states ``q``.

        Parameters
        ----------
        q : int64[m]
            The states before.
        base : bool[m, n_base]
            The base atoms of the letter.
        inputs : int64[m], optional
            The inputs' valuation (bit k: input k), when the mission has inputs.

        Returns
        -------
        q : int64[m]
            The states after.
        robot_fails : bool[m]
            A guarantee's initial or safety condition fails on this letter.
        env_fails : bool[m]
            An assumption's does.
        """
        q = np.asarray(q, dtype=np.int64)
        m = q.shape[0]
        parts = self.decode(q)
        started = parts[0].astype(bool)
        nf = len(self.flags)
        prev = {name: base[:, k] for k, name in enumerate(self.base_atoms)}
        valuation = np.zeros(m, dtype=np.int64) if inputs is None else np.asarray(inputs, dtype=np.int64)
        for k, name in enumerate(self.inputs):
            prev[name] = ((valuation >> k) & 1).astype(bool)
        for k, name in enumerate(self.flags):
            prev[name] = parts[2 + k].astype(bool)
        now = dict(prev)
        new_flags = []
        for k, name in enumerate(self.flags):
            spec = self.mission.flags[name]
            value = ~evaluate(spec.clear, prev, m) & (prev[name] | evaluate(spec.set, prev, m))
            new_flags.append(value.astype(np.int64))
            now[name] = value
        new_monitors = [mon.step(parts[2 + nf + k], now, m) for k, mon in enumerate(self.monitors)]
        memo_before = parts[-1]
        memo_now = np.zeros(m, dtype=np.int64)
        for k, name in enumerate(self.memo_atoms):
            memo_now |= now[name].astype(np.int64) << k
        before = dict(now)
        for k, name in enumerate(self.memo_atoms):
            before[name] = ((memo_before >> k) & 1).astype(bool)

        def fails(init, every, step_rules) -> np.ndarray:
            bad = np.zeros(m, dtype=bool)
            for f in init:
                bad |= ~started & ~evaluate(f, now, m)
            for f in every:
                bad |= ~evaluate(f, now, m)
            for f in step_rules:
                bad |= started & ~_evaluate_step(f, before, now, m)
            return bad

        robot = fails(self.guarantee_init, self.guarantee_now, self.guarantee_next)
        env = fails(self.assumption_init, self.assumption_now, self.assumption_next)
        kept = valuation if self.inputs_kept else np.zeros(m, dtype=np.int64)
        q_new = self.encode([np.ones(m, dtype=np.int64), kept, *new_flags, *new_monitors, memo_now])
        return q_new, robot, env

    def read_every_input(self, q: int, base: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Read one letter from state ``q`` under every valuation of the inputs (:meth:`read`, row k: valuation k).

        Parameters
        ----------
        q : int
            The state before.
        base : bool[n_base]
            The letter's base atoms.

        Returns
        -------
        q, robot_fails, env_fails : arrays of length 2^k
        """
        every = np.arange(1 << len(self.inputs), dtype=np.int64)
        return self.read(np.full(every.shape[0], q, dtype=np.int64),
                         np.repeat(np.asarray(base, dtype=bool)[None, :], every.shape[0], axis=0), every)

    def justice(self, side: str, q: np.ndarray, base: np.ndarray) -> list[np.ndarray]:
        """The justice sets of one side on letters (states after reading ``q``, base atoms ``base``).

        Parameters
        ----------
        side : {"assumption", "guarantee"}
            Which side.
        q : int64[m]
            States after the letters.
        base : bool[m, n_base]
            Their base atoms.

        Returns
        -------
        list of bool[m]
        """
        entries = self.assumption_justice if side == "assumption" else self.guarantee_justice
        atoms = self.atoms_of(q, base)
        parts = self.decode(q)
        nf = len(self.flags)
        out = []
        for how, what in entries:
            if how == "formula":
                out.append(evaluate(what, atoms, q.shape[0]))
            else:
                out.append(self.monitors[what].accepting(parts[2 + nf + what]))
        return out

    def persist(self, q: np.ndarray, base: np.ndarray) -> np.ndarray:
        """bool[m]: the letters on which every ``F G p`` guarantee's ``p`` holds.

        Parameters
        ----------
        q : int64[m]
            States after the letters.
        base : bool[m, n_base]
            Their base atoms.

        Returns
        -------
        bool[m]
        """
        atoms = self.atoms_of(q, base)
        ok = np.ones(q.shape[0], dtype=bool)
        for f in self.guarantee_persist:
            ok &= evaluate(f, atoms, q.shape[0])
        return ok


def _evaluate_step(formula: Formula, before: dict[str, np.ndarray], now: dict[str, np.ndarray], m: int
                   ) -> np.ndarray:
    """A step rule: ``X`` subformulas on the new letter, the rest on the one before."""
    if formula.op == "X":
        return evaluate(formula.args[0], now, m)
    if formula.op == "atom":
        return before[formula.name]
    if formula.op in ("true", "false"):
        return evaluate(formula, before, m)
    if formula.op == "!":
        return ~_evaluate_step(formula.args[0], before, now, m)
    a = _evaluate_step(formula.args[0], before, now, m)
    b = _evaluate_step(formula.args[1], before, now, m)
    return {"&": a & b, "|": a | b, "->": ~a | b, "<->": a == b}[formula.op]


def _outside_next_atoms(formula: Formula) -> set[str]:
    if formula.op == "X":
        return set()
    if formula.op == "atom":
        return {formula.name}
    found: set[str] = set()
    for a in formula.args:
        found |= _outside_next_atoms(a)
    return found


def _first_temporal(formula: Formula) -> Formula | None:
    if formula.op in ("G", "F", "X", "U"):
        return formula
    for a in formula.args:
        hit = _first_temporal(a)
        if hit is not None:
            return hit
    return None


def _step_rule_ok(formula: Formula) -> Formula | None:
    """None when ``formula`` is a step rule (``X`` over state formulas only), else the part that is not."""
    if formula.op == "X":
        inner = formula.args[0]
        return None if not inner.is_temporal() else _first_temporal(inner)
    if formula.op in ("G", "F", "U"):
        return formula
    for a in formula.args:
        bad = _step_rule_ok(a)
        if bad is not None:
            return bad
    return None


def _sequence_parts(formula: Formula) -> list[Formula] | None:
    """``F (p1 & F (p2 & ... F pk))`` -> [p1, ..., pk]; None for another shape."""
    if formula.op != "F":
        return None
    body = formula.args[0]
    if not body.is_temporal():
        return [body]
    if body.op == "&":
        left, right = body.args
        for state, rest in ((left, right), (right, left)):
            if not state.is_temporal():
                tail = _sequence_parts(rest)
                if tail is not None:
                    return [state, *tail]
    return None


def compile_mission(mission: Mission) -> CompiledMission:
    """Compile a mission (module docstring for the shapes it takes).

    Parameters
    ----------
    mission : Mission
        The mission.

    Returns
    -------
    CompiledMission

    Raises
    ------
    MissionError
        For a conjunct outside the fragment, naming it and the part that does not fit.

    Examples
    --------
    >>> from cases import get_world
    >>> from cases.missions.spec import build_mission
    >>> m = build_mission(get_world("paper-2d"), regions={"a": [[0, 1], [0, 1]]}, ltl="F G a")
    >>> compile_mission(m).guarantee_persist[0].name
    'a'
    >>> try:
    ...     compile_mission(build_mission(get_world("paper-2d"), regions={"a": [[0, 1], [0, 1]]}, ltl="G F G a"))
    ... except MissionError as exc:
    ...     print(exc)
    mission: cannot translate 'G (F (G a))' exactly: 'G a' inside 'G F' must be a state formula (the fragment: ...
    """
    guarantees = list(mission.guarantees)
    assumptions = list(mission.assumptions)
    if len(guarantees) == 1 and guarantees[0].op == "->" and not assumptions:
        assumptions = conjuncts(guarantees[0].args[0])
        guarantees = conjuncts(guarantees[0].args[1])
    base = [*mission.regions, *mission.events, "goal", "start", "hit"]
    compiled = CompiledMission(mission, base, list(mission.inputs), list(mission.flags))
    memo: set[str] = set()
    for side, formulas in (("assumption", assumptions), ("guarantee", guarantees)):
        for whole in formulas:
            for part in conjuncts(whole):
                _compile_conjunct(compiled, side, part, memo)
    compiled.memo_atoms = sorted(memo)
    if compiled.n_states > MAX_MONITOR_STATES:
        raise MissionError(f"mission: its monitor would have {compiled.n_states:,} states (flags, sequences, "
                           f"responses and step rules multiply); at most {MAX_MONITOR_STATES:,} are taken")
    return compiled


_FRAGMENT = ("the fragment: p, G p, G with X over state formulas, G F p, F p, F (p & F q ...), p U q, "
             "G (p -> F q), F G p; see cases.missions.compile")


def _compile_conjunct(c: CompiledMission, side: str, f: Formula, memo: set[str]) -> None:
    justice = c.assumption_justice if side == "assumption" else c.guarantee_justice

    def refuse(part: Formula, why: str) -> MissionError:
        return MissionError(f"mission: cannot translate {str(f)!r} exactly: {str(part)!r} {why} ({_FRAGMENT})")

    if not f.is_temporal():
        (c.assumption_init if side == "assumption" else c.guarantee_init).append(f)
        return
    if f.op == "G":
        body = f.args[0]
        if not body.is_temporal():
            (c.assumption_now if side == "assumption" else c.guarantee_now).append(body)
            return
        if body.op == "F":
            inner = body.args[0]
            if inner.is_temporal():
                raise refuse(_first_temporal(inner), "inside 'G F' must be a state formula")
            justice.append(("formula", inner))
            return
        if body.op == "->" and body.args[1].op == "F" and not body.args[0].is_temporal():
            visit = body.args[1].args[0]
            if visit.is_temporal():
                raise refuse(_first_temporal(visit), "after 'G (p -> F' must be a state formula")
            c.monitors.append(Monitor("pending", (body.args[0], visit), 2))
            justice.append(("monitor", len(c.monitors) - 1))
            return
        if body.next_depth() > 1:
            raise refuse(body, "nests X (one step ahead at most)")
        bad = _step_rule_ok(body)
        if bad is not None:
            raise refuse(bad, "inside 'G' must be a state formula, 'F p', 'p -> F q' or a step rule with X over "
                              "state formulas")
        memo.update(_outside_next_atoms(body))
        (c.assumption_next if side == "assumption" else c.guarantee_next).append(body)
        return
    if f.op == "F":
        body = f.args[0]
        if body.op == "G":
            inner = body.args[0]
            if inner.is_temporal():
                raise refuse(_first_temporal(inner), "inside 'F G' must be a state formula")
            if side == "assumption":
                raise refuse(f, "is a persistence assumption, which GR(1) does not take (assume 'G F p' instead)")
            c.guarantee_persist.append(inner)
            return
        parts = _sequence_parts(f)
        if parts is None:
            raise refuse(_first_temporal(body), "inside 'F' must be a state formula or 'p & F (...)' (a sequence)")
        if len(parts) == 1:
            c.monitors.append(Monitor("seen", (parts[0],), 2))
        else:
            c.monitors.append(Monitor("sequence", tuple(parts), len(parts) + 1))
        justice.append(("monitor", len(c.monitors) - 1))
        return
    if f.op == "U":
        left, right = f.args
        for part in (left, right):
            if part.is_temporal():
                raise refuse(_first_temporal(part), "on either side of 'U' must be a state formula")
        c.monitors.append(Monitor("until", (left, right), 3))
        justice.append(("monitor", len(c.monitors) - 1))
        return
    raise refuse(_first_temporal(f) if f.op not in ("G", "F", "U", "X") else f,
                 "is not a conjunct the translation takes")
