"""Case 1: obstacles appear once, at random, inside the compact region R.

Simulator: at the first change ``count`` random free cells of R become
obstacles and stay for good.  Game face: value 0 is "before the change";
from it the environment picks any placement of up to ``count`` cells of R
(start, goal and static cells excluded); a placement then stays (settled,
so the product needs no period counter there).
"""

from __future__ import annotations

from abstraction import EnvModel
from cases.env_state import EnvState
from cases.kinds.base import ReplayStep
from cases.kinds.placements import AppearingKind, set_component
from cases.kinds.registry import register_case_kind

__all__ = ["Case1", "BEFORE_CHANGE"]

#: The label of case 1's value 0, the environment before its one change.
BEFORE_CHANGE = "before the change"


class Case1(AppearingKind):
    """Case 1 (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("1", count=1))
    >>> env = model.rules.game_face(model)
    >>> env.n_states, env.components[0].labels[0]       # before the change, then {} and 40 single cells
    (42, 'before the change')
    """

    name = "1"
    title = "case 1"
    waits_when_blocked = True

    def step(self, model, rng, state, history):
        # The one change draws the cells; later changes keep them.
        if state.changes > 0:
            return EnvState(state.cells, state.movers, state.changes + 1)
        return super().step(model, rng, state, history)

    def game_face(self, model) -> EnvModel:
        # Before the change, then one placement of up to ``count`` cells for good.
        _, sets = self.enumerate_sets(model, model.spec.count, "count", extra_states=1)
        values = [()] + sets  # value 0: before the change (no cells yet)
        succ = [list(range(1, len(values)))] + [[i] for i in range(1, len(values))]
        comp = set_component("placement", values, model.grid.n_cells, succ, False, labels=[BEFORE_CHANGE] + sets)
        return EnvModel((comp,), (0,), model.grid.n_cells)

    def abstract_state(self, model, env, state):
        # "Before the change" until the first change, then the placement.
        if state.changes == 0:
            return env.components[0].value_of(BEFORE_CHANGE)
        return super().abstract_state(model, env, state)

    def replay_change(self, model, env, old, new, covered, context, n_change):
        # The first change as for every appearing case; later ones keep the cells.
        if n_change > 1:
            same = env.occupancy([old])[0].tolist() == env.occupancy([new])[0].tolist()
            return ReplayStep(same, "" if same else "case 1 changes only once", context)
        return super().replay_change(model, env, old, new, covered, context, n_change)


register_case_kind(Case1)
