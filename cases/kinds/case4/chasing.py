"""Case 4's ``chasing-movers``: movers that follow one fixed rule, closing in on the robot; a trap there is real.

An environment with fewer choices is weaker: if it keeps the robot from
the goal, the real one does.  ``frozen-movers`` restricts the environment
by holding some movers; this method restricts it further and differently:
every moving mover *chases*.  At each change it takes, among its legal
moves of the real rule (the exact lattice, never onto a cell the robot has
covered, "stay" included), the one whose box centre comes nearest the
robot's cell centre (Euclidean; ties go to staying, then to the lowest
position id).  The environment then has one move per change, so the
restricted game is the robot's alone: a breadth-first exploration of the
states the robot can reach against that fixed rule, however far it
wanders, with no branching on the movers' side.  That is what lets it
prove traps whose game is far too large to explore with every mover move
(3D worlds, movers as fast as the robot): a mover guarding an opening
shadows the robot across it, and a robot that cannot get past a mover
that only shadows cannot get past the real one.

The sets of chasing movers are tried smallest first (one mover chasing,
the others held at their start; then two; ...; all of them last: a mover
held adds nothing to the state, so the smaller games are met first), with
an equal share of a quarter of the vertex budget (:func:`cases.kinds.case4.frozen.first_trap`);
each restricted game is the explicit game of the movers' exact rule
(:class:`ChasingMoverRule`, the covered path tracked exactly), solved on
the fly.  A robot win proves nothing (the real movers could do better), so
this method proves losses only; every loss is replayed by the driver under
the simulator's rule, like every loss.  The rule is a heuristic of the
search, not of the verdict: whatever it chooses, a trap it proves is a
real trap.
"""

from __future__ import annotations

import itertools

import numpy as np

from cases.kinds.case4.frozen import exact_movers_refusal, first_trap, held_lattice, movers_text
from cases.kinds.case4.lattice import MoverLattice, MoverRule
from cases.methods.explicit import explicit_rule_of
from cases.methods.protocol import Budget, MethodResult, Proves, SolvingMethod
from cases.methods.registry import register_method

__all__ = ["ChasingMovers", "ChasingMoverRule", "box_centres"]


def box_centres(lattice: MoverLattice) -> np.ndarray:
    """float[n_positions, ndim]: the centre of each position's box.

    Parameters
    ----------
    lattice : MoverLattice
        The mover's exact positions.

    Returns
    -------
    float[n_positions, ndim]

    Examples
    --------
    >>> from abstraction import Grid
    >>> from cases.kinds.case4.lattice import mover_lattice
    >>> lat = mover_lattice(Grid([[0, 1.6], [0, 0.4]], 0.2), np.array([[0.0, 0.4], [0.0, 0.4]]),
    ...                     np.array([[0.0, 1.6], [0.0, 0.4]]), np.array([0.4, 0.0]), np.zeros(4, bool), 3)
    >>> box_centres(lat)[lat.initial].round(6).tolist()
    [0.2, 0.2]
    """
    q = np.stack(np.unravel_index(np.arange(lattice.n_positions), lattice.shape), axis=1)
    return lattice.lo_min + q * lattice.half + lattice.size / 2


class ChasingMoverRule(MoverRule):
    """:class:`MoverRule` with each chasing mover's moves cut to the one nearest the robot (module docstring).

    Parameters
    ----------
    n_cells : int
        Cells of the grid.
    lattices : sequence of MoverLattice
        One per mover (held movers as :func:`held_lattice` makes them).
    chasing : iterable of int
        The movers that chase (the others keep every move their lattice has).
    cell_centres : float[n_cells, ndim]
        The grid's cell centres.
    """

    def __init__(self, n_cells: int, lattices, chasing, cell_centres: np.ndarray) -> None:
        super().__init__(n_cells, lattices)
        self.chasing = frozenset(int(i) for i in chasing)
        self._cell_centres = np.asarray(cell_centres, dtype=float)
        self._centres = {i: box_centres(self.lattices[i]) for i in self.chasing}

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray,
                  covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """The mover's legal moves, cut to the nearest the robot's cell when it chases (one per state).

        Parameters
        ----------
        stage, cells, words, covered
            As :meth:`MoverRule.env_moves`.

        Returns
        -------
        parent : int64[e]
        words : uint64[e, n_words]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        if stage not in self.chasing:
            return super().env_moves(stage, cells, words, covered)
        parent, nxt, now = self.legal_positions(stage, cells, words, covered)
        if not parent.shape[0]:
            return parent, self._set(words[parent], stage, nxt)
        gap = self._centres[stage][nxt] - self._cell_centres[np.asarray(cells, dtype=np.int64)[parent]]
        # one integer key per move, least first: the squared distance (rounded, so that equal distances tie
        # whatever the float noise), then staying before moving, then the lowest position id
        n_pos = np.int64(self.lattices[stage].n_positions)
        distance = np.rint((gap * gap).sum(axis=1) * 1e6).astype(np.int64)
        key = (distance * 2 + (nxt != now[parent])) * n_pos + nxt
        starts = np.flatnonzero(np.r_[True, parent[1:] != parent[:-1]])
        least = np.minimum.reduceat(key, starts)
        keep = np.flatnonzero(key == np.repeat(least, np.diff(np.r_[starts, parent.shape[0]])))
        return parent[keep], self._set(words[parent[keep]], stage, nxt[keep])


class ChasingMovers(SolvingMethod):
    """Case 4: the exact game against movers that chase the robot by a fixed rule (module docstring)."""

    name = "chasing-movers"
    description = ("case 4: the exact game with the movers chasing the robot by a fixed rule (the nearest legal "
                   "move), the others held, solved on the fly; a trap there is real (losses only)")
    proves = Proves(frozenset({"not winnable"}), "bounds")
    work_unit = "vertices"

    def applies(self, model):
        # Case 4, with the movers' exact lattices.
        return exact_movers_refusal(self.name, model)

    def solve(self, model, budget: Budget) -> MethodResult:
        # Smallest sets of chasers first, an equal share of the budget each; the first trap is the answer.
        rule = explicit_rule_of(model)
        k = len(rule.lattices)
        centres = model.world.grid.centres

        def restrict(chasing: tuple[int, ...]) -> ChasingMoverRule:
            lattices = [lat if i in chasing else held_lattice(lat) for i, lat in enumerate(rule.lattices)]
            return ChasingMoverRule(model.world.grid.n_cells, lattices, chasing, centres).bind(model.rules, model)

        def describe(chasing: tuple[int, ...]) -> str:
            held = sorted(set(range(k)) - set(chasing))
            held_text = f", {movers_text(held)} held at the start," if held else ""
            return f"{movers_text(chasing)} chasing the robot{held_text}"

        subsets = [s for size in range(1, k + 1) for s in itertools.combinations(range(k), size)]
        return first_trap(self, model, budget, subsets, restrict, describe, sets="set of chasing movers",
                          nothing="the robot gets past every set of chasing movers (the others held), which proves "
                                  "nothing")


register_method(ChasingMovers)
