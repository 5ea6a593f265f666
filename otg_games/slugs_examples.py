"""slugs' two GR(1) benchmarks, built through the research API as scenarios and missions.

Both obstacles are :class:`cases.chasers.ChaserKind` kinds registered with
:func:`cases.register_case_kind` (through :func:`cases.chasers.register_chaser`);
the missions are :func:`cases.missions.build_mission` missions.  Cells are
one unit wide (``h = 0.5``), so cell (x, y) is the box [x, x+1] x [y, y+1];
the published examples count y downwards, which changes nothing here.

* :func:`evasion_scenario` — R. Ehlers' moving-obstacle evasion family: an
  N x N grid, the robot in corner (0, 0), a 2 x 2 block in the opposite
  corner moving by -1, 0 or +1 on each axis at half speed with at most c
  glitches; the mission ``G !hit``.  Known answer: realizable iff the robot
  can evade forever (../shared/BENCHMARKS.md, section 6).
* :func:`delivery_scenario` — the grid delivery-with-evasion example: 24 x 8
  cells, walls at rows 2 and 5 for x in 4..19 and the block x 11..12,
  y 3..4; a 2 x 2 obstacle from (16, 6) moving at most one cell along at most
  one axis, assumed to visit corner (11, 6) infinitely often; an input
  ``request``; two pending flags; the robot keeps off the obstacle and clears
  each flag infinitely often.

>>> world, spec, mission = evasion_scenario(8, 0)
>>> world.grid.shape, spec.kind, spec.count, mission.text
((8, 8), 'evasion', 0, 'G !hit')
"""

from __future__ import annotations

from abstraction import check_whole_number
from cases import CaseSpec, World, build_case_spec, build_world
from cases.chasers import register_chaser
from cases.missions import Mission, build_mission

__all__ = ["evasion_scenario", "delivery_scenario", "EVASION_KIND", "DELIVERY_KIND", "EVASION_PUBLISHED"]

#: The kinds' registry names.
EVASION_KIND, DELIVERY_KIND = "evasion", "delivery-obstacle"
#: The evasion family's published configurations: (N, c, realizable), None where unknown.
EVASION_PUBLISHED = ((8, 0, True), (8, 1, False), (16, 3, True), (16, 4, False), (24, 7, True), (24, 8, False),
                     (32, 11, True), (32, 12, False), (48, 19, True), (48, 20, False), (64, 27, True),
                     (64, 28, False), (96, 43, True), (96, 44, False), (128, 59, None), (128, 60, None))


def evasion_scenario(n: int, c: int) -> tuple[World, CaseSpec, Mission]:
    """The evasion benchmark on an ``n`` x ``n`` grid with ``c`` glitches.

    Parameters
    ----------
    n : int
        Grid side, at least 3.
    c : int
        Glitch budget, at least 0.

    Returns
    -------
    world : World
    spec : CaseSpec
        Kind ``evasion`` (registered here), period 1, ``count`` = c.
    mission : Mission
        ``G !hit``.

    Examples
    --------
    >>> from cases import build_case
    >>> from cases.missions import solve_mission
    >>> world, spec, mission = evasion_scenario(8, 1)
    >>> solve_mission(build_case(world, spec), mission).realizable
    False
    """
    n = check_whole_number(n, "n", minimum=3)
    c = check_whole_number(c, "c", minimum=0)
    register_chaser(EVASION_KIND, moves="king", half_speed=True)
    world = build_world(bounds=[[0, n], [0, n]], h=0.5, start=[0.5, 0.5], goal=[n - 2.5, 0.5],
                        name=f"evasion-{n}", corner_cutting=True)
    spec = build_case_spec(world, EVASION_KIND, period=1, count=c, movers=[{"box": [[n - 2, n], [n - 2, n]]}])
    return world, spec, build_mission(world, avoid=["hit"])


def delivery_scenario() -> tuple[World, CaseSpec, Mission]:
    """slugs' grid delivery-with-evasion example (module docstring).

    Returns
    -------
    world : World
    spec : CaseSpec
        Kind ``delivery-obstacle`` (registered here: rook moves, full speed), period 1.
    mission : Mission
        ``(G F home) -> (G !hit & G F !pending1 & G F !pending2)`` with the two flags.

    Examples
    --------
    >>> world, spec, mission = delivery_scenario()
    >>> world.grid.shape, sorted(mission.flags)
    ((24, 8), ['pending1', 'pending2'])
    """
    register_chaser(DELIVERY_KIND, moves="rook", half_speed=False)
    walls = [[[4, 20], [2, 3]], [[4, 20], [5, 6]], [[11, 13], [3, 5]]]
    world = build_world(bounds=[[0, 24], [0, 8]], h=0.5, start=[0.5, 0.5], goal=[23.5, 0.5], obstacles=walls,
                        name="slugs-delivery", corner_cutting=True)
    spec = build_case_spec(world, DELIVERY_KIND, period=1, movers=[{"box": [[16, 18], [6, 8]]}])
    mission = build_mission(
        world,
        regions={"region1": [[9, 11], [3, 5]], "region2": [[13, 15], [3, 5]]},
        events={"home": {"mover": 1, "box": [[11, 13], [6, 8]]}},
        inputs=["request"],
        flags={"pending1": {"set": "request", "clear": "region1"},
               "pending2": {"set": "region1 & pending1", "clear": "region2"}},
        assume=["G F home"],
        guarantee=["G !hit", "G F !pending1", "G F !pending2"],
    )
    return world, spec, mission
