"""The simulator face of every case: determinism and the rules of DESIGN.md."""

import numpy as np
import pytest

from cases import CASE_KINDS, build_case, get_world, paper_case
from otg_games.loop import run_on_the_go

WORLDS = ["paper-2d", "paper-3d-a", "paper-3d-b"]


def walk(model, rng, changes=15):
    """Drive the simulator with a fixed agent walk; yield (state, history)."""
    world = model.world
    state = model.reset()
    history = [world.start_cell]
    free = np.flatnonzero(~world.static_blocked)
    for _ in range(changes):
        new = model.step(rng, state, history)
        yield state, new, list(history)
        state = new
        occ = model.occupancy(state) | world.static_blocked
        options = free[~occ[free]]
        history.append(int(rng.choice(options)))


@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("kind", CASE_KINDS)
def test_same_seed_same_trace(world, kind):
    w = get_world(world)
    a = run_on_the_go(w, paper_case(kind, w), seed=11, max_steps=60)
    b = run_on_the_go(w, paper_case(kind, w), seed=11, max_steps=60)
    assert a.cells == b.cells and a.obstacles == b.obstacles and a.outcome == b.outcome


@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("kind", CASE_KINDS)
@pytest.mark.parametrize("seed", range(3))
def test_rules_of_every_case(world, kind, seed):
    w = get_world(world)
    model = build_case(w, paper_case(kind, w))
    spec = model.spec
    rng = np.random.default_rng(seed)
    for old, new, history in walk(model, rng):
        occ = model.occupancy(new)
        agent = history[-1]
        assert not occ[agent], "an obstacle took the agent's cell"
        assert not occ[w.start_cell], "an obstacle took the start cell"
        assert not occ[w.goal_cell], "an obstacle took the goal cell"
        assert not (occ & w.static_blocked).any(), "a dynamic obstacle on a static one"
        old_cells, new_cells = set(old.cells.tolist()), set(new.cells.tolist())
        if kind == "static":
            assert not occ.any()
        elif kind == "1":
            if old.changes == 0:
                assert len(new_cells) == spec.count
            else:
                assert new_cells == old_cells
            assert model.region_cells[list(new_cells)].all()
        elif kind == "2a":
            assert len(new_cells) == spec.count and model.region_cells[list(new_cells)].all()
        elif kind in ("2b", "3"):
            assert old_cells <= new_cells
            assert len(new_cells - old_cells) <= spec.count
            assert len(new_cells) <= spec.max_total
            if kind == "2b":
                assert model.region_cells[list(new_cells)].all()
            else:
                assert not (new_cells - old_cells) & set(history), "case 3 put an obstacle on the covered path"
        elif kind == "4":
            covered = np.zeros(w.grid.n_cells, bool)
            covered[history] = True
            for i, mover in enumerate(spec.movers):
                shift = new.movers[i] - old.movers[i]
                assert np.allclose(shift[:, 0], shift[:, 1])
                assert (np.abs(shift[:, 0]) <= mover.step + 1e-12).all(), "a mover stepped too far"
                assert (new.movers[i][:, 0] >= mover.region[:, 0] - 1e-9).all()
                assert (new.movers[i][:, 1] <= mover.region[:, 1] + 1e-9).all()
                if not np.allclose(shift, 0):
                    foot = w.grid.blocked_by_boxes([new.movers[i]])
                    assert not (foot & covered).any(), "a mover moved onto the covered path"
                    assert not (foot & w.static_blocked).any()


def test_case_4_movers_do_move():
    w = get_world("paper-2d")
    model = build_case(w, paper_case("4", w))
    rng = np.random.default_rng(0)
    moved = sum(not np.allclose(old.movers, new.movers) for old, new, _ in walk(model, rng, 20))
    assert moved >= 15
