"""What the simulator's own rules share as rules of the explicit game: they are exact, and judged by the kind.

A *real rule* (:class:`cases.kinds.placement_rule.PlacementRule`,
:class:`cases.kinds.mover_rule.MoverRule`) makes exactly the moves the
simulator can make; a replay of one of its plays still judges every change
by the kind's :meth:`cases.CaseKind.check_change` (the rule the simulator
samples from), on the simulator state the words stand for.
"""

from __future__ import annotations

import numpy as np

from cases.env_state import EnvState

__all__ = ["RealRule"]


class RealRule:
    """Mixin of the real rules: exact, bound to a kind and a model, judged by the kind's rule."""

    exact = True
    kind = None
    model = None

    def bind(self, kind, model) -> "RealRule":
        """Tie the rule to the kind and model whose changes it judges.

        Parameters
        ----------
        kind : CaseKind
            The kind.
        model : CaseModel
            The world and case.

        Returns
        -------
        RealRule
            This rule.
        """
        self.kind, self.model = kind, model
        return self

    def state_of(self, words: np.ndarray, previous: EnvState, n_change: int) -> EnvState:
        """The simulator state one state's words stand for (after ``previous``).

        Parameters
        ----------
        words : uint64[n_words]
            One state.
        previous : EnvState
            The state before (what the words do not hold, such as boxes of case 1-3).
        n_change : int
            Changes so far.

        Returns
        -------
        EnvState

        Raises
        ------
        NotImplementedError
            In the mixin.
        """
        raise NotImplementedError

    def start_context(self) -> EnvState:
        """The simulator's initial state (the context of the first change).

        Returns
        -------
        EnvState
        """
        return self.model.reset()

    def judge(self, old_words: np.ndarray, new_words: np.ndarray, history: list[int], context: EnvState,
              n_change: int):
        """A change judged by the kind's rule on the simulator states the words stand for.

        Parameters
        ----------
        old_words, new_words : uint64[n_words]
            The states before and after.
        history : list of int
            Cells covered, the last the robot's at the change.
        context : EnvState
            The simulator state before the change.
        n_change : int
            1 for the first change.

        Returns
        -------
        violation : Violation or None
        state : EnvState
            The state after.
        context : EnvState
            The same state (the next change's context).
        """
        new = self.state_of(new_words, context, n_change)
        return self.kind.check_change(self.model, context, new, history, n_change), new, new
