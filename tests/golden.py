"""Golden runs recorded before the case-registry restructure (issue 9).

``canonical`` reduces a trace to the fields that must not change (timings
left out); ``GRID_RUNS``, ``DRONE_RUNS`` and ``VERDICT_RUNS`` list what was
recorded.  The files under ``tests/data/golden/`` were written with the
code as it stood before the restructure (the commit "Golden traces and
verdicts recorded before the case-registry restructure");
``tests/test_golden.py`` compares today's runs with them.  The drone runs
were recorded again when issue 13 changed how the drone flies (the route
with priced reversals, the centreline tracker, inputs cut to reach their
bounds): they now guard that flight.
"""

from __future__ import annotations

import json
from pathlib import Path

GOLDEN_DIR = Path(__file__).resolve().parent / "data" / "golden"

#: (world, case kind, planner, seed) of the grid-agent runs.
GRID_RUNS = [(w, k, p, s) for w in ("paper-2d", "paper-3d-a") for k in ("static", "1", "2a", "2b", "3", "4")
             for p in ("wavefront", "astar") for s in (0, 1, 2)]
#: (world, case kind, seed) of the drone runs (constant schedule).
DRONE_RUNS = [("paper-3d-b", k, 0) for k in ("static", "1", "2b", "3", "4")]
#: (TOML scenario under tests/data, count override or None) of the recorded verdicts.
VERDICT_RUNS = [("doorway-2a.toml", None), ("doorway-2a.toml", 1), ("doorway-mover-blocks.toml", None),
                ("doorway-mover-penned.toml", None)]


def canonical(trace) -> dict:
    """The fields of a trace that the restructure must keep."""
    flight = getattr(trace, "flight", None)
    if flight is not None:
        drone = {"states": flight.states, "inputs": flight.inputs, "tau": flight.tau,
                 "initial_state": flight.initial_state, "repairs": flight.repairs,
                 "excluded_moves": flight.excluded_moves}
    else:
        drone = None
    return json.loads(json.dumps({
        "world": trace.world, "case": trace.case, "planner": trace.planner, "seed": trace.seed,
        "period": trace.period, "schedule": trace.schedule, "cells": trace.cells, "positions": trace.positions,
        "env_states": trace.env_states, "env_index": trace.env_index, "obstacles": trace.obstacles,
        "plans": [[p.step, p.path] for p in trace.plans], "outcome": trace.outcome.value,
        "message": trace.message, "drone": drone,
    }))


def golden_name(*parts) -> str:
    return "-".join(str(p) for p in parts).replace(".toml", "") + ".json"


def load_golden(name: str) -> dict:
    return json.loads((GOLDEN_DIR / name).read_text())
