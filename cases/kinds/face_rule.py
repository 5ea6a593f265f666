"""A kind's game face as the rule of its explicit game (for kinds without a rule of their own).

The explicit game (:func:`abstraction.explore_game`) asks a rule for its
moves; a kind that defines only a game face (a user's kind, say) gets
this one: an environment state is a face state, a change is one choice per
component among its successors, never onto the robot (the core rule), and
a replay is judged by the kind's :meth:`cases.CaseKind.replay_change`.  It is
exact exactly when the face is (:attr:`cases.CaseKind.face_exact`); the
explicit game still adds what the face product lacks: the paper's schedule
in the state.
"""

from __future__ import annotations

import numpy as np

from abstraction import EnvModel
from cases.env_state import EnvState
from solvers._kernels import expand_ranges

__all__ = ["FaceRule"]


class FaceRule:
    """An :class:`abstraction.exploration.ExplicitRule` over a game face (module docstring).

    Parameters
    ----------
    kind : CaseKind
        The kind (its abstraction of states and its replay).
    model : CaseModel
        The world and case.
    face : EnvModel
        The kind's game face.
    """

    n_words = 1
    covered_cells = None

    def __init__(self, kind, model, face: EnvModel) -> None:
        self.kind = kind
        self.model = model
        self.face = face
        self.exact = bool(kind.face_exact)
        self.n_stages = max(1, len(face.components))
        self.memoryless = len(face.components) == 1 and face.components[0].memoryless
        self._settled = face.settled_states()
        self.max_branching = max([int(np.diff(c.succ_indptr).max(initial=1)) for c in face.components] or [1])

    def initial_words(self) -> np.ndarray:
        """uint64[1]: the face's initial state.

        Returns
        -------
        uint64[1]
        """
        return np.array([self.face.initial_state], dtype=np.uint64)

    def occupancy(self, words: np.ndarray) -> np.ndarray:
        """bool[m, n_cells]: the footprint of each face state.

        Parameters
        ----------
        words : uint64[m, 1]
            Face states.

        Returns
        -------
        bool[m, n_cells]
        """
        return self.face.occupancy(np.asarray(words, dtype=np.int64).reshape(-1))

    def settled(self, words: np.ndarray) -> np.ndarray:
        """bool[m]: face states that can no longer change.

        Parameters
        ----------
        words : uint64[m, 1]
            Face states.

        Returns
        -------
        bool[m]
        """
        return self._settled[np.asarray(words, dtype=np.int64).reshape(-1)]

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray,
                  covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Component ``stage``'s successors, never with the robot's cell in their core.

        Parameters
        ----------
        stage : int
            Which component chooses.
        cells : int64[m]
            The robot's cells.
        words : uint64[m, 1]
            Face states.
        covered : None
            Faces do not read the covered path.

        Returns
        -------
        parent : int64[e]
        words : uint64[e, 1]
        """
        states = np.asarray(words, dtype=np.int64).reshape(-1)
        if not self.face.components:
            return np.arange(states.shape[0]), np.asarray(words, dtype=np.uint64).reshape(-1, 1)
        comp = self.face.components[stage]
        radix = int(self.face.radix[stage])
        value = (states // radix) % comp.n_values
        rows = np.zeros_like(value) if comp.memoryless else value
        positions, lengths = expand_ranges(comp.succ_indptr, rows)
        parent = np.repeat(np.arange(states.shape[0]), lengths)
        nxt = comp.succ_indices[positions]
        ok = ~comp.core[nxt, np.asarray(cells, dtype=np.int64)[parent]]
        parent, nxt = parent[ok], nxt[ok]
        new = states[parent] + (nxt - value[parent]) * radix
        return parent, new.astype(np.uint64).reshape(-1, 1)

    def encode(self, state: EnvState) -> np.ndarray:
        """uint64[1]: the face state of a simulator state (the kind's abstraction).

        Parameters
        ----------
        state : EnvState
            The simulator's state.

        Returns
        -------
        uint64[1]
        """
        return np.array([self.kind.abstract_state(self.model, self.face, state)], dtype=np.uint64)

    def start_context(self):
        """The replay's context before the first change (the kind's).

        Returns
        -------
        object
        """
        return self.kind.replay_start(self.model)

    def judge(self, old_words: np.ndarray, new_words: np.ndarray, history: list[int], context, n_change: int):
        """A change of face states judged by the kind's replay.

        Parameters
        ----------
        old_words, new_words : uint64[1]
            Face states before and after.
        history : list of int
            Cells covered, the last the robot's at the change.
        context : object
            From :meth:`start_context` or the previous judgement.
        n_change : int
            1 for the first change.

        Returns
        -------
        violation : Violation or None
        state : EnvState or None
            The realising simulator state, when the kind gives one.
        context : object
        """
        step = self.kind.replay_change(self.model, self.face, int(old_words[0]), int(new_words[0]), history,
                                       context, n_change)
        return step.violation, step.state, step.context
