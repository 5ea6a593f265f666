"""The game face of a case: all moves the environment *could* make.

Each kind builds its own environment model (:meth:`cases.CaseKind.game_face`,
one module per kind under :mod:`cases.kinds`); the face over-approximates
the kind's simulator (DESIGN.md, "The cases: two faces each"), which
:func:`cases.check_case` tests by sampling through :func:`abstract_state`.
"""

from __future__ import annotations

from abstraction import EnvModel
from cases.env_state import EnvState
from cases.kinds import MAX_ENV_MOVES, MAX_ENV_STATES, count_growth_moves, count_subsets
from cases.models import CaseModel

__all__ = ["game_face", "abstract_state", "count_subsets", "count_growth_moves", "MAX_ENV_STATES", "MAX_ENV_MOVES"]


def game_face(model: CaseModel) -> EnvModel:
    """The environment model (game face) of a case on its world.

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    EnvModel

    Raises
    ------
    GameTooLargeError
        When the environment alone has more than :data:`MAX_ENV_STATES`
        states (checked by counting, before enumerating).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> env = game_face(build_case(get_world("paper-2d"), paper_case("2a", count=1)))
    >>> env.n_states, env.components[0].memoryless      # {} and 40 single cells of R
    (41, True)
    """
    return model.rules.game_face(model)


def abstract_state(model: CaseModel, env: EnvModel, state: EnvState) -> int:
    """The game state that abstracts a simulator state.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    env : EnvModel
        ``game_face(model)``.
    state : EnvState
        An environment state.

    Returns
    -------
    int

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("1", count=1))
    >>> abstract_state(model, game_face(model), model.reset())     # before the change
    0
    """
    return model.rules.abstract_state(model, env, state)
