"""SCOTS's ``vehicle`` example, rebuilt exactly (shared/BENCHMARKS.md section 3).

A car-like vehicle in a 10 m x 10 m maze: x1, x2 position, x3 heading;
u1 speed, u2 steering angle::

    α = arctan(tan(u2) / 2)
    ẋ1 = u1 cos(α + x3) / cos α,  ẋ2 = u1 sin(α + x3) / cos α,  ẋ3 = u1 tan(u2)

τ = 0.3 s, classical RK4 with 10 sub-steps, input held.  Growth bound
(closed form): with c = |u1| √(tan²(u2)/4 + 1), a radius r becomes
r1 + c r3 τ, r2 + c r3 τ, r3.  State grid lb = (0, 0, -3.5), ub = (10, 10,
3.5), η = 0.2 (91,035 cells; the heading is not wrapped); inputs lb =
(-1, -1), ub = (1, 1), η = 0.3 (49 inputs).  Obstacle cells (every
heading) meet one of :data:`OBSTACLES`; the target is the cells inside
[9, 9.5] x [0, 0.5].  SCOTS v0.2 reports 35,772,302 transitions and a
winning domain of 48,018 cells (start (0.6, 0.6, 0) with value 462): this
rebuild gives the same (tested).

:func:`vehicle_problem` builds the grids (any ``eta``, for coarser
versions), :func:`simulate_closed_loop` flies a controller on the real ODE
(scipy ``solve_ivp``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from abstraction import InputError
from abstraction.continuous import ContinuousAbstraction, UniformGrid, build_abstraction
from abstraction.synthesis import Controller, synthesize

__all__ = ["vehicle_dynamics", "vehicle_growth_bound", "OBSTACLES", "TARGET", "TAU", "VehicleProblem",
           "vehicle_problem", "solve_vehicle", "ClosedLoopRun", "simulate_closed_loop"]

#: Sampling time (s).
TAU = 0.3
#: The maze's walls, x1 x x2 boxes (every heading).
OBSTACLES = np.array([
    [[1.0, 1.2], [0.0, 9.0]], [[2.2, 2.4], [0.0, 5.0]], [[2.2, 2.4], [6.0, 10.0]], [[3.4, 3.6], [0.0, 9.0]],
    [[4.6, 4.8], [1.0, 10.0]], [[5.8, 6.0], [0.0, 6.0]], [[5.8, 6.0], [7.0, 10.0]], [[7.0, 7.2], [1.0, 10.0]],
    [[8.2, 8.4], [0.0, 8.5]], [[8.4, 9.3], [8.3, 8.5]], [[9.3, 10.0], [7.1, 7.3]], [[8.4, 9.3], [5.9, 6.1]],
    [[9.3, 10.0], [4.7, 4.9]], [[8.4, 9.3], [3.5, 3.7]], [[9.3, 10.0], [2.3, 2.5]],
])
#: The target, x1 x x2 (every heading).
TARGET = np.array([[9.0, 9.5], [0.0, 0.5]])


def vehicle_dynamics(t: float, x: np.ndarray, u: np.ndarray, params=None) -> np.ndarray:
    """f(t, x, u, params) of the vehicle; broadcasts over leading axes.

    Parameters
    ----------
    t : float
        Unused (time-invariant).
    x : float array (..., 3)
        States.
    u : float array (..., 2)
        Inputs.
    params : object
        Unused.

    Returns
    -------
    float[..., 3]

    Examples
    --------
    >>> vehicle_dynamics(0.0, np.zeros(3), np.array([1.0, 0.0])).tolist()
    [1.0, 0.0, 0.0]
    """
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    u1, u2 = u[..., 0], u[..., 1]
    alpha = np.arctan(np.tan(u2) / 2)
    heading = x[..., 2]
    return np.stack(np.broadcast_arrays(u1 * np.cos(alpha + heading) / np.cos(alpha),
                                        u1 * np.sin(alpha + heading) / np.cos(alpha),
                                        u1 * np.tan(u2) + 0 * heading), axis=-1)


def vehicle_growth_bound(r: np.ndarray, u: np.ndarray, params=None) -> np.ndarray:
    """The closed-form growth bound over τ: r1 + c r3 τ, r2 + c r3 τ, r3.

    Parameters
    ----------
    r : float[3]
        Radius of the cell (half-widths plus the margin).
    u : float[2]
        An input.
    params : object
        Unused.

    Returns
    -------
    float[3]

    Examples
    --------
    >>> vehicle_growth_bound(np.array([0.1, 0.1, 0.1]), np.array([0.0, 0.3])).tolist()
    [0.1, 0.1, 0.1]
    """
    c = abs(float(u[0])) * np.sqrt(np.tan(float(u[1])) ** 2 / 4 + 1)
    return np.array([r[0] + c * r[2] * TAU, r[1] + c * r[2] * TAU, r[2]])


@dataclass(frozen=True, eq=False)
class VehicleProblem:
    """The vehicle's grids, obstacle cells and target cells."""

    states: UniformGrid
    inputs: UniformGrid
    obstacle: np.ndarray = field(repr=False)
    target: np.ndarray = field(repr=False)

    def build(self) -> ContinuousAbstraction:
        """The abstraction (the position axes declared invariant: same result, faster).

        Returns
        -------
        ContinuousAbstraction
        """
        return build_abstraction(vehicle_dynamics, vehicle_growth_bound, self.states, self.inputs, TAU,
                                 substeps=10, obstacle=self.obstacle, invariant_axes=(0, 1))


