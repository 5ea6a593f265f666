"""Verdicts, strategies and counterexamples on scenarios with known answers."""

import itertools
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from abstraction import GameTooLargeError, neighbour_table
from cases import build_case, build_case_spec, build_world, get_world, paper_case, resolve_scenario
from otg_games import Outcome, run_on_the_go
from otg_games.verdicts.counterexample import find_counterexample
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case

DATA = Path(__file__).resolve().parents[1] / "data"


def scenario(name, **options):
    return resolve_scenario(str(DATA / name), None, **options)


@pytest.mark.parametrize(
    "name, options, winnable",
    [
        ("doorway-mover-blocks.toml", {}, False),
        ("doorway-mover-penned.toml", {}, True),
        ("doorway-2a.toml", {}, False),
        ("doorway-2a.toml", {"count": 1}, True),
    ],
)
def test_known_verdicts(name, options, winnable):
    world, spec = scenario(name, **options)
    verdict = solve_case(world, spec, verify=True)
    assert verdict.winnable is winnable
    assert (verdict.worst_case_steps is not None) is winnable


def test_static_verdict_is_the_bfs_distance():
    w = get_world("paper-2d")
    verdict = solve_case(w, paper_case("static", w))
    assert verdict.winnable and verdict.worst_case_steps == 43
    assert run_on_the_go(w, paper_case("static", w)).steps == 43


# ----------------------------------------------------------- brute force
def brute_force_winning_cells(world, spec):
    """Naive: explicit (agent, obstacle set, counter) positions from the case
    rules, Python sets, a fixed point on "the planner can force the goal"."""
    grid = world.grid
    static = world.static_blocked
    n = grid.n_cells
    free = [c for c in range(n) if not static[c]]
    if spec.kind in ("2a", "2b", "3"):
        pool = [c for c in range(n) if not static[c] and c not in (world.start_cell, world.goal_cell)]
        if spec.kind != "3":
            region = set(np.flatnonzero(grid.blocked_by_boxes([spec.region])).tolist())
            pool = [c for c in pool if c in region]
        cap = spec.count if spec.kind == "2a" else spec.max_total
        states = [frozenset(s) for k in range(cap + 1) for s in itertools.combinations(pool, k)]
    else:
        raise ValueError

    def env_moves(obst, agent):
        if spec.kind == "2a":
            return [s for s in states if agent not in s]
        return [s for s in states if obst <= s and len(s - obst) <= spec.count and agent not in s]

    def agent_moves(agent, obst):
        blocked = static.copy()
        blocked[list(obst)] = True
        row = neighbour_table(grid, blocked)[agent]
        return [agent] + [int(v) for v in row[1:] if v >= 0]

    T = spec.period
    win = set()
    positions = [(a, s, c) for a in free for s in states for c in range(T) if a not in s]
    changed = True
    while changed:
        changed = False
        for a, s, c in positions:
            if (a, s, c) in win:
                continue
            ok = a == world.goal_cell
            for b in ([] if ok else agent_moves(a, s)):
                if b == world.goal_cell:
                    ok = True
                elif c + 1 < T:
                    ok = (b, s, c + 1) in win
                else:
                    ok = all((b, s2, 0) in win for s2 in env_moves(s, b))
                if ok:
                    break
            if ok:
                win.add((a, s, c))
                changed = True
    return {a for a in free if (a, frozenset(), 0) in win}


TINY = build_world([[0, 1.6], [0, 1.2]], 0.2, [0.2, 0.2], [1.4, 1.0], [[[0.4, 0.8], [0.0, 0.8]]], name="tiny")


@pytest.mark.parametrize(
    "kind, options",
    [
        ("2a", dict(region=[[0.8, 1.2], [0.0, 1.2]], count=1)),
        ("2a", dict(region=[[0.8, 1.2], [0.0, 1.2]], count=1, period=2)),
        ("2b", dict(region=[[0.8, 1.6], [0.0, 1.2]], count=1, max_total=2)),
        ("3", dict(count=1, max_total=1)),
        ("3", dict(count=1, max_total=2, period=2)),
    ],
)
def test_game_agrees_with_brute_force_on_tiny_worlds(kind, options):
    # the brute force plays the game face (up to count cells, anywhere but the agent): the product on the face
    spec = build_case_spec(TINY, kind, **options)
    verdict = solve_case(TINY, spec, method="face-product", verify=True)
    expected = brute_force_winning_cells(TINY, spec)
    got = set(np.flatnonzero(verdict.winning_cells()).tolist())
    assert got == expected


