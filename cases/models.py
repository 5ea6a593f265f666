"""The cases' simulator face: a world paired with a case, ``reset`` / ``step``.

Every case model has ``reset() -> EnvState`` and
``step(rng, state, agent_history) -> EnvState`` (one environment change)
and ``occupancy(state) -> bool[n_cells]`` (the dynamic obstacle cells).
The rule of each kind lives in its class (:mod:`cases.kinds`); this model
only holds what every kind shares: the region's cells, the protected cells
(static ones, start, goal) and the occupancy of a state.

Appearing obstacles never take the start cell, the goal cell or the
agent's current cell.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from abstraction import InputError
from cases.env_state import EnvState
from cases.kinds import CaseKind, get_case_kind
from cases.spec import CaseSpec
from cases.world import World

__all__ = ["EnvState", "CaseModel", "build_case"]


@dataclass(frozen=True, eq=False)
class CaseModel:
    """A world together with a case: the simulator face.

    Build it with :func:`build_case`.

    Examples
    --------
    >>> import numpy as np
    >>> from cases import get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("2b"))
    >>> state = model.reset()
    >>> rng = np.random.default_rng(0)
    >>> state = model.step(rng, state, [model.world.start_cell])
    >>> len(state.cells), bool(model.region_cells[state.cells].all())
    (3, True)
    """

    world: World
    spec: CaseSpec

    @property
    def kind(self) -> str:
        """The case kind's name."""
        return self.spec.kind

    def cached(self, key: str, build):
        """A value computed once per model (a method's rule or face), kept beside the model.

        Parameters
        ----------
        key : str
            What it is.
        build : callable
            ``build()`` computes it the first time.

        Returns
        -------
        object
        """
        store = self.__dict__.setdefault("_cache", {})
        if key not in store:
            store[key] = build()
        return store[key]

    @cached_property
    def rules(self) -> CaseKind:
        """The case kind that owns every rule of this case (:mod:`cases.kinds`)."""
        return get_case_kind(self.spec.kind)

    @property
    def grid(self):
        """The world's grid."""
        return self.world.grid

    @cached_property
    def region_cells(self) -> np.ndarray:
        """bool[n_cells]: cells of the region R (cases 1, 2a, 2b); all of X otherwise.

        R is a place, not an obstacle: its cells are those it overlaps with
        positive length, under either obstacle rule.
        """
        if self.spec.region is None:
            return np.ones(self.grid.n_cells, dtype=bool)
        return self.grid.blocked_by_boxes([self.spec.region], rule="overlap")

    @cached_property
    def protected(self) -> np.ndarray:
        """bool[n_cells]: cells no obstacle may ever take (static ones, start, goal)."""
        mask = self.world.static_blocked.copy()
        mask[self.world.start_cell] = True
        mask[self.world.goal_cell] = True
        return mask

    # ------------------------------------------------------------ simulator
    def reset(self) -> EnvState:
        """The initial environment state (no dynamic cells; movers at their boxes).

        Returns
        -------
        EnvState
        """
        movers = np.asarray([m.box for m in self.spec.movers], dtype=float).reshape(
            len(self.spec.movers), self.world.ndim, 2)
        return EnvState(cells=np.zeros(0, dtype=np.int64), movers=movers, changes=0)

    def occupancy(self, state: EnvState) -> np.ndarray:
        """bool[n_cells]: cells occupied by dynamic obstacles in ``state``.

        Parameters
        ----------
        state : EnvState
            An environment state.

        Returns
        -------
        bool[n_cells]
        """
        occ = np.zeros(self.grid.n_cells, dtype=bool)
        occ[state.cells] = True
        if state.movers.shape[0]:
            occ |= self.grid.blocked_by_boxes(state.movers)
        return occ

    def step(self, rng: np.random.Generator, state: EnvState, agent_history) -> EnvState:
        """One environment change, following the case kind's simulator rule.

        Parameters
        ----------
        rng : numpy Generator
            The random source.
        state : EnvState
            An environment state.
        agent_history : sequence of int
            Flat cells the agent has covered so far, the last being its
            current cell.

        Returns
        -------
        EnvState

        Raises
        ------
        InputError
            When ``agent_history`` is empty.
        """
        history = np.asarray(agent_history, dtype=np.int64).reshape(-1)
        if history.size == 0:
            raise InputError("agent_history must hold at least the agent's current cell")
        return self.rules.step(self, rng, state, history)

    def appearing(self, state: EnvState, agent_history) -> tuple[np.ndarray, int]:
        """Cases 1-3: the cells new obstacles may take at the next change, and how many appear.

        Parameters
        ----------
        state : EnvState
            An environment state.
        agent_history : sequence of int
            Cells the robot has covered, its current cell last.

        Returns
        -------
        candidates : int64[c]
        size : int
        """
        return self.rules.appearing(self, state, agent_history)


def build_case(world: World, spec: CaseSpec) -> CaseModel:
    """Pair a world with a validated case spec.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    spec : CaseSpec
        The case (kind and parameters).

    Returns
    -------
    CaseModel

    Raises
    ------
    InputError
        When the case's boxes do not have the world's dimension.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> build_case(get_world("paper-2d"), paper_case("1")).rules.waits_when_blocked
    True
    """
    n = world.ndim
    shapes = ([] if spec.region is None else [np.shape(spec.region)]) + [np.shape(m.box) for m in spec.movers]
    wrong = [shape for shape in shapes if shape != (n, 2)]
    if wrong:
        dims = f"{wrong[0][0]}D" if len(wrong[0]) == 2 else f"of shape {wrong[0]}"
        raise InputError(f"the case's boxes are {dims} but {world.name} is {n}D; "
                         "build the case for this world (paper_case(kind, world) or build_case_spec(world, ...))")
    return CaseModel(world=world, spec=_within_room(world, spec))


def _within_room(world: World, spec: CaseSpec) -> CaseSpec:
    """The spec with ``count`` and ``max_total`` at most the cells an obstacle may ever take.

    A change draws ``min(count, room)`` cells and the obstacles never
    exceed the region's placeable cells, so a larger number means "all of
    them": the same play, the same game, and no work (change times,
    enumerations) that grows with the huge number.
    """
    reads = get_case_kind(spec.kind).parameters
    if not {"count", "max_total"} & set(reads):
        return spec
    probe = CaseModel(world=world, spec=spec)
    room = max(1, int((probe.region_cells & ~probe.protected).sum()))
    count = min(spec.count, room) if "count" in reads else spec.count
    total = min(spec.max_total, room) if "max_total" in reads else spec.max_total
    if (count, total) == (spec.count, spec.max_total):
        return spec
    return dataclasses.replace(spec, count=count, max_total=total)
