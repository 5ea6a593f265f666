"""The game-solving entry point: one answer whatever the method, and a refusal that says why."""

import numpy as np
import pytest

from abstraction import InputError, bitset_applies, solve_product_game
from benchmarks.pursuit import pursuit_env, pursuit_world
from cases import get_world, paper_case
from otg_games import solve_case
from otg_games.cli import main


@pytest.mark.parametrize("layout", ["1door", "2door", "free", "clutter"])
@pytest.mark.parametrize("connectivity", ["axis", "full"])
def test_auto_picks_bitset_and_agrees_with_explicit(layout, connectivity):
    world = pursuit_world(12, 10, layout)
    env = pursuit_env(world, layout, connectivity)
    args = (env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, 1)
    kw = dict(collision="lose", connectivity=connectivity, corner_cutting=connectivity == "full")
    auto = solve_product_game(*args, **kw)
    explicit = solve_product_game(*args, method="explicit", **kw)
    assert auto.method == "bitset" and auto.edges is None and explicit.method == "explicit"
    assert (auto.winnable, auto.start_rank) == (explicit.winnable, explicit.start_rank)


def test_bitset_refuses_what_it_cannot_solve_with_the_reason():
    world = pursuit_world(8, 8, "2door")
    env = pursuit_env(world, "2door", "axis")
    args = (env, world.grid, world.static_blocked, world.start_cell, world.goal_cell)
    assert "T = 1" in bitset_applies(env, world.grid, world.static_blocked, 2, connectivity="axis")
    assert "corner rule" in bitset_applies(env, world.grid, world.static_blocked, 1, connectivity="full")
    with pytest.raises(InputError, match="T = 1"):
        solve_product_game(*args, 2, connectivity="axis", method="bitset")
    with pytest.raises(InputError, match="method must be one of"):
        solve_product_game(*args, 1, method="bdd")


def test_solve_case_methods_on_the_paper_cases():
    world = get_world("paper-2d")
    spec = paper_case("4", world)
    with pytest.raises(InputError, match="exactly one mover, the model has 2 components"):
        solve_case(world, spec, method="bitset")
    auto = solve_case(world, paper_case("1", world, count=1))
    explicit = solve_case(world, paper_case("1", world, count=1), method="explicit")
    assert auto.method == "most-vital" and explicit.method == "explicit"
    assert auto.winnable and (auto.worst_case_steps == explicit.worst_case_steps)


def test_a_one_cell_mover_scenario_solves_the_same_both_ways():
    """A pursuit-style scenario through solve_case's bitset route: same verdict and steps as explicit."""
    from abstraction import solve_product_game as solve

    world = pursuit_world(10, 9, "2door")
    env = pursuit_env(world, "2door", "axis")
    a = solve(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, 1, collision="forbid",
              connectivity="axis", method="bitset")
    b = solve(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, 1, collision="forbid",
              connectivity="axis", method="explicit")
    assert (a.winnable, a.start_rank) == (b.winnable, b.start_rank)
    assert np.isfinite(a.solve_seconds)


def test_cli_method_flag(capsys):
    assert main(["solve", "paper-2d", "--case", "1", "--count", "1", "--method", "explicit"]) == 0
    assert "explicit" in capsys.readouterr().out
    assert main(["solve", "paper-2d", "--case", "4", "--method", "bitset"]) == 2
    assert "bitset method does not apply" in capsys.readouterr().err
