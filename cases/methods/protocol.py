"""The contract of a solving method: what it proves, when it applies, what it returns.

A solving method decides "can the robot always reach the goal?" for a
:class:`cases.CaseModel`, in the manner of Oink's solver table: every
method is one object with

* ``name`` and a one-line ``description``;
* ``proves`` (:class:`Proves`): which verdicts it can prove and whether its
  steps are the exact minimax or only bounds of it;
* ``applies(model) -> Refusal | None``: a typed reason why it cannot run
  on this model (never an empty string), None when it can;
* ``estimate_bytes(model)``: an upper bound of its peak memory, checked
  against the budget before anything large is allocated;
* ``solve(model, budget) -> MethodResult``.

A case kind lists its methods in order (:attr:`cases.CaseKind.methods`);
one driver (:func:`cases.methods.solve_model`) tries them, collects the
refusals and returns the first definite answer.  The minimax number of
agent moves a method reports is always a bound of the *real* minimax (the
simulator's rule): ``steps_lower <= minimax <= steps_upper``.
"""

from __future__ import annotations

import enum
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, ClassVar, Literal

from abstraction import DEFAULT_MAX_BYTES, InputError

if TYPE_CHECKING:  # pragma: no cover
    from abstraction import ProductSolution

__all__ = [
    "Status", "Proves", "Budget", "MethodResult", "SolvingMethod", "MethodRefusedError",
    "Refusal", "NotListed", "ScheduleRefused", "ParameterRefused", "ShapeRefused", "NotApplicable", "MemoryRefused",
    "WorkRefused", "TimeRefused", "NoCertificate", "SpuriousCounterexample", "DEFAULT_MAX_WORK",
    "memory_ceiling", "ceiling_of", "gib_text",
]

#: Default work budget of a method: states, placements or nodes it may count before it gives up.
DEFAULT_MAX_WORK = 20_000_000


class Status(enum.Enum):
    """A method's answer."""

    WINNABLE = "winnable"
    NOT_WINNABLE = "not winnable"
    UNKNOWN = "unknown"

    @property
    def winnable(self) -> bool | None:
        """True, False, or None when unknown."""
        return {Status.WINNABLE: True, Status.NOT_WINNABLE: False, Status.UNKNOWN: None}[self]


@dataclass(frozen=True)
class Proves:
    """What a method can prove.

    Attributes
    ----------
    verdicts : frozenset of {"winnable", "not winnable"}
        The verdicts it can reach.
    steps : {"exact", "upper bound", "bounds"}
        Its winnable steps: the exact minimax, an upper bound (with the
        static shortest path below), or two bounds that meet only sometimes.
    """

    verdicts: frozenset[str]
    steps: Literal["exact", "upper bound", "bounds"]

    def describe(self) -> str:
        """One phrase: the verdicts and the steps.

        Returns
        -------
        str

        Examples
        --------
        >>> Proves(frozenset({"winnable"}), "upper bound").describe()
        'winnable (steps: upper bound)'
        """
        order = [v for v in ("winnable", "not winnable") if v in self.verdicts]
        return f"{' or '.join(order)} (steps: {self.steps})"


@dataclass(frozen=True)
class Budget:
    """How much a method may spend: memory, counted work and, only when asked, seconds.

    Work is counted (states explored, placements evaluated, search nodes),
    so that the same input gives the same answer on a quiet and on a
    loaded machine; ``time_limit`` exists only when the caller sets it,
    and a verdict it stops is named as such.

    Attributes
    ----------
    max_bytes : int
        Memory ceiling, checked before allocating.
    max_work : int
        Work units a method may count (each method says what it counts).
    time_limit : float or None
        Wall seconds, only when asked for (None: no clock).

    Examples
    --------
    >>> Budget().max_work
    20000000
    """

    max_bytes: int = DEFAULT_MAX_BYTES
    max_work: int = DEFAULT_MAX_WORK
    time_limit: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.max_bytes, int) or self.max_bytes <= 0:
            raise InputError(f"max_bytes must be a positive whole number, got {self.max_bytes!r}")
        if not isinstance(self.max_work, int) or self.max_work <= 0:
            raise InputError(f"max_work must be a positive whole number, got {self.max_work!r}")
        if self.time_limit is not None and not (isinstance(self.time_limit, (int, float)) and 0 < self.time_limit
                                                < float("inf")):
            raise InputError(f"time_limit must be a positive number of seconds, got {self.time_limit!r}")


_CEILING: ContextVar[int] = ContextVar("otg_memory_ceiling", default=DEFAULT_MAX_BYTES)


def memory_ceiling() -> int:
    """The memory ceiling of the method running now (the driver's budget; the default outside one).

    What is built once per model, before any method reads its budget (a
    placement face), is refused against this ceiling, so a user's lower
    ``--max-gib`` is honoured there too.

    Returns
    -------
    int
        Bytes.

    Examples
    --------
    >>> with ceiling_of(Budget(max_bytes=1024)):
    ...     memory_ceiling()
    1024
    """
    return _CEILING.get()