def vehicle_problem(eta: float = 0.2, input_eta: float = 0.3) -> VehicleProblem:
    """The SCOTS vehicle's grids (``eta`` per state axis, ``input_eta`` per input axis).

    Parameters
    ----------
    eta : float
        State cell width (SCOTS: 0.2).
    input_eta : float
        Input grid width (SCOTS: 0.3).

    Returns
    -------
    VehicleProblem

    Examples
    --------
    >>> p = vehicle_problem()
    >>> p.states.n_cells, p.inputs.n_cells, int(p.obstacle.sum()), int(p.target.sum())
    (91035, 49, 25690, 140)
    """
    states = UniformGrid([0, 0, -3.5], [10, 10, 3.5], [eta, eta, eta])
    inputs = UniformGrid([-1, -1], [1, 1], [input_eta, input_eta])
    every_heading = [-np.inf, np.inf]
    obstacle = np.zeros(states.n_cells, dtype=bool)
    for box in OBSTACLES:
        obstacle |= states.cells_meeting([box[0], box[1], every_heading])
    target = states.cells_inside([TARGET[0], TARGET[1], every_heading])
    return VehicleProblem(states, inputs, obstacle, target)


def solve_vehicle(problem: VehicleProblem | None = None) -> tuple[ContinuousAbstraction, Controller]:
    """Build the abstraction and synthesize the reach-the-target controller.

    Parameters
    ----------
    problem : VehicleProblem, optional
        Default: SCOTS's grids.

    Returns
    -------
    abstraction : ContinuousAbstraction
    controller : Controller
    """
    problem = vehicle_problem() if problem is None else problem
    abstraction = problem.build()
    return abstraction, synthesize(abstraction, reach=problem.target)


@dataclass(frozen=True)
class ClosedLoopRun:
    """A closed-loop simulation: the states at every sampling time and the inputs held between them.

    Attributes
    ----------
    states : float[k + 1, n]
    inputs : float[k, m]
    reached : bool
        The last state lies in a target cell.
    reason : str
    """

    states: np.ndarray
    inputs: np.ndarray
    reached: bool
    reason: str


def simulate_closed_loop(f, controller: Controller, x0, tau: float = TAU, params=None, max_steps: int = 2000,
                         rtol: float = 1e-9) -> ClosedLoopRun:
    """Apply ``controller`` to the real ODE (``solve_ivp``, RK45) from ``x0`` until the target.

    Parameters
    ----------
    f : callable
        ``f(t, x, u, params)``.
    controller : Controller
        A reach controller.
    x0 : float array (n,)
        The initial state.
    tau : float
        Sampling time (the input is held over it).
    params : object
        Passed to ``f``.
    max_steps : int
        The step budget.
    rtol : float
        ``solve_ivp``'s tolerance (``atol`` the same).

    Returns
    -------
    ClosedLoopRun

    Raises
    ------
    InputError
        When ``x0`` lies outside the winning domain.
    """
    x = np.asarray(x0, dtype=float)
    m = controller.abstraction.inputs.ndim
    states, inputs = [x], []
    controller.input_for(x)  # raises outside the domain
    for _ in range(max_steps):
        cell = controller.cell_of(x)
        if cell >= 0 and controller.target[cell]:
            return ClosedLoopRun(np.asarray(states), np.asarray(inputs).reshape(-1, m), True, "reached the target")
        try:
            u = controller.input_for(x)
        except InputError as exc:
            return ClosedLoopRun(np.asarray(states), np.asarray(inputs).reshape(-1, m), False, str(exc))
        sol = solve_ivp(lambda t, y: f(t, y, u, params), (0.0, tau), x, rtol=rtol, atol=rtol)
        x = sol.y[:, -1]
        states.append(x)
        inputs.append(u)
    return ClosedLoopRun(np.asarray(states), np.asarray(inputs).reshape(-1, m), False,
                         f"not in the target after {max_steps} steps")
