"""The grid's rules: the paper's IsObstacle (touching blocks) and corner cutting, everywhere alike."""

from fractions import Fraction
from itertools import product

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from abstraction import Grid, InputError, flat_offsets, legal_moves
from abstraction.search import bfs_distances, bitset_distances


def brute_force_blocked(shape, h, box, rule):
    """Exact rational geometry per cell: closed cell [k w, (k+1) w] against the closed box."""
    w = 2 * h
    mask = np.zeros(shape, dtype=bool)
    for index in product(*(range(n) for n in shape)):
        hit = True
        for k, (lo, hi) in zip(index, box):
            a, b = k * w, (k + 1) * w
            overlap = min(b, hi) - max(a, lo)
            hit &= overlap > 0 if rule == "overlap" else overlap >= 0
        mask[index] = hit
    return mask.reshape(-1)


@st.composite
def grid_and_box(draw):
    ndim = draw(st.sampled_from([2, 3]))
    shape = tuple(draw(st.integers(1, 5)) for _ in range(ndim))
    h = Fraction(1, 5)  # cells 0.4 wide: the built-in worlds' lattice, where 1.2 / 0.4 is not 3 in floating point
    box = []
    for n in shape:
        lo = Fraction(draw(st.integers(-2, 4 * n + 2)), 4) * 2 * h  # quarter-cell lattice, some on grid lines
        hi = lo + Fraction(draw(st.integers(1, 4 * n)), 4) * 2 * h
        box.append((lo, hi))
    return shape, h, box


@settings(max_examples=200, deadline=None)
@given(grid_and_box(), st.sampled_from(["overlap", "touch"]))
def test_blocked_cells_match_exact_geometry(case, rule):
    shape, h, box = case
    grid = Grid([[0, float(2 * h * n)] for n in shape], float(h), obstacle_rule=rule)
    box_f = [[float(lo), float(hi)] for lo, hi in box]
    if rule == "overlap":
        inside = all(hi > 0 and lo < 2 * h * n for (lo, hi), n in zip(box, shape))
    else:  # a box touching X from outside touches the cells on its border
        inside = all(hi >= 0 and lo <= 2 * h * n for (lo, hi), n in zip(box, shape))
    clipped = [(max(lo, 0), min(hi, 2 * h * n)) for (lo, hi), n in zip(box, shape)]
    expected = brute_force_blocked(shape, h, clipped, rule) if inside else np.zeros(grid.n_cells, bool)
    assert grid.blocked_by_boxes([box_f]).tolist() == expected.tolist()
    assert grid.blocked_by_boxes([box_f], rule=rule).tolist() == expected.tolist()


def test_rules_are_validated():
    with pytest.raises(InputError, match="corner_cutting must be true or false"):
        Grid([[0, 1], [0, 1]], 0.5, corner_cutting="yes")
    with pytest.raises(InputError, match="obstacle_rule must be one of"):
        Grid([[0, 1], [0, 1]], 0.5, obstacle_rule="near")
    with pytest.raises(InputError, match="rule must be one of"):
        Grid([[0, 1], [0, 1]], 0.5).blocked_by_boxes([[[0, 1], [0, 1]]], rule="near")


def test_the_grids_corner_rule_is_the_default_of_every_move_function():
    rng = np.random.default_rng(3)
    for corner_cutting in (False, True):
        grid = Grid([[0, 2.4], [0, 2.0]], 0.2, corner_cutting=corner_cutting)
        blocked = rng.random(grid.n_cells) < 0.3
        blocked[0] = False
        explicit = legal_moves(grid, blocked, corner_cutting=corner_cutting)
        assert (legal_moves(grid, blocked) == explicit).all()
        reference = bfs_distances(explicit, flat_offsets(grid), 0)
        assert (bitset_distances(grid, blocked, 0) == reference).all()