@contextmanager
def ceiling_of(budget: "Budget"):
    """Make ``budget.max_bytes`` the :func:`memory_ceiling` inside the block.

    Parameters
    ----------
    budget : Budget
        The running methods' budget.

    Yields
    ------
    None
    """
    token = _CEILING.set(int(budget.max_bytes))
    try:
        yield
    finally:
        _CEILING.reset(token)


# ------------------------------------------------------------------ refusals
@dataclass(frozen=True)
class Refusal:
    """Why a method did not decide a model (the base of a small typed tree).

    Callers match on the subclass; :attr:`message` is for people.

    Attributes
    ----------
    method : str
        The method that refused.
    """

    method: str

    @property
    def message(self) -> str:
        """One readable line."""
        return f"{self.method} does not apply"

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class NotListed(Refusal):
    """The method is not one of the kind's methods.

    Attributes
    ----------
    kind : str
    listed : tuple of str
        The kind's methods.
    """

    kind: str = ""
    listed: tuple[str, ...] = ()

    @property
    def message(self) -> str:
        return f"{self.method} is not a method of case kind {self.kind!r}; its methods: {', '.join(self.listed)}"


@dataclass(frozen=True)
class ScheduleRefused(Refusal):
    """The method handles another schedule.

    Attributes
    ----------
    schedule : str
        The model's.
    needs : str
        What the method handles.
    """

    schedule: str = ""
    needs: str = ""

    @property
    def message(self) -> str:
        return f"{self.method} handles {self.needs}, not schedule = {self.schedule!r}"


@dataclass(frozen=True)
class ParameterRefused(Refusal):
    """A parameter's value is outside what the method handles.

    Attributes
    ----------
    parameter : str
    value : object
    needs : str
    """

    parameter: str = ""
    value: Any = None
    needs: str = ""

    @property
    def message(self) -> str:
        return f"{self.method} needs {self.needs} ({self.parameter} = {self.value!r})"


@dataclass(frozen=True)
class ShapeRefused(Refusal):
    """The model's shape is not one the method's argument covers (a structural precondition).

    Attributes
    ----------
    needs : str
        What it would need.
    """

    needs: str = ""

    @property
    def message(self) -> str:
        return f"{self.method} needs {self.needs}"


@dataclass(frozen=True)
class NotApplicable(Refusal):
    """The method's own check of the model says no, in its own words.

    Attributes
    ----------
    why : str
        What the check found.
    """

    why: str = ""

    @property
    def message(self) -> str:
        return f"the {self.method} method does not apply: {self.why}"


@dataclass(frozen=True)
class MemoryRefused(Refusal):
    """The method's estimate is over the memory ceiling (checked before allocating).

    Attributes
    ----------
    estimate_bytes : int
    max_bytes : int
    what : str
        What the estimate covers.
    """

    estimate_bytes: int = 0
    max_bytes: int = 0
    what: str = ""

    @property
    def message(self) -> str:
        return (f"{self.method} needs about {gib_text(self.estimate_bytes)}, over the ceiling of {gib_text(self.max_bytes)}"
                + (f" ({self.what})" if self.what else ""))


@dataclass(frozen=True)
class WorkRefused(Refusal):
    """The method passed its work budget (counted, so the same on every machine).

    Attributes
    ----------
    used : int
        Work counted when it stopped (at least the budget).
    max_work : int
    unit : str
        What it counts ("states", "placements").
    """

    used: int = 0
    max_work: int = 0
    unit: str = "work units"

    @property
    def message(self) -> str:
        return f"{self.method} passed its budget of {self.max_work:,} {self.unit}"


@dataclass(frozen=True)
class TimeRefused(Refusal):
    """The method passed a time limit the caller set (the only budget that depends on the machine).

    Attributes
    ----------
    seconds : float
    """

    seconds: float = 0.0

    @property
    def message(self) -> str:
        return f"{self.method} passed the time limit of {self.seconds:g} s that was asked for"


@dataclass(frozen=True)
class NoCertificate(Refusal):
    """The method ran and found no certificate (its sufficient condition does not hold here).

    Attributes
    ----------
    why : str
    """

    why: str = ""

    @property
    def message(self) -> str:
        return f"{self.method}: {self.why}"


@dataclass(frozen=True)
class SpuriousCounterexample(Refusal):
    """The method's environment win did not replay under the simulator's rule.

    Attributes
    ----------
    violation : object
        The typed violation of the replay (:class:`cases.replay.Violation`).
    """

    violation: Any = None

    @property
    def message(self) -> str:
        return f"{self.method}: its counterexample is spurious ({self.violation})"


def gib_text(n: int) -> str:
    """Bytes as GiB with enough digits to tell a small ceiling from zero.

    Parameters
    ----------
    n : int
        Bytes.

    Returns
    -------
    str

    Examples
    --------
    >>> gib_text(3 * 2**30), gib_text(2**20)
    ('3.00 GiB', '9.77e-04 GiB')
    """
    g = n / 1024**3
    return f"{g:.2f} GiB" if g >= 0.01 or g == 0 else f"{g:.2e} GiB"


