"""Pictures of runs: 2D and 3D frames, strips, GIFs, game heat maps, drone runs.

Import this submodule explicitly (``from otg_games import plotting``);
``import otg_games`` does not import matplotlib.  Figures are built with
``matplotlib.figure.Figure`` and the Agg canvas, never pyplot, so nothing
here needs a display.  Every ``plot_*`` function takes ``ax=None`` and
returns a dict of the artists it drew; the ``save_*`` functions write
files.

The look follows the paper's figures: a light cell grid, static obstacles
as red bars, dynamic obstacles (appeared cells, or moving boxes) in orange,
the start purple, the goal green, the path covered so far solid blue and
the planned path not yet covered faint blue, the step and case in the
title.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from mpl_toolkits.mplot3d.art3d import Line3D, Poly3DCollection

from abstraction import InputError
from cases import World
from otg_games.outputs import atomic_path
from otg_games.progress import progress_bar
from otg_games.trace import Trace

__all__ = [
    "COLOURS", "new_figure", "plot_frame", "plot_strip", "plot_heatmap", "plot_kinodynamic", "plot_closed_loop",
    "save_frame", "save_strip", "save_gif", "save_figure", "gif_frame_steps", "check_gif_frames", "MAX_GIF_FRAMES",
    "plot_sweep", "plot_mission",
]

COLOURS = {
    "static": "#d62728",      # red bars
    "dynamic": "#ff9f1c",     # appeared / moving obstacles
    "start": "#7b2cbf",       # purple
    "goal": "#2ca02c",        # green
    "path": "#1f4fd1",        # covered path
    "plan": "#8fb3ff",        # planned, not yet covered
    "grid": "#e4e4e4",
    "region": "#555555",      # the region R, dashed
    "first plan": "#777777",  # 3D: the run's first plan, dashed (repairs leave it)
}


def new_figure(width: float = 6.0, height: float = 4.8) -> Figure:
    """A figure on the Agg canvas (no display needed)."""
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _step(trace: Trace, step: int | None) -> int:
    if not trace.cells:
        raise InputError("the trace has no steps to draw")
    last = len(trace.cells) - 1
    step = last if step is None else int(step)
    if not 0 <= step <= last:
        raise InputError(f"step must be in [0, {last}], got {step}")
    return step


def _plan_ahead(trace: Trace, step: int, grid) -> list[int]:
    """The latest plan made at or before ``step``, from the agent's cell on.

    Nothing when the obstacles in force at ``step`` take a cell of it: a
    plan the current environment contradicts is never drawn (a blocked run
    ends with no plan on screen).
    """
    plans = [p for p in trace.plans if p.step <= step and p.path]
    if not plans:
        return []
    path = plans[-1].path
    cell = trace.cells[step]
    if cell in path:
        ahead = path[path.index(cell):]
    else:  # the drone between two planned cells: from the planned cell nearest to it, so the plan never blinks
        centres = grid.flat_centre(np.asarray(path, dtype=np.int64)).reshape(len(path), -1)
        nearest = int(np.argmin(np.linalg.norm(centres - np.asarray(trace.positions[step]), axis=1)))
        ahead = path[nearest:]
    taken = set(trace.obstacles_at(step))
    return [] if any(c in taken for c in ahead) else ahead


def _movers_at(trace: Trace, step: int) -> np.ndarray:
    if not trace.env_states:
        return np.zeros((0, 2, 2))
    state = trace.env_states[trace.env_index[step]]
    return np.asarray(state.get("movers", []), dtype=float)


def _centres(world: World, cells) -> np.ndarray:
    return world.grid.flat_centre(np.asarray(cells, dtype=np.int64)).reshape(-1, world.ndim)


def _title(trace: Trace, step: int) -> str:
    case = "static" if trace.case == "static" else f"case {trace.case}"
    return f"{trace.world} — {case}, step {step} ({trace.planner})"


def plot_frame(trace: Trace, world: World, step: int | None = None, ax=None, *, show_plan: bool = True,
               region=None) -> dict[str, Any]:
    """Draw one step of a run (2D or 3D, chosen by the world).

    ``show_plan=False`` leaves the plan out (a setup picture); ``region``
    (a box, 2D) outlines the case's region R, dashed.

    Returns
    -------
    dict
        ``static`` (obstacle patches or 3D collections), ``dynamic`` (the
        dynamic obstacle patches), ``covered`` and ``planned`` (path lines),
        ``start``, ``goal`` (markers), ``ax``.
    """
    step = _step(trace, step)
    if world.ndim == 3:
        out = _plot_frame_3d(trace, world, step, ax, show_plan=show_plan)
    else:
        out = _plot_frame_2d(trace, world, step, ax, show_plan=show_plan, region=region)
    return out


def _plot_frame_2d(trace: Trace, world: World, step: int, ax, show_plan: bool = True, region=None) -> dict[str, Any]:
    if ax is None:
        ax = new_figure().add_subplot(1, 1, 1)
    grid = world.grid
    (x0, x1), (y0, y1) = grid.bounds
    w = grid.cell_width
    xs = np.arange(grid.shape[0] + 1) * w + x0
    ys = np.arange(grid.shape[1] + 1) * w + y0
    lines = [[(x, y0), (x, y1)] for x in xs] + [[(x0, y), (x1, y)] for y in ys]
    ax.add_collection(LineCollection(lines, colors=COLOURS["grid"], linewidths=0.6, zorder=0))
    static = []
    for box in world.obstacles:
        patch = Rectangle((box[0, 0], box[1, 0]), box[0, 1] - box[0, 0], box[1, 1] - box[1, 0],
                          facecolor=COLOURS["static"], edgecolor="none", zorder=2)
        ax.add_patch(patch)
        static.append(patch)
    dynamic = []
    movers = _movers_at(trace, step)
    if movers.shape[0]:
        for box in movers:
            patch = Rectangle((box[0, 0], box[1, 0]), box[0, 1] - box[0, 0], box[1, 1] - box[1, 0],
                              facecolor=COLOURS["dynamic"], edgecolor="black", linewidth=0.5, zorder=3)
            ax.add_patch(patch)
            dynamic.append(patch)
    else:
        for c in _centres(world, trace.obstacles_at(step)):
            patch = Rectangle((c[0] - grid.h, c[1] - grid.h), w, w, facecolor=COLOURS["dynamic"],
                              edgecolor="black", linewidth=0.5, zorder=3)
            ax.add_patch(patch)
            dynamic.append(patch)
    if region is not None:
        r = np.asarray(region, dtype=float)
        ax.add_patch(Rectangle((r[0, 0], r[1, 0]), r[0, 1] - r[0, 0], r[1, 1] - r[1, 0], facecolor="none",
                               edgecolor=COLOURS["region"], linestyle="--", linewidth=1.2, zorder=2.5))
    covered_pts = np.asarray(trace.positions[: step + 1], dtype=float)
    (covered,) = ax.plot(covered_pts[:, 0], covered_pts[:, 1], "-", color=COLOURS["path"], linewidth=2.2, zorder=5)
    ahead = _centres(world, _plan_ahead(trace, step, world.grid) if show_plan else [])
    (planned,) = ax.plot(ahead[:, 0] if ahead.size else [], ahead[:, 1] if ahead.size else [], "-",
                         color=COLOURS["plan"], linewidth=1.6, alpha=0.8, zorder=4)
    start = ax.scatter(*world.start, s=90, color=COLOURS["start"], zorder=6, label="start")
    goal = ax.scatter(*world.goal, s=90, color=COLOURS["goal"], zorder=6, label="goal")
    # below the start and goal markers, so both stay visible when the agent stands on them
    (agent,) = ax.plot(*covered_pts[-1], "o", color=COLOURS["path"], markersize=6, zorder=5.5)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(_title(trace, step), fontsize=9)
    return {"ax": ax, "static": static, "dynamic": dynamic, "covered": covered, "planned": planned,
            "start": start, "goal": goal, "agent": agent}


def _box_faces(box: np.ndarray) -> list[list[tuple[float, float, float]]]:
    (x0, x1), (y0, y1), (z0, z1) = box
    corners = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])
    faces_idx = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [[tuple(corners[i]) for i in f] for f in faces_idx]


def _view_direction(elev: float, azim: float) -> np.ndarray:
    """Unit vector from the scene towards the camera."""
    e, a = np.radians(elev), np.radians(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def painter_order(lo: np.ndarray, hi: np.ndarray, toward_camera: np.ndarray) -> np.ndarray:
    """A drawing order for axis-aligned boxes (a segment is its bounding box): behind first.

    Box a is behind box b when a plane perpendicular to some axis separates
    them and b lies on the camera's side of it; that is exact for disjoint
    boxes seen along a fixed direction.  The order is a topological one of
    that relation (Kahn's algorithm), ties and the rare cycle broken by the
    depth of the centres, so a path between two walls is drawn after the far
    wall and before the near one, whatever the walls' sizes.

    Parameters
    ----------
    lo, hi : float array (k, 3)
        The boxes' corners.
    toward_camera : float array (3,)
        The unit vector from the scene towards the camera.

    Returns
    -------
    int64[k]
        Each box's rank (0: drawn first).
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    k = lo.shape[0]
    behind = np.zeros((k, k), dtype=bool)
    for axis, v in enumerate(np.asarray(toward_camera, dtype=float)):
        if abs(v) < 1e-9:
            continue
        if v > 0:  # larger coordinates are nearer the camera
            behind |= hi[:, None, axis] <= lo[None, :, axis] + 1e-9
        else:
            behind |= lo[:, None, axis] >= hi[None, :, axis] - 1e-9
    both = behind & behind.T  # separated along axes that disagree: they do not overlap on screen
    behind &= ~both
    np.fill_diagonal(behind, False)
    depth = ((lo + hi) / 2) @ np.asarray(toward_camera, dtype=float)
    waiting = behind.sum(axis=0)  # how many boxes must be drawn before each
    rank = np.full(k, -1, dtype=np.int64)
    for r in range(k):
        free = np.flatnonzero((rank < 0) & (waiting == 0))
        if free.size == 0:  # a cycle: the farthest of what is left goes first
            free = np.flatnonzero(rank < 0)
        pick = int(free[np.argmin(depth[free])])
        rank[pick] = r
        waiting -= behind[pick]
    return rank


def _plot_frame_3d(trace: Trace, world: World, step: int, ax, elev: float = 24.0, azim: float = -58.0,
                   show_plan: bool = True):
    """3D frame in painter's order (the paper's occlusion fix).

    Matplotlib's 3D axes cannot depth-sort lines against polygons, so a
    path behind a bar may be drawn over it.  Here ``computed_zorder`` is off
    and every bar, cube and path segment is ranked by :func:`painter_order`
    (behind first, by separating planes, not by centres: a tall wall's
    centre says little about what it hides).
    """
    if ax is None:
        ax = new_figure(6.4, 5.6).add_subplot(1, 1, 1, projection="3d")
    ax.computed_zorder = False
    view = _view_direction(elev, azim)
    span = world.grid.hi - world.grid.lo
    items: list[tuple[Any, np.ndarray, np.ndarray]] = []  # (artist, lower corner, upper corner)

    static = []
    for box in world.obstacles:
        coll = Poly3DCollection(_box_faces(box), facecolor=COLOURS["static"], edgecolor="#7a1010",
                                linewidths=0.3, alpha=0.85)
        items.append((coll, box[:, 0], box[:, 1]))
        ax.add_collection3d(coll)
        static.append(coll)
    dynamic = []
    movers = _movers_at(trace, step)
    boxes = movers if movers.shape[0] else [world.grid.cell_box(c) for c in trace.obstacles_at(step)]
    for box in boxes:
        coll = Poly3DCollection(_box_faces(np.asarray(box)), facecolor=COLOURS["dynamic"], edgecolor="black",
                                linewidths=0.3, alpha=0.95)
        items.append((coll, np.asarray(box)[:, 0], np.asarray(box)[:, 1]))
        ax.add_collection3d(coll)
        dynamic.append(coll)
    pts = np.asarray(trace.positions[: step + 1], dtype=float)
    covered = []
    for a, b in zip(pts[:-1], pts[1:]):
        seg = Line3D([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=COLOURS["path"], linewidth=2.2)
        items.append((seg, np.minimum(a, b), np.maximum(a, b)))
        ax.add_line(seg)
        covered.append(seg)
    # the first plan, dashed: where the covered path leaves it, the robot repaired its path
    first = _centres(world, trace.plans[0].path if show_plan and trace.plans and trace.plans[0].path else [])
    for a, b in zip(first[:-1], first[1:]):
        seg = Line3D([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=COLOURS["first plan"], linewidth=1.0,
                     linestyle="--")
        items.append((seg, np.minimum(a, b), np.maximum(a, b)))
        ax.add_line(seg)
    ahead = _centres(world, _plan_ahead(trace, step, world.grid) if show_plan else [])
    planned = []
    for a, b in zip(ahead[:-1], ahead[1:]):
        seg = Line3D([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=COLOURS["plan"], linewidth=1.4, alpha=0.8)
        items.append((seg, np.minimum(a, b), np.maximum(a, b)))
        ax.add_line(seg)
        planned.append(seg)
    if items:
        rank = painter_order(np.asarray([i[1] for i in items]), np.asarray([i[2] for i in items]), view)
        for (artist, _, _), r in zip(items, rank):
            artist.set_zorder(10.0 + float(r) / len(items))
    start = ax.scatter(*world.start, s=60, color=COLOURS["start"], depthshade=False)
    start.set_zorder(100)
    goal = ax.scatter(*world.goal, s=60, color=COLOURS["goal"], depthshade=False)
    goal.set_zorder(100)
    (x0, x1), (y0, y1), (z0, z1) = world.grid.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(z0, z1)
    ax.view_init(elev=elev, azim=azim)
    ax.set_box_aspect(tuple(span))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(_title(trace, step), fontsize=9)
    return {"ax": ax, "static": static, "dynamic": dynamic, "covered": covered, "planned": planned,
            "start": start, "goal": goal}


#: The most frames a GIF is rendered with (about a minute of rendering; more: choose ``every``).
MAX_GIF_FRAMES = 5000


def check_gif_frames(steps: int, every: int = 1) -> None:
    """Refuse a GIF of more than :data:`MAX_GIF_FRAMES` frames before rendering any, naming the ``every`` that fits.

    Parameters
    ----------
    steps : int
        The run's steps (its frames are steps + 1 at ``every = 1``).
    every : int
        One frame per this many steps.

    Raises
    ------
    InputError
        When the frames would exceed the limit.
    """
    frames = steps // max(1, every) + 2
    if frames > MAX_GIF_FRAMES:
        fits = -(-(steps + 1) // (MAX_GIF_FRAMES - 1))
        raise InputError(f"a GIF of {steps:,} steps at one frame per {every} step{'s' if every > 1 else ''} has "
                         f"{frames:,} frames, more than {MAX_GIF_FRAMES:,}; use --gif-every {fits} (or more)")


def gif_frame_steps(trace: Trace, every: int = 1) -> list[int]:
    """The steps a GIF shows: every ``every``-th step, always the last one."""
    last = len(trace.cells) - 1
    steps = list(range(0, last + 1, max(1, every)))
    if steps[-1] != last:
        steps.append(last)
    return steps


def plot_strip(trace: Trace, world: World, n_frames: int = 6, fig: Figure | None = None, *, region=None
               ) -> dict[str, Any]:
    """``n_frames`` evenly spaced frames of a run side by side, with a legend (2D: ``region`` R outlined)."""
    last = len(trace.cells) - 1
    steps = sorted(set(np.linspace(0, last, min(n_frames, last + 1)).round().astype(int).tolist()))
    if fig is None:
        fig = new_figure(3.2 * len(steps), 3.2 if world.ndim == 2 else 3.6)
    frames = []
    for i, step in enumerate(steps):
        kw = {"projection": "3d"} if world.ndim == 3 else {}
        ax = fig.add_subplot(1, len(steps), i + 1, **kw)
        frames.append(plot_frame(trace, world, step, ax=ax, region=region))
        ax.set_title(f"step {step}", fontsize=9)
    if world.ndim == 2:
        fig.legend(handles=_legend_handles(region is not None), loc="lower center", ncol=7, fontsize=8,
                   frameon=False, bbox_to_anchor=(0.5, -0.02))
    fig.suptitle(_title(trace, steps[-1]).rsplit(",", 1)[0] + f" — {trace.outcome.value} after {trace.steps} steps",
                 fontsize=10)
    return {"fig": fig, "frames": frames, "steps": steps}


def _legend_handles(with_region: bool) -> list:
    """What a 2D frame's marks mean (proxy artists for a figure legend)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=COLOURS["static"], label="static obstacle"),
               Patch(facecolor=COLOURS["dynamic"], edgecolor="black", linewidth=0.5, label="dynamic obstacle"),
               Line2D([], [], color=COLOURS["path"], linewidth=2.2, label="covered path"),
               Line2D([], [], color=COLOURS["plan"], linewidth=1.6, label="plan"),
               Line2D([], [], marker="o", linestyle="", color=COLOURS["start"], label="start"),
               Line2D([], [], marker="o", linestyle="", color=COLOURS["goal"], label="goal")]
    if with_region:
        handles.append(Patch(facecolor="none", edgecolor=COLOURS["region"], linestyle="--", label="region R"))
    return handles


def plot_heatmap(verdict, state: int | None = None, ax=None) -> dict[str, Any]:
    """Worst-case agent moves to the goal from every cell, for one environment state.

    Cells from which the environment wins are grey; static obstacles red.
    2D worlds only.
    """
    enc = verdict.encoding
    grid = enc.grid
    if grid.ndim != 2:
        raise InputError("heat maps are drawn for 2D worlds")
    if ax is None:
        ax = new_figure().add_subplot(1, 1, 1)
    steps = verdict.steps_map(state).astype(float)
    static = enc.free_index < 0
    lost = (steps < 0) & ~static
    image = np.where(steps >= 0, steps, np.nan).reshape(grid.shape).T
    (x0, x1), (y0, y1) = grid.bounds
    img = ax.imshow(image, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis_r", zorder=1)
    overlay = np.where(lost, 1.0, np.where(static, 2.0, np.nan)).reshape(grid.shape).T
    ax.imshow(overlay, origin="lower", extent=(x0, x1, y0, y1), zorder=2,
              cmap=ListedColormap(["#b0b0b0", COLOURS["static"]]), vmin=1, vmax=2)
    bar = ax.figure.colorbar(img, ax=ax, fraction=0.046, pad=0.04, label="worst-case moves to the goal")
    ax.set_title(f"{verdict.world} case {verdict.case}: winning region (grey = lost)", fontsize=9)
    return {"ax": ax, "image": img, "colorbar": bar}


def plot_kinodynamic(trace: Trace, world: World, fig: Figure | None = None, n_frames: int = 3) -> dict[str, Any]:
    """The drone's progression (``n_frames`` frames) above, its control inputs over time below, as in the paper.

    The flown path is the trace's true positions, drawn by :func:`plot_frame`
    segment by segment in the painter's depth order of the bars (the
    occlusion fix), never as one line on top of everything.

    Parameters
    ----------
    trace : Trace
        A drone run (``trace.flight`` set).
    world : World
        The world (grid, static obstacles, start, goal).
    fig : Figure, optional
        The figure to draw into (default: a new one).
    n_frames : int
        Frames of the progression, evenly spaced, the last step included.

    Returns
    -------
    dict
        ``fig``, ``frames`` (one dict of artists per frame), ``steps``,
        ``inputs`` (the three input lines).

    Raises
    ------
    InputError
        For a trace without drone states.
    """
    if trace.flight is None or not trace.flight.states:
        raise InputError("this trace has no drone states (a run of the drone agent has them)")
    last = len(trace.cells) - 1
    steps = sorted(set(np.linspace(0, last, min(max(1, n_frames), last + 1)).round().astype(int).tolist()))
    if fig is None:
        fig = new_figure(3.8 * len(steps), 7.2)
    frames = []
    for i, step in enumerate(steps):
        ax = fig.add_subplot(2, len(steps), i + 1, projection="3d")
        frames.append(plot_frame(trace, world, step, ax=ax))
        ax.set_title(f"interval {step} ({step * trace.flight.tau:.1f} s)", fontsize=9)
    right = fig.add_subplot(2, 1, 2)
    inputs = np.asarray(trace.flight.inputs, dtype=float).reshape(-1, 3)
    t = np.arange(inputs.shape[0]) * float(trace.flight.tau)
    lines = []
    for k, name in enumerate(("omega (yaw rate)", "alpha (pitch rate)", "a (acceleration)")):
        (ln,) = right.step(t, inputs[:, k], where="post", label=name)
        lines.append(ln)
    right.set_xlabel("time [s]")
    right.set_ylabel("omega, alpha [rad/s]; a [m/s^2]")
    right.set_title("control inputs", fontsize=9)
    right.legend(fontsize=8)
    return {"fig": fig, "frames": frames, "steps": steps, "inputs": lines}


def plot_closed_loop(controller, run=None, obstacles=(), target=None, ax=None) -> dict[str, Any]:
    """A planar controller's winning domain, obstacles, target and closed-loop path (SCOTS's vehicle picture).

    The winning domain is projected onto the first two state axes: a cell
    (x1, x2) is shaded when the controller wins there at some value of the
    other axes, darker where it wins at more of them.

    Parameters
    ----------
    controller : abstraction.synthesis.Controller
        A synthesized controller.
    run : ClosedLoopRun, optional
        Its states' first two coordinates are drawn as the path.
    obstacles : sequence of float[2, 2]
        Boxes (x1, x2) to draw in red.
    target : float[2, 2], optional
        The target box, drawn in green.
    ax : matplotlib Axes, optional
        The axes to draw into (default: new ones).

    Returns
    -------
    dict
        ``ax``, ``domain`` (the image), ``path`` (the line or None).

    Raises
    ------
    InputError
        For a state grid with fewer than two axes.
    """
    grid = controller.abstraction.states
    if grid.ndim < 2:
        raise InputError("the closed-loop picture needs at least two state axes")
    if ax is None:
        ax = new_figure(6, 6).add_subplot(1, 1, 1)
    share = controller.winning.reshape(grid.shape).reshape(grid.shape[0], grid.shape[1], -1).mean(axis=2)
    x0, y0 = grid.first[:2] - grid.eta[:2] / 2
    x1, y1 = grid.last[:2] + grid.eta[:2] / 2
    image = ax.imshow(np.where(share > 0, share, np.nan).T, origin="lower", extent=(x0, x1, y0, y1),
                      cmap="Blues", vmin=0, vmax=1, zorder=1)
    for box in obstacles:
        (a, b), (c, d) = np.asarray(box)[:2]
        ax.add_patch(Rectangle((a, c), b - a, d - c, color=COLOURS["static"], zorder=2))
    if target is not None:
        (a, b), (c, d) = np.asarray(target)[:2]
        ax.add_patch(Rectangle((a, c), b - a, d - c, color=COLOURS["goal"], alpha=0.8, zorder=3))
    path = None
    if run is not None:
        (path,) = ax.plot(run.states[:, 0], run.states[:, 1], color="black", linewidth=1.2, zorder=4)
        ax.plot(run.states[0, 0], run.states[0, 1], "o", color=COLOURS["start"], zorder=5)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(f"winning domain {controller.domain_size:,} cells (shade: share of headings)", fontsize=9)
    return {"ax": ax, "domain": image, "path": path}


def save_figure(fig: Figure, path: str | os.PathLike) -> Path:
    """Write a figure; the file appears only when complete (:func:`otg_games.outputs.atomic_path`)."""
    path = Path(path)
    with atomic_path(path, "picture") as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight", format=path.suffix.lstrip(".").lower() or None)
    return path


_MISSION_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666")


def plot_mission(ax, world: World, mission, trace: Trace | None = None, step: int | None = None,
                 max_numbers: int = 12) -> dict[str, Any]:
    """Draw a mission's regions (outlined, named) and the order of the visits so far (numbered).

    Parameters
    ----------
    ax : matplotlib Axes
        A frame's axes (2D, or 3D: the regions as wire boxes).
    world : World
        The world.
    mission : Mission or None
        Its ``regions`` are drawn (None: the regions the trace's mission report keeps).
    trace : Trace, optional
        A mission run: its report's visits up to ``step`` are numbered in order at the entry cells.
    step : int, optional
        The frame's step (default: the last).
    max_numbers : int
        The most recent visits numbered (the earlier ones are counted in the title only).

    Returns
    -------
    dict
        ``regions`` (patches or lines per region) and ``numbers`` (the text artists).
    """
    regions: dict[str, Any] = {}
    boxes = mission.regions if mission is not None else {
        name: np.asarray(box, dtype=float) for name, box in ((trace.mission or {}).get("regions") or {}).items()}
    for k, (name, box) in enumerate(boxes.items()):
        colour = _MISSION_COLOURS[k % len(_MISSION_COLOURS)]
        if world.ndim == 2:
            patch = Rectangle((box[0, 0], box[1, 0]), box[0, 1] - box[0, 0], box[1, 1] - box[1, 0],
                              facecolor=colour, alpha=0.18, edgecolor=colour, linewidth=1.6, zorder=1)
            ax.add_patch(patch)
            ax.text(box[0, 0], box[1, 1], f" {name}", color=colour, fontsize=8, va="bottom", zorder=6)
            regions[name] = patch
        else:
            (a, b), (c, d), (e, f) = box
            corners = np.array([[x, y, z] for x in (a, b) for y in (c, d) for z in (e, f)])
            edges = [(0, 1), (0, 2), (0, 4), (1, 3), (1, 5), (2, 3), (2, 6), (3, 7), (4, 5), (4, 6), (5, 7), (6, 7)]
            regions[name] = [ax.plot(*corners[[i, j]].T, color=colour, linewidth=1.2)[0] for i, j in edges]
            ax.text(b, d, f, name, color=colour, fontsize=8)
    numbers = []
    if trace is not None and trace.mission is not None:
        last = len(trace.cells) - 1 if step is None else step
        visits = [v for v in trace.mission.get("visits", []) if v["step"] <= last]
        for order, visit in enumerate(visits[-max_numbers:], start=max(1, len(visits) - max_numbers + 1)):
            centre = world.grid.flat_centre(trace.cells[visit["step"]])
            numbers.append(ax.text(*centre, str(order), fontsize=7, ha="center", va="center", zorder=7,
                                   bbox={"boxstyle": "circle,pad=0.15", "facecolor": "white", "alpha": 0.8}))
        ax.set_title(f"{ax.get_title()}\nmission: {trace.mission.get('mission', '')}; visits {len(visits)}",
                     fontsize=8)
    return {"regions": regions, "numbers": numbers}


def save_frame(trace: Trace, world: World, path: str | os.PathLike, step: int | None = None, *,
               show_plan: bool = True, region=None, mission=None) -> Path:
    """Write one frame (the last step by default) as a PNG (``show_plan``, ``region``: as :func:`plot_frame`;
    ``mission``: its regions and visit order, :func:`plot_mission`)."""
    fig = new_figure(6.0, 4.8) if world.ndim == 2 else new_figure(6.4, 5.6)
    kw = {"projection": "3d"} if world.ndim == 3 else {}
    ax = fig.add_subplot(1, 1, 1, **kw)
    plot_frame(trace, world, step, ax=ax, show_plan=show_plan, region=region)
    if mission is not None or (trace.mission or {}).get("regions"):
        plot_mission(ax, world, mission, trace, step)
    return save_figure(fig, path)


def save_strip(trace: Trace, world: World, path: str | os.PathLike, n_frames: int = 6, *, region=None) -> Path:
    """Write ``n_frames`` evenly spaced frames in one PNG (``region``: R outlined, 2D)."""
    return save_figure(plot_strip(trace, world, n_frames, region=region)["fig"], path)


def save_gif(trace: Trace, world: World, path: str | os.PathLike, every: int = 1, fps: int = 6, *,
             mission=None) -> Path:
    """Animate a whole run: one GIF frame per ``every`` steps (and the last step).

    Uses matplotlib's animation with the Pillow writer (Pillow comes with
    matplotlib).  ``mission``: its regions and visit order on every frame.
    """
    check_gif_frames(max(0, len(trace.cells) - 1), every)
    steps = gif_frame_steps(trace, every)
    fig = new_figure(6.0, 4.8) if world.ndim == 2 else new_figure(6.4, 5.6)
    kw = {"projection": "3d"} if world.ndim == 3 else {}
    ax = fig.add_subplot(1, 1, 1, **kw)

    def draw(i: int):
        ax.clear()
        artists = list(plot_frame(trace, world, steps[i], ax=ax).values())[1:2]
        if mission is not None or (trace.mission or {}).get("regions"):
            plot_mission(ax, world, mission, trace, steps[i])
        return artists

    anim = FuncAnimation(fig, draw, frames=len(steps), blit=False)
    path = Path(path)
    with progress_bar(len(steps), f"rendering {path.name}") as bar, atomic_path(path, "GIF") as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps), progress_callback=lambda i, n: bar.update(1))
    return path


def plot_sweep(result, path: str | os.PathLike) -> Path:
    """Success rate with its exact 95% interval per combination, and the steps histogram.

    Parameters
    ----------
    result : SweepResult
        :func:`otg_games.probability.sweep.sweep`'s answer.
    path : path-like
        The image.

    Returns
    -------
    Path
    """
    fig = new_figure(10.0, 4.0)
    left, right = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    labels = [", ".join(f"{k}={v}" for k, v in s["params"].items()) or "all runs" for s in result.summary]
    rate = np.array([s["success_rate"] for s in result.summary], dtype=float)
    lo = np.array([s["ci_low"] for s in result.summary], dtype=float)
    hi = np.array([s["ci_high"] for s in result.summary], dtype=float)
    x = np.arange(len(labels))
    left.errorbar(x, rate, yerr=[rate - lo, hi - rate], fmt="o", capsize=4, color="tab:blue")
    left.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    left.set_ylim(-0.05, 1.05)
    left.set_xlim(-0.5, len(labels) - 0.5)
    left.set_ylabel("success rate (95% Clopper-Pearson)")
    left.set_title(f"{result.summary[0]['runs'] if result.summary else 0} runs per combination", fontsize=9)
    for i, label in enumerate(labels):
        steps = [r["steps"] for r in result.rows if int(r["combination"]) == i and r["outcome"] == "reached"]
        if steps:
            right.hist(steps, bins=np.arange(min(steps), max(steps) + 2) - 0.5, alpha=0.5, label=label)
    right.set_xlabel("steps to the goal (reached runs)")
    right.set_ylabel("runs")
    if labels:
        right.legend(fontsize=7)
    return save_figure(fig, path)
