"""Random tiny cases of every kind: worlds of at most 4 x 3 cells and small parameters (for exhaustive checks)."""

from __future__ import annotations

import numpy as np

from cases import build_case_spec, get_case_kind
from tests.cases.random_worlds import CELL, random_region, random_world


def random_movers(rng: np.random.Generator, world, n_movers: int) -> list[dict]:
    """Up to ``n_movers`` movers: a box of a half or a whole cell per axis, a region around it, a random step."""
    nx, ny = world.grid.shape
    movers = []
    for _ in range(n_movers):
        for _attempt in range(50):
            sx, sy = (0.2, 0.4)[int(rng.integers(0, 2))], (0.2, 0.4)[int(rng.integers(0, 2))]
            x0 = int(rng.integers(0, int(round(nx * CELL / 0.2)) - int(round(sx / 0.2)) + 1)) * 0.2
            y0 = int(rng.integers(0, int(round(ny * CELL / 0.2)) - int(round(sy / 0.2)) + 1)) * 0.2
            box = [[x0, x0 + sx], [y0, y0 + sy]]
            rx0 = int(rng.integers(0, int(round(x0 / 0.2)) + 1)) * 0.2
            ry0 = int(rng.integers(0, int(round(y0 / 0.2)) + 1)) * 0.2
            rx1 = x0 + sx + int(rng.integers(0, int(round((nx * CELL - x0 - sx) / 0.2)) + 1)) * 0.2
            ry1 = y0 + sy + int(rng.integers(0, int(round((ny * CELL - y0 - sy) / 0.2)) + 1)) * 0.2
            covers = world.grid.blocked_by_boxes([np.array(box)])
            if covers[world.start_cell] or covers[world.goal_cell]:
                continue
            movers.append({"box": box, "region": [[rx0, rx1], [ry0, ry1]],
                           "step": [float(rng.choice([0.0, 0.2, 0.4])), float(rng.choice([0.0, 0.2, 0.4]))]})
            break
    return movers


def random_tiny_case(rng: np.random.Generator, kind: str, schedule: str, *, max_x: int = 4, max_y: int = 3,
                     min_side: int = 2, max_movers: int = 2):
    """A tiny world and a case of ``kind`` read off the kind's own parameters; None when the draw fails.

    ``min_side = 1`` also draws worlds one cell wide; ``max_movers`` bounds case 4's movers (1 to it).
    """
    world = random_world(rng, max_x=max_x, max_y=max_y, min_side=min_side)
    if world is None:
        return None
    used = get_case_kind(kind).parameters
    params: dict = {"period": int(rng.integers(1, 3)), "schedule": schedule}
    if "region" in used:
        params["region"] = random_region(rng, world)
    if "count" in used:
        params["count"] = int(rng.integers(1, 3))
    if "max_total" in used:
        params["max_total"] = int(rng.integers(1, 3))
    if "movers" in used:
        movers = random_movers(rng, world, int(rng.integers(1, max_movers + 1)))
        if not movers:
            return None
        params["movers"] = movers
    try:
        return world, build_case_spec(world, kind, **params)
    except ValueError:
        return None
