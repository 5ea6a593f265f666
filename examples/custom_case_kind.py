"""Register your own case kind, and ``otg simulate`` / ``otg solve`` use it.

    python examples/custom_case_kind.py [OUT_DIR]

A kind is one class (:class:`cases.CaseKind`) that owns every rule of the
kind: its parameters, its simulator step, whether the robot waits, its game
face, and the replay of a game play.  This one is a *door*: the cells of
the region R are a door that closes at one change and opens at the next
(it cannot close on the robot: then it stays open one more period).  The
script registers it, checks its contract (the simulator inside the game
face), and runs the command line on a TOML scenario that says
``kind = "door"``.  Output goes to OUT_DIR (a temporary folder by default).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from abstraction import EnvComponent, EnvModel, InputError, check_box
from cases import CaseKind, EnvState, ReplayStep, build_case, check_case, register_case_kind, resolve_scenario
from cases.violations import RuleBroken
from otg_games.cli import main as otg

SCENARIO = """\
[world]
name = "door"
bounds = [[0, 4], [0, 2.4]]
h = 0.2
start = [0.2, 0.2]
goal = [3.8, 0.2]
obstacles = [[[1.6, 2.0], [0.0, 1.2]], [[1.6, 2.0], [1.6, 2.4]]]   # a wall with a one-cell doorway

[case]
kind = "door"
period = 2
region = [[1.6, 2.0], [1.2, 1.6]]                                   # the door itself
"""


class DoorKind(CaseKind):
    """A door over the region R: closed at every other change, never onto the robot."""

    name = "door"
    title = "the door"
    parameters = frozenset({"region"})
    waits_when_blocked = True  # the door opens again: worth waiting for

    def check_parameters(self, world, *, region, movers, prefix):
        if region is None:
            raise InputError(f"{prefix}.region is required for the door (its cells)")
        return check_box(region, world.ndim, f"{prefix}.region"), ()

    @staticmethod
    def door(model) -> np.ndarray:
        return np.flatnonzero(model.region_cells & ~model.protected)

    # simulator: close when open (unless the robot stands in the door), open when closed
    def step(self, model, rng, state, history):
        door = self.door(model)
        closing = state.cells.size == 0 and int(history[-1]) not in set(door.tolist())
        return EnvState(door if closing else door[:0], state.movers, state.changes + 1)

    # game face: value 0 open, value 1 closed; open may stay open (the simulator does when the robot is in it)
    def game_face(self, model) -> EnvModel:
        n = model.grid.n_cells
        occ = np.zeros((2, n), dtype=bool)
        occ[1, self.door(model)] = True
        comp = EnvComponent("door", occ, occ.copy(), np.array([0, 2, 3]), np.array([0, 1, 0]),
                            labels=["open", "closed"])
        return EnvModel((comp,), (0,), n)

    def abstract_state(self, model, env, state) -> int:
        return 0 if state.cells.size == 0 else 1

    def replay_change(self, model, env, old, new, covered, context, n_change):
        in_door = covered[-1] in set(self.door(model).tolist())
        expected = 1 if old == 0 and not in_door else 0
        ok = new == expected
        why = RuleBroken(n_change, f"the door goes {['open', 'closed'][expected]} here")
        return ReplayStep(ok, None if ok else why, context)


def run(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    register_case_kind(DoorKind, replace=True)
    toml = out / "door.toml"
    toml.write_text(SCENARIO)
    world, spec = resolve_scenario(str(toml))
    checked = check_case(build_case(world, spec))
    print(f"contract: {checked} simulated changes, each a move of the game face")
    code_sim = otg(["simulate", str(toml), "--seed", "1"])
    code_solve = otg(["solve", str(toml)])
    return code_sim or code_solve


if __name__ == "__main__":
    if len(sys.argv) > 1:
        raise SystemExit(run(Path(sys.argv[1])))
    with tempfile.TemporaryDirectory() as tmp:
        raise SystemExit(run(Path(tmp)))
