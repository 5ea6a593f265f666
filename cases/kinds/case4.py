"""Case 4: obstacles move adversarially (the paper's movers).

Simulator: every mover takes a uniform random step within ``step`` (per
axis in [-step, step]) staying inside its region, off static obstacles,
off the covered path and off the goal cell; a step that breaks a rule is
redrawn up to :data:`MOVER_RETRIES` times, then the mover stays.  Choice
(not fixed by the paper): movers keep off the goal cell, as appearing
obstacles do; otherwise a mover could park on the goal for ever.

Game face: per mover, the anchor cell (the cell holding the box's lower
corner) moves by any offset the continuous step can cause; the footprint
is every cell the box can touch from anywhere in its anchor cell, the core
the cells it covers from everywhere in it.  Anchors whose core meets a
static obstacle or the goal are left out (the simulator never goes there);
the initial anchor is always kept.  A joint move of the movers is split
into one choice per mover.

Replay: a play's anchors are realised by concrete boxes that the simulator
could reach (within the step, inside the region, off static obstacles,
the covered path and the goal); a play that needs an unreachable anchor is
spurious.

Refinement (counterexample-guided): when a play is spurious because a
mover cannot reach an anchor, :meth:`Case4.refine` halves that mover's
anchors along every axis whose step is not a whole number of anchors (the
paper's y step is half a cell: the coarse face lets the mover move a whole
cell), and the game is solved again on the finer face, until the verdict
is definite, the play is spurious for a reason refinement cannot remove,
or the finer game would not fit.  Each anchor width is remembered beside
its component (:data:`_ANCHOR_WIDTHS`), so that states and replays read
the face they belong to.

Where the product game does not fit: ``outrun``, ``wait-frozen`` and
``gap-routes`` (:meth:`Case4.solve_game`), each a sufficient condition
for a win with an upper bound on the moves.
"""

from __future__ import annotations

import itertools
import re
import time
import weakref
from dataclasses import replace

import numpy as np

from abstraction import (
    DEFAULT_MAX_BYTES, EnvComponent, EnvModel, GameTooLargeError, InputError, ProductSolution,
    UnsupportedParameterError, bitset_applies, check_box, estimate_product_size, grid_distances,
)
from abstraction.cell_strategies import TimedRoute, WaitThenDescend
from abstraction.gap_routes import ObservedRoutes, gap_routes
from abstraction.joint_routes import JointObservedRoutes, joint_routes
from abstraction.outrun import ReachableOccupancy, frozen_worst_distance, outrun_route
from cases.env_state import EnvState
from cases.kinds.base import CaseKind, ReplayStep, box_inside
from cases.kinds.placements import too_many_states
from cases.spec import change_times
from cases.kinds.registry import register_case_kind
from cases.spec import MoverSpec

__all__ = ["Case4", "MOVER_RETRIES"]

#: Redraws of an illegal case-4 step before the mover stays put.
MOVER_RETRIES = 10

#: Anchor widths (metres per axis) of every refined mover component; absent: one cell.
_ANCHOR_WIDTHS: "weakref.WeakKeyDictionary[EnvComponent, np.ndarray]" = weakref.WeakKeyDictionary()

#: How many times a mover's anchors may be halved.
MAX_REFINEMENTS = 3


def anchor_width(grid, comp: EnvComponent) -> np.ndarray:
    """float[n]: the anchor width of a mover component (one cell unless refined)."""
    width = _ANCHOR_WIDTHS.get(comp)
    return np.full(grid.ndim, grid.cell_width) if width is None else width


def default_step(world) -> np.ndarray:
    """The paper's step: 2D [2h, h], 3D [h, h, h]."""
    h = world.grid.h
    return np.array([2 * h, h]) if world.ndim == 2 else np.array([h, h, h])