# ------------------------------------------------------------- strategies
@pytest.mark.parametrize("name, options", [("doorway-mover-penned.toml", {}), ("doorway-2a.toml", {"count": 1})])
def test_game_strategy_always_wins_within_worst_case_steps(name, options):
    world, spec = scenario(name, **options)
    planner = GamePlanner.for_case(world, spec)
    bound = planner.verdict.worst_case_steps
    for seed in range(40):
        trace = run_on_the_go(world, spec, planner, seed=seed)
        assert trace.outcome is Outcome.REACHED, (seed, trace.message)
        assert trace.steps <= bound
        for t, cell in enumerate(trace.cells):
            assert cell not in set(trace.obstacles_at(t))
    assert planner.fallbacks == 0


def test_game_strategy_on_paper_case_1():
    w = get_world("paper-2d")
    spec = paper_case("1", w, count=2)
    explicit = GamePlanner(verdict=solve_case(w, spec, method="explicit", verify=True))
    structural = GamePlanner.for_case(w, spec)
    assert structural.verdict.method == "most-vital"
    assert structural.verdict.worst_case_steps == explicit.verdict.worst_case_steps == 47
    for planner in (explicit, structural):
        for seed in range(25):
            trace = run_on_the_go(w, spec, planner, seed=seed)
            assert trace.outcome is Outcome.REACHED and trace.steps <= planner.verdict.worst_case_steps
        assert planner.fallbacks == 0


# --------------------------------------------------------- counterexamples
def test_counterexample_names_the_doorway():
    world, spec = scenario("doorway-2a.toml")
    cx = find_counterexample(world, spec)
    assert cx is not None and not cx.spurious
    doorway = set(np.flatnonzero(world.grid.blocked_by_boxes([spec.region])).tolist())
    assert set(cx.blockage_cells) == doorway
    trace = cx.trace
    assert world.goal_cell not in trace.cells
    for t, cell in enumerate(trace.cells):
        assert cell not in set(trace.obstacles_at(t))
    # the play is a lasso: the last planner position repeats an earlier one
    assert trace.lasso.cycle_moves >= 1


def test_counterexample_is_none_when_winnable():
    world, spec = scenario("doorway-mover-penned.toml")
    assert find_counterexample(world, spec) is None


def test_case_3_blocks_a_corridor_for_real():
    # A one-cell-wide corridor: one case-3 obstacle ahead of the robot cuts it for good.
    w = build_world([[0, 2.0], [0, 0.4]], 0.2, [0.2, 0.2], [1.8, 0.2], name="corridor")
    cx = find_counterexample(w, build_case_spec(w, "3", count=1, max_total=1))
    assert cx is not None and not cx.spurious
    assert len(cx.blockage_cells) == 1 and cx.blockage_cells[0] > max(cx.trace.cells)


def test_mover_parked_at_the_doorway_is_a_real_trap():
    world, spec = scenario("doorway-mover-blocks.toml")
    cx = find_counterexample(world, spec)
    assert cx is not None and not cx.spurious


def test_paper_case_4_coarse_counterexample_is_spurious_and_refinement_stops_at_the_step_face():
    # The cell-sized anchors let a mover reach the next cell in y from
    # anywhere in its anchor; from its real initial position it cannot.
    from cases.methods.face import FaceProductMethod, _result
    from cases.replay import replay_face_play
    from cases.violations import NoFreePosition, UnreachablePosition

    w = get_world("paper-2d")
    spec = paper_case("4", w)
    model = build_case(w, spec)
    rules = model.rules
    coarse = rules.solve_product(model, method="explicit")
    assert coarse.winnable is False
    play = replay_face_play(model, coarse)
    assert play.spurious and isinstance(play.violation, UnreachablePosition) and play.violation.mover == 0
    assert "mover 0" in play.reason and "step" in play.reason
    # counterexample-guided refinement halves the anchors along y, mover 0 then mover 1, and stops there:
    # the face on which every mover's step is a whole number of anchors, where the face product starts
    first = rules.refine(model, None, play.violation)
    assert first == (1, 0)
    other = UnreachablePosition(play.violation.change, 1, play.violation.anchor)
    assert rules.refine(model, first, other) == (1, 1)
    assert rules.refine(model, (1, 1), play.violation) is None
    assert rules.refine(model, None, NoFreePosition(1, 0, ())) is None  # only an unreachable anchor is refined
    from cases.kinds.case4 import step_refinement
    assert step_refinement(model) == (1, 1)
    # on that face the environment's play needs a mover on the robot's own cell: spurious too (issue 24)
    step = rules.solve_product(model, method="explicit", refinement=(1, 1))
    assert step.winnable is False
    again = replay_face_play(model, step)
    assert again.spurious and isinstance(again.violation, NoFreePosition)
    # so the face product says unknown, naming the broken rule; the case is decided by another method
    face = solve_case(w, spec, method="face-product")
    assert face.winnable is None and "spurious" in face.reason
    assert _result(FaceProductMethod(), model, step, 0.0).refinement == (1, 1)


