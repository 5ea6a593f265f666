"""Moving AI benchmark maps (``.map``) and scenarios (``.scen``).

Convention of the published optimal lengths: 8-connected, diagonal cost
√2, no corner cutting through blocked cells, (0, 0) top-left, x = column.
Terrain ``.`` and ``G`` are passable (``S`` swamp and ``W`` water are
treated as blocked here, as are ``@``, ``O`` and ``T``).

A map becomes a :class:`~abstraction.Grid` with h = 0.5 (unit cells), axis
0 = x (column) and axis 1 = y (row), so cell (x, y) has flat index
``x * height + y``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from abstraction import Grid, InputError

__all__ = ["MovingAIMap", "MovingAIScenario", "read_map", "read_scenarios"]

_PASSABLE = frozenset(".G")


@dataclass(frozen=True, eq=False)
class MovingAIMap:
    """A Moving AI map: ``blocked[x, y]`` is True on walls."""

    name: str
    width: int
    height: int
    blocked: np.ndarray

    @property
    def grid(self) -> Grid:
        """Unit cells over [0, width] x [0, height]."""
        return Grid([[0, self.width], [0, self.height]], 0.5)

    @property
    def blocked_flat(self) -> np.ndarray:
        """bool[n_cells] in the grid's flat order (x-major)."""
        return self.blocked.reshape(-1)

    def flat(self, x: int, y: int) -> int:
        """The flat cell of map column ``x`` and row ``y``.

        Parameters
        ----------
        x, y : int
            Column and row.

        Returns
        -------
        int
        """
        return int(x) * self.height + int(y)


@dataclass(frozen=True)
class MovingAIScenario:
    """One line of a ``.scen`` file."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def read_map(path: str | os.PathLike) -> MovingAIMap:
    """Read a ``type octile`` Moving AI map file.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    MovingAIMap

    Raises
    ------
    InputError
        When the file cannot be read or its header or rows are malformed.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        i += 1
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputError(f"{path}: the header needs 'height N' and 'width N' before 'map'") from None
    rows = lines[i + 1 : i + 1 + height]
    if len(rows) != height or any(len(r) < width for r in rows):
        raise InputError(f"{path}: expected {height} rows of {width} characters after 'map'")
    chars = np.array([list(r[:width]) for r in rows])  # [y, x]
    passable = np.isin(chars, list(_PASSABLE))
    return MovingAIMap(name=path.name, width=width, height=height, blocked=~passable.T.copy())


def read_scenarios(path: str | os.PathLike) -> list[MovingAIScenario]:
    """Read a ``version 1`` Moving AI scenario file.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    list of MovingAIScenario

    Raises
    ------
    InputError
        When the file cannot be read or a line is malformed (named).
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None
    out = []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.startswith("version"):
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise InputError(f"{path}, line {number}: expected 9 fields, got {len(parts)}")
        b, name, w, h, sx, sy, gx, gy, length = parts
        out.append(MovingAIScenario(int(b), name, int(w), int(h), (int(sx), int(sy)), (int(gx), int(gy)),
                                    float(length)))
    return out
