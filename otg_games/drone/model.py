"""The paper's drone: six states, three inputs, bounds, and two integrators.

State x = (x, y, z, ψ, θ, v), inputs u = (ω, α, a)::

    ẋ = v cosψ cosθ,  ẏ = v sinψ cosθ,  ż = v sinθ,  ψ̇ = ω,  θ̇ = α,  v̇ = a

with ψ, θ ∈ [−π/6, π/6], v ∈ [−½, ½], ω, α ∈ [−π/2, π/2], a ∈ [−1, 1]
(the defaults of :class:`DroneParams`).  Inputs are held constant over a
control interval τ = 0.3 s.

Two integrators: :func:`integrate_reference` (scipy ``solve_ivp``, RK45,
rtol = atol = 1e-10) and :func:`integrate_rk4`, a fixed-step RK4 that
integrates many (state, input) pairs at once by broadcasting.  With the
default 6 sub-steps per interval they agree to better than
``RK4_TOLERANCE`` = 1e-6 m (tested on random admissible inputs).

Because the inputs are constant, ψ, θ and v are linear in time over an
interval; their bounds hold on the whole interval when they hold at both
ends, which is what :func:`admissible` checks.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from abstraction import InputError, check_whole_number

__all__ = ["DroneParams", "dynamics", "integrate_rk4", "integrate_reference", "admissible", "saturating_inputs", "RK4_TOLERANCE",
           "input_grid"]

RK4_TOLERANCE = 1e-6


#: The RK4 steps per control interval a model accepts (each flight integrates every candidate input that often).
MAX_SUBSTEPS = 1000
#: The range each bound is accepted in (the model's physics and its times stay finite and meaningful there).
_RANGES = {"psi_max": (1e-3, 10.0, "rad"), "theta_max": (1e-3, 10.0, "rad"),  # and below pi/2: checked after
           "v_max": (1e-3, 1e3, "m/s"), "omega_max": (1e-3, 1e3, "rad/s"), "alpha_max": (1e-3, 1e3, "rad/s^2"),
           "a_max": (1e-3, 1e3, "m/s^2"), "tau": (1e-3, 10.0, "s")}


@dataclass(frozen=True)
class DroneParams:
    """Bounds and timing of the drone model (the paper's values by default).

    Angles in radians, rates in rad/s, speed in m/s, acceleration in m/s²,
    ``tau`` (the control interval) in seconds; ``substeps`` RK4 steps per
    interval.  Written in a scenario's ``[drone]`` table under the same
    names (:meth:`from_table`).

    Raises
    ------
    InputError
        For a bound that is not a positive finite number, or outside the
        range the model is built for (speeds and accelerations 0.001 to
        1,000, ``tau`` 0.001 to 10 s; an angle bound below π/2), or
        substeps that are not a whole number from 1 to 1,000.

    Examples
    --------
    >>> DroneParams(v_max=1.0).tau
    0.3
    """

    psi_max: float = np.pi / 6
    theta_max: float = np.pi / 6
    v_max: float = 0.5
    omega_max: float = np.pi / 2
    alpha_max: float = np.pi / 2
    a_max: float = 1.0
    tau: float = 0.3
    substeps: int = 6

    def __post_init__(self) -> None:
        for name in ("psi_max", "theta_max", "v_max", "omega_max", "alpha_max", "a_max", "tau"):
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise InputError(f"drone.{name} must be a number, got {value!r}")
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"drone.{name} must be positive and finite, got {value!r}")
            lo, hi, unit = _RANGES[name]
            if not lo <= value <= hi:
                raise InputError(f"drone.{name} = {value!r} {unit} is outside the range the model is built for "
                                 f"({lo:g} to {hi:g} {unit}): its flights would take no time or forever")
            object.__setattr__(self, name, float(value))
        for name in ("psi_max", "theta_max"):
            if getattr(self, name) >= np.pi / 2:
                raise InputError(f"drone.{name} must stay below pi/2 (the model flies forward), got "
                                 f"{getattr(self, name)!r}")
        object.__setattr__(self, "substeps", check_whole_number(self.substeps, "drone.substeps"))
        if self.substeps > MAX_SUBSTEPS:
            raise InputError(f"drone.substeps = {self.substeps:,} RK4 steps per control interval is more than "
                             f"{MAX_SUBSTEPS:,} (the default is 6)")

    @classmethod
    def from_table(cls, table: dict[str, Any] | None, source: str = "[drone]") -> "DroneParams":
        """The parameters a scenario's ``[drone]`` table gives (the paper's for the rest).

        Parameters
        ----------
        table : dict or None
            The scenario's table (None: the defaults).
        source : str
            For messages.

        Returns
        -------
        DroneParams

        Raises
        ------
        InputError
            Naming an unknown key or a bad value.

        Examples
        --------
        >>> DroneParams.from_table({"v_max": 0.8, "tau": 0.2}).v_max
        0.8
        """
        table = dict(table or {})
        known = [f.name for f in fields(cls)]
        unknown = sorted(set(table) - set(known))
        if unknown:
            raise InputError(f"{source}: drone has unknown key(s) {unknown}; expected {known}")
        try:
            return cls(**table)
        except InputError as exc:
            raise InputError(f"{source}: {exc}") from None


def dynamics(t: float, x: np.ndarray, u: np.ndarray, params: DroneParams | None = None) -> np.ndarray:
    """f(t, x, u, params): the state derivative; broadcasts over leading axes.

    Examples
    --------
    >>> dynamics(0.0, np.array([0, 0, 0, 0, 0, 0.5]), np.array([0, 0, 0])).tolist()
    [0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    psi, theta, v = x[..., 3], x[..., 4], x[..., 5]
    ct = np.cos(theta)
    return np.stack([v * np.cos(psi) * ct, v * np.sin(psi) * ct, v * np.sin(theta),
                     u[..., 0] * np.ones_like(v), u[..., 1] * np.ones_like(v), u[..., 2] * np.ones_like(v)], axis=-1)


def integrate_rk4(x0: np.ndarray, u: np.ndarray, params: DroneParams = DroneParams(),
                  substeps: int | None = None) -> np.ndarray:
    """Fixed-step RK4 over one interval for many (x0, u) pairs at once.

    For this vector field RK4 needs no stage-by-stage loop: with the inputs
    constant, ψ, θ and v are linear in time and the position's derivative
    depends on time alone, so RK4's stages are the velocity at the start,
    middle (twice) and end of each sub-step, exactly, and a sub-step is
    Simpson's rule on the velocity.  Evaluated that way, once for all
    sub-steps (the same numbers as the stage loop up to rounding: tested).

    Parameters
    ----------
    x0 : float[..., 6]
        The drone's initial states.
    u : float[..., 3]   (broadcast against x0)
        Inputs, broadcast against ``x0``.
    params : DroneParams
        ``tau`` and the default ``substeps``.
    substeps : int, optional
        RK4 steps per interval (default: the parameters').

    Returns
    -------
    float[..., substeps + 1, 6]
        The states at every sub-step, x0 first, the interval's end last.

    Examples
    --------
    >>> traj = integrate_rk4(np.array([0, 0, 0, 0, 0, 0.5]), np.zeros(3))
    >>> traj.shape, round(float(traj[-1, 0]), 6)      # 0.5 m/s for 0.3 s
    ((7, 6), 0.15)
    """
    n = params.substeps if substeps is None else substeps
    h = params.tau / n
    x0, u = np.asarray(x0, dtype=float), np.asarray(u, dtype=float)
    shape = np.broadcast_shapes(x0.shape[:-1], u.shape[:-1])
    x0 = np.broadcast_to(x0, shape + (6,))
    u = np.broadcast_to(u, shape + (3,))
    t = np.arange(2 * n + 1) * (0.5 * h)                           # sub-step ends and middles
    angles_speed = x0[..., None, 3:] + t[:, None] * u[..., None, :]  # (..., 2n+1, 3): ψ, θ, v
    psi, theta, v = angles_speed[..., 0], angles_speed[..., 1], angles_speed[..., 2]
    ct = np.cos(theta)
    vel = np.stack([v * np.cos(psi) * ct, v * np.sin(psi) * ct, v * np.sin(theta)], axis=-1)
    increments = (h / 6.0) * (vel[..., 0:-1:2, :] + 4.0 * vel[..., 1::2, :] + vel[..., 2::2, :])
    out = np.empty(shape + (n + 1, 6))
    out[..., 0, :3] = x0[..., :3]
    out[..., 1:, :3] = x0[..., None, :3] + np.cumsum(increments, axis=-2)
    out[..., :, 3:] = angles_speed[..., 0::2, :]
    return out


def integrate_reference(x0: np.ndarray, u: np.ndarray, params: DroneParams = DroneParams(),
                        samples: int | None = None) -> np.ndarray:
    """scipy ``solve_ivp`` (RK45, rtol = atol = 1e-10) over one interval.

    Returns the states at ``samples + 1`` evenly spaced times (default: the
    RK4 sub-steps), shape (samples + 1, 6).
    """
    n = params.substeps if samples is None else samples
    times = np.linspace(0.0, params.tau, n + 1)
    sol = solve_ivp(lambda t, x: dynamics(t, x, u, params), (0.0, params.tau), np.asarray(x0, dtype=float),
                    method="RK45", t_eval=times, rtol=1e-10, atol=1e-10)
    return sol.y.T


def admissible(x0: np.ndarray, u: np.ndarray, params: DroneParams = DroneParams()) -> np.ndarray:
    """bool[...]: inputs within their bounds and ψ, θ, v within theirs over the interval."""
    x0 = np.asarray(x0, dtype=float)
    u = np.asarray(u, dtype=float)
    shape = np.broadcast_shapes(x0.shape[:-1], u.shape[:-1])
    x0 = np.broadcast_to(x0, shape + (6,))
    u = np.broadcast_to(u, shape + (3,))
    tol = 1e-9
    ok = (np.abs(u[..., 0]) <= params.omega_max + tol) & (np.abs(u[..., 1]) <= params.alpha_max + tol) & (
        np.abs(u[..., 2]) <= params.a_max + tol)
    end = x0[..., 3:] + params.tau * u  # ψ, θ, v are linear in time
    for k, bound in enumerate((params.psi_max, params.theta_max, params.v_max)):
        ok &= (np.abs(x0[..., 3 + k]) <= bound + tol) & (np.abs(end[..., k]) <= bound + tol)
    return ok


def saturating_inputs(state: np.ndarray, u: np.ndarray, params: DroneParams = DroneParams()) -> np.ndarray:
    """Candidate inputs that would carry ψ, θ or v past its bound, cut to reach the bound exactly.

    A fixed input grid moves v in steps of ``a tau``: from rest, the
    paper's 5 accelerations reach 0.45 m/s and never the bound 0.5 (nor
    ψ its 30°).  Cutting each overshooting input to the one that ends the
    interval on the bound lets the drone fly at full speed and full yaw.

    Parameters
    ----------
    state : float[..., 6]
        Drone states.
    u : float[K, 3]
        Candidate inputs.
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    float[..., K, 3]

    Examples
    --------
    >>> u = saturating_inputs(np.array([0, 0, 0, 0, 0, 0.45]), np.array([[0.0, 0.0, 1.0]]))
    >>> round(float(u[0, 2]), 6)      # not 1 m/s^2 (0.75 m/s): just enough for 0.5 m/s
    0.166667
    """
    state = np.asarray(state, dtype=float)
    bound = np.array([params.psi_max, params.theta_max, params.v_max])
    now = state[..., None, 3:]
    end = np.clip(now + params.tau * u, -bound, bound)
    return (end - now) / params.tau


def rate_levels(n: int) -> np.ndarray:
    """Turn-rate levels as fractions of the bound: 0 and ±1, ±1/3, ±1/9, ... (``n`` odd).

    Geometric levels reach many more angles in a few intervals than an even
    grid does, so holding an angle between two levels needs no alternation
    between large opposite rates (the inputs stay smooth).

    Parameters
    ----------
    n : int
        Odd, at least 1.

    Returns
    -------
    float[n]

    Examples
    --------
    >>> rate_levels(7).round(3).tolist()
    [-1.0, -0.333, -0.111, 0.0, 0.111, 0.333, 1.0]
    """
    half = np.power(3.0, -np.arange((n - 1) // 2))
    return np.concatenate([-half, [0.0], half[::-1]])


def input_grid(params: DroneParams = DroneParams(), n_rate: int = 7, n_acc: int = 5) -> np.ndarray:
    """Candidate inputs: turn rates on :func:`rate_levels`, accelerations on an even grid; float[K, 3]."""
    w = rate_levels(n_rate) * params.omega_max
    al = rate_levels(n_rate) * params.alpha_max
    a = np.linspace(-params.a_max, params.a_max, n_acc)
    return np.stack(np.meshgrid(w, al, a, indexing="ij"), axis=-1).reshape(-1, 3)
