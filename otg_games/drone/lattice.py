"""The drone as a manoeuvre abstraction: heading, pitch and speed on a lattice, position in the world's cells.

The drone's position does not enter its dynamics (DESIGN: ẋ = v cosψ cosθ,
…; ψ̇ = ω, θ̇ = α, v̇ = a), so it fits :mod:`abstraction.manoeuvres`:

* a *mode* is a lattice point (ψ, θ, v): ``yaw_levels`` headings evenly in
  [−ψ_max, ψ_max], ``pitch_levels`` pitches, ``speed_levels`` speeds in
  [−v_max, v_max] (odd counts, so that level flight and rest are modes);
* a *manoeuvre* holds one constant input for ``intervals`` control
  intervals (T = ``intervals`` · τ), chosen so that ψ, θ and v move exactly
  from one lattice point to another: u = (Δψ, Δθ, Δv) / T, kept when every
  component is within its bound (ψ, θ, v are linear in time, so their
  bounds hold on the whole manoeuvre);
* its displacement d(t) is the same from every position.  It is integrated
  once per manoeuvre (:func:`otg_games.drone.model.integrate_rk4`, ``samples``
  sub-steps), and the cells it reaches and sweeps are bounded soundly:

  - successors: the cell's box moved by d(T), widened by
    :data:`~otg_games.drone.model.RK4_TOLERANCE` on every axis the drone moves
    along (an axis whose speed bound is exactly zero, y at ψ = 0 say,
    does not move at all);
  - sweep: per sub-step [tⱼ, tⱼ₊₁], the box moved by the hull of d(tⱼ)
    and d(tⱼ₊₁) (each widened by the tolerance, except d(0) = 0, which is
    exact).  An axis moves monotonically within a sub-step unless the
    factor of its velocity that can change sign (v; sin ψ for y; sin θ
    for z: all linear in time through ψ, θ, v) crosses zero inside it;
    there the hull is widened by (the axis's speed bound) · h / 2 more.
    So the whole continuous path is covered, and a body that starts by a
    wall and moves away from it does not sweep the wall.

The position cells are the world's cut :data:`REFINE` times finer per axis
(the drone's sideways progress per manoeuvre exceeds such a cell, so the
abstraction's environment cannot hold it in place), over a corridor of
:data:`CORRIDOR_CELLS` world cells around the tracker's fastest route on the
static world (:func:`route_corridor`; everything outside is treated as
blocked, which is sound and keeps the relation near 6·10^7 transitions);
the target is the goal region (:func:`goal_region`).  Built by
:func:`flight_abstraction`.

The abstraction is then a reach game over (cell, mode): its winning domain,
value (manoeuvres to the goal) and controller come from
:meth:`abstraction.ManoeuvreAbstraction.synthesize`.  A drone state is on
the lattice when ψ, θ, v lie within :data:`LATTICE_TOLERANCE` of a mode
(the drone starts at rest and level, a mode; each manoeuvre's input is
computed from the actual state to the target mode, so rounding never
accumulates).  What this proves is said in
:mod:`otg_games.drone.synthesized`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.ndimage import binary_dilation

from abstraction import (
    Grid, InputError, ManoeuvreAbstraction, ManoeuvreController, ManoeuvreTable, build_manoeuvre_abstraction,
    check_whole_number, drone_legal_moves,
)
from otg_games.drone.model import RK4_TOLERANCE, DroneParams, integrate_rk4
from otg_games.drone.controller import cells_of  # the simulator's own point -> cell rule
from otg_games.drone.route import fastest_route

__all__ = ["DroneLattice", "drone_manoeuvre_table", "drone_abstraction", "goal_region", "route_corridor",
           "refined_grid", "refine_mask", "FlightAbstraction", "flight_abstraction", "synthesize_flight",
           "DroneSynthesis", "LatticeFlight", "fly_lattice_controller", "LATTICE_TOLERANCE", "GUARANTEED_LATTICE",
           "REFINE", "CORRIDOR_CELLS"]

#: A drone state is on the lattice when ψ, θ and v are this close to a mode's.
LATTICE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class DroneLattice:
    """The lattice of drone modes and the manoeuvres between them.

    Parameters
    ----------
    params : DroneParams
    yaw_levels, pitch_levels, speed_levels : int
        Odd, at least 1 (3: −bound, 0, +bound).
    intervals : int
        Control intervals per manoeuvre.
    samples : int
        RK4 sub-steps per manoeuvre (also the sweep's samples).

    Raises
    ------
    InputError
        For an even or non-positive level count, or bad intervals / samples.

    Examples
    --------
    >>> lat = DroneLattice()
    >>> lat.n_modes, lat.seconds
    (27, 0.9)
    """

    params: DroneParams = DroneParams()
    yaw_levels: int = 3
    pitch_levels: int = 3
    speed_levels: int = 3
    intervals: int = 3
    samples: int = 60

    def __post_init__(self) -> None:
        for name in ("yaw_levels", "pitch_levels", "speed_levels"):
            n = check_whole_number(getattr(self, name), f"lattice.{name}", minimum=1)
            if n % 2 == 0:
                raise InputError(f"lattice.{name} must be odd (0 must be a level: level flight and rest), got {n}")
        check_whole_number(self.intervals, "lattice.intervals", minimum=1)
        check_whole_number(self.samples, "lattice.samples", minimum=1)

    @property
    def seconds(self) -> float:
        """Duration of one manoeuvre, s."""
        return round(self.intervals * self.params.tau, 12)

    @property
    def levels(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ψ, θ and v levels."""
        p = self.params
        return (np.linspace(-p.psi_max, p.psi_max, self.yaw_levels),
                np.linspace(-p.theta_max, p.theta_max, self.pitch_levels),
                np.linspace(-p.v_max, p.v_max, self.speed_levels))

    @property
    def modes(self) -> np.ndarray:
        """float[n_modes, 3]: (ψ, θ, v) of every mode, ψ slowest."""
        psi, theta, v = self.levels
        return np.stack(np.meshgrid(psi, theta, v, indexing="ij"), axis=-1).reshape(-1, 3)

    @property
    def n_modes(self) -> int:
        return self.yaw_levels * self.pitch_levels * self.speed_levels

    def mode_of(self, state: np.ndarray) -> int:
        """The mode of a drone state, or -1 when its ψ, θ, v are off the lattice.

        Parameters
        ----------
        state : float[6]
            The drone's state (x, y, z, yaw, pitch, speed).

        Returns
        -------
        int

        Examples
        --------
        >>> DroneLattice().mode_of(np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))
        13
        """
        gap = np.abs(self.modes - np.asarray(state, dtype=float)[3:6]).max(axis=1)
        best = int(np.argmin(gap))
        return best if gap[best] <= LATTICE_TOLERANCE else -1

    def input_towards(self, state: np.ndarray, mode: int) -> np.ndarray:
        """The constant input that carries ψ, θ, v from ``state``'s values to ``mode``'s in one manoeuvre.

        Computed from the actual values (not the lattice point they are
        near), so rounding never accumulates from manoeuvre to manoeuvre.

        Parameters
        ----------
        state : float[6]
            The drone's state (x, y, z, yaw, pitch, speed).
        mode : int
            The manoeuvre mode.

        Returns
        -------
        float[3]

        Examples
        --------
        >>> DroneLattice().input_towards(np.zeros(6), 14).round(4).tolist()   # from rest to 0.5 m/s in 0.9 s
        [0.0, 0.0, 0.5556]
        """
        return (self.modes[mode] - np.asarray(state, dtype=float)[3:6]) / self.seconds

    def manoeuvres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every admissible manoeuvre, sorted by its first mode.

        Returns
        -------
        mode_from, mode_to : int64[M]
        inputs : float[M, 3]
            (ω, α, a) held over the manoeuvre.
        """
        modes = self.modes
        p = self.params
        src, dst = np.meshgrid(np.arange(self.n_modes), np.arange(self.n_modes), indexing="ij")
        src, dst = src.ravel(), dst.ravel()
        u = (modes[dst] - modes[src]) / (self.intervals * p.tau)
        ok = np.all(np.abs(u) <= np.array([p.omega_max, p.alpha_max, p.a_max]) + 1e-12, axis=1)
        return src[ok], dst[ok], u[ok]


def _offsets_in_boxes(lower: np.ndarray, upper: np.ndarray) -> list[np.ndarray]:
    """Per manoeuvre, the distinct offsets inside the union of its boxes (lower, upper: (M, B, 3))."""
    lo, hi = int(lower.min()), int(upper.max())
    axis = np.arange(lo, hi + 1)
    cube = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)  # (C, 3)
    out = []
    for low, up in zip(lower, upper):
        inside = np.all((cube[None, :, :] >= low[:, None, :]) & (cube[None, :, :] <= up[:, None, :]), axis=2)
        out.append(cube[inside.any(axis=0)])
    return out


def drone_manoeuvre_table(grid: Grid, lattice: DroneLattice = DroneLattice()) -> ManoeuvreTable:
    """The drone's manoeuvres as cell offsets on ``grid`` (see the module docstring for the bounds).

    Parameters
    ----------
    grid : Grid
        3D.
    lattice : DroneLattice
        The drone's state lattice.

    Returns
    -------
    ManoeuvreTable

    Raises
    ------
    InputError
        For a grid that is not 3D.

    Examples
    --------
    >>> t = drone_manoeuvre_table(Grid([[0, 4]] * 3, 0.2))
    >>> t.n_manoeuvres, t.n_modes
    (567, 27)
    """
    if grid.ndim != 3:
        raise InputError(f"the drone's manoeuvres need a 3D grid, got {grid.ndim}D")
    p = lattice.params
    mode_from, mode_to, u = lattice.manoeuvres()
    modes = lattice.modes
    start = np.zeros((mode_from.shape[0], 6))
    start[:, 3:] = modes[mode_from]
    traj = integrate_rk4(start, u, replace(p, tau=lattice.intervals * p.tau), substeps=lattice.samples)
    d = traj[..., :3]                                                     # (M, samples + 1, 3)
    # speed bound per axis over the manoeuvre: ψ, θ, v are linear, so |v|, |sin ψ|, |sin θ| peak at an end
    a, b = modes[mode_from], modes[mode_to]
    speed = np.maximum(np.abs(a[:, 2]), np.abs(b[:, 2]))
    axis_speed = np.stack([speed, speed * np.maximum(np.abs(np.sin(a[:, 0])), np.abs(np.sin(b[:, 0]))),
                           speed * np.maximum(np.abs(np.sin(a[:, 1])), np.abs(np.sin(b[:, 1])))], axis=1)
    moving = axis_speed > 0
    if np.any(d[~np.broadcast_to(moving[:, None, :], d.shape)] != 0.0):
        raise AssertionError("a displacement along an axis whose speed bound is zero")  # the model's structure
    n = lattice.samples
    h = lattice.seconds / n
    # each sample's interval: exact at t = 0, within the RK4 tolerance after it (on the axes that move)
    err = np.where(moving, RK4_TOLERANCE, 0.0)[:, None, :] * (np.arange(n + 1) > 0)[None, :, None]
    lo, hi = d - err, d + err
    # between two samples an axis moves monotonically unless its velocity's factor (v; sin ψ for y; sin θ for z)
    # crosses zero inside: then the path may leave the two samples' hull by at most speed * h / 2
    t = np.arange(n + 1) * h
    crossing = np.zeros((mode_from.shape[0], n, 3), dtype=bool)
    for k, axes in ((2, (0, 1, 2)), (0, (1,)), (1, (2,))):  # v moves every axis, ψ only y, θ only z
        rate = (b[:, k] - a[:, k]) / lattice.seconds
        with np.errstate(divide="ignore", invalid="ignore"):
            zero = np.where(rate != 0, -a[:, k] / rate, np.inf)
        inside = (zero[:, None] > t[None, :-1]) & (zero[:, None] < t[None, 1:])
        for axis in axes:
            crossing[:, :, axis] |= inside
    slack = np.where(crossing, (axis_speed * h / 2)[:, None, :], 0.0)
    seg_lo = np.minimum(lo[:, :-1], lo[:, 1:]) - slack
    seg_hi = np.maximum(hi[:, :-1], hi[:, 1:]) + slack
    w = grid.cell_width
    sweep_lo = np.floor(seg_lo / w).astype(np.int64)
    sweep_hi = np.ceil((w + seg_hi) / w).astype(np.int64) - 1
    succ_lo = np.floor(lo[:, -1] / w).astype(np.int64)
    succ_hi = np.ceil((w + hi[:, -1]) / w).astype(np.int64) - 1
    succ = _offsets_in_boxes(succ_lo[:, None, :], succ_hi[:, None, :])
    sweep = _offsets_in_boxes(sweep_lo, sweep_hi)
    lengths = lambda parts: np.concatenate([[0], np.cumsum([q.shape[0] for q in parts])]).astype(np.int64)
    bounds = np.array([p.omega_max, p.alpha_max, p.a_max])
    return ManoeuvreTable(
        n_modes=lattice.n_modes, mode_from=mode_from.astype(np.int32), mode_to=mode_to.astype(np.int32),
        succ_ptr=lengths(succ), succ=np.concatenate(succ), sweep_ptr=lengths(sweep), sweep=np.concatenate(sweep),
        preference=((u / bounds) ** 2).sum(axis=1),
    )


#: The abstractions built lately, by (grid geometry, lattice): they hold no occupancy.
_CACHE: dict[tuple, ManoeuvreAbstraction] = {}
_CACHE_SIZE = 1  # about 1.5 GB each on the paper worlds


def drone_abstraction(grid: Grid, lattice: DroneLattice = DroneLattice(), max_gib: float | None = 4.0,
                      sources: np.ndarray | None = None) -> ManoeuvreAbstraction:
    """The drone's manoeuvre abstraction over ``grid`` (cached per grid, lattice and sources: no occupancy in it).

    Parameters
    ----------
    grid : Grid
        3D.
    lattice : DroneLattice
        The drone's state lattice.
    max_gib : float or None
        Refuse before allocating when the estimate is larger (None: no ceiling).
    sources : bool[n_cells], optional
        Build manoeuvres only from these cells (:func:`build_manoeuvre_abstraction`).

    Returns
    -------
    ManoeuvreAbstraction

    Raises
    ------
    GameTooLargeError
        Over ``max_gib``.

    Examples
    --------
    >>> a = drone_abstraction(Grid([[0, 4]] * 3, 0.2))
    >>> a.n_states
    27000
    """
    max_bytes = None if max_gib is None else int(max_gib * 2**30)
    sources = None if sources is None else np.asarray(sources, dtype=bool)
    key = (tuple(grid.shape), tuple(float(x) for x in grid.lo), float(grid.cell_width), lattice,
           None if sources is None else np.packbits(sources).tobytes())
    if key not in _CACHE:
        built = build_manoeuvre_abstraction(grid, drone_manoeuvre_table(grid, lattice), max_bytes=max_bytes,
                                            sources=sources)
        while len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = built
    return _CACHE[key]


@dataclass(frozen=True)
class LatticeFlight:
    """The real drone flown by a lattice controller (:func:`fly_lattice_controller`).

    Attributes
    ----------
    states : float[n + 1, 6]
        The state at the start and after every control interval.
    inputs : float[n, 3]
        The input held over every interval.
    cells : list of int
        The abstraction cell at every manoeuvre boundary, the start first.
    reached : bool
        The flight ended in a target state.
    bound : int
        The controller's value at the start: manoeuvres it guarantees (-1: not winning).
    monitor : str
        Empty when every realised cell was one the abstraction predicted and
        every sampled point lay in the manoeuvre's swept cells; else what failed.
    message : str
        Why the flight ended.
    """

    states: np.ndarray
    inputs: np.ndarray
    cells: list[int]
    reached: bool
    bound: int
    monitor: str
    message: str

    @property
    def manoeuvres(self) -> int:
        return len(self.cells) - 1


def fly_lattice_controller(abstraction: ManoeuvreAbstraction, controller: ManoeuvreController,
                           lattice: DroneLattice, x0: np.ndarray, max_manoeuvres: int = 1000,
                           fine: int = 10) -> LatticeFlight:
    """Fly the real drone (the simulator's RK4 per control interval) with a lattice controller.

    At every manoeuvre boundary the drone's (cell, mode) is looked up, the
    controller's pair for it is played: the input that carries ψ, θ, v from
    their actual values to the target mode's, held for the manoeuvre.  The
    flight checks the abstraction as it goes (``monitor``): the cell reached
    must be one of the pair's successors, and every point sampled
    ``fine`` times per interval must lie in the pair's swept cells
    (``fine=0``: no sweep check, for a quick prediction).

    Parameters
    ----------
    abstraction : ManoeuvreAbstraction
        Over the grid the controller was synthesized on.
    controller : ManoeuvreController
        A synthesized controller.
    lattice : DroneLattice
        The lattice the abstraction was built with.
    x0 : float[6]
        On the lattice.
    max_manoeuvres : int
        The most manoeuvres the table may hold.
    fine : int
        Samples per control interval for the sweep check (0: none).

    Returns
    -------
    LatticeFlight

    Raises
    ------
    InputError
        When ``x0`` is off the lattice.
    """
    grid, p = abstraction.grid, lattice.params
    x = np.asarray(x0, dtype=float).copy()
    mode = lattice.mode_of(x)
    if mode < 0:
        raise InputError(f"the drone's heading, pitch and speed {x[3:6].tolist()} are not a lattice mode")
    states, inputs, cells = [x.copy()], [], []
    monitor, message, previous = "", "", None
    fine_params = replace(p, substeps=p.substeps * max(1, fine))
    for _ in range(max_manoeuvres + 1):
        cell = int(cells_of(grid, x[None, :3])[0][0])
        mode = lattice.mode_of(x)
        cells.append(cell)
        if mode < 0:
            monitor, message = monitor or "the drone left the lattice", "off the lattice"
            break
        state = abstraction.state(cell, mode)
        if previous is not None and state not in set(abstraction.successors(previous).tolist()):
            monitor = monitor or f"manoeuvre {len(cells) - 1} ended in state {state}, not a predicted successor"
        if controller.value[state] == 0:
            return LatticeFlight(np.array(states), np.array(inputs).reshape(-1, 3), cells, True,
                                 int(controller.value[abstraction.state(cells[0], lattice.mode_of(states[0]))]),
                                 monitor, "reached the target")
        pair = int(controller.choice[state])
        if pair < 0:
            message = "outside the controller's winning domain"
            break
        u = lattice.input_towards(x, abstraction.mode_after(pair))
        swept = set(abstraction.swept_cells(np.array([pair])).tolist()) if fine else set()
        for _ in range(lattice.intervals):
            if fine:
                samples = integrate_rk4(x, u, fine_params)
                sampled, inside = cells_of(grid, samples[:, :3])
                if not inside.all() or not set(sampled.tolist()) <= swept:
                    monitor = monitor or f"manoeuvre {len(cells)}: a sampled point left the swept cells"
            x = integrate_rk4(x, u, p)[-1]
            states.append(x.copy())
            inputs.append(u.copy())
        previous = pair
    else:
        message = f"no arrival within {max_manoeuvres} manoeuvres"
    bound = int(controller.value[abstraction.state(cells[0], lattice.mode_of(states[0]))])
    return LatticeFlight(np.array(states), np.array(inputs).reshape(-1, 3), cells, False, bound, monitor, message)


#: The lattice the synthesized flight uses by default: 27 modes, manoeuvres of 3 intervals (0.9 s).
GUARANTEED_LATTICE = DroneLattice(intervals=3)
#: Abstraction cells per world cell and axis.  A manoeuvre must move the drone out of its abstraction cell
#: along every axis it moves along, or the abstraction's environment could hold it there forever: sideways
#: the drone makes at most 0.225 m per 0.9 s manoeuvre, less than a 0.4 m world cell, more than 0.2 m.
REFINE = 2
#: World cells (per axis) around the tracker's fastest route that the abstraction covers.
CORRIDOR_CELLS = 3


def refined_grid(grid: Grid, factor: int = REFINE) -> Grid:
    """The same box cut into cells ``factor`` times finer per axis.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    factor : int
        Sub-cells per cell along each axis.

    Returns
    -------
    Grid

    Examples
    --------
    >>> refined_grid(Grid([[0, 4]] * 3, 0.2)).shape
    (20, 20, 20)
    """
    factor = check_whole_number(factor, "factor")
    return Grid(np.stack([grid.lo, grid.hi], axis=1).tolist(), grid.h / factor)


def refine_mask(mask: np.ndarray, grid: Grid, factor: int = REFINE) -> np.ndarray:
    """A mask over ``grid``'s cells carried to :func:`refined_grid` (every sub-cell takes its cell's value).

    Parameters
    ----------
    mask : bool[n_cells]
        A value per cell of ``grid``.
    grid : Grid
        The workspace's grid.
    factor : int
        Sub-cells per cell along each axis.

    Returns
    -------
    bool[n_cells * factor^ndim]

    Examples
    --------
    >>> g = Grid([[0, 0.8], [0, 0.4]], 0.2)
    >>> refine_mask(np.array([True, False]), g).reshape(4, 2).tolist()
    [[True, True], [True, True], [False, False], [False, False]]
    """
    cube = np.asarray(mask, dtype=bool).reshape(grid.shape)
    for axis in range(grid.ndim):
        cube = np.repeat(cube, factor, axis=axis)
    return cube.ravel()


def goal_region(world, radius: int = 1) -> np.ndarray:
    """bool[n_cells]: the free world cells within ``radius`` cells (per axis) of the goal cell.

    A body known only up to its cell cannot be forced into one given cell
    (a box of one cell moved by anything but a whole number of cells
    straddles two), so the synthesized flight's target is this region.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    radius : int
        At least 1.

    Returns
    -------
    bool[n_cells]
    """
    radius = check_whole_number(radius, "radius", minimum=1)
    grid = world.grid
    index = grid.unravel(np.arange(grid.n_cells))
    near = np.all(np.abs(index - grid.unravel(world.goal_cell)) <= radius, axis=-1)
    return near & ~world.static_blocked


def route_corridor(world, radius: int = CORRIDOR_CELLS, params: DroneParams = DroneParams()) -> np.ndarray:
    """bool[n_cells]: the free world cells within ``radius`` cells of the tracker's fastest route on the static world.

    Where there is no route, every free cell (the abstraction then covers the whole world).

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    radius : int
        How far from the route, in cells.
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    bool[n_cells]
    """
    radius = check_whole_number(radius, "corridor", minimum=0)
    grid, free = world.grid, ~world.static_blocked
    legal, offsets = drone_legal_moves(grid, world.static_blocked)
    route = fastest_route(grid, legal, offsets, world.start_cell, 0, world.goal_cell, params)
    if route is None:
        return free
    near = np.zeros(grid.n_cells, dtype=bool)
    near[np.asarray(route)] = True
    if radius:
        near = binary_dilation(near.reshape(grid.shape), np.ones((3,) * grid.ndim, bool), iterations=radius).ravel()
    return near & free


@dataclass(frozen=True, eq=False)
class FlightAbstraction:
    """The drone's manoeuvre abstraction over a world: finer cells, a corridor, the goal region.

    Attributes
    ----------
    world_grid : Grid
    factor : int
        Abstraction cells per world cell and axis.
    abstraction : ManoeuvreAbstraction
        Over :func:`refined_grid`; manoeuvres only from the corridor's cells.
    lattice : DroneLattice
    corridor, region : bool[n_world_cells]
        The cells covered; the target.
    """

    world_grid: Grid
    factor: int
    abstraction: ManoeuvreAbstraction
    lattice: DroneLattice
    corridor: np.ndarray
    region: np.ndarray

    def occupancy(self, world_blocked: np.ndarray) -> np.ndarray:
        """The abstraction's blocked cells: the world's, and everything outside the corridor.

        Parameters
        ----------
        world_blocked : bool[n_world_cells]
            Cells of the world's grid that are blocked.

        Returns
        -------
        bool[n_cells]
        """
        return refine_mask(np.asarray(world_blocked, bool) | ~self.corridor, self.world_grid, self.factor)

    def synthesize(self, world_blocked: np.ndarray) -> ManoeuvreController:
        """The reach controller into the free part of the goal region on this occupancy.

        Parameters
        ----------
        world_blocked : bool[n_world_cells]
            Cells of the world's grid that are blocked.

        Returns
        -------
        ManoeuvreController
        """
        target = refine_mask(self.region & ~np.asarray(world_blocked, bool), self.world_grid, self.factor)
        return self.abstraction.synthesize(self.occupancy(world_blocked), target)

    def state_of(self, x: np.ndarray) -> int:
        """The abstraction state of a drone state (-1 off the lattice).

        Parameters
        ----------
        x : float[6]
            The drone's state (x, y, z, yaw, pitch, speed).

        Returns
        -------
        int
        """
        mode = self.lattice.mode_of(x)
        if mode < 0:
            return -1
        return self.abstraction.state(int(cells_of(self.abstraction.grid, np.asarray(x)[None, :3])[0][0]), mode)


def flight_abstraction(world, lattice: DroneLattice = GUARANTEED_LATTICE, radius: int = 1, factor: int = REFINE,
                       corridor: int = CORRIDOR_CELLS, max_gib: float | None = 4.0) -> FlightAbstraction:
    """The drone's :class:`FlightAbstraction` of a 3D world (the relation cached per grid, lattice and corridor).

    Parameters
    ----------
    world : World
        3D.
    lattice : DroneLattice
        The drone's state lattice.
    radius : int
        The goal region (:func:`goal_region`).
    factor : int
        Abstraction cells per world cell and axis.
    corridor : int
        World cells around the tracker's route covered (:func:`route_corridor`).
    max_gib : float or None
        Memory ceiling of the relation, checked before it is built.

    Returns
    -------
    FlightAbstraction

    Raises
    ------
    InputError
        For a world that is not 3D.
    """
    if world.ndim != 3:
        raise InputError(f"the drone flies in 3D worlds; {world.name} is {world.ndim}D")
    near = route_corridor(world, corridor, lattice.params)
    fine = refined_grid(world.grid, factor)
    abstraction = drone_abstraction(fine, lattice, max_gib, sources=refine_mask(near, world.grid, factor))
    return FlightAbstraction(world.grid, factor, abstraction, lattice, near, goal_region(world, radius))


@dataclass(frozen=True, eq=False)
class DroneSynthesis:
    """A synthesized drone controller for one occupancy (:func:`synthesize_flight`)."""

    flight: FlightAbstraction
    controller: ManoeuvreController
    start_state: int

    @property
    def start_value(self) -> int:
        """Manoeuvres guaranteed from the start (-1: the start is not in the winning domain)."""
        return int(self.controller.value[self.start_state])

    @property
    def domain_cells(self) -> int:
        """Abstraction cells with at least one winning mode, the target excluded."""
        a = self.flight.abstraction
        win = (self.controller.value.reshape(-1, a.table.n_modes) > 0).any(axis=1)
        return int(win.sum())


def synthesize_flight(world, lattice: DroneLattice = GUARANTEED_LATTICE, radius: int = 1,
                      blocked: np.ndarray | None = None, max_gib: float | None = 4.0) -> DroneSynthesis:
    """A reach controller bringing the drone, at rest at the start, into the goal region.

    Parameters
    ----------
    world : World
        3D.
    lattice : DroneLattice
        The drone's state lattice.
    radius : int
        The target is :func:`goal_region` with this radius.
    blocked : bool[n_cells], optional
        The occupancy (default: the world's static obstacles).
    max_gib : float or None
        Memory ceiling of the abstraction (checked before it is built).

    Returns
    -------
    DroneSynthesis

    Examples
    --------
    >>> from cases import get_world
    >>> s = synthesize_flight(get_world("paper-3d-b"))   # doctest: +SKIP
    >>> s.start_value                                     # doctest: +SKIP
    49
    """
    flight = flight_abstraction(world, lattice, radius, max_gib=max_gib)
    controller = flight.synthesize(world.static_blocked if blocked is None else blocked)
    return DroneSynthesis(flight, controller, flight.state_of(np.array([*world.start, 0.0, 0.0, 0.0])))
