"""Why an environment change is not one the simulator can make: small typed records.

A replay of a counterexample (:mod:`cases.replay`) judges every change by
the case kind's own rule (:meth:`cases.CaseKind.check_change`, the rule the
simulator samples from).  A change that breaks it is a :class:`Violation`;
callers match on the subclass (refinement of case 4's face reads
:class:`UnreachablePosition`), and :attr:`Violation.message` is for people.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Violation", "RuleBroken", "IllegalPlacement", "WrongCount", "ObstaclesVanished", "OneChangeOnly", "NeverChanges",
           "UnreachablePosition", "NoFreePosition", "NotTrapped", "FaceBlocksFreeCell"]


@dataclass(frozen=True)
class Violation:
    """A change the simulator cannot make (the base class).

    Attributes
    ----------
    change : int
        Which change (1 for the first; 0 when no one change is to blame).
    """

    change: int

    @property
    def detail(self) -> str:
        """What the rule forbids."""
        return "the simulator cannot make this change"

    @property
    def message(self) -> str:
        """One readable line."""
        return f"change {self.change}: {self.detail}" if self.change else self.detail

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class RuleBroken(Violation):
    """A rule of a kind's own (a user's kind says which, in its words).

    Attributes
    ----------
    why : str
        The rule the change breaks.
    """

    why: str = ""

    @property
    def detail(self) -> str:
        return self.why


@dataclass(frozen=True)
class IllegalPlacement(Violation):
    """New obstacles where the rule puts none.

    Attributes
    ----------
    cells : tuple of int
        The cells no obstacle may take now.
    rule : str
        Where the rule does put them.
    """

    cells: tuple[int, ...] = ()
    rule: str = ""

    @property
    def detail(self) -> str:
        return f"new obstacles appear only {self.rule}; the play puts one on {list(self.cells)}"


@dataclass(frozen=True)
class WrongCount(Violation):
    """Not the number of new cells the rule draws.

    Attributes
    ----------
    expected, got : int
    """

    expected: int = 0
    got: int = 0

    @property
    def detail(self) -> str:
        return f"exactly {self.expected} cells appear at this change, the play adds {self.got}"


@dataclass(frozen=True)
class ObstaclesVanished(Violation):
    """Obstacles that persist were removed."""

    @property
    def detail(self) -> str:
        return "accumulated obstacles vanished"


@dataclass(frozen=True)
class OneChangeOnly(Violation):
    """Case 1 changed again after its one change."""

    @property
    def detail(self) -> str:
        return "case 1 changes only once"


@dataclass(frozen=True)
class NeverChanges(Violation):
    """A kind whose environment never changes changed.

    Attributes
    ----------
    kind : str
    """

    kind: str = ""

    @property
    def detail(self) -> str:
        return f"{self.kind} never changes"


@dataclass(frozen=True)
class UnreachablePosition(Violation):
    """A mover asked to be where no displacement within its step takes it.

    Attributes
    ----------
    mover : int
    anchor : tuple of int
        The position (anchor or lattice indices) asked for.
    """

    mover: int = 0
    anchor: tuple[int, ...] = ()

    @property
    def detail(self) -> str:
        return f"mover {self.mover} cannot reach anchor {list(self.anchor)} within its step"


@dataclass(frozen=True)
class NoFreePosition(Violation):
    """No box of the asked anchor keeps off the banned cells.

    Attributes
    ----------
    mover : int
    anchor : tuple of int
    """

    mover: int = 0
    anchor: tuple[int, ...] = ()

    @property
    def detail(self) -> str:
        return (f"mover {self.mover} has no position in anchor {list(self.anchor)} off the covered path, the robot, "
                "the static obstacles and the goal")


@dataclass(frozen=True)
class NotTrapped(Violation):
    """The play does not end in a trap that can never open.

    Attributes
    ----------
    why : str
    """

    why: str = ""

    @property
    def detail(self) -> str:
        return self.why


@dataclass(frozen=True)
class FaceBlocksFreeCell(Violation):
    """The face game blocks a cell that the realised obstacles leave free.

    The face's robot then has fewer moves than the real one, so the face's
    win for the environment says nothing about the real game.

    Attributes
    ----------
    cell : int
        A cell the face blocks and the real state does not.
    """

    cell: int = 0

    @property
    def detail(self) -> str:
        return (f"the face game blocks cell {self.cell}, which the realised obstacles leave free: "
                "the real robot has a move the face's robot lacks")
