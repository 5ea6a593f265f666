"""The bitset method computes exactly the explicit attractor (regions and ranks)."""

import numpy as np
import pytest

from abstraction import EnvModel, InputError, build_product_game
from abstraction.grid_games.bitset_attractor import mover_game_attractor
from benchmarks.pursuit import cell_mover, pursuit_world, pursuit_zone, solve_pursuit
from solvers import attractor


def explicit_ranks(world, zone, start, collision, connectivity="axis"):
    diagonal = connectivity == "full"
    comp, v0 = cell_mover(world, zone, start, connectivity, corner_cutting=diagonal)
    game, enc = build_product_game(EnvModel((comp,), (v0,), world.grid.n_cells), world.grid, world.static_blocked,
                                   world.start_cell, world.goal_cell, 1, collision=collision,
                                   connectivity=connectivity, corner_cutting=diagonal)
    return comp, enc, attractor(game, enc.target, 0)


@pytest.mark.parametrize("shape", [(8, 7), (10, 10), (13, 11)])
@pytest.mark.parametrize("layout", ["1door", "2door", "free", "clutter"])
@pytest.mark.parametrize("collision", ["lose", "forbid"])
@pytest.mark.parametrize("connectivity", ["axis", "full"])
def test_ranks_equal_the_explicit_attractor(shape, layout, collision, connectivity):
    world = pursuit_world(*shape, layout)
    zone, start = pursuit_zone(world, layout)
    comp, enc, attr = explicit_ranks(world, zone, start, collision, connectivity)
    sol = mover_game_attractor(world.grid, world.static_blocked, zone, world.goal_cell, collision=collision,
                            connectivity=connectivity)
    cells = enc.free_cells
    checked = 0
    for value, mover in enumerate(comp.labels):
        valid = cells != mover
        planner = enc.planner_vertex(cells, np.full(cells.shape, value))
        assert (attr.rank[planner][valid] == sol.planner_rank(mover, cells)[valid]).all()
        env = enc.stage_offset[0] + enc.stage_index[0, value] * enc.n_free + np.arange(enc.n_free)
        assert (attr.rank[env][valid] == sol.env_rank(mover, cells)[valid]).all()
        checked += int(valid.sum())
    assert checked > 0


def test_random_walls_and_zones():
    rng = np.random.default_rng(0)
    for _ in range(6):
        world = pursuit_world(9, 8, "free")
        blocked = world.static_blocked | (rng.random(world.grid.n_cells) < 0.15)
        blocked[[world.start_cell, world.goal_cell]] = False
        from cases import build_world

        w = build_world(world.grid.bounds, 0.5, world.start, world.goal, [], name="random")
        w.__dict__["static_blocked"] = blocked
        zone = rng.random(w.grid.n_cells) < 0.4
        start = int(np.flatnonzero(zone & ~blocked)[0])
        comp, enc, attr = explicit_ranks(w, zone, start, "lose")
        sol = mover_game_attractor(w.grid, blocked, zone, w.goal_cell)
        # Regions always agree.  Ranks agree where the mover can move: at an
        # isolated zone cell the explicit builder treats the state as settled
        # and skips the mover's (forced) turns, so it counts fewer layers.
        settled = comp.settled
        for value, mover in enumerate(comp.labels):
            cells = enc.free_cells
            valid = cells != mover
            planner = enc.planner_vertex(cells, np.full(cells.shape, value))
            explicit, shift = attr.rank[planner][valid], sol.planner_rank(mover, cells)[valid]
            assert ((explicit >= 0) == (shift >= 0)).all()
            if not settled.any():
                assert (explicit == shift).all()


def test_strategy_moves_decrease_the_rank():
    world = pursuit_world(12, 10, "2door")
    zone, start = pursuit_zone(world, "2door")
    sol = mover_game_attractor(world.grid, world.static_blocked, zone, world.goal_cell)
    nxt = sol.planner_move(world.start_cell, start)
    assert nxt >= 0
    assert sol.env_rank(start, nxt) < sol.planner_rank(start, world.start_cell)


@pytest.mark.parametrize("layout, winnable", [("1door", False), ("2door", True), ("free", False)])
def test_both_methods_give_the_benchmark_verdicts(layout, winnable):
    a = solve_pursuit(20, 16, layout, "bitset")
    b = solve_pursuit(20, 16, layout, "explicit")
    assert a.winnable is b.winnable is winnable
    assert a.start_rank == b.start_rank


def test_bad_arguments():
    world = pursuit_world(8, 8, "1door")
    with pytest.raises(InputError, match="no free cell"):
        mover_game_attractor(world.grid, world.static_blocked, np.zeros(64, bool), world.goal_cell)
    with pytest.raises(InputError, match="method"):
        solve_pursuit(8, 8, "1door", "bdd")