class Case4(CaseKind):
    """Case 4 (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("4"))
    >>> [c.name for c in model.rules.game_face(model).components]
    ['mover 0', 'mover 1']
    """

    name = "4"
    title = "case 4"
    parameters = frozenset({"movers"})

    def check_parameters(self, world, *, region, movers, prefix):
        # Validate every mover: box, region (default X), step (default the paper's).
        ndim = world.ndim
        region_arr = None if region is None else check_box(region, ndim, f"{prefix}.region")
        if not movers:
            raise InputError(f"{prefix}.movers: case 4 needs at least one moving obstacle")
        specs: list[MoverSpec] = []
        for i, mover in enumerate(movers):
            name = f"{prefix}.movers[{i}]"
            if isinstance(mover, MoverSpec):
                mover = {"box": mover.box, "region": mover.region, "step": mover.step}
            if not isinstance(mover, dict):
                raise InputError(f"{name} must be a table with box, region, step; got {mover!r}")
            unknown = set(mover) - {"box", "region", "step"}
            if unknown:
                raise InputError(f"{name} has unknown key(s) {sorted(unknown)}; expected box, region, step")
            if "box" not in mover:
                raise InputError(f"{name}.box is required")
            box = check_box(mover["box"], ndim, f"{name}.box")
            reg = world.grid.bounds.copy() if mover.get("region") is None else check_box(
                mover["region"], ndim, f"{name}.region")
            if not box_inside(reg, world.grid.bounds):
                raise InputError(f"{name}.region {reg.tolist()} is not inside X")
            if not box_inside(box, reg):
                raise InputError(f"{name}.box {box.tolist()} does not start inside its region {reg.tolist()}")
            covered = world.grid.blocked_by_boxes([box])
            for label, cell in (("start", world.start_cell), ("goal", world.goal_cell)):
                if covered[cell]:
                    raise InputError(f"{name}.box {box.tolist()} covers the {label} cell; a mover must start off "
                                     f"the {label}")
            step = default_step(world) if mover.get("step") is None else np.asarray(mover["step"], dtype=float)
            if step.shape != (ndim,) or not np.isfinite(step).all() or (step < 0).any():
                raise InputError(f"{name}.step must be {ndim} non-negative numbers, got {mover.get('step')!r}")
            specs.append(MoverSpec(box=box, region=reg, step=step))
        return region_arr, tuple(specs)

    # ------------------------------------------------------------ simulator
    def step(self, model, rng, state, history):
        # Every mover takes a uniform random step (redrawn when it breaks a rule).
        grid = model.grid
        covered = np.zeros(grid.n_cells, dtype=bool)
        covered[np.asarray(history, dtype=np.int64)] = True
        banned = model.world.static_blocked | covered
        banned[model.world.goal_cell] = True
        out = state.movers.copy()
        for i, spec in enumerate(model.spec.movers):
            for _ in range(MOVER_RETRIES):
                shift = rng.uniform(-spec.step, spec.step)
                box = out[i] + shift[:, None]
                if np.any(box[:, 0] < spec.region[:, 0] - 1e-9) or np.any(box[:, 1] > spec.region[:, 1] + 1e-9):
                    continue
                if banned[grid.blocked_by_boxes([box])].any():
                    continue
                out[i] = box
                break
        return EnvState(state.cells, out, state.changes + 1)

    # ------------------------------------------------------------ game face
    def game_face(self, model, refinement: tuple[int, ...] | None = None) -> EnvModel:
        # One component per mover over its anchors (see the module docstring); refinement: halvings per mover.
        comps = self._components(model, refinement or (0,) * len(model.spec.movers))
        n_states = int(np.prod([c.n_values for c in comps]))
        too_many_states(n_states, f"{len(comps)} movers", "use fewer movers or smaller regions")
        return self._face(model, comps)

    def _components(self, model, levels, off: tuple[int, ...] = ()) -> tuple[EnvComponent, ...]:
        """Every mover's component with ``levels[i]`` halvings, its footprints off the cells ``off``."""
        return tuple(self._mover_component(model, i, self._widths(model, i, levels[i]), off)
                     for i in range(len(model.spec.movers)))

    def _face(self, model, comps) -> EnvModel:
        """The movers' components, started at the anchors of their boxes."""
        initial = tuple(self._anchor_value(model, c, m.box) for c, m in zip(comps, model.spec.movers))
        return EnvModel(tuple(comps), initial, model.grid.n_cells)

    @staticmethod
    def _widths(model, i: int, level: int) -> np.ndarray:
        """Anchor widths of mover i after ``level`` halvings of the axes its step does not fill."""
        w = np.full(model.world.ndim, model.grid.cell_width)
        step = model.spec.movers[i].step
        for _ in range(level):
            ratio = step / w
            fine = np.abs(ratio - np.round(ratio)) > 1e-9
            w = np.where(fine, w / 2, w)
        return w

    @staticmethod
    def _anchor_range(model, i: int, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The first and last anchor index per axis of mover i's lower corner, for anchor widths ``w``."""
        grid, spec = model.grid, model.spec.movers[i]
        size = spec.box[:, 1] - spec.box[:, 0]
        first = np.floor((spec.region[:, 0] - grid.lo) / w + 1e-9).astype(np.int64)
        last = np.floor((spec.region[:, 1] - size - grid.lo) / w + 1e-9).astype(np.int64)
        return first, last

    @staticmethod
    def _mover_component(model, i: int, w: np.ndarray | None = None, off: tuple[int, ...] = ()) -> EnvComponent:
        grid = model.grid
        spec = model.spec.movers[i]
        w = np.full(grid.ndim, grid.cell_width) if w is None else np.asarray(w, dtype=float)
        size = spec.box[:, 1] - spec.box[:, 0]
        lo_min = spec.region[:, 0]
        lo_max = spec.region[:, 1] - size
        first, last = Case4._anchor_range(model, i, w)
        ranges = [np.arange(a, b + 1) for a, b in zip(first, last)]
        anchors = np.array(list(itertools.product(*ranges)), dtype=np.int64).reshape(-1, grid.ndim)
        cell_lo = grid.lo + anchors * w
        l1 = np.maximum(cell_lo, lo_min)
        l2 = np.minimum(cell_lo + w, lo_max)
        footprint = grid.cells_of_each_box(l1, l2 + size)
        has_core = np.all(l2 < l1 + size - 1e-12, axis=1)
        core = np.zeros_like(footprint)
        core[has_core] = grid.cells_of_each_box(l2[has_core], (l1 + size)[has_core])
        initial = tuple(np.floor((spec.box[:, 0] - grid.lo) / w + 1e-9).astype(np.int64).tolist())
        is_initial = np.all(anchors == np.asarray(initial), axis=1)
        keep = ~(core & model.world.static_blocked[None, :]).any(axis=1) & ~core[:, model.world.goal_cell]
        keep |= is_initial
        anchors, footprint, core = anchors[keep], footprint[keep], core[keep]
        footprint[:, list(off)] = False  # cells the simulator's mover never takes (the covered start, the goal)
        core[:, list(off)] = False
        # transitions: anchor + offset, for offsets within ceil(step / w) per axis
        reach = np.ceil(spec.step / w - 1e-9).astype(np.int64)
        offs = np.array(list(itertools.product(*[np.arange(-r, r + 1) for r in reach])), dtype=np.int64)
        lookup = {tuple(a): j for j, a in enumerate(anchors.tolist())}
        succ = []
        for a in anchors.tolist():
            succ.append([lookup[t] for t in map(tuple, (np.asarray(a) + offs).tolist()) if t in lookup])
        indptr = np.concatenate([[0], np.cumsum([len(x) for x in succ])]).astype(np.int64)
        indices = np.fromiter(itertools.chain.from_iterable(succ), dtype=np.int64, count=int(indptr[-1]))
        comp = EnvComponent(name=f"mover {i}", occupancy=footprint, core=core, succ_indptr=indptr,
                            succ_indices=indices, labels=[tuple(a) for a in anchors.tolist()])
        if not np.allclose(w, grid.cell_width):
            _ANCHOR_WIDTHS[comp] = w
        return comp

    @staticmethod
    def _anchor_value(model, comp: EnvComponent, box: np.ndarray) -> int:
        grid = model.grid
        w = anchor_width(grid, comp)
        anchor = tuple(np.floor((box[:, 0] - grid.lo) / w + 1e-9).astype(np.int64).tolist())
        try:
            return comp.value_of(anchor)
        except InputError:
            raise InputError(f"{comp.name}: box {box.tolist()} lies outside its game abstraction") from None

    def abstract_state(self, model, env: EnvModel, state: EnvState) -> int:
        # The joint anchor cells of the movers' boxes.
        values = [self._anchor_value(model, comp, state.movers[i]) for i, comp in enumerate(env.components)]
        return int(env.encode(values))

    # ---------------------------------------------------------------- replay
    def replay_start(self, model) -> np.ndarray:
        # The movers' initial boxes.
        return np.asarray([m.box for m in model.spec.movers], dtype=float)

    def replay_change(self, model, env, old, new, covered, context, n_change):
        # Find concrete boxes in the new anchors that the simulator could reach.
        grid = model.grid
        boxes = context
        values = env.decode(new)
        banned = model.world.static_blocked.copy()
        banned[covered] = True
        banned[model.world.goal_cell] = True
        out = boxes.copy()
        for i, spec in enumerate(model.spec.movers):
            anchor = np.asarray(env.components[i].labels[values[i]], dtype=float)
            w = anchor_width(grid, env.components[i])
            size = spec.box[:, 1] - spec.box[:, 0]
            lo_cell = grid.lo + anchor * w
            old_lo = boxes[i][:, 0]
            lo_min = np.maximum.reduce([lo_cell, spec.region[:, 0], old_lo - spec.step])
            lo_max = np.minimum.reduce([lo_cell + w * (1 - 1e-9), spec.region[:, 1] - size, old_lo + spec.step])
            if np.any(lo_min > lo_max + 1e-12):
                return ReplayStep(False, f"mover {i} cannot reach anchor {anchor.astype(int).tolist()} within its step",
                                  boxes)
            if np.allclose(lo_min, old_lo) and np.allclose(lo_max, old_lo):
                continue
            found = None
            axes = [np.linspace(a, b, 5) for a, b in zip(lo_min, lo_max)]
            for lo in itertools.product(*axes):
                box = np.stack([np.asarray(lo), np.asarray(lo) + size], axis=1)
                if not banned[grid.blocked_by_boxes([box])].any():
                    found = box
                    break
            if found is None and not np.all((old_lo >= lo_min - 1e-12) & (old_lo <= lo_max + 1e-12)):
                return ReplayStep(False, f"mover {i} has no position in anchor {anchor.astype(int).tolist()} off the "
                                         "covered path, the static obstacles and the goal", boxes)
            out[i] = found if found is not None else boxes[i]
        return ReplayStep(True, "", out)


    # -------------------------------------------------------------- solving
    def solve_game(self, model, *, method="auto", max_bytes=DEFAULT_MAX_BYTES):
        """The product game where it fits (constant period); else the structural methods; else unknown.

        The structural methods, in order: outrun, wait-frozen, gap-routes, joint-routes.

        ``outrun`` (any schedule): the earliest route that no mover position
        reachable by the time of each move can block
        (:func:`abstraction.outrun.outrun_route` on the movers' anchor faces).
        ``wait-frozen`` (a schedule whose periods grow): wait at the start
        until the change after which the movers stand still long enough, then
        walk the shortest path among them; the bound is that change's step
        plus the longest shortest path over every joint mover position
        reachable by then (:func:`abstraction.outrun.frozen_worst_distance`).
        ``gap-routes`` (the movers met one at a time): routes chosen at a
        decision cell in front of each mover's region for where it is
        (:meth:`gap_routes`).  ``joint-routes`` (two movers whose cells
        touch): seen both from one decision cell, a first leg for both
        values through the first mover's cells, a second leg for the
        second's value at its end (:meth:`joint_routes`).  All four are
        winnable with an upper bound on the moves (exact when it equals the
        static world's shortest path, a lower bound of every play).

        Parameters
        ----------
        model : CaseModel
        method : {"auto", "explicit", "bitset"}
        max_bytes : int

        Returns
        -------
        ProductSolution
        """
        if method != "auto":
            return self.solve_product(model, method=method, max_bytes=max_bytes)
        try:
            return self._product_on_step_face(model, max_bytes)
        except (GameTooLargeError, UnsupportedParameterError) as exc:
            why = str(exc)
        t0 = time.perf_counter()
        refusals: list[str] = []
        found = (self.outrun(model) or self.wait_frozen(model)
                 or self.gap_routes(model, max_bytes=max_bytes, refusals=refusals)
                 or self.joint_routes(model, max_bytes=max_bytes, refusals=refusals))
        if found is not None:
            return found
        nearest = self._nearest(model)
        bound = (f"; what is known: a win, if there is one, takes at least {nearest} moves (the static shortest "
                 "path)" if nearest >= 0 else "")
        return ProductSolution(method="none", winnable=None, start_rank=-1, vertices=0, edges=None,
                               build_seconds=0.0, solve_seconds=time.perf_counter() - t0,
                               reason=f"no exact method of case 4 fits: the product game does not apply ({why}); "
                                      f"no route outruns the movers' reach, no wait outlasts them, and no routes "
                                      f"chosen at decision cells outrun them, one at a time or two together"
                                      f"{''.join('; ' + r for r in refusals)}{bound}")

    def step_refinement(self, model) -> tuple[int, ...]:
        """Per mover, the halvings after which its step is a whole number of anchors on every axis.

        On that face no play needs a move the mover's step cannot make, the
        spurious reason :meth:`refine` removes (capped at
        :data:`MAX_REFINEMENTS`).

        Parameters
        ----------
        model : CaseModel

        Returns
        -------
        tuple of int

        Examples
        --------
        >>> from cases import build_case, get_world, paper_case
        >>> model = build_case(get_world("paper-2d"), paper_case("4"))
        >>> model.rules.step_refinement(model)      # the paper's y step is half a cell
        (1, 1)
        """
        levels = []
        for i in range(len(model.spec.movers)):
            level = 0
            while self._can_halve(model, i, level):
                level += 1
            levels.append(level)
        return tuple(levels)

    def _product_on_step_face(self, model, max_bytes: int) -> ProductSolution:
        """The product game, on the :meth:`step_refinement` face when it is finer and fits, else on the coarse face.

        Counterexample-guided refinement would reach that face anyway when
        the coarse face's plays need moves the movers' steps cannot make
        (paper-2d: two refinements, three solves); starting there solves
        once.  Every face over-approximates the movers, so a finer face is
        as sound and never less decisive.  The coarse face is kept where
        the bitset method decides it (one one-cell mover: far cheaper), and
        where the finer game's estimate (the coarse one's, times the growth
        of the movers' anchors) is over the ceiling.
        """
        levels = self.step_refinement(model)
        if any(levels) and self._step_face_fits(model, levels, max_bytes):
            try:
                solved = self.solve_product(model, method="explicit", max_bytes=max_bytes, refinement=levels)
            except GameTooLargeError:
                pass  # the estimate was a guess from the coarse face; the real guard refused
            else:
                note = (f"solved on the face whose anchors divide every mover's step (refinement {levels}), "
                        "where the coarse face's plays would need moves no step can make")
                return replace(solved, reason=(solved.reason + "; " if solved.reason else "") + note)
        return self.solve_product(model, method="auto", max_bytes=max_bytes)

    def _step_face_fits(self, model, levels: tuple[int, ...], max_bytes: int) -> bool:
        """Whether to try the step face: the bitset method does not decide the coarse face, and the coarse
        face's estimate, times the growth of the movers' anchors, fits (checked before the finer face is built)."""
        world = model.world
        coarse = self.game_face(model)
        if not bitset_applies(coarse, world.grid, world.static_blocked, model.spec.period):
            return False  # "": it applies, and it is far cheaper
        growth = 1.0  # of the environment states: each mover's anchors, before the static ones are left out
        for i, level in enumerate(levels):
            counts = [np.prod(last - first + 1) for first, last in
                      (self._anchor_range(model, i, self._widths(model, i, lv)) for lv in (0, level))]
            growth *= float(counts[1]) / float(counts[0])
        return estimate_product_size(coarse, world.grid, world.static_blocked, model.spec.period).bytes * growth \
            <= max_bytes

    def _can_halve(self, model, i: int, level: int) -> bool:
        """Whether one more halving changes mover i's anchors (its step is not yet whole anchors; within the cap)."""
        return level < MAX_REFINEMENTS and not np.allclose(self._widths(model, i, level + 1),
                                                           self._widths(model, i, level))

    def _reach(self, model, keep_off_goal: bool = True) -> ReachableOccupancy:
        """Where the movers may be after k changes (their one-cell anchor faces, each mover on its own).

        ``keep_off_goal``: the simulator's movers never cover the goal cell,
        so it is removed from every footprint; False keeps the face's
        footprints as they are (what the explicit product game sees, which
        may cover the goal from an anchor beside it).
        """
        never = np.zeros(model.grid.n_cells, dtype=bool)
        never[model.world.goal_cell] = keep_off_goal
        return ReachableOccupancy(self._face(model, self._components(model, (0,) * len(model.spec.movers))), never)

    @staticmethod
    def _nearest(model) -> int:
        """The static world's shortest path from the start (a lower bound of every play; -1: walled off)."""
        world = model.world
        return int(grid_distances(world.grid, world.static_blocked, world.goal_cell)[world.start_cell])

    def _solution(self, model, method: str, steps: int, strategy, reason: str, t0: float) -> ProductSolution:
        nearest = self._nearest(model)
        return ProductSolution(method=method, winnable=True, start_rank=-1, vertices=0, edges=None,
                               build_seconds=0.0, solve_seconds=time.perf_counter() - t0, steps=int(steps),
                               steps_exact=int(steps) == nearest, strategy=strategy, reason=reason)

    def outrun(self, model, *, keep_off_goal: bool = True) -> ProductSolution | None:
        """Winnable by a route no reachable mover can block in time (see :meth:`solve_game`), or None.

        Parameters
        ----------
        model : CaseModel
        keep_off_goal : bool
            Movers never cover the goal (the simulator's rule; False: the
            face's footprints as the product game has them).

        Returns
        -------
        ProductSolution or None
        """
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        reach = self._reach(model, keep_off_goal)
        times = change_times(spec.period, spec.schedule, 1)

        def changes_before(j: int) -> int:
            nonlocal times
            while times[-1] < j:  # enough change times to cover move j
                times = change_times(spec.period, spec.schedule, 2 * len(times))
            return int(np.searchsorted(times, j - 1, side="right"))

        route = outrun_route(world.grid, world.static_blocked, world.start_cell, world.goal_cell, reach,
                             changes_before)
        if route is None:
            return None
        moves = len(route) - 1
        n = max(1, changes_before(moves + 1))
        return self._solution(
            model, "outrun", moves, TimedRoute(tuple(route), tuple(times[:n])),
            f"a route of {moves} moves (waits included) that no mover can block: every move enters only cells "
            "no mover can reach by then", t0)

    def gap_face(self, model) -> EnvModel:
        """The face :meth:`gap_routes` plays on: each mover on its step face, its footprints off the start and goal.

        Parameters
        ----------
        model : CaseModel

        Returns
        -------
        EnvModel
        """
        world = model.world
        return self._face(model, self._components(model, self.step_refinement(model),
                                                  (world.start_cell, world.goal_cell)))

    def gap_routes(self, model, *, max_bytes: int = DEFAULT_MAX_BYTES,
                   refusals: list | None = None) -> ProductSolution | None:
        """Winnable by routes chosen at decision cells, outrunning one mover at a time, or None.

        :func:`abstraction.gap_routes.gap_routes` on the movers' step faces
        (anchors that divide every step, so a mover's face moves no faster
        than the mover), each footprint without the start and the goal
        (movers keep off the covered path and the goal).  The bound adds to
        the routes the waits at decision cells until a period starts (there
        the robot sees the movers): an upper bound.

        Parameters
        ----------
        model : CaseModel
        max_bytes : int
            Memory ceiling of its tables (over it: None).
        refusals : list, optional
            Where the ceiling stops it, a line saying so is appended.

        Returns
        -------
        ProductSolution or None
        """
        t0 = time.perf_counter()
        world = model.world
        if not self._step_face_fits_bytes(model, max_bytes, "gap-routes", refusals):
            return None
        env = self.gap_face(model)
        found = gap_routes(world.grid, world.static_blocked, world.start_cell, world.goal_cell, env,
                           max_bytes=max_bytes, refusals=refusals)
        if found is None:
            return None
        # the waits: a decision is taken at a period's start, the first at or after the arrival
        moves, next_start = len(found.prefix) - 1, self._next_start(model)
        for phase in found.phases:
            moves = next_start(moves) + phase.longest
        return self._solution(
            model, "gap-routes", moves, ObservedRoutes(found, env),
            f"a prefix of {len(found.prefix) - 1} moves to a decision cell, then at each of {len(found.phases)} "
            f"decision cells a route chosen for where its mover is, safe against every mover value: at most "
            f"{moves} moves, an upper bound", t0)

    def joint_routes(self, model, *, max_bytes: int = DEFAULT_MAX_BYTES,
                     refusals: list | None = None) -> ProductSolution | None:
        """Winnable by routes through two movers met together, or None.

        :func:`abstraction.joint_routes.joint_routes` on the step face of
        :meth:`gap_face`: for two movers whose cells touch (a window
        roamed by one that opens into the other's room), seen both from a
        decision cell, a first leg chosen for both values crosses the
        first mover's cells, and a second leg chosen at its end for the
        second mover's value then reaches the goal.  The bound adds the
        waits for a period's start at both decision cells: an upper bound.

        Parameters
        ----------
        model : CaseModel
        max_bytes : int
            Memory ceiling of its tables (over it: None).
        refusals : list, optional
            Where the ceiling stops it, a line saying so is appended.

        Returns
        -------
        ProductSolution or None
        """
        t0 = time.perf_counter()
        world = model.world
        if len(model.spec.movers) != 2 or not self._step_face_fits_bytes(model, max_bytes, "joint-routes",
                                                                         refusals):
            return None
        env = self.gap_face(model)
        found = joint_routes(world.grid, world.static_blocked, world.start_cell, world.goal_cell, env,
                             max_bytes=max_bytes, change_at=self._next_start(model), refusals=refusals,
                             period=model.spec.period if model.spec.schedule == "constant" else 1)
        if found is None:
            return None
        return self._solution(
            model, "joint-routes", found.bound, JointObservedRoutes(found, env),
            f"a prefix of {len(found.prefix) - 1} moves to a decision cell that sees both movers, a first leg "
            f"of at most {found.first_leg} moves chosen for both through mover {found.first}'s cells, then a "
            f"second leg chosen for mover {found.second} that reaches the goal within {found.deadline} moves: "
            f"at most {found.bound} moves, an upper bound", t0)

    def _step_face_fits_bytes(self, model, max_bytes: int, method: str = "", refusals: list | None = None) -> bool:
        """Whether the step face's footprints and cores fit in ``max_bytes`` (checked before building them).

        When they do not and ``refusals`` is given, a line naming ``method`` is appended.
        """
        for i, level in enumerate(self.step_refinement(model)):
            first, last = self._anchor_range(model, i, self._widths(model, i, level))
            values = int(np.prod(np.maximum(last - first + 1, 0)))
            if 2 * values * model.grid.n_cells > max_bytes:
                if refusals is not None:
                    refusals.append(f"{method} needs about {2 * values * model.grid.n_cells / 2**30:.2f} GiB for "
                                    f"mover {i}'s footprints alone, over the ceiling of {max_bytes / 2**30:.2f} GiB")
                return False
        return True

    @staticmethod
    def _next_start(model):
        """``f(t)``: the first period start at or after move t (the planner sees the movers there)."""
        spec = model.spec

        def at_or_after(t: int) -> int:
            n = 2
            times = change_times(spec.period, spec.schedule, n)
            while times[-1] < t:
                n *= 2
                times = change_times(spec.period, spec.schedule, n)
            return min(x for x in [0] + list(times) if x >= t)
        return at_or_after

    def wait_frozen(self, model, *, max_changes: int = 12, keep_off_goal: bool = True) -> ProductSolution | None:
        """Winnable by waiting for a long still period (see :meth:`solve_game`), or None.

        Parameters
        ----------
        model : CaseModel
        max_changes : int
            The latest change considered.
        keep_off_goal : bool
            As for :meth:`outrun`.

        Returns
        -------
        ProductSolution or None
        """
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        reach = self._reach(model, keep_off_goal)
        times = change_times(spec.period, spec.schedule, max_changes + 1)
        nearest = self._nearest(model)
        if nearest < 0:
            return None
        for k in range(0, max_changes + 1):
            now = 0 if k == 0 else times[k - 1]
            still = times[k] - now
            if still < nearest:
                continue  # no walk fits in this still period, whatever the movers do
            bound = frozen_worst_distance(world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                          reach, k)
            if bound is None:
                return None  # a reachable position cuts the start off (it stays reachable) or too many positions
            if bound.distance <= still:
                steps = now + bound.distance
                return self._solution(
                    model, "wait-frozen", steps, WaitThenDescend(k),
                    f"the robot waits at the start until change {k} (after step {now}); the movers then stand "
                    f"still for {still} moves, and every one of their {bound.states:,} joint positions reachable "
                    f"by then leaves a path of at most {bound.distance} moves", t0)
        return None

    # ----------------------------------------------------------- refinement
    def refined_face(self, model, refinement):
        # The mover face with ``refinement[i]`` halvings of mover i's anchors.
        return self.game_face(model, refinement)

    def refine(self, model, refinement, reason: str):
        """The next refinement after a spurious play (None when refining cannot help).

        Parameters
        ----------
        model : CaseModel
        refinement : tuple of int or None
            The current halvings per mover.
        reason : str
            Why the play was spurious (it names the mover that could not
            reach an anchor).

        Returns
        -------
        tuple of int or None
        """
        found = re.search(r"mover (\d+) cannot reach anchor", reason)
        if not found:
            return None
        i = int(found.group(1))
        levels = list(refinement or (0,) * len(model.spec.movers))
        if not self._can_halve(model, i, levels[i]):
            return None
        levels[i] += 1
        return tuple(levels)


register_case_kind(Case4)
