"""Grid mapping and blocking, by hand, 2D and 3D."""

import numpy as np
import pytest

from abstraction import Grid, InputError, check_box


def test_paper_world_has_25_by_20_cells():
    grid = Grid([[0, 10], [0, 8]], 0.2)
    assert grid.shape == (25, 20) and grid.n_cells == 500


def test_points_map_to_containing_cells():
    grid = Grid([[0, 1.2], [0, 0.8]], 0.2)  # 3 x 2
    pts = [[0.0, 0.0], [0.39, 0.41], [0.4, 0.0], [1.2, 0.8], [0.8, 0.4]]
    assert grid.point_to_index(pts).tolist() == [[0, 0], [0, 1], [1, 0], [2, 1], [2, 1]]
    assert grid.point_to_flat(pts).tolist() == [0, 1, 2, 5, 5]


def test_upper_boundary_belongs_to_the_last_cell():
    grid = Grid([[0, 10], [0, 8]], 0.2)
    assert grid.point_to_index([10.0, 8.0]).tolist() == [24, 19]


def test_centres_and_index_round_trip():
    grid = Grid([[1, 3], [0, 2], [-1, 1]], 0.25)
    flat = np.arange(grid.n_cells)
    assert (grid.ravel(grid.unravel(flat)) == flat).all()
    assert np.allclose(grid.cell_centre([0, 0, 0]), [1.25, 0.25, -0.75])
    assert (grid.point_to_flat(grid.centres) == flat).all()


def test_points_outside_or_not_finite_are_errors():
    grid = Grid([[0, 1], [0, 1]], 0.25)
    with pytest.raises(InputError, match=r"start \[1.5, 0.5\] lies outside X"):
        grid.point_to_index([1.5, 0.5], "start")
    with pytest.raises(InputError, match="finite"):
        grid.point_to_index([np.nan, 0.5])
    with pytest.raises(InputError, match="2 coordinates"):
        grid.point_to_index([0.5, 0.5, 0.5])


def test_positive_overlap_blocks_touching_does_not():
    grid = Grid([[0, 1.2], [0, 0.8]], 0.2)  # cells are 0.4 wide
    # exactly one cell, aligned
    assert np.flatnonzero(grid.blocked_by_boxes([[[0.4, 0.8], [0.0, 0.4]]])).tolist() == [2]
    # a box touching cells 0 and 2 only along x = 0.4 blocks nothing to its left
    assert np.flatnonzero(grid.blocked_by_boxes([[[0.4, 0.5], [0.1, 0.2]]])).tolist() == [2]
    # a corner touch: box [0.8, 1.2] x [0.4, 0.8] touches cell (1, 0) at a corner only
    assert np.flatnonzero(grid.blocked_by_boxes([[[0.8, 1.2], [0.4, 0.8]]])).tolist() == [5]
    # a thin box crossing a cell boundary blocks both
    assert np.flatnonzero(grid.blocked_by_boxes([[[0.3, 0.5], [0.0, 0.1]]])).tolist() == [0, 2]
    # boxes reaching outside X are clipped
    assert np.flatnonzero(grid.blocked_by_boxes([[[-5, 0.2], [-5, 5]]])).tolist() == [0, 1]


def test_blocking_in_3d():
    grid = Grid([[0, 0.8]] * 3, 0.2)  # 2 x 2 x 2
    mask = grid.blocked_by_boxes([[[0.4, 0.8], [0.0, 0.4], [0.3, 0.5]]])
    assert grid.unravel(np.flatnonzero(mask)).tolist() == [[1, 0, 0], [1, 0, 1]]


def test_every_point_of_an_obstacle_lies_in_a_blocked_cell():
    rng = np.random.default_rng(0)
    grid = Grid([[0, 4], [0, 3]], 0.1)
    for _ in range(30):
        lo = rng.uniform([0, 0], [3.5, 2.5])
        box = np.stack([lo, lo + rng.uniform(0.01, 0.6, 2)], axis=1)
        mask = grid.blocked_by_boxes([box])
        pts = rng.uniform(box[:, 0], np.minimum(box[:, 1], grid.hi), size=(200, 2))
        assert mask[grid.point_to_flat(pts)].all()


@pytest.mark.parametrize(
    "bounds, h, words",
    [
        ([[0, 10], [0, 8]], 0, "h .* must be positive"),
        ([[0, 10], [0, 8]], -0.2, "must be positive"),
        ([[0, 10], [0, 8]], float("nan"), "positive and finite"),
        ([[0, 10], [0, 8]], 0.3, "does not divide the bounds on axis 0"),
        ([[10, 0], [0, 8]], 0.2, "inverted on axis 0"),
        ([[0, 10]], 0.2, "2 or 3"),
        ([[0, 10], [0, 8]], 1e-5, "more than the limit"),
        ([[0, float("inf")], [0, 8]], 0.2, "finite"),
    ],
)
def test_bad_grids_are_refused(bounds, h, words):
    with pytest.raises(InputError, match=words):
        Grid(bounds, h)


def test_check_box_names_the_field():
    with pytest.raises(InputError, match=r"obstacles\[2\] is empty or inverted on axis 1"):
        check_box([[0, 1], [3, 3]], 2, "obstacles[2]")
    with pytest.raises(InputError, match="2 \\[lo, hi\\] pairs"):
        check_box([[0, 1]], 2)
