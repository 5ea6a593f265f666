"""Worlds: a workspace X, its grid, static box obstacles, start and goal."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from abstraction import Grid, InputError, check_box, check_point

__all__ = ["World", "build_world"]


@dataclass(frozen=True, eq=False)
class World:
    """A static world.  Build it with :func:`build_world`, which validates.

    Attributes
    ----------
    name : str
    grid : Grid
    start, goal : float[n]
        Points in X; their cells must be free of static obstacles.
    obstacles : float[k, n, 2]
        Static closed boxes, per axis ``[lo, hi]``.
    """

    name: str
    grid: Grid
    start: np.ndarray
    goal: np.ndarray
    obstacles: np.ndarray = field(repr=False)

    @property
    def ndim(self) -> int:
        return self.grid.ndim

    @cached_property
    def static_blocked(self) -> np.ndarray:
        """bool[n_cells]: cells blocked by the static obstacles."""
        mask = self.grid.blocked_by_boxes(self.obstacles)
        mask.flags.writeable = False
        return mask

    @cached_property
    def start_cell(self) -> int:
        """Flat index of the start cell."""
        return int(self.grid.point_to_flat(self.start))

    @cached_property
    def goal_cell(self) -> int:
        """Flat index of the goal cell."""
        return int(self.grid.point_to_flat(self.goal))

    @property
    def rules(self) -> dict[str, Any]:
        """The grid's cell and move rules: ``{"corner_cutting": bool, "obstacle_rule": str}``."""
        return {"corner_cutting": self.grid.corner_cutting, "obstacle_rule": self.grid.obstacle_rule}

    def with_rules(self, corner_cutting: bool | None = None, obstacle_rule: str | None = None) -> "World":
        """The same world under other grid rules (None keeps a rule), validated again.

        Parameters
        ----------
        corner_cutting : bool, optional
            The new move rule (default: unchanged).
        obstacle_rule : {"overlap", "touch"}, optional
            The new obstacle rule (default: unchanged).

        Returns
        -------
        World

        Raises
        ------
        InputError
            For a bad rule, or a start or goal the new rule blocks.

        Examples
        --------
        >>> w = build_world([[0, 5], [0, 2]], 0.5, [0.2, 0.2], [4.8, 1.8], [[[2.0, 3.0], [0, 1.0]]])
        >>> int(w.static_blocked.sum()), int(w.with_rules(obstacle_rule="touch").static_blocked.sum())
        (1, 6)
        """
        rules = self.rules
        if corner_cutting is not None:
            rules["corner_cutting"] = corner_cutting
        if obstacle_rule is not None:
            rules["obstacle_rule"] = obstacle_rule
        if rules == self.rules:
            return self
        return build_world(self.grid.bounds, self.grid.h, self.start, self.goal, self.obstacles, self.name, **rules)

    def describe(self) -> str:
        """One line: name, dimension, cells, obstacles (and the grid's rules when not the defaults).

        Returns
        -------
        str
        """
        shape = " x ".join(map(str, self.grid.shape))
        rules = []
        if self.grid.corner_cutting:
            rules.append("corner cutting")
        if self.grid.obstacle_rule != "overlap":
            rules.append(f"obstacles block the cells they {self.grid.obstacle_rule}")
        return (f"{self.name}: {self.ndim}D, X = {self.grid.bounds.tolist()}, h = {self.grid.h}, "
                f"{shape} cells, {len(self.obstacles)} static obstacles" + "".join(f", {r}" for r in rules))


def build_world(
    bounds: Any,
    h: float,
    start: Any,
    goal: Any,
    obstacles: Any = (),
    name: str = "world",
    corner_cutting: bool = False,
    obstacle_rule: str = "overlap",
) -> World:
    """Validate the pieces of a world and build it.

    Parameters
    ----------
    bounds : array-like (n, 2)
        X, one ``[lo, hi]`` per axis.
    h : float
        Cell half-width.
    start, goal : array-like (n,)
        Points in X, in free cells.
    obstacles : sequence of boxes
        Static closed boxes, per axis ``[lo, hi]``.
    name : str
        Shown in output and figures.
    corner_cutting : bool
        The paper-literal move rule (see :class:`abstraction.Grid`).
    obstacle_rule : {"overlap", "touch"}
        ``"touch"``: the paper's ``IsObstacle`` (a cell touching a box is
        blocked); default ``"overlap"``: positive overlap on every axis.

    Returns
    -------
    World

    Raises
    ------
    InputError
        Naming the bad field: bounds, h, start, goal, obstacles[i].

    Examples
    --------
    >>> w = build_world([[0, 3], [0, 2]], 0.5, [0.2, 0.2], [2.8, 1.8], [[[1.0, 2.0], [0, 1.0]]])
    >>> w.grid.shape, w.start_cell, w.goal_cell, np.flatnonzero(w.static_blocked).tolist()
    ((3, 2), 0, 5, [2])
    """
    grid = Grid(bounds, h, corner_cutting=corner_cutting, obstacle_rule=obstacle_rule)
    ndim = grid.ndim
    start_pt = check_point(start, ndim, "start")
    goal_pt = check_point(goal, ndim, "goal")
    boxes = []
    try:
        items = list(obstacles)
    except TypeError:
        raise InputError(f"obstacles must be a list of boxes, got {obstacles!r}") from None
    for i, box in enumerate(items):
        checked = check_box(box, ndim, f"obstacles[{i}]")
        if grid.obstacle_rule == "touch":
            outside = np.any(checked[:, 1] < grid.lo) or np.any(checked[:, 0] > grid.hi)
        else:
            outside = np.any(checked[:, 1] <= grid.lo) or np.any(checked[:, 0] >= grid.hi)
        if outside:
            raise InputError(f"obstacles[{i}] {checked.tolist()} lies entirely outside X = {grid.bounds.tolist()}")
        boxes.append(checked)
    box_arr = np.asarray(boxes, dtype=float).reshape(len(boxes), ndim, 2)
    box_arr.flags.writeable = False
    world = World(name=str(name), grid=grid, start=start_pt, goal=goal_pt, obstacles=box_arr)
    for label, point in (("start", start_pt), ("goal", goal_pt)):
        cell = int(grid.point_to_flat(point, label))
        if world.static_blocked[cell]:
            raise InputError(f"{label} {point.tolist()} lies in a cell blocked by a static obstacle")
    if world.start_cell == world.goal_cell:
        raise InputError(f"start and goal lie in the same cell {world.start_cell}; nothing to plan")
    return world
