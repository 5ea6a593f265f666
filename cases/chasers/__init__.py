"""Obstacles that chase the robot: one block moving cell by cell, allowed onto the robot (slugs' benchmarks).

The paper's movers never move onto the robot; the obstacles of the reactive
synthesis benchmarks do, and the robot must keep out of their way (a
mission's ``G !hit``).  :class:`ChaserKind` is such a kind, one class for a
family, configured per instance and registered under its own name with
:func:`cases.register_case_kind` (:func:`register_chaser`):

* the obstacle is ``[[case.movers]]``'s one box, aligned to the cells (its
  ``region``, default the whole box X, is where it may roam; it never
  covers a static obstacle's cell); a ``step`` key, if written, must be one
  cell per axis (the kind's moves are fixed);
* every change (``period = 1``: every step) it moves by one of the kind's
  offsets in cells: ``"king"``, -1, 0 or +1 on each axis, or ``"rook"``,
  at most one cell along at most one axis; it stays on the grid (a move
  out of its region is no move);
* ``half_speed``: after a change in which it moved it must stand still,
  unless it spends a glitch; ``case.count`` is the glitch budget ``c``
  (0 allowed), and it starts as if it had just moved (it must stand still
  at the first change unless it spends one) — R. Ehlers' moving-obstacle
  evasion family;
* it may move onto the robot, and the robot may step where it stands now
  (it leaves before the step is judged): only the mission judges a
  collision (``hit``), on the state after both have moved.

Its explicit rule (:class:`ChaserRule`) is the simulator's own (exact) and
its simulator draws uniformly among the same legal moves.
:meth:`ChaserKind.solve_mission` decides the evasion mission ``G !hit``
symbolically, on boolean arrays over every (robot cell, obstacle position)
pair (:func:`evasion_winning`), one layer per glitch count: the greatest
fixpoint "safe, and some robot move after which every obstacle move stays
winning", with the robot's moves a dilation and the obstacle's an erosion of
the arrays along their axes.  It applies to that mission on a world without
static obstacles under the constant schedule of period 1; every other
mission on these kinds goes through the explicit product.

>>> kind = register_chaser("evasion-doc", moves="king", half_speed=True)
>>> kind.title
'the chasing obstacle (evasion-doc)'
>>> from cases import unregister_case_kind
>>> unregister_case_kind("evasion-doc")
"""

from cases.chasers.evasion import evasion_winning
from cases.chasers.kind import ChaserKind, register_chaser
from cases.chasers.rule import CHASER_MOVES, ChaserRule, ChaserState

__all__ = ["ChaserKind", "ChaserRule", "ChaserState", "register_chaser", "evasion_winning", "CHASER_MOVES"]
