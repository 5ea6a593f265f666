"""Controller synthesis on a continuous system's abstraction, with :mod:`solvers`.

The abstraction (:class:`abstraction.continuous.ContinuousAbstraction`) is a
game: at a cell the controller picks an input, then the environment picks
any successor cell of that (cell, input).  :func:`synthesize` solves it:

* ``reach``: the least fixed point W = target ∪ {cells with an input whose
  non-empty successor set lies in W} (:func:`solvers.bipartite_reach`,
  the attractor on the abstraction's own arrays: no game graph built); the
  value of a cell is the number of steps the controller can guarantee
  (1 + the largest successor value, minimised over the inputs), and the
  controller keeps, per cell, the inputs that achieve it;
* ``reach`` with ``avoid``: the same, never entering ``avoid``
  (:func:`solvers.solve_reach_avoid`);
* ``safe`` alone: the largest set of safe cells the controller can stay in
  (:func:`solvers.solve_safety`); every input whose successors stay in it
  is allowed.

Obstacle cells have no transitions, so they are never in a winning domain
(unless they are target cells).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction.continuous import ContinuousAbstraction
from abstraction.errors import InputError
from solvers import solve_reach_avoid, solve_safety

__all__ = ["Controller", "synthesize"]


@dataclass(frozen=True, eq=False)
class Controller:
    """A synthesized controller: its domain, its values and the inputs it allows.

    Attributes
    ----------
    abstraction : ContinuousAbstraction
    objective : {"reach", "reach-avoid", "safe"}
    winning : bool[n_cells]
        The winning domain (target cells included for reach objectives).
    target : bool[n_cells]
        The target (empty for safety).
    value : int64[n_cells]
        Guaranteed steps to the target (-1 outside the domain; 0 on the
        target and everywhere for safety).
    allowed : bool[n_cells, n_inputs]
        The inputs the controller allows in each cell of the domain.
    """

    abstraction: ContinuousAbstraction
    objective: str
    winning: np.ndarray = field(repr=False)
    target: np.ndarray = field(repr=False)
    value: np.ndarray = field(repr=False)
    allowed: np.ndarray = field(repr=False)

    @property
    def domain_size(self) -> int:
        """Winning cells outside the target (how SCOTS counts its winning domain)."""
        return int((self.winning & ~self.target).sum())

    def cell_of(self, x) -> int:
        """The flat cell containing state ``x`` (-1 outside the grid).

        Parameters
        ----------
        x : float array (n,)
            A state.

        Returns
        -------
        int
        """
        idx = self.abstraction.states.index_of(np.asarray(x, dtype=float))
        return -1 if idx[0] < 0 else int(self.abstraction.states.ravel(idx))

    def input_for(self, x) -> np.ndarray:
        """An allowed input at state ``x`` (the lowest-numbered one).

        Parameters
        ----------
        x : float array (n,)
            A state.

        Returns
        -------
        float[m]

        Raises
        ------
        InputError
            When ``x`` lies outside the winning domain.
        """
        cell = self.cell_of(x)
        if cell < 0 or not self.winning[cell] or not self.allowed[cell].any():
            raise InputError(f"state {np.asarray(x).tolist()} lies outside the controller's winning domain")
        return self.abstraction.inputs.centres(int(np.argmax(self.allowed[cell])))


def _mask(abstraction: ContinuousAbstraction, cells, name: str) -> np.ndarray:
    n = abstraction.states.n_cells
    mask = np.asarray(cells)
    if mask.dtype != bool:
        out = np.zeros(n, dtype=bool)
        out[mask.astype(np.int64)] = True
        mask = out
    if mask.shape != (n,):
        raise InputError(f"{name} must be a bool mask of shape ({n},) or cell ids")
    return mask


def synthesize(abstraction: ContinuousAbstraction, *, reach=None, avoid=None, safe=None) -> Controller:
    """Solve the abstraction's game for a reach, reach-avoid or safety objective.

    Parameters
    ----------
    abstraction : ContinuousAbstraction
        The abstraction of the continuous system.
    reach : bool[n_cells] or cell ids, optional
        The target.
    avoid : bool[n_cells] or cell ids, optional
        With ``reach``: cells never to enter.
    safe : bool[n_cells] or cell ids, optional
        Without ``reach``: cells never to leave.

    Returns
    -------
    Controller

    Raises
    ------
    InputError
        For no objective, both ``reach`` and ``safe``, or malformed masks.

    Examples
    --------
    >>> from abstraction.continuous import UniformGrid, build_abstraction
    >>> s = UniformGrid([0], [1], [0.1]); u = UniformGrid([-1], [1], [1])
    >>> a = build_abstraction(lambda t, x, u, p: 0.2 * u, lambda r, u, p: r, s, u, 1.0)
    >>> ctl = synthesize(a, reach=[8, 9, 10])
    >>> ctl.value.tolist()       # the environment may advance the system only one cell a step
    [8, 7, 6, 5, 4, 3, 2, 1, 0, 0, 0]
    >>> bool(ctl.allowed[:8, 2].all()), ctl.domain_size       # input +1 everywhere left of the target
    (True, 8)
    """
    n, m = abstraction.states.n_cells, abstraction.n_pairs
    if (reach is None) == (safe is None):
        raise InputError("give exactly one objective: reach (optionally with avoid) or safe")
    pair_input = abstraction.pair_input
    allowed = np.zeros((n, abstraction.inputs.n_cells), dtype=bool)
    if reach is not None and avoid is None:
        target = _mask(abstraction, reach, "reach")
        fixed = abstraction.relation.reach(target)
        done = np.flatnonzero(fixed.pair_level >= 0)  # few of the pairs: the rest never won
        cells = abstraction.pair_cell[done]
        best = done[(fixed.pair_level[done] == fixed.value[cells] - 1) & ~target[cells]]
        allowed[abstraction.pair_cell[best], pair_input[best]] = True
        return Controller(abstraction, "reach", fixed.value >= 0, target, fixed.value, allowed)
    game = abstraction.game()
    pad = np.zeros(m, dtype=bool)
    if safe is not None:
        if avoid is not None:
            raise InputError("avoid goes with reach; for safety give the safe cells alone")
        safe_mask = _mask(abstraction, safe, "safe")
        sol = solve_safety(game, np.concatenate([safe_mask, np.ones(m, dtype=bool)]), 0)
        winning = sol.winner[:n] == 0
        good_pair = (sol.winner[n:] == 0) & winning[abstraction.pair_cell]
        allowed[abstraction.pair_cell[good_pair], pair_input[good_pair]] = True
        value = np.where(winning, 0, -1).astype(np.int64)
        return Controller(abstraction, "safe", winning, np.zeros(n, dtype=bool), value, allowed)
    target = _mask(abstraction, reach, "reach")
    full_target = np.concatenate([target, pad])
    avoid_mask = _mask(abstraction, avoid, "avoid")
    sol = solve_reach_avoid(game, full_target, np.concatenate([avoid_mask, pad]), 0)
    region, rank, objective = sol.winner == 0, sol.rank, "reach-avoid"
    winning = region[:n]
    # cell rank 2v (v steps), pair rank 2v - 1: the pairs that achieve a cell's value
    cell_rank = rank[:n][abstraction.pair_cell]
    pair_rank = rank[n:]
    best = region[n:] & (pair_rank == cell_rank - 1) & winning[abstraction.pair_cell] & ~target[abstraction.pair_cell]
    allowed[abstraction.pair_cell[best], pair_input[best]] = True
    value = np.where(winning, rank[:n] // 2, -1).astype(np.int64)
    return Controller(abstraction, objective, winning, target, value, allowed)
