"""The mission's condition solved on its product: GR(1), co-Büchi, or parity with counters.

* no ``F G`` guarantee: GR(1) by the Piterman–Pnueli–Sa'ar fixpoint
  (:func:`solvers.solve_gr1`; safety alone is GR(1) with no justice);
* ``F G`` guarantees and no justice guarantee: co-Büchi;
* both: a parity game with a round-robin counter over the justice
  guarantees (priority 3 where a persistence fails, 2 where a round ends);
* ``F G`` guarantees under justice assumptions: the environment's
  generalized Büchi condition as a parity game with a round-robin counter;
* ``F G`` and ``G F`` guarantees together under justice assumptions (a
  Streett condition): parity on two nested counter products
  (:func:`solvers.gr1_persistence_parity_game`).

A counter product that would not fit the memory ceiling is refused
before it is built (:func:`check_parity_fits`, an upper bound of the peak).

>>> # used by cases.missions.solve.solve_mission; see its tests
"""

from __future__ import annotations

import numpy as np

from cases.missions.compile import CompiledMission
from cases.missions.counterexample import counter_strategy_play, gr1_violating_lasso, report_play
from cases.missions.product import MissionProduct
from cases.missions.results import MissionResult, MissionStrategy
from solvers import gr1_parity_game, gr1_persistence_parity_game, solve_cobuchi, solve_gr1, solve_parity

__all__ = ["solve_product", "parity_game_of", "check_parity_fits", "ParityTooLarge"]


class ParityTooLarge(RuntimeError):
    """A counter product as a parity game would not fit the memory ceiling (refused before it is built)."""


def held_bytes(product: MissionProduct | None) -> int:
    """What the explored game and the product keep while a counter product is built: four times their arrays (the
    row tables' hashes, the letters, a solver's result)."""
    if product is None:
        return 0
    explored = product.explored
    return 4 * (product.game.nbytes + product.table.rows.nbytes + explored.game.nbytes + explored.rows.nbytes)


def check_parity_fits(game, n_assumptions: int, n_guarantees: int, max_bytes: int | None,
                       product: MissionProduct | None = None) -> None:
    """Refuse (raise :class:`ParityTooLarge`) a counter product whose parity game, solved, would pass ``max_bytes``
    beside what ``product`` holds."""
    from solvers import gr1_parity_game_bytes

    need = gr1_parity_game_bytes(game, n_assumptions, n_guarantees) + held_bytes(product)
    if max_bytes is not None and need > max_bytes:
        raise ParityTooLarge(f"its counter product as a parity game, solved, needs about {need / 2**30:.2f} GiB "
                              f"(an upper bound), over the ceiling of {max_bytes / 2**30:.2f} GiB")


def parity_game_of(product: MissionProduct, compiled: CompiledMission, max_bytes: int | None = None):
    """The mission's condition as one parity game over the product: (game, priority, entry, vertex_of, route,
    the GR1ParityGame it is, or None when it is the product itself)."""
    game = product.game
    assume = product.justice("assumption")
    guarantee = product.justice("guarantee")
    if not compiled.guarantee_persist:
        check_parity_fits(game, len(assume), len(guarantee), max_bytes, product)
        pg = gr1_parity_game(game, assume, guarantee)
        return pg.game, pg.priority, pg.entry(product.initial), pg.vertex_of, "gr1 (parity)", pg
    rejecting = product.persist_fails()
    if assume and guarantee:
        check_parity_fits(game, len(assume), len(guarantee) * (len(assume) + 1) * 3, max_bytes, product)
        pp = gr1_persistence_parity_game(game, assume, guarantee, rejecting)
        return pp.game, pp.priority, pp.entry(product.initial), pp.vertex_of, "parity", pp
    if assume:
        check_parity_fits(game, 0, len(assume) + 1, max_bytes, product)
        pg = gr1_parity_game(game, [], [*assume, rejecting])
        priority = np.where(pg.priority == 2, 1, 0).astype(np.int64)
        return pg.game, priority, pg.entry(product.initial), pg.vertex_of, "parity", pg
    if not guarantee:
        priority = np.where(rejecting, 1, 0).astype(np.int64)
        return game, priority, product.initial, np.arange(game.n_vertices), "cobuchi (parity)", None
    check_parity_fits(game, 0, len(guarantee), max_bytes, product)
    pg = gr1_parity_game(game, [], guarantee)
    priority = np.maximum(pg.priority, 3 * rejecting[pg.vertex_of])
    return pg.game, priority, pg.entry(product.initial), pg.vertex_of, "parity", pg


