"""The case contract: seeded, reproducible, and the game face covers the simulator."""

from __future__ import annotations

import numpy as np

from abstraction import EnvModel, InputError, flat_offsets, legal_moves
from cases.game_face import abstract_state, game_face
from cases.models import CaseModel

__all__ = ["check_case", "CaseContractError"]


class CaseContractError(InputError):
    """A case kind broke its contract; the message says which rule and where.

    An :class:`abstraction.InputError` (a ``ValueError``): the case kind
    handed in (a built-in one, or one a user registered) is wrong.
    """


def _random_walk_step(rng, model: CaseModel, state, cell: int) -> int:
    blocked = model.world.static_blocked | model.occupancy(state)
    legal = legal_moves(model.grid, blocked)[cell]
    legal[0] = True
    dest = cell + flat_offsets(model.grid)[legal]
    return int(rng.choice(dest))


def check_case(model: CaseModel, seeds=range(20), changes: int = 12, env: EnvModel | None = None) -> int:
    """Check a case's contract.

    For every seed: the simulator is deterministic (same seed, same
    states); every simulated state is valid (no obstacle on the agent, the
    start or the goal); and every simulated change is a move of the game
    face: the abstract successor is a successor of the abstract state, the
    agent is outside its core, and the real occupied cells lie inside its
    footprint.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    seeds : iterable of int
        The runs' seeds.
    changes : int
        Environment changes simulated per seed (the agent walks at random).
    env : EnvModel, optional
        The game face (default: the kind's).

    Returns
    -------
    int
        The number of transitions checked.

    Raises
    ------
    CaseContractError
        Naming the rule, the seed and the change.
    """
    env = game_face(model) if env is None else env
    world = model.world
    checked = 0
    for seed in seeds:
        runs = []
        for _ in range(2):
            rng = np.random.default_rng(seed)
            state = model.reset()
            cell = world.start_cell
            history = [cell]
            states = [state]
            for _ in range(changes):
                cell = _random_walk_step(rng, model, state, cell)
                history.append(cell)
                state = model.step(rng, state, history)
                states.append(state)
            runs.append((states, history))
        (sa, ha), (sb, hb) = runs
        if ha != hb or any(a.to_json() != b.to_json() for a, b in zip(sa, sb)):
            raise CaseContractError(f"case {model.kind}: seed {seed} gave two different runs")
        s_abs = abstract_state(model, env, sa[0])
        if s_abs != env.initial_state:
            raise CaseContractError(f"case {model.kind}: the initial state is not the game's initial state")
        for t in range(1, len(sa)):
            agent = ha[t]
            occ = model.occupancy(sa[t])
            for name, c in (("agent's", agent), ("start", world.start_cell), ("goal", world.goal_cell)):
                if occ[c]:
                    raise CaseContractError(f"case {model.kind}, seed {seed}, change {t}: obstacle on the {name} cell")
            nxt = abstract_state(model, env, sa[t])
            old_v = env.decode(s_abs)
            new_v = env.decode(nxt)
            for j, comp in enumerate(env.components):
                if new_v[j] not in comp.successors(int(old_v[j])):
                    raise CaseContractError(
                        f"case {model.kind}, seed {seed}, change {t}: {comp.name} moved "
                        f"{comp.labels[old_v[j]]} -> {comp.labels[new_v[j]]}, not a move of the game")
                if comp.core[new_v[j], agent]:
                    raise CaseContractError(f"case {model.kind}, seed {seed}, change {t}: the game forbids this "
                                            f"move (agent in the core of {comp.name})")
            foot = env.occupancy([nxt])[0]
            if (occ & ~foot).any():
                bad = int(np.flatnonzero(occ & ~foot)[0])
                raise CaseContractError(f"case {model.kind}, seed {seed}, change {t}: cell {bad} is occupied "
                                        "but outside the game's footprint")
            s_abs = nxt
            checked += 1
    return checked
