"""One state of a simulated environment (the simulator face's currency)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["EnvState"]


@dataclass(frozen=True, eq=False)
class EnvState:
    """One state of the environment.

    Attributes
    ----------
    cells : int64[k], sorted
        Dynamic obstacle cells (cases 1-3).
    movers : float[m, n, 2]
        Current boxes of the case-4 movers (empty elsewhere).
    changes : int
        Number of environment changes so far.
    """

    cells: np.ndarray
    movers: np.ndarray
    changes: int = 0

    def to_json(self) -> dict:
        """The state as plain lists (what a trace stores).

        Returns
        -------
        dict
            ``{"cells": [...], "movers": [...], "changes": n}``.
        """
        return {"cells": self.cells.tolist(), "movers": self.movers.tolist(), "changes": self.changes}

    @classmethod
    def from_json(cls, data: dict, ndim: int) -> "EnvState":
        """The inverse of :meth:`to_json`.

        Parameters
        ----------
        data : dict
            As written by :meth:`to_json`.
        ndim : int
            The world's dimension (shapes an empty mover list).

        Returns
        -------
        EnvState
        """
        movers = np.asarray(data.get("movers", []), dtype=float).reshape(-1, ndim, 2)
        return cls(cells=np.asarray(data.get("cells", []), dtype=np.int64), movers=movers,
                   changes=int(data.get("changes", 0)))
