"""The built-in worlds of the paper and their case parameters.

``paper-2d`` (DESIGN.md): X = [0,10] x [0,8], h = 0.2 (25 x 20 cells),
start (0.6, 0.6), goal (9.4, 7.4); red bars O1 = [2.0,2.8] x [0,5.6],
O2 = [4.8,5.6] x [2.4,8.0], O3 = [7.2,8.0] x [0,5.6].  Cases 1-2 use the
compact region R = [2.8,4.8] x [3.2,6.4]; cases 1-3 count = 3 and
max_total = 12; case 4 has two movers, [4.0,4.4] x [1.2,1.6] roaming
[2.8,7.2] x [0,2.4] and [6.0,6.4] x [6.4,6.8] roaming [5.6,7.2] x [5.6,8.0],
each stepping up to [2h, h].

``paper-3d-a``: X = [0,10]^3, h = 0.2 (25^3 cells), start (1,1,1), goal
(9,5,5).  Three red bars standing on the floor, the 2D layout stretched
into a room: B1 = [2.6,3.4] x [0,6.4] x [0,10] (a wall with an opening at
y > 6.4), B2 = [5.6,6.4] x [3.6,10] x [0,10] (an opening at y < 3.6) and a
low bar B3 = [7.6,8.4] x [0,10] x [0,2.4] (fly over it, z > 2.4).  The
openings are wide (3.6 m) so that the drone, whose yaw and pitch are held
within ±30°, can turn through them.  Case 1 region: [3.4,5.6] x [4.0,8.0] x
[0,10] (between the walls); case 4 movers: a 0.4 m cube roaming the gap
of B1, another roaming the gap of B2.

``paper-3d-b``: same X, start and goal.  A wall across the room at
x ∈ [4.6,5.4] with a square window y, z ∈ [3.0,7.0] (four boxes) and two
pillars, P1 = [2.0,2.8] x [4.0,4.8] x [0,10] and P2 = [7.0,7.8] x
[1.6,2.4] x [0,10].  Case 1 region: [3.0,4.6] x [3.0,7.0] x [3.0,7.0]
(in front of the window); case 4 movers: a 0.4 m cube roaming the window
and one roaming behind the wall.

Every world reaches its goal in the static case (tested).
"""

from __future__ import annotations

from typing import Callable

from abstraction import InputError
from cases.kinds import case_kind_names, get_case_kind
from cases.parameters import build_case_spec
from cases.spec import CaseSpec
from cases.world import World, build_world

__all__ = ["WORLDS", "get_world", "paper_case", "list_worlds"]


def _paper_2d() -> World:
    return build_world(
        bounds=[[0, 10], [0, 8]], h=0.2, start=[0.6, 0.6], goal=[9.4, 7.4], name="paper-2d",
        obstacles=[
            [[2.0, 2.8], [0.0, 5.6]],
            [[4.8, 5.6], [2.4, 8.0]],
            [[7.2, 8.0], [0.0, 5.6]],
        ],
    )


def _paper_3d_a() -> World:
    return build_world(
        bounds=[[0, 10]] * 3, h=0.2, start=[1.0, 1.0, 1.0], goal=[9.0, 5.0, 5.0], name="paper-3d-a",
        obstacles=[
            [[2.6, 3.4], [0.0, 6.4], [0.0, 10.0]],
            [[5.6, 6.4], [3.6, 10.0], [0.0, 10.0]],
            [[7.6, 8.4], [0.0, 10.0], [0.0, 2.4]],
        ],
    )


def _paper_3d_b() -> World:
    wall_x = [4.6, 5.4]
    return build_world(
        bounds=[[0, 10]] * 3, h=0.2, start=[1.0, 1.0, 1.0], goal=[9.0, 5.0, 5.0], name="paper-3d-b",
        obstacles=[
            [wall_x, [0.0, 10.0], [0.0, 3.0]],
            [wall_x, [0.0, 10.0], [7.0, 10.0]],
            [wall_x, [0.0, 3.0], [3.0, 7.0]],
            [wall_x, [7.0, 10.0], [3.0, 7.0]],
            [[2.0, 2.8], [4.0, 4.8], [0.0, 10.0]],
            [[7.0, 7.8], [1.6, 2.4], [0.0, 10.0]],
        ],
    )


