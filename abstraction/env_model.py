"""Finite nondeterministic environment models: the game face of a case.

An environment state is a tuple of component values, numbered in mixed
radix (component 0 varies slowest)::

    state = v_0 * r_0 + v_1 * r_1 + ... ,  r_j = n_{j+1} * n_{j+2} * ...

Each component (one obstacle process: a placement set, a mover) has

* ``occupancy[v]`` — cells the planner must treat as blocked while the
  component is in value v (for a case-4 mover: every cell its box can
  touch from anywhere in its anchor cell: a conservative footprint);
* ``core[v]`` — cells *surely* occupied in value v (every box position of
  the anchor covers them).  The environment may not move to v while the
  agent stands in ``core[v]`` (the paper's "never onto the agent" rule;
  sound because the real occupied cells contain the core);
* ``successors`` — a CSR relation over values: the moves it may make at a
  change, one component after the other (a joint move of k movers is
  split into k single-mover choices).

Flags keep products small: a *memoryless* component has the same
successor set from every value (case 2a: the fresh draw ignores the old
placement), so one environment vertex per agent cell serves every state;
a value whose only successor is itself is *settled* (case 1 after its one
change): no environment vertex and no period counter are needed there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import c_strides

__all__ = ["EnvComponent", "EnvModel"]


@dataclass(frozen=True, eq=False)
class EnvComponent:
    """One obstacle process of an environment model.

    Attributes
    ----------
    name : str
    occupancy : bool[n_values, n_cells]
    core : bool[n_values, n_cells]
        Must be a subset of ``occupancy``.
    succ_indptr : int64[n_values + 1]
    succ_indices : int64[n_edges]
        Successor values of each value (the component's possible moves).
    memoryless : bool
        Every value has the same successor list (``succ`` row 0).
    labels : list, optional
        A human-readable description of each value (cells, anchor...).
    """

    name: str
    occupancy: np.ndarray
    core: np.ndarray
    succ_indptr: np.ndarray
    succ_indices: np.ndarray
    memoryless: bool = False
    labels: Sequence = field(default=(), repr=False)

    def __post_init__(self) -> None:
        n = self.occupancy.shape[0]
        if self.core.shape != self.occupancy.shape:
            raise InputError(f"component {self.name}: core and occupancy shapes differ")
        if (self.core & ~self.occupancy).any():
            raise InputError(f"component {self.name}: core must be inside occupancy")
        if self.succ_indptr.shape != (n + 1,):
            raise InputError(f"component {self.name}: succ_indptr must have shape ({n + 1},)")
        if self.succ_indices.size and (self.succ_indices.min() < 0 or self.succ_indices.max() >= n):
            raise InputError(f"component {self.name}: successor ids out of range")

    @property
    def n_values(self) -> int:
        return int(self.occupancy.shape[0])

    @property
    def settled(self) -> np.ndarray:
        """bool[n_values]: values whose only move is to stay."""
        if self.memoryless:
            return np.zeros(self.n_values, dtype=bool)
        deg = np.diff(self.succ_indptr)
        only = np.full(self.n_values, -1, dtype=np.int64)
        single = deg == 1
        only[single] = self.succ_indices[self.succ_indptr[:-1][single]]
        return single & (only == np.arange(self.n_values))

    def value_of(self, label) -> int:
        """The value whose label is ``label`` (a dict built once).

        Parameters
        ----------
        label : object
            One of :attr:`labels`.

        Returns
        -------
        int

        Raises
        ------
        InputError
            When no value has that label.
        """
        index = self.__dict__.get("_label_index")
        if index is None:
            index = {lab: i for i, lab in enumerate(self.labels)}
            object.__setattr__(self, "_label_index", index)
        try:
            return index[label]
        except KeyError:
            raise InputError(f"{self.name}: {label!r} is not a value of this component") from None

    def successors(self, value: int) -> np.ndarray:
        """The values this component may move to from ``value`` at a change.

        Parameters
        ----------
        value : int
            A component value.

        Returns
        -------
        int64[k]
        """
        row = 0 if self.memoryless else value
        return self.succ_indices[self.succ_indptr[row] : self.succ_indptr[row + 1]]

    def n_successor_edges(self) -> int:
        """The number of moves over all values (the CSR's length).

        Returns
        -------
        int
        """
        return int(self.succ_indices.shape[0])


@dataclass(frozen=True, eq=False)
class EnvModel:
    """A product of components: the environment's game face.

    Attributes
    ----------
    components : tuple of EnvComponent
    initial : tuple of int
        The initial value of each component.
    n_cells : int
    """

    components: tuple[EnvComponent, ...]
    initial: tuple[int, ...]
    n_cells: int

    @property
    def sizes(self) -> np.ndarray:
        return np.asarray([c.n_values for c in self.components], dtype=np.int64)

    @property
    def n_states(self) -> int:
        return int(np.prod(self.sizes)) if self.components else 1

    @property
    def radix(self) -> np.ndarray:
        """Multiplier of each component's value in the state number."""
        return c_strides(self.sizes)

    def encode(self, values) -> np.ndarray:
        """Component values -> state numbers (mixed radix, component 0 slowest).

        Parameters
        ----------
        values : int array (..., k)
            One value per component.

        Returns
        -------
        int64[...]
        """
        return np.asarray(values, dtype=np.int64) @ self.radix

    def decode(self, states) -> np.ndarray:
        """State numbers -> component values.

        Parameters
        ----------
        states : int array (...)
            Encoded environment states.

        Returns
        -------
        int64[..., k]
        """
        states = np.asarray(states, dtype=np.int64)
        return (states[..., None] // self.radix) % self.sizes

    @property
    def initial_state(self) -> int:
        return int(self.encode(self.initial))

    def occupancy(self, states=None) -> np.ndarray:
        """The footprint of each state: cells the planner must treat as blocked.

        Parameters
        ----------
        states : int array, optional
            Default: every state.

        Returns
        -------
        bool[len(states), n_cells]
        """
        states = np.arange(self.n_states) if states is None else np.asarray(states, dtype=np.int64)
        values = self.decode(states)
        occ = np.zeros((states.shape[0], self.n_cells), dtype=bool)
        for j, comp in enumerate(self.components):
            occ |= comp.occupancy[values[:, j]]
        return occ

    def settled_states(self) -> np.ndarray:
        """States in which no component can change any more.

        Returns
        -------
        bool[n_states]
        """
        if not self.components:
            return np.ones(1, dtype=bool)
        values = self.decode(np.arange(self.n_states))
        out = np.ones(self.n_states, dtype=bool)
        for j, comp in enumerate(self.components):
            out &= comp.settled[values[:, j]]
        return out
