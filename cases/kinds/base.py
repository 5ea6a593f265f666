"""The contract of a case kind: one class owns every rule of the kind.

A case kind (static, 1, 2a, 2b, 3, 4, or one a user registers) answers, for
a :class:`cases.CaseModel` (a world paired with the kind's parameters):

* which parameters it reads and how they are validated
  (:meth:`CaseKind.check_parameters`);
* the simulator face: one environment change (:meth:`CaseKind.step`) and,
  for appearing obstacles, where they may appear (:meth:`CaseKind.appearing`);
* the loop's rule when no plan exists (:attr:`CaseKind.waits_when_blocked`);
* the game face: the environment model that over-approximates the
  simulator (:meth:`CaseKind.game_face`) and the map from simulator states
  to game states (:meth:`CaseKind.abstract_state`);
* the replay of a game play under the real rules
  (:meth:`CaseKind.replay_start`, :meth:`CaseKind.replay_change`);
* its own game solver (:meth:`CaseKind.solve_game`; by default the
  explicit product game and its attractor, the reference every structural
  solver must agree with).

Subclass :class:`CaseKind`, set :attr:`~CaseKind.name`, and register it with
:func:`cases.register_case_kind`; the loop, ``otg simulate`` and ``otg
solve`` pick it up by its name (``examples/custom_case_kind.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, ClassVar, Literal, Protocol, Sequence

import numpy as np

from abstraction import (
    DEFAULT_MAX_BYTES, EnvModel, InputError, ProductSolution, UnsupportedParameterError, check_box,
    solve_product_game,
)
from cases.env_state import EnvState
from cases.violations import NeverChanges, Violation

if TYPE_CHECKING:  # pragma: no cover
    from abstraction import Grid
    from cases.methods.protocol import Budget, MethodResult
    from cases.spec import CaseSpec
    from cases.world import World


class ModelView(Protocol):
    """What a case kind reads of its model: :class:`cases.CaseModel` is the implementation.

    Declared here, beside the kinds, so that they need not import
    :mod:`cases.models` (which imports them): the hooks' ``model`` is
    annotated with this protocol.
    """

    world: "World"
    spec: "CaseSpec"

    @property
    def grid(self) -> "Grid": ...

    @property
    def rules(self) -> "CaseKind": ...

    @property
    def region_cells(self) -> np.ndarray: ...

    @property
    def protected(self) -> np.ndarray: ...

    def occupancy(self, state: EnvState) -> np.ndarray: ...

    def reset(self) -> EnvState: ...

__all__ = ["CaseKind", "ReplayStep", "SIZE_HINT", "box_inside"]

#: What to reduce when a game is too large (used in size-guard messages).
SIZE_HINT = "a coarser h, a smaller region, a lower count / max_total, or fewer movers"


def box_inside(box: np.ndarray, outer: np.ndarray) -> bool:
    """Is the closed box ``box`` inside ``outer`` (to 1e-9)?

    Parameters
    ----------
    box, outer : float[n, 2]
        The box and the box it must lie in.

    Returns
    -------
    bool

    Examples
    --------
    >>> box_inside(np.array([[1.0, 2.0]]), np.array([[0.0, 2.0]]))
    True
    """
    return bool(np.all(box[:, 0] >= outer[:, 0] - 1e-9) and np.all(box[:, 1] <= outer[:, 1] + 1e-9))


@dataclass(frozen=True)
class ReplayStep:
    """The answer of :meth:`CaseKind.replay_change` for one environment change of a face play.

    Attributes
    ----------
    legal : bool
        The simulator could make this change.
    violation : Violation or None
        Which rule it breaks (None when legal).
    context : object
        What the next change needs to know (case 4: the concrete boxes).
    state : EnvState or None
        The simulator state that realises the change (None: the kind does not say).
    """

    legal: bool
    violation: Violation | None = None
    context: Any = None
    state: EnvState | None = None


class CaseKind:
    """Base class of a case kind; see the module docstring for the contract.

    Class attributes
    ----------------
    name : str
        The registry key (``case.kind`` in TOML, ``--case`` on the CLI).
    title : str
        How figures and messages name it ("case 1", "the static world").
    parameters : frozenset of str
        Which of ``region``, ``count``, ``max_total``, ``movers`` it reads.
    waits_when_blocked : bool
        When no plan exists, the robot waits in place (the environment may
        clear: cases 1-2) instead of stopping ("road blocked completely").
    obstacles_persist : bool
        No obstacle ever vanishes (static, 1, 2b, 3): a robot cut off from
        the goal stays cut off.
    accumulates : bool
        Old obstacles stay and new ones join them (2b, 3).
    methods : tuple of str
        The solving methods the kind tries, in order (:mod:`cases.methods`);
        :meth:`add_method` extends an instance's list.
    count_minimum : int
        The least ``case.count`` the kind takes (1; the chasing obstacle's
        glitch budget may be 0).
    uniform_explicit_draws : bool
        Every successor of an environment vertex of :meth:`explicit_rule` is
        equally likely under the simulator's draw, so the explicit game is
        the random model (the appearing kinds: case 3's exact probabilities).
    face_exact : bool
        The game face's values are the real case's (static, 1, 2a: a face
        placement of fewer cells is dominated by one of exactly ``count``);
        False when it over-approximates (2b, 3, 4: the environment of the
        game may save its budget or move where the real one cannot), so that
        a game's worst-case steps are only an upper bound.
    """

    name: ClassVar[str] = ""
    title: ClassVar[str] = ""
    parameters: ClassVar[frozenset[str]] = frozenset()
    waits_when_blocked: ClassVar[bool] = False
    face_exact: ClassVar[bool] = False
    obstacles_persist: ClassVar[bool] = False
    accumulates: ClassVar[bool] = False
    methods: tuple[str, ...] = ("explicit", "face-product")
    count_minimum: ClassVar[int] = 1
    uniform_explicit_draws: ClassVar[bool] = False

    # ------------------------------------------------------------ parameters
    def check_parameters(self, world: "World", *, region: Any, movers: Any, prefix: str
                         ) -> tuple[np.ndarray | None, tuple]:
        """Validate the kind-specific parameters against ``world``.

        Parameters
        ----------
        world : World
            The world (grid, static obstacles, start, goal).
        region : array-like or None
            ``case.region`` as given.
        movers : sequence
            ``case.movers`` as given.
        prefix : str
            Field prefix for messages (``"case"``).

        Returns
        -------
        region : float[n, 2] or None
        movers : tuple of MoverSpec

        Raises
        ------
        InputError
            Naming the field.
        """
        region_arr = None if region is None else check_box(region, world.ndim, f"{prefix}.region")
        return region_arr, ()

    # ------------------------------------------------------------- simulator
    def step(self, model: "ModelView", rng: np.random.Generator, state: EnvState, history: np.ndarray
             ) -> EnvState:
        """One environment change under the kind's simulator rule.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        rng : numpy Generator
            The random source.
        state : EnvState
            An environment state.
        history : int64[k]
            Cells the agent has covered, the last its current cell.

        Returns
        -------
        EnvState
        """
        return EnvState(state.cells, state.movers, state.changes + 1)

    def appearing(self, model: "ModelView", state: EnvState, history: np.ndarray) -> tuple[np.ndarray, int]:
        """Where new obstacles may appear at the next change, and how many do.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        state : EnvState
            An environment state.
        history : int64[k]
            Cells the agent has covered, the last its current cell.

        Returns
        -------
        candidates : int64[c]
        size : int

        Raises
        ------
        InputError
            For a kind whose obstacles do not appear.
        """
        raise InputError(f"{self.title or self.name}: no obstacles appear in this case")

    def settled(self, model: "ModelView", state: EnvState) -> str:
        """Why the environment can no longer change from ``state`` ("" while it still may).

        The loop does not wait for a way to clear in a settled environment:
        it reports "road blocked completely" at once, with this reason.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        state : EnvState
            An environment state.

        Returns
        -------
        str
        """
        return ""

    # ------------------------------------------------------------ game face
    def game_face(self, model: "ModelView") -> EnvModel:
        """The environment model (every move the environment could make).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        EnvModel

        Raises
        ------
        NotImplementedError
            In a kind that defines no game face.
        """
        raise NotImplementedError(f"case kind {self.name!r} defines no game face")

    def abstract_state(self, model: "ModelView", env: EnvModel, state: EnvState) -> int:
        """The game state that abstracts a simulator state.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        env : EnvModel
            :meth:`game_face` of ``model``.
        state : EnvState
            An environment state.

        Returns
        -------
        int

        Raises
        ------
        NotImplementedError
            In a kind that defines no game face.
        """
        raise NotImplementedError(f"case kind {self.name!r} defines no abstraction of its states")

    # ---------------------------------------------------------------- replay
    def replay_start(self, model: "ModelView") -> Any:
        """The replay context before the first change (None unless the kind needs one).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        object
        """
        return None

    def replay_change(self, model: "ModelView", env: EnvModel, old: int, new: int, covered: list[int],
                      context: Any, n_change: int) -> ReplayStep:
        """Could the simulator change game state ``old`` into ``new``?

        Parameters
        ----------
        model : CaseModel
            The world and case.
        env : EnvModel
            The environment's game face (its states and moves).
        old, new : int
            Game states before and after the change.
        covered : list of int
            Cells the agent has covered, the last its current cell.
        context : object
            From :meth:`replay_start` or the previous :class:`ReplayStep`.
        n_change : int
            1 for the first change.

        Returns
        -------
        ReplayStep
        """
        if old == new:
            return ReplayStep(True, None, context)
        return ReplayStep(False, NeverChanges(n_change, self.title or self.name), context)

    # ------------------------------------------------------------- the rule
    def check_change(self, model: "ModelView", old: EnvState, new: EnvState, history: Sequence[int],
                     n_change: int) -> Violation | None:
        """Could the simulator's rule change ``old`` into ``new``?  The one legality test of a kind.

        The simulator samples from this rule and every replay judges by it
        (:mod:`cases.replay`).  The base kind never changes.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        old, new : EnvState
            The states before and after the change.
        history : sequence of int
            Cells the robot has covered, the last its cell at the change.
        n_change : int
            1 for the first change.

        Returns
        -------
        Violation or None
            None when the change is one the simulator can make.
        """
        same = np.array_equal(model.occupancy(old), model.occupancy(new))
        return None if same else NeverChanges(n_change, self.title or self.name)

    def scripted_step(self, model: "ModelView", state: EnvState, history: Sequence[int], wanted: Sequence[int]
                      ) -> tuple[EnvState | None, Violation | None]:
        """The change the simulator's rule makes when a script wants ``wanted`` (a scripted environment).

        Kinds whose obstacles appear (:class:`cases.AppearingKind`) draw the
        wanted cells, padded to the exact number the rule draws; the base
        kind changes nothing.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        state : EnvState
            The state before the change.
        history : sequence of int
            Cells covered so far, the last the robot's.
        wanted : sequence of int
            The cells the script wants.

        Returns
        -------
        state : EnvState or None
            None when the rule cannot make the change.
        violation : Violation or None
            Why not.
        """
        if list(wanted):
            return None, NeverChanges(state.changes + 1, self.title or self.name)
        return EnvState(state.cells, state.movers, state.changes + 1), None

    def explicit_rule(self, model: "ModelView"):
        """The kind's real rule for the explicit game (:class:`abstraction.exploration.ExplicitRule`).

        The base kind offers its game face as the rule
        (:class:`cases.kinds.face_rule.FaceRule`): exact when
        :attr:`face_exact`, an over-approximation otherwise.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        ExplicitRule
            With ``exact``, ``encode(state)`` and ``judge(...)`` for replays.

        Raises
        ------
        InputError
            When the rule cannot be built (too large, or no face).
        """
        from cases.kinds.face_rule import FaceRule

        try:
            face = self.game_face(model)
        except NotImplementedError as exc:
            raise InputError(str(exc)) from None
        return FaceRule(self, model, face)

    def solve_mission(self, model: "ModelView", compiled: Any, max_vertices: int, max_bytes: int | None
                      ) -> tuple[bool | None, str, int] | None:
        """The kind's own way to decide a mission, where it has one (the base kind has none: None).

        :func:`cases.missions.solve_mission` asks first; None sends the
        mission to the explicit product.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        compiled : CompiledMission
            The mission.
        max_vertices : int
            Budget of work.
        max_bytes : int or None
            Memory ceiling.

        Returns
        -------
        tuple or None
            ``(realizable, reason, work)``, ``realizable`` None for unknown.
        """
        return None

    # ---------------------------------------------------------------- solving
    def solve_game(self, model: "ModelView", *, method: str = "auto", budget: "Budget | None" = None
                   ) -> "MethodResult":
        """Decide the kind's game: try its methods in order (:attr:`methods`), or the one asked for.

        The one driver of every kind (:func:`cases.methods.solve_with_methods`):
        each method's refusal is collected, the first definite answer is
        returned (its counterexample replayed under the simulator's rule),
        and an answer whose steps are only bounds is tightened by a later
        exact method where one fits.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        method : str
            ``auto`` (the kind's methods in order) or one method's name.
        budget : Budget, optional
            Memory, work and (only when asked) time; default :class:`cases.methods.Budget`.

        Returns
        -------
        MethodResult
        """
        from cases.methods.driver import solve_with_methods

        return solve_with_methods(self, model, method, budget)

    def add_method(self, name: str, *, before: str | None = None) -> None:
        """Put a registered solving method in this kind's list (at the end, or before ``before``).

        Parameters
        ----------
        name : str
            A method of :func:`cases.methods.method_names`.
        before : str, optional
            A method already listed.

        Raises
        ------
        InputError
            For an unknown method, or a ``before`` not listed.
        """
        from cases.methods.registry import get_method

        get_method(name)
        listed = [m for m in self.methods if m != name]
        if before is None:
            listed.append(name)
        elif before not in listed:
            raise InputError(f"{before!r} is not a method of case kind {self.name!r}")
        else:
            listed.insert(listed.index(before), name)
        self.methods = tuple(listed)

    def initial_refinement(self, model: "ModelView", max_bytes: int) -> Any:
        """The refinement of its face the product game starts on (None: the coarse face).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        max_bytes : int
            The memory ceiling.

        Returns
        -------
        object or None
        """
        return None

    def schedule_matters(self, model: "ModelView") -> bool:
        """Does ``schedule = "paper"`` give another game than the constant period?

        The product game on the face models a constant period only; where
        the schedule matters it refuses the paper's (the explicit game keeps
        the schedule in its state).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        bool
        """
        return True

    def solve_product(self, model: "ModelView", *, method: Literal["auto", "explicit", "bitset"] = "auto",
                      max_bytes: int = DEFAULT_MAX_BYTES, refinement: Any = None) -> ProductSolution:
        """The product game of the kind's face and its attractor (the face-product and bitset methods).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        method : {"auto", "explicit", "bitset"}
            See :func:`abstraction.solve_product_game`.
        max_bytes : int
            Memory ceiling.
        refinement : object, optional
            A finer face from :meth:`refine` (:meth:`refined_face` builds it).

        Returns
        -------
        ProductSolution

        Raises
        ------
        GameTooLargeError
            Before allocating, when the game would not fit.
        UnsupportedParameterError
            For the paper's schedule where it matters.
        """
        self.check_schedule(model)
        world = model.world
        face = self.game_face(model) if refinement is None else self.refined_face(model, refinement)
        solved = solve_product_game(face, world.grid, world.static_blocked, world.start_cell,
                                    world.goal_cell, model.spec.period, method=method, max_bytes=max_bytes,
                                    size_hint=SIZE_HINT)
        return solved if refinement is None else replace(solved, refinement=refinement)

    def check_schedule(self, model: "ModelView") -> None:
        """Refuse the paper's schedule where it matters: the product game on the face models a constant period.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Raises
        ------
        UnsupportedParameterError
            For ``schedule = "paper"`` when :meth:`schedule_matters`.
        """
        if model.spec.schedule != "constant" and self.schedule_matters(model):
            raise UnsupportedParameterError(
                f"{self.title or self.name}: schedule = {model.spec.schedule!r} (changes after steps 1, 2, 4, 10, "
                f"34, ... for T = 1) cannot be represented by the product game on the face, which models a "
                f"constant period (the explicit game keeps the schedule in its state)")

    def never_blocked(self, model: "ModelView") -> str:
        """Why a replanning robot never lacks a path and reaches the goal with probability 1 ("" when not shown).

        The probability route (:func:`otg_games.probability.exact.case_probability`)
        answers 1 without a Markov model when a kind shows this: for the
        paper's wavefront (it follows a shortest path of the occupancy it
        sees and waits only when there is none) and so for the best planner
        too, under any schedule, any period and any bound on waiting.  The
        base class shows nothing.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        str
            The argument, "" when the kind cannot show it.
        """
        return ""

    def markov_reason(self, model: "ModelView") -> str:
        """Why the kind's random process is not a finite Markov model over its game states ("" when it is).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        str
        """
        return (f"{self.title or self.name}: its random process is not a finite Markov model over its game states "
                "(estimate it with otg sweep)")

    def change_probabilities(self, model: "ModelView", env: EnvModel, agent: np.ndarray, old: np.ndarray,
                             new: np.ndarray) -> np.ndarray:
        """The simulator's probability of each change ``old -> new`` with the agent in ``agent`` (its random model).

        Only kinds whose random process is a finite Markov model over their
        game states answer; the others refuse.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        env : EnvModel
            :meth:`game_face` of ``model``.
        agent, old, new : int64[k]
            Agent cells, game states before and after, one per change.

        Returns
        -------
        float64[k]

        Raises
        ------
        UnsupportedParameterError
            When the kind's random process is not a finite Markov model.
        """
        raise UnsupportedParameterError(self.markov_reason(model))

    def refined_face(self, model: "ModelView", refinement: Any) -> EnvModel:
        """The game face after a refinement from :meth:`refine`.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        refinement : object
            The kind's refinement (None: the coarsest face).

        Returns
        -------
        EnvModel

        Raises
        ------
        NotImplementedError
            In a kind that does not refine.
        """
        raise NotImplementedError(f"case kind {self.name!r} does not refine its game face")

    def refine(self, model: "ModelView", refinement: Any, violation: Violation) -> Any:
        """A finer game face after a spurious counterexample (None: this kind does not refine).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        refinement : object or None
            The refinement the spurious play came from.
        violation : Violation
            Why the play was spurious (the kind matches on its type).

        Returns
        -------
        object or None
            Passed back to :meth:`solve_product` as ``refinement``.
        """
        return None

    @property
    def slug(self) -> str:
        """A file-name word for the kind ("case-1"; the static world: "static")."""
        return f"case-{self.name}"

    def __repr__(self) -> str:
        return f"<case kind {self.name!r}>"