WORLDS: dict[str, tuple[Callable[[], World], str]] = {
    "paper-2d": (_paper_2d, "the paper's 2D world: three red bars, 25 x 20 cells"),
    "paper-3d-a": (_paper_3d_a, "3D room, two walls with side openings and a low bar, 25^3 cells"),
    "paper-3d-b": (_paper_3d_b, "3D room, a wall with a window and two pillars, 25^3 cells"),
}

_CASE_PARAMS: dict[str, dict] = {
    "paper-2d": {
        "region": [[2.8, 4.8], [3.2, 6.4]],
        "movers": [
            {"box": [[4.0, 4.4], [1.2, 1.6]], "region": [[2.8, 7.2], [0.0, 2.4]], "step": [0.4, 0.2]},
            {"box": [[6.0, 6.4], [6.4, 6.8]], "region": [[5.6, 7.2], [5.6, 8.0]], "step": [0.4, 0.2]},
        ],
    },
    "paper-3d-a": {
        "region": [[3.4, 5.6], [4.0, 8.0], [0.0, 10.0]],
        "movers": [
            {"box": [[2.8, 3.2], [7.0, 7.4], [4.0, 4.4]], "region": [[2.6, 3.4], [6.4, 10.0], [0.0, 10.0]]},
            {"box": [[5.8, 6.2], [2.0, 2.4], [4.0, 4.4]], "region": [[5.6, 6.4], [0.0, 3.6], [0.0, 10.0]]},
        ],
    },
    "paper-3d-b": {
        "region": [[3.0, 4.6], [3.0, 7.0], [3.0, 7.0]],
        "movers": [
            {"box": [[4.8, 5.2], [4.0, 4.4], [4.0, 4.4]], "region": [[4.6, 5.4], [3.0, 7.0], [3.0, 7.0]]},
            {"box": [[6.0, 6.4], [6.0, 6.4], [6.0, 6.4]], "region": [[5.4, 7.0], [3.0, 8.0], [2.0, 8.0]]},
        ],
    },
}


def list_worlds() -> list[tuple[str, str]]:
    """Every built-in world.

    Returns
    -------
    list of (str, str)
        ``(name, description)``.
    """
    return [(name, desc) for name, (_, desc) in WORLDS.items()]


def get_world(name: str) -> World:
    """A built-in world by name.

    Parameters
    ----------
    name : str
        ``paper-2d``, ``paper-3d-a`` or ``paper-3d-b``.

    Returns
    -------
    World

    Raises
    ------
    InputError
        For an unknown name.

    Examples
    --------
    >>> get_world("paper-2d").grid.shape
    (25, 20)
    """
    if name not in WORLDS:
        raise InputError(f"unknown world {name!r}; built-in worlds: {', '.join(WORLDS)}")
    return WORLDS[name][0]()


def paper_case(kind: str, world: str | World = "paper-2d", **options) -> CaseSpec:
    """The case ``kind`` with the paper's parameters for a built-in world.

    Parameters
    ----------
    kind : str
        A registered case kind.
    world : str or World
        Whose parameters (a world that is not built in gets the defaults).
    **options
        period, schedule, count, max_total, region, movers: override the
        paper's values (None keeps them).

    Returns
    -------
    CaseSpec

    Raises
    ------
    InputError
        For an unknown kind or a bad parameter.

    Examples
    --------
    >>> paper_case("4").movers[0].step.tolist()
    [0.4, 0.2]
    """
    w = get_world(world) if isinstance(world, str) else world
    if kind not in case_kind_names():
        raise InputError(f"unknown case {kind!r}; cases: {', '.join(case_kind_names())}")
    used = get_case_kind(kind).parameters
    params = dict(_CASE_PARAMS.get(w.name, {}))
    params.update({k: v for k, v in options.items() if v is not None})
    if "region" not in used and "region" not in options:
        params.pop("region", None)
    if "movers" not in used:
        params.pop("movers", None)
    return build_case_spec(w, kind, **params)
