"""The distortion schedule as a small automaton over "phases" (steps since the last change).

A planner vertex of an explicit game carries its phase: which period it is
in and how many moves of it are made.  Under a constant period T there is
one period type; under the paper's schedule (T <- T * i) the periods are
T, T, 2T, 6T, 24T, ... so the change index is part of the state.

Two facts keep the automaton finite and small, without changing any value:

* **Long periods are compressed.**  A period of L moves is represented by
  ``min(L, cap)`` phases, its first moves, and the remaining ``L - cap``
  moves (spent waiting) are charged at once when it ends (the
  :attr:`PhaseTable.delay` of its type).  With
  ``cap`` at least the longest walk that can matter (every cell of a
  component can be reached, and every set of cells covered, within ``cap``
  moves), a robot can do in ``cap`` moves whatever it could do in ``L``:
  reach the goal (a distance is below ``cap``), or be anywhere of its
  component at the change, having covered any set of cells it could have
  covered.
* **The tail is merged.**  Once a period is at least ``cap`` long, every
  later one is too (the periods never shrink), so from then on every
  period has the same shape; the automaton keeps one tail type that
  repeats.  Who wins does not depend on the merge.  The merged tail charges
  the first tail period's delay at every tail change, which is below the
  real one for later changes, so a value at or beyond the first tail
  change (:attr:`PhaseTable.tail_change_time`) is only a lower bound;
  every value below it is exact (the plays that realise it never reach a
  tail change).

>>> table = build_phases(1, "paper", cap=8)
>>> table.lengths, table.tail_merged, table.tail_change_time      # 1, 1, 2, 6, then 24 >= 8
((1, 1, 2, 6, 24), True, 34)
>>> build_phases(3, "constant", cap=8).n_phases                    # c = 0, 1, 2; and "settled"
4
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from abstraction.errors import InputError

__all__ = ["PhaseTable", "build_phases", "frozen_after", "free_long_periods", "waiting_long_periods"]


@dataclass(frozen=True, eq=False)
class PhaseTable:
    """The phases of a schedule (see the module docstring).

    Attributes
    ----------
    lengths : tuple of int
        The real length of each period type (the last one repeats).
    kept : tuple of int
        Phases kept per type: ``min(length, cap)``.
    offset : int64[n_types]
        The first phase of each type.
    phase_type, phase_moves : int64[n_phases]
        The type and the moves made so far of each phase (-1 for settled).
    next_phase : int64[n_phases]
        The phase after a move that does not end the period.
    ends_period : bool[n_phases]
        A move from this phase ends its period (the environment changes).
    next_type : int64[n_types]
        The type of the period after each one.
    delay : int64[n_types]
        Moves charged at once when a period of this type ends.
    settled : int
        The one phase of an environment that can no longer change.
    tail_merged : bool
        The last type stands for every later period (the paper's schedule).
    tail_change_time : int or None
        Moves until the first change of the merged tail: values from the
        start below it are exact (None: constant schedule, all exact).
    cap : int
    may_end : bool[n_phases], optional
        A move from this phase may end its period or go on
        (:func:`free_long_periods`: the robot's choice; :func:`waiting_long_periods`:
        the environment's); None: no such phase.
    stay_only : bool[n_phases], optional
        The robot's one move from this phase is standing still
        (:func:`waiting_long_periods`); None: no such phase.
    """

    lengths: tuple[int, ...]
    kept: tuple[int, ...]
    offset: np.ndarray
    phase_type: np.ndarray
    phase_moves: np.ndarray
    next_phase: np.ndarray
    ends_period: np.ndarray
    next_type: np.ndarray
    delay: np.ndarray
    settled: int
    tail_merged: bool
    tail_change_time: int | None
    cap: int
    may_end: np.ndarray | None = None
    stay_only: np.ndarray | None = None

    @property
    def n_phases(self) -> int:
        """Phases, the settled one included."""
        return int(self.phase_type.shape[0])

    @property
    def n_types(self) -> int:
        """Period types."""
        return len(self.lengths)

    def first_phase(self, period_type: int) -> int:
        """The phase at the start of a period of ``period_type``.

        Parameters
        ----------
        period_type : int
            A period type.

        Returns
        -------
        int
        """
        return int(self.offset[period_type])

    def phase_at(self, changes: int, moves_since: int) -> int:
        """The phase after ``changes`` changes and ``moves_since`` moves since the last (-1: in the delay).

        The kept phases are a period's first moves; its remaining moves,
        charged at once, are the delay, which a robot spends waiting in
        place (there is nothing left to do: a walk that matters fits in the
        kept moves).

        Parameters
        ----------
        changes : int
            Environment changes so far.
        moves_since : int
            Agent moves since the last change (or the start).

        Returns
        -------
        int
            A phase, or -1 when the period's kept moves are spent.

        Raises
        ------
        InputError
            When ``moves_since`` is not below the period's length.
        """
        kind = min(int(changes), self.n_types - 1)
        length = self.lengths[kind]
        free = self.may_end is not None and bool(self.may_end[self.offset[kind] + self.kept[kind] - 1])
        if not 0 <= moves_since < length and not (free and moves_since >= 0 and kind == self.n_types - 1):
            raise InputError(f"{moves_since} moves since the last change, but period {changes + 1} has {length}")
        if free:  # a free or waiting phase stands for every later move of the period
            return int(self.offset[kind] + min(moves_since, self.kept[kind] - 1))
        if moves_since >= self.kept[kind]:
            return -1
        return int(self.offset[kind] + moves_since)


def build_phases(period: int, schedule: str, cap: int, *, max_types: int = 64, min_types: int = 0) -> PhaseTable:
    """The phase automaton of ``schedule`` starting at ``period``, compressed at ``cap``.

    Parameters
    ----------
    period : int
        The first T.
    schedule : {"constant", "paper"}
        Fixed T, or T <- T * i.
    cap : int
        The longest walk that can matter (see the module docstring).
    max_types : int
        At most this many period types before the tail (the paper's periods
        pass any cap after a few).
    min_types : int
        At least this many before the tail (the paper's schedule): more
        changes kept apart, for values beyond the first tail change.

    Returns
    -------
    PhaseTable

    Raises
    ------
    InputError
        For a non-positive period or cap, or an unknown schedule.
    """
    if int(period) < 1 or int(cap) < 1:
        raise InputError(f"period and cap must be at least 1, got {period} and {cap}")
    if schedule not in ("constant", "paper"):
        raise InputError(f"schedule must be 'constant' or 'paper', got {schedule!r}")
    period, cap = int(period), int(cap)
    if schedule == "constant":
        lengths = [period]
        merged = False
    else:
        lengths, length, i = [], period, 1
        while (length < cap or len(lengths) < min_types) and len(lengths) < max_types:
            lengths.append(length)
            length *= i
            i += 1
        lengths.append(length)
        merged = True
    kept = [min(length, cap) for length in lengths]
    offset = np.concatenate([[0], np.cumsum(kept)[:-1]]).astype(np.int64)
    n = int(sum(kept))
    phase_type = np.concatenate([np.full(k, j, dtype=np.int64) for j, k in enumerate(kept)] + [[-1]])
    phase_moves = np.concatenate([np.arange(k, dtype=np.int64) for k in kept] + [[-1]])
    last = np.zeros(n + 1, dtype=bool)
    last[offset + np.asarray(kept) - 1] = True
    next_phase = np.where(last, -1, np.arange(n + 1) + 1)
    next_phase[n] = n
    last[n] = False
    next_type = np.minimum(np.arange(len(lengths)) + 1, len(lengths) - 1).astype(np.int64)
    delay = np.asarray([length - k for length, k in zip(lengths, kept)], dtype=np.int64)
    tail_time = int(sum(lengths)) if merged else None
    return PhaseTable(lengths=tuple(lengths), kept=tuple(kept), offset=offset, phase_type=phase_type,
                      phase_moves=phase_moves, next_phase=next_phase.astype(np.int64), ends_period=last,
                      next_type=next_type, delay=delay, settled=n, tail_merged=merged, tail_change_time=tail_time,
                      cap=cap)


def frozen_after(table: PhaseTable, changes: int) -> PhaseTable:
    """The schedule of an environment that makes its first ``changes`` changes and then never changes again.

    The first ``changes`` periods of ``table`` are kept (each must be kept
    whole: no delay); the change that ends the last of them leads to the
    settled phase, where moves go on and no period ends.  For a kind whose
    rule may always leave the state as it is, this is one of the real
    environment's behaviours (it stands still at every later change), so
    an environment that wins the frozen game wins the real one.

    Parameters
    ----------
    table : PhaseTable
        A schedule's phases.
    changes : int
        Changes before the freeze (at least 1, at most the types kept whole).

    Returns
    -------
    PhaseTable

    Raises
    ------
    InputError
        When a kept period is compressed, or ``changes`` is out of range.

    Examples
    --------
    >>> frozen = frozen_after(build_phases(1, "paper", cap=8), 3)
    >>> frozen.lengths[:3], frozen.n_phases, int(frozen.next_type[2]) == frozen.n_types - 1
    ((1, 1, 2), 5, True)
    """
    k = int(changes)
    if not 1 <= k <= table.n_types or any(table.kept[i] < table.lengths[i] for i in range(k)):
        raise InputError(f"freezing after {k} changes needs that many periods kept whole; the table keeps "
                         f"{sum(kept == length for kept, length in zip(table.kept, table.lengths))}")
    n = int(sum(table.kept[:k]))
    phase_type = np.concatenate([table.phase_type[:n], [-1]]).astype(np.int64)
    phase_moves = np.concatenate([table.phase_moves[:n], [-1]]).astype(np.int64)
    ends = np.concatenate([table.ends_period[:n], [False]])
    next_phase = np.concatenate([table.next_phase[:n], [n]]).astype(np.int64)
    next_phase[:n] = np.where(ends[:n], -1, next_phase[:n])
    next_type = np.minimum(np.arange(k + 1) + 1, k).astype(np.int64)
    offset = np.concatenate([table.offset[:k], [n]]).astype(np.int64)
    return PhaseTable(lengths=tuple(table.lengths[:k]) + (1,), kept=tuple(table.kept[:k]) + (0,), offset=offset,
                      phase_type=phase_type, phase_moves=phase_moves, next_phase=next_phase, ends_period=ends,
                      next_type=next_type, delay=np.zeros(k + 1, dtype=np.int64), settled=n, tail_merged=False,
                      tail_change_time=None, cap=table.cap)


def free_long_periods(period: int, schedule: str, keep: int, *, max_types: int = 64) -> PhaseTable:
    """The schedule with every period longer than ``keep`` moves ended when the robot chooses.

    The periods of at most ``keep`` moves are kept whole; each longer one is
    a single phase whose every move may end the period or go on (the
    robot's choice: :attr:`PhaseTable.may_end`), and the first such type is
    the merged tail (every later period is longer still).  A robot here is
    *stronger* than the real one: a real period of ``L`` moves is one of its
    choices, so an environment that wins against it wins the real game.
    Plays that never end a free period are no real plays: whoever solves
    the game must count them as the robot's losses
    (:func:`solvers.contraction.contract_player0_regions`).

    Parameters
    ----------
    period : int
        The first T.
    schedule : {"constant", "paper"}
        Fixed T, or T <- T * i.
    keep : int
        Periods of at most this many moves are kept whole.
    max_types : int
        At most this many period types kept whole.

    Returns
    -------
    PhaseTable

    Raises
    ------
    InputError
        For a non-positive period or ``keep``, or an unknown schedule.

    Examples
    --------
    >>> table = free_long_periods(1, "paper", keep=2)      # periods 1, 1, 2, then 6, 24, ... free
    >>> table.lengths[:3], table.n_phases, bool(table.may_end[4])
    ((1, 1, 2), 6, True)
    """
    if int(period) < 1 or int(keep) < 1:
        raise InputError(f"period and keep must be at least 1, got {period} and {keep}")
    if schedule not in ("constant", "paper"):
        raise InputError(f"schedule must be 'constant' or 'paper', got {schedule!r}")
    lengths, length, i = [], int(period), 1
    while length <= keep and len(lengths) < max_types:
        lengths.append(length)
        if schedule == "constant":
            break
        length *= i
        i += 1
    whole = len(lengths)
    free = schedule == "paper" or length > keep
    if schedule == "constant" and length <= keep:
        free = False
    kept = list(lengths) + ([1] if free else [])
    all_lengths = tuple(lengths) + ((length,) if free else ())
    offset = np.concatenate([[0], np.cumsum(kept)[:-1]]).astype(np.int64)
    n = int(sum(kept))
    phase_type = np.concatenate([np.full(k, j, dtype=np.int64) for j, k in enumerate(kept)] + [[-1]])
    phase_moves = np.concatenate([np.arange(k, dtype=np.int64) for k in kept] + [[-1]])
    last = np.zeros(n + 1, dtype=bool)
    last[offset[:whole] + np.asarray(lengths, dtype=np.int64) - 1] = True
    next_phase = np.where(last, -1, np.arange(n + 1) + 1)
    may_end = np.zeros(n + 1, dtype=bool)
    if free:
        next_phase[n - 1] = n - 1  # the free phase goes on in itself
        may_end[n - 1] = True
    next_phase[n] = n
    n_types = len(kept)
    next_type = np.minimum(np.arange(n_types) + 1, n_types - 1).astype(np.int64)
    if schedule == "constant" and not free:
        next_type[:] = 0
    return PhaseTable(lengths=all_lengths, kept=tuple(kept), offset=offset, phase_type=phase_type,
                      phase_moves=phase_moves, next_phase=next_phase.astype(np.int64), ends_period=last,
                      next_type=next_type, delay=np.zeros(n_types, dtype=np.int64), settled=n, tail_merged=free,
                      tail_change_time=None, cap=int(keep), may_end=may_end)


def waiting_long_periods(period: int, schedule: str, cap: int) -> PhaseTable:
    """The schedule with the robot standing still after the first ``cap`` moves of a longer period, for as long
    as the *environment* chooses.

    As :func:`build_phases`, but each compressed period type (longer than
    ``cap``) gets one more phase after its kept ones: a *waiting* phase
    whose one robot move is standing still (:attr:`PhaseTable.stay_only`)
    and where every move may end the period or go on
    (:attr:`PhaseTable.may_end`), which the solver gives to the
    environment.  The robot is restricted (it stands still through the rest
    of a long period) and the environment made stronger (it picks the
    period's length, and the inputs at every step of the wait), so a robot
    that wins here wins the real game by standing still.  Plays that wait
    for ever are no real plays: the solver counts them as the
    environment's losses.

    Parameters
    ----------
    period : int
        The first T.
    schedule : {"constant", "paper"}
        Fixed T, or T <- T * i.
    cap : int
        Moves the robot makes in a period before it waits.

    Returns
    -------
    PhaseTable

    Examples
    --------
    >>> table = waiting_long_periods(1, "paper", cap=2)   # 1, 1, 2 kept whole; then 2 moves and a wait
    >>> table.kept, table.n_phases, bool(table.stay_only[6]), bool(table.may_end[6])
    ((1, 1, 2, 3, 3), 11, True, True)
    >>> table.phase_at(3, 1), table.phase_at(3, 2), table.phase_at(9, 10**6)
    (5, 6, 9)
    """
    base = build_phases(period, schedule, cap)
    while base.tail_merged and base.delay[-1] == 0:  # the merged tail must be longer than the kept moves
        base = build_phases(period, schedule, cap, min_types=base.n_types + 1)
    waits = [k for k in range(base.n_types) if base.delay[k] > 0]
    kept = [base.kept[k] + (1 if k in waits else 0) for k in range(base.n_types)]
    offset = np.concatenate([[0], np.cumsum(kept)[:-1]]).astype(np.int64)
    n = int(sum(kept))
    phase_type = np.concatenate([np.full(k, j, dtype=np.int64) for j, k in enumerate(kept)] + [[-1]])
    phase_moves = np.concatenate([np.arange(k, dtype=np.int64) for k in kept] + [[-1]])
    last = np.zeros(n + 1, dtype=bool)
    last[offset + np.asarray(kept) - 1] = True
    next_phase = np.where(last, -1, np.arange(n + 1) + 1)
    wait = np.zeros(n + 1, dtype=bool)
    wait[offset[waits] + np.asarray(kept, dtype=np.int64)[waits] - 1] = True
    next_phase[wait] = np.flatnonzero(wait)  # the wait goes on in itself
    last[wait] = False
    next_phase[n] = n
    return PhaseTable(lengths=base.lengths, kept=tuple(kept), offset=offset, phase_type=phase_type,
                      phase_moves=phase_moves, next_phase=next_phase.astype(np.int64), ends_period=last,
                      next_type=base.next_type, delay=np.zeros(base.n_types, dtype=np.int64), settled=n,
                      tail_merged=base.tail_merged, tail_change_time=None, cap=int(cap), may_end=wait.copy(),
                      stay_only=wait)
