"""Case 4, the movers, as a package: its rules, its faces, its exact positions, its structural methods.

* :mod:`cases.kinds.case4.rules` — :class:`Case4`: parameters, the
  simulator's step and its one legality test, the replay of a face play,
  refinement driven by typed violations;
* :mod:`cases.kinds.case4.faces` — the anchor faces (coarse, refined, the
  step face), each component carrying its widths (:class:`MoverComponent`);
* :mod:`cases.kinds.case4.lattice` — the exact positions of a mover, the
  rule of the explicit game (:class:`MoverRule`);
* :mod:`cases.kinds.case4.methods` — outrun, wait-frozen, gap-routes,
  joint-routes: entries of the method registry;
* :mod:`cases.kinds.case4.frozen` — frozen-movers: the exact game with some
  movers held at their start (a trap there is real);
* :mod:`cases.kinds.case4.fenced` — fenced-movers: the movers the robot
  can keep clear of fenced off, the rest decided (a win there is real);
* :mod:`cases.kinds.case4.chasing` — chasing-movers: the exact game with the
  movers chasing the robot by a fixed rule (a trap there is real).
"""

from cases.kinds.case4.faces import MoverComponent, gap_face, step_refinement
from cases.kinds.case4.lattice import MoverLattice, MoverRule, box_is_legal, mover_lattice
from cases.kinds.case4.rules import MOVER_RETRIES, Case4, default_step
from cases.kinds.case4.methods import BitRows, GapRoutes, JointRoutes, MoverScript, Outrun, WaitFrozen
from cases.kinds.case4.frozen import FrozenMovers
from cases.kinds.case4.chasing import ChasingMovers
from cases.kinds.case4.fenced import FencedMovers

__all__ = ["Case4", "MOVER_RETRIES", "default_step", "MoverComponent", "gap_face", "step_refinement",
           "MoverLattice", "MoverRule", "box_is_legal", "mover_lattice", "Outrun", "WaitFrozen", "GapRoutes",
           "JointRoutes", "BitRows", "MoverScript", "FrozenMovers", "ChasingMovers", "FencedMovers"]
