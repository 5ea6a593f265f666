"""Rendering is headless; the artists match the trace; pixels have the right colours."""

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from PIL import Image

from cases import build_case_spec, build_world, get_world, paper_case
from otg_games import plotting, run_on_the_go
from otg_games.cli import main

SMALL = build_world([[0, 2.0], [0, 1.6]], 0.2, [0.2, 0.2], [1.8, 1.4], [[[0.8, 1.2], [0.0, 0.8]]], name="small")


def test_2d_frame_artists_match_the_trace():
    w = get_world("paper-2d")
    trace = run_on_the_go(w, paper_case("2b", w), seed=2)
    step = 12
    art = plotting.plot_frame(trace, w, step)
    assert len(art["static"]) == len(w.obstacles)
    assert len(art["dynamic"]) == len(trace.obstacles_at(step))
    xy = np.column_stack(art["covered"].get_data())
    assert np.allclose(xy, np.asarray(trace.positions[: step + 1]))
    assert "step 12" in art["ax"].get_title() and "case 2b" in art["ax"].get_title()


def test_case_4_draws_the_moving_boxes():
    w = get_world("paper-2d")
    trace = run_on_the_go(w, paper_case("4", w), seed=0)
    art = plotting.plot_frame(trace, w, 10)
    assert len(art["dynamic"]) == 2
    boxes = np.asarray(trace.env_states[trace.env_index[10]]["movers"])
    assert art["dynamic"][0].get_x() == pytest.approx(boxes[0, 0, 0])


def test_3d_frame_orders_segments_by_depth():
    w = get_world("paper-3d-a")
    trace = run_on_the_go(w, paper_case("1", w), seed=0)
    art = plotting.plot_frame(trace, w)
    assert len(art["static"]) == len(w.obstacles)
    assert len(art["covered"]) == trace.steps
    assert art["ax"].computed_zorder is False
    orders = [seg.get_zorder() for seg in art["covered"]]
    assert len(set(np.round(orders, 6))) > 1  # depth-dependent, not one constant


def pixel(fig, ax, point):
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    x, y = ax.transData.transform(point)
    height = rgba.shape[0]
    return rgba[int(round(height - y)), int(round(x)), :3] / 255.0


def test_pixel_colours_of_a_small_frame():
    trace = run_on_the_go(SMALL, build_case_spec(SMALL, "static"))
    fig = plotting.new_figure(4, 3.2)
    ax = fig.add_subplot(1, 1, 1)
    plotting.plot_frame(trace, SMALL, 0, ax=ax)
    obstacle_centre = SMALL.grid.flat_centre(np.flatnonzero(SMALL.static_blocked)[0])
    assert np.allclose(pixel(fig, ax, obstacle_centre), to_rgb(plotting.COLOURS["static"]), atol=0.05)
    assert np.allclose(pixel(fig, ax, SMALL.start), to_rgb(plotting.COLOURS["start"]), atol=0.05)
    assert np.allclose(pixel(fig, ax, SMALL.goal), to_rgb(plotting.COLOURS["goal"]), atol=0.05)


def test_gif_has_one_frame_per_step(tmp_path):
    trace = run_on_the_go(SMALL, build_case_spec(SMALL, "static"))
    path = plotting.save_gif(trace, SMALL, tmp_path / "run.gif")
    with Image.open(path) as im:
        assert im.n_frames == trace.steps + 1
    assert plotting.gif_frame_steps(trace, every=3)[-1] == trace.steps


def test_simulate_writes_plot_and_gif(tmp_path, capsys):
    code = main(["simulate", "paper-2d", "--case", "3", "--plot", str(tmp_path / "f.png"),
                 "--gif", str(tmp_path / "r.gif")])
    assert code == 0
    assert (tmp_path / "f.png").stat().st_size > 1000 and (tmp_path / "r.gif").stat().st_size > 1000


def test_heatmap_needs_2d_and_draws():
    from otg_games.verdicts.verdict import solve_case

    w = get_world("paper-2d")
    art = plotting.plot_heatmap(solve_case(w, paper_case("static", w), method="face-product"))
    data = art["image"].get_array()  # rows are y, columns x
    ix, iy = w.grid.point_to_index(w.start)
    assert data[iy, ix] == 43  # the start is 43 moves from the goal in the static world


def test_otg_paper_writes_every_figure(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    index = (out / "index.html").read_text()
    names = [line.split("]", 1)[1].split()[0] for line in printed.splitlines() if line.startswith("[")]
    assert len(names) >= 17
    for name in names:
        assert (out / name).stat().st_size > 1000
        assert name in index
    for required in ("setup-paper-2d.png", "setup-paper-3d-a.png", "setup-paper-3d-b.png", "2d-static.png",
                     "2d-case-1.png", "2d-case-2a.png", "2d-case-2b.png", "2d-case-3.png", "2d-case-4.png",
                     "2d-case-1-comparison.png", "3d-a-case-1.png", "3d-a-case-4.png", "3d-b-case-1.png",
                     "3d-b-case-4.png"):
        assert required in names
    trace_steps = int(printed.split("case 4, wavefront replanned every period (seed 0): reached after ")[1].split()[0])
    with Image.open(out / "2d-case-4.gif") as im:
        assert im.n_frames == trace_steps + 1
    assert (out / "README.md").exists()


def test_drone_figure_shows_the_progression_and_no_line_over_the_walls():
    from mpl_toolkits.mplot3d.art3d import Line3D

    from cases import get_world, paper_case
    from otg_games import DroneAgent, run_on_the_go

    world = get_world("paper-3d-b")
    trace = run_on_the_go(world, paper_case("static", world), DroneAgent(), seed=0)
    out = plotting.plot_kinodynamic(trace, world, n_frames=3)
    assert len(out["frames"]) == 3 and out["steps"][-1] == trace.steps and len(out["inputs"]) == 3
    for frame in out["frames"]:
        ax = frame["ax"]
        assert ax.computed_zorder is False
        lines = [a for a in ax.get_children() if isinstance(a, Line3D)]
        # every path segment sits at its own depth, below the 100 of the start / goal markers
        assert lines and max(line.get_zorder() for line in lines) < 100


def test_the_painter_order_puts_what_lies_between_two_walls_between_them():
    """paper-3d-a's walls and a segment between them: far wall, segment, near wall (issue 26: the path was drawn
    over the near wall because the tall wall's centre was farther from the camera than the low segment's)."""
    import numpy as np

    from otg_games.plotting import _view_direction, painter_order

    toward = _view_direction(24.0, -58.0)  # the camera sits at +x, -y, +z
    far_wall = ([2.8, 0.0, 0.0], [3.2, 10.0, 10.0])      # smaller x: farther from a camera at +x
    near_wall = ([6.0, 0.0, 0.0], [6.4, 10.0, 10.0])
    segment = ([4.0, 1.0, 1.0], [4.4, 1.2, 1.0])         # low and near the y = 0 side: a small centre depth
    lo, hi = (np.asarray([b[i] for b in (far_wall, near_wall, segment)]) for i in (0, 1))
    rank = painter_order(lo, hi, toward)
    assert rank[0] < rank[2] < rank[1]
    centre_depth = ((lo + hi) / 2) @ toward
    assert centre_depth[2] > centre_depth[1]  # by centres the segment would have been drawn over the near wall
