"""Random and hand-built games for the solver tests."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import numpy as np

from solvers import GameGraph

FAILED_DIR = Path(__file__).resolve().parents[2] / "failing-games"


def random_edges(rng, n, max_out=4, dead_fraction=0.1):
    """Random owners and edges; about ``dead_fraction`` of vertices are dead ends."""
    owner = rng.integers(0, 2, size=n)
    edges = []
    for v in range(n):
        if rng.random() < dead_fraction:
            continue
        k = int(rng.integers(1, max_out + 1))
        for w in rng.integers(0, n, size=k):
            edges.append((v, int(w)))
    return owner.tolist(), edges


def to_game(owner, edges):
    src = np.array([u for u, _ in edges], dtype=np.int64)
    dst = np.array([v for _, v in edges], dtype=np.int64)
    return GameGraph.from_edges(np.array(owner), src, dst)


@contextlib.contextmanager
def saved_on_failure(name, seed, owner, edges, **extra):
    """On an assertion failure, write the game to failing-games/ and name the seed."""
    try:
        yield
    except AssertionError as exc:
        FAILED_DIR.mkdir(exist_ok=True)
        path = FAILED_DIR / f"{name}-seed{seed}.json"
        path.write_text(json.dumps({"seed": seed, "owner": owner, "edges": edges, **extra}))
        raise AssertionError(f"{exc}\n(seed {seed}; game saved to {path})") from exc