# ---------------------------------------------------------------- sizes
def test_size_guard_refuses_before_allocating():
    w = get_world("paper-2d")
    tracemalloc.start()
    with pytest.raises(GameTooLargeError, match="over the ceiling .* reduce it"):
        solve_case(w, paper_case("1", w, count=2), method="face-product", max_gib=0.01)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 50 * 1024**2  # the 340k-vertex game itself would need far more


# ------------------------------------------------------- property tests
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(["2a", "3"]), period=st.integers(1, 2))
def test_strategies_win_and_counter_strategies_trap(seed, kind, period):
    """On random small walled worlds: the planner's strategy reaches the target
    against every environment move (random plays), the environment's strategy
    keeps every random planner play out of it."""
    rng = np.random.default_rng(seed)
    walls = [[[float(x), float(x) + 0.4], [float(y), float(y) + 0.4]]
             for x, y in (rng.integers(1, 4, size=(3, 2)) * 0.4).tolist()]
    try:
        world = build_world([[0, 2.0], [0, 1.6]], 0.2, [0.2, 0.2], [1.8, 1.4], walls, name="random")
    except ValueError:
        return  # a wall on the start or goal: not a world
    region = [[0.4, 1.6], [0.0, 1.6]] if kind == "2a" else None
    spec = build_case_spec(world, kind, region=region, count=1, max_total=1, period=period)
    verdict = solve_case(world, spec, method="face-product", verify=True)
    game, enc, sol = verdict.game, verdict.encoding, verdict.solution
    depth = verdict.depth
    starts = enc.planner_vertex(enc.free_cells, np.full(enc.free_cells.shape, enc.env.initial_state))
    for v0 in starts[:12]:
        winner = sol.winner[v0]
        for _ in range(5):
            v, planner_moves = int(v0), 0
            for _ in range(4 * game.n_vertices):
                if enc.target[v] or game.out_degree[v] == 0:
                    break
                succ = game.successors(v)
                planner_moves += int(v < enc.n_planner)  # the agent moves from planner vertices
                if game.owner[v] == winner:
                    # the planner plays the minimax strategy (it keeps the proven bound), the environment its trap
                    strategy = verdict.product.moves.strategy if winner == 0 else sol.strategy[1]
                    nxt = int(strategy[v])
                    assert nxt in succ  # a strategy move is a move of the game
                    v = nxt
                else:
                    v = int(rng.choice(succ))
            if winner == 0:
                assert enc.target[v], "the planner's strategy failed to reach the goal"
                assert planner_moves <= depth[v0]  # within the proven worst case
            else:
                assert not enc.target[v], "the environment's strategy let the planner through"


def test_worst_case_steps_is_the_minimax_number_of_agent_moves():
    """Issue 10's 6 x 2 world: walk the bottom row and stand on the only region cell at the change: 5 moves."""
    world = build_world(bounds=[[0, 2.4], [0, 0.8]], h=0.2, start=[2.2, 0.2], goal=[0.2, 0.2],
                        obstacles=[[[0.4, 0.6], [0.6, 0.8]]], name="six-by-two")
    spec = build_case_spec(world, "2b", period=2, count=1, max_total=1, region=[[1.4, 1.6], [0.2, 0.4]])
    verdict = solve_case(world, spec)
    assert verdict.winnable and verdict.worst_case_steps == 5
    planner = GamePlanner(verdict=verdict)
    for seed in range(20):
        trace = run_on_the_go(world, spec, planner, seed=seed)
        assert trace.outcome is Outcome.REACHED and trace.steps <= 5


def test_the_game_planner_of_a_structurally_lost_case_is_the_wavefront_throughout():
    """paper-2d case 2b: a timed cut proves it not winnable and the explicit game would not fit; the game
    planner then plans every period by the fallback (and says so), and an unknown verdict still refuses."""
    from abstraction import GameTooLargeError
    from cases import get_world, paper_case
    from otg_games.verdicts.game_planner import GamePlanner
    from otg_games.loop import run_on_the_go

    w = get_world("paper-2d")
    planner = GamePlanner.for_case(w, paper_case("2b", w))
    assert planner.verdict.winnable is False and planner.verdict.method == "timed-cut"
    trace = run_on_the_go(w, paper_case("2b", w), planner, seed=1)
    assert planner.strategy_periods == 0 and planner.fallbacks == trace.summary()["replans"] > 0
    w3 = get_world("paper-3d-b")
    with pytest.raises(GameTooLargeError):
        # unknown (joint-routes, which decides it, needs more than 0.2 GiB): no strategy to play
        GamePlanner.for_case(w3, paper_case("4", w3), max_gib=0.2)
