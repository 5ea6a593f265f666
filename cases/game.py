"""A world and a case -> the product game (vertices, edges, encoding).

The construction itself is :func:`abstraction.build_product_game`; this
module supplies the game face of the case and the size guard.
"""

from __future__ import annotations

from typing import Literal

from abstraction import (
    DEFAULT_MAX_BYTES, GameEncoding, GameSize, build_product_game, estimate_product_size,
)
from cases.game_face import game_face
from cases.kinds import SIZE_HINT
from cases.models import build_case
from cases.spec import CaseSpec
from cases.world import World
from solvers import GameGraph

__all__ = ["build_game", "estimate_game_size"]


def _max_bytes(max_gib: float | None) -> int:
    return DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3)


def estimate_game_size(world: World, case: CaseSpec) -> GameSize:
    """Vertices, edges and bytes of the game of ``case`` on ``world``, before building it.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    case : CaseSpec
        The case (kind and parameters).

    Returns
    -------
    GameSize

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> size = estimate_game_size(get_world("paper-2d"), paper_case("4"))
    >>> size.vertices > 10**5, size.bytes < 4 * 1024**3
    (True, True)
    """
    env = game_face(build_case(world, case))
    return estimate_product_size(env, world.grid, world.static_blocked, case.period)


def build_game(world: World, case: CaseSpec, *, max_gib: float | None = None,
               collision: Literal["forbid", "lose"] = "forbid",
               connectivity: Literal["full", "axis"] = "full") -> tuple[GameGraph, GameEncoding]:
    """The product game of ``case`` on ``world`` and what its vertices mean.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    case : CaseSpec
        The case (kind and parameters).
    max_gib : float, optional
        Memory ceiling (default 4 GiB).
    collision : {"forbid", "lose"}
        An obstacle on the robot's cell: a move the environment may not make, or a loss for the robot.
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    game : GameGraph
    encoding : GameEncoding

    Raises
    ------
    GameTooLargeError
        Before allocating, when the estimate is over ``max_gib``; the
        message gives the estimate and what to reduce.
    """
    env = game_face(build_case(world, case))
    return build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                              case.period, collision=collision, connectivity=connectivity,
                              max_bytes=_max_bytes(max_gib), size_hint=SIZE_HINT)