class MethodRefusedError(InputError):
    """A forced method (``--method NAME``) refused the model; carries the typed refusal.

    Parameters
    ----------
    refusal : Refusal
    """

    def __init__(self, refusal: Refusal) -> None:
        super().__init__(refusal.message)
        self.refusal = refusal


# -------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class MethodResult:
    """A method's answer with its witness.

    Attributes
    ----------
    method : str
        The method that answered.
    status : Status
    steps_lower, steps_upper : int or None
        Bounds of the real minimax number of agent moves:
        ``steps_lower <= minimax <= steps_upper``.  When winnable,
        ``steps_upper`` is what the strategy guarantees; None when no bound
        is known (``steps_upper`` None: no strategy is known to win).
    strategy : object or None
        Winnable: the planner's strategy (:class:`abstraction.Strategy`).
    observe : callable or None
        ``observe(model, state, history) -> observation`` for the strategy's
        view (None: it reads only the occupancy and the change count).
    env_script : object or None
        Not winnable: the environment's counter-strategy, replayed in the
        simulator (:class:`cases.PlacementScript` or :class:`cases.MoverScript`).
    reason : str
        How the answer was reached, or why it is unknown.
    refusal : Refusal or None
        Unknown: the typed reason.
    product : ProductSolution or None
        The product-game methods' own result (game, encoding, strategies).
    game : object or None
        The explicit method's explored game (:class:`abstraction.ExploredGame`).
    vertices : int
    edges : int or None
    build_seconds, solve_seconds : float
    work : int
        Work counted (the method's own unit).
    refinement : object
        The face refinement the answer came from (case 4), None otherwise.
    notes : tuple of Refusal
        What the methods tried before this one said.
    replay : ReplayedPlay or None
        Not winnable: the counterexample as the simulator's rule replayed it
        (:func:`cases.replay.check_counterexample`).
    """

    method: str
    status: Status
    steps_lower: int | None = None
    steps_upper: int | None = None
    strategy: Any = field(default=None, repr=False)
    observe: Any = field(default=None, repr=False)
    env_script: Any = field(default=None, repr=False)
    reason: str = ""
    refusal: Refusal | None = None
    product: "ProductSolution | None" = field(default=None, repr=False)
    game: Any = field(default=None, repr=False)
    vertices: int = 0
    edges: int | None = None
    build_seconds: float = 0.0
    solve_seconds: float = 0.0
    work: int = 0
    refinement: Any = None
    notes: tuple[Refusal, ...] = ()
    replay: Any = field(default=None, repr=False)

    @property
    def winnable(self) -> bool | None:
        """True, False, or None when unknown."""
        return self.status.winnable

    @property
    def definite(self) -> bool:
        """Winnable or not winnable."""
        return self.status is not Status.UNKNOWN

    @property
    def steps_exact(self) -> bool:
        """The bounds meet: the minimax is known exactly."""
        return self.steps_lower is not None and self.steps_lower == self.steps_upper

    def with_(self, **changes: Any) -> "MethodResult":
        """A copy with ``changes`` (a frozen dataclass's replace).

        Parameters
        ----------
        **changes
            Fields to change.

        Returns
        -------
        MethodResult
        """
        return replace(self, **changes)


# --------------------------------------------------------------------- method
class SolvingMethod:
    """Base class of a solving method; see the module docstring.

    Class attributes
    ----------------
    name : str
        The registry key (``otg solve --method NAME``).
    description : str
        One line for ``otg methods``.
    proves : Proves
        What it can prove.
    work_unit : str
        What its work budget counts.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    proves: ClassVar[Proves] = Proves(frozenset(), "bounds")
    work_unit: ClassVar[str] = "work units"

    def applies(self, model: Any) -> Refusal | None:
        """Why this method cannot run on ``model`` (None when it can).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        Refusal or None
        """
        return None

    def estimate_bytes(self, model: Any) -> int:
        """An upper bound of the method's peak memory on ``model`` (0: negligible).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        int
        """
        return 0

    def solve(self, model: Any, budget: Budget) -> MethodResult:
        """Decide ``model`` within ``budget``.

        Parameters
        ----------
        model : CaseModel
            The world and case (the method applies to it).
        budget : Budget
            Memory, work and (only when asked) time.

        Returns
        -------
        MethodResult

        Raises
        ------
        NotImplementedError
            In the base class.
        """
        raise NotImplementedError(f"solving method {self.name!r} defines no solve")

    def result(self, status: Status, **fields: Any) -> MethodResult:
        """A :class:`MethodResult` of this method.

        Parameters
        ----------
        status : Status
            The verdict.
        **fields
            The result's other fields.

        Returns
        -------
        MethodResult
        """
        return MethodResult(method=self.name, status=status, **fields)

    def unknown(self, refusal: Refusal, **fields: Any) -> MethodResult:
        """An unknown answer carrying its typed reason.

        Parameters
        ----------
        refusal : Refusal
            Why the method did not decide.
        **fields
            The result's other fields (bounds known so far).

        Returns
        -------
        MethodResult
        """
        return MethodResult(method=self.name, status=Status.UNKNOWN, refusal=refusal,
                            reason=fields.pop("reason", refusal.message), **fields)

    def __repr__(self) -> str:
        return f"<solving method {self.name!r}>"