def solve_product(product: MissionProduct, compiled: CompiledMission, rule, model, want_counterexample: bool,
                   max_bytes: int | None = None) -> MissionResult:
    try:
        return _solve_product_within(product, compiled, rule, model, want_counterexample, max_bytes)
    except ParityTooLarge as exc:
        return MissionResult(None, f"the mission's product ({product.n_vertices:,} vertices) is built, but {exc}",
                             compiled=compiled, product=product)


def _solve_product_within(product: MissionProduct, compiled: CompiledMission, rule, model, want_counterexample: bool,
                          max_bytes: int | None) -> MissionResult:
    game = product.game
    assume = product.justice("assumption")
    guarantee = product.justice("guarantee")
    exact = bool(getattr(rule, "exact", False))
    sizes = f"{product.n_vertices:,} product vertices ({compiled.n_states:,} monitor states)"
    if not compiled.guarantee_persist:
        sol = solve_gr1(game, assume, guarantee)
        won = bool(sol.region0[product.initial])
        route = "gr1"
        strategy = MissionStrategy(product, route, gr1=sol) if won else None
        counter_game = None
        lasso = None
        if not won and want_counterexample:
            lasso = gr1_violating_lasso(game, assume, guarantee, ~sol.region0, product.initial)
    else:
        rejecting = product.persist_fails()
        if not assume and not guarantee:
            sol = solve_cobuchi(game, rejecting)
            won = bool(sol.winner[product.initial] == 0)
            route = "cobuchi"
            strategy = MissionStrategy(product, route, positional=sol.strategy[0]) if won else None
            priority = np.where(rejecting, 1, 0).astype(np.int64)
            counter_game = (game, priority, sol.strategy[1], product.initial, np.arange(game.n_vertices))
        else:  # a parity game on a counter product (parity_game_of says which)
            pgame, priority, entry, vertex_of, _, counters = parity_game_of(product, compiled, max_bytes)
            par = solve_parity(pgame, priority)
            won = bool(par.winner[entry] == 0)
            route = "parity"
            strategy = MissionStrategy(product, route, parity=(counters, par.strategy[0])) if won else None
            counter_game = (pgame, priority, par.strategy[1], entry, vertex_of)
    if won:
        return MissionResult(True, f"realizable: {route} on the explicit product, {sizes}", route=route,
                             compiled=compiled, product=product, strategy=strategy)
    ce = None
    if want_counterexample and counter_game is not None:
        ce = counter_strategy_play(product, *counter_game, rule=rule, model=model)
    elif want_counterexample and not compiled.guarantee_persist:
        path, cycle_at = lasso
        ce = report_play(product, path, cycle_at, np.ones(game.n_vertices, dtype=np.int64), np.arange(game.n_vertices),
                          rule=rule)
    real = ce is not None and ce.real
    if not exact or (want_counterexample and not real):
        why = "its face over-approximates the case" if not exact else "its play breaks the kind's own rule"
        return MissionResult(None, f"the environment wins the product game ({sizes}), but {why}, so that is no "
                                   "proof", route=route, compiled=compiled, product=product, counterexample=ce)
    return MissionResult(False, f"unrealizable: {route} on the explicit product, {sizes}; the environment's "
                                "counter-strategy wins", route=route, compiled=compiled, product=product,
                         counterexample=ce)
