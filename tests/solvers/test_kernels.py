"""The array kernels behind the solvers, against plain loops."""

from __future__ import annotations

import numpy as np
import pytest

from solvers._kernels import pick_successor
from solvers.constants import NO_MOVE


@pytest.mark.parametrize("seed", range(60))
def test_pick_successor_takes_the_last_allowed_successor_of_every_mover(seed):
    """Both paths (a few movers: their rows; many: one pass over the edges) against a loop over the rows."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 40))
    degree = rng.integers(0, 5, size=n)
    indptr = np.concatenate([[0], np.cumsum(degree)]).astype(np.int64)
    indices = rng.integers(0, n, size=int(indptr[-1])).astype(np.int32)
    movers = rng.random(n) < (0.1 if seed % 2 else 0.9)
    allowed = rng.random(n) < 0.5
    got = pick_successor(indptr, indices, movers, allowed)
    for v in range(n):
        row = [int(w) for w in indices[indptr[v]:indptr[v + 1]] if allowed[w]]
        assert got[v] == (row[-1] if movers[v] and row else NO_MOVE)
