"""Manoeuvre abstractions: built relation, usable masks and controllers against naive references."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from abstraction import (
    GameTooLargeError, Grid, InputError, ManoeuvreTable, build_manoeuvre_abstraction, estimate_manoeuvre_bytes,
)


def random_table(rng, n_modes, ndim=2):
    """Random manoeuvres: each a mode change, 1-4 successor offsets, a sweep holding them and zero."""
    rows = []
    for src in range(n_modes):
        for _ in range(int(rng.integers(1, 4))):
            succ = np.unique(rng.integers(-2, 3, size=(int(rng.integers(1, 5)), ndim)), axis=0)
            extra = rng.integers(-2, 3, size=(int(rng.integers(0, 3)), ndim))
            sweep = np.unique(np.concatenate([succ, extra, np.zeros((1, ndim), int)]), axis=0)
            rows.append((src, int(rng.integers(0, n_modes)), succ, sweep))
    ptr = lambda parts: np.concatenate([[0], np.cumsum([q.shape[0] for q in parts])]).astype(np.int64)
    return ManoeuvreTable(n_modes, np.array([r[0] for r in rows], np.int32), np.array([r[1] for r in rows], np.int32),
                          ptr([r[2] for r in rows]), np.concatenate([r[2] for r in rows]),
                          ptr([r[3] for r in rows]), np.concatenate([r[3] for r in rows]), rng.random(len(rows)))


def naive_pairs(grid, table, sources):
    """(cell, manoeuvre, successor states, swept cells) of every pair whose sweep stays inside, by loops."""
    out = []
    for cell in range(grid.n_cells):
        if sources is not None and not sources[cell]:
            continue
        idx = grid.unravel(cell)
        for m in range(table.n_manoeuvres):
            sweep = idx + table.sweep[table.sweep_ptr[m]:table.sweep_ptr[m + 1]]
            if (sweep < 0).any() or (sweep >= np.array(grid.shape)).any():
                continue
            succ = idx + table.succ[table.succ_ptr[m]:table.succ_ptr[m + 1]]
            states = sorted(int(grid.ravel(s)) * table.n_modes + int(table.mode_to[m]) for s in succ)
            out.append((cell, m, states, {int(grid.ravel(s)) for s in sweep}))
    return out


def naive_values(n_states, pairs, usable, target):
    """The reach values by a plain fixed point: value = 1 + min over usable pairs of the largest successor value."""
    value = np.where(target, 0, -1)
    while True:
        new = value.copy()
        for (state, succ), ok in zip(pairs, usable):
            if not ok or target[state] or not all(value[s] >= 0 for s in succ):
                continue
            candidate = 1 + max(value[s] for s in succ)
            if new[state] < 0 or candidate < new[state]:
                new[state] = candidate
        if np.array_equal(new, value):
            return value
        value = new


@pytest.mark.parametrize("seed", range(25))
def test_relation_usable_mask_and_values_match_naive_loops(seed):
    rng = np.random.default_rng(seed)
    grid = Grid([[0, int(rng.integers(2, 6))], [0, int(rng.integers(2, 6))]], 0.5)
    table = random_table(rng, int(rng.integers(1, 4)))
    sources = rng.random(grid.n_cells) < 0.8 if seed % 2 else None
    a = build_manoeuvre_abstraction(grid, table, sources=sources)
    expected = naive_pairs(grid, table, sources)
    assert a.n_pairs == len(expected)
    assert (np.diff(a.pair_state) >= 0).all()
    got = [(int(a.pair_cells()[p]), int(a.pair_manoeuvre[p]), sorted(a.successors(p).tolist())) for p in range(a.n_pairs)]
    assert got == [(c, m, s) for c, m, s, _ in expected]
    blocked = rng.random(grid.n_cells) < 0.25
    usable = a.usable(blocked)
    assert usable.tolist() == [not any(blocked[c] for c in swept) for _, _, _, swept in expected]
    target_cells = rng.random(grid.n_cells) < 0.15
    controller = a.synthesize(blocked, target_cells)
    target = np.repeat(target_cells & ~blocked, table.n_modes)
    pairs = [(int(a.pair_state[p]), a.successors(p).tolist()) for p in range(a.n_pairs)]
    assert np.array_equal(controller.value, naive_values(a.n_states, pairs, usable, target))
    # the chosen pair achieves the value, and is usable; target and losing states choose nothing
    for state in range(a.n_states):
        p = controller.choice[state]
        if controller.value[state] > 0:
            assert p >= 0 and usable[p] and a.pair_state[p] == state
            assert max(controller.value[a.successors(p)]) == controller.value[state] - 1
            # of the pairs that achieve the value, one whose successors are nearest the target on average
            achieving = [q for q in range(a.n_pairs) if a.pair_state[q] == state and usable[q]
                         and min(controller.value[a.successors(q)]) >= 0
                         and max(controller.value[a.successors(q)]) == controller.value[state] - 1]
            assert np.mean(controller.value[a.successors(p)]) == min(
                np.mean(controller.value[a.successors(q)]) for q in achieving)
        else:
            assert p == -1


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10**6))
def test_closed_loop_pairs_are_closed_under_the_controller(seed):
    rng = np.random.default_rng(seed)
    grid = Grid([[0, 5], [0, 5]], 0.5)
    table = random_table(rng, 2)
    a = build_manoeuvre_abstraction(grid, table)
    controller = a.synthesize(rng.random(grid.n_cells) < 0.2, rng.random(grid.n_cells) < 0.2)
    winning = np.flatnonzero(controller.value > 0)
    if not winning.size:
        return
    start = int(rng.choice(winning))
    played = a.closed_loop_pairs(controller, start)
    assert controller.choice[start] in played
    reached = set(np.concatenate([a.successors(p) for p in played]).tolist()) | {start}
    # every state the closed loop can reach plays a pair in the set (or is the target)
    for s in reached:
        assert controller.value[s] == 0 or controller.choice[s] in played
    swept = a.swept_cells(played)
    assert np.isin(a.pair_cells()[played], swept).all()


def test_the_size_guard_refuses_before_building():
    rng = np.random.default_rng(1)
    grid = Grid([[0, 5], [0, 5]], 0.5)
    table = random_table(rng, 2)
    need = estimate_manoeuvre_bytes(grid, table)
    with pytest.raises(GameTooLargeError, match="GiB"):
        build_manoeuvre_abstraction(grid, table, max_bytes=need - 1)
    build_manoeuvre_abstraction(grid, table, max_bytes=need)


def test_bad_tables_and_masks_are_refused():
    ok = dict(n_modes=1, mode_from=np.array([0]), mode_to=np.array([0]), succ_ptr=np.array([0, 1]),
              succ=np.array([[1, 0]]), sweep_ptr=np.array([0, 2]), sweep=np.array([[0, 0], [1, 0]]),
              preference=np.zeros(1))
    with pytest.raises(InputError, match="outside"):
        ManoeuvreTable(**{**ok, "mode_to": np.array([3])})
    with pytest.raises(InputError, match="at least one successor"):
        ManoeuvreTable(**{**ok, "succ_ptr": np.array([0, 0])})
    grid = Grid([[0, 3], [0, 1]], 0.5)
    with pytest.raises(InputError, match="columns"):
        build_manoeuvre_abstraction(Grid([[0, 3], [0, 1], [0, 1]], 0.5), ManoeuvreTable(**ok))
    a = build_manoeuvre_abstraction(grid, ManoeuvreTable(**ok))
    with pytest.raises(InputError, match="one entry per cell"):
        a.usable(np.zeros(5, bool))
    with pytest.raises(InputError, match="one entry per cell"):
        build_manoeuvre_abstraction(grid, ManoeuvreTable(**ok), sources=np.ones(2, bool))
