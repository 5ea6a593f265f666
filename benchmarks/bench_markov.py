"""Value iteration against Storm's sparse engine on issue 11's grid MDP; print a table.

    python benchmarks/bench_markov.py [--size 700] [--horizon 1000] [--repeat 3]

The model (issue 11, measured there with stormpy 2.0): a robot on a
size x size grid, start at the south-west corner, goal at the north-east
corner (absorbing).  Actions east, west, north, south wherever the move
stays inside; each succeeds with probability 0.9, otherwise the robot
stays, except that a failed south move sends it back to the start.  At
700 x 700: 490,000 states and 3,914,396 transitions (a south move into the
start merges its two outcomes; the goal keeps one self-loop), which Storm
builds in 1.6-1.7 s and solves for the maximal probability of reaching the
goal within 1,000 steps in 13.1 s.  Here the MDP is built with
:class:`solvers.MDP` (vectorised, no loop over states) and solved with
:func:`solvers.reach_probability` (``horizon``: exact bounded reachability),
then the unbounded maximum by interval iteration.  Medians of --repeat runs.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.sparse as sp

from _timing import median_time
from solvers import MDP, reach_probability

#: Storm's figures for the 700 x 700 model (issue 11): build s, bounded (1,000 steps) s.
STORM = {"build": (1.6, 1.7), "bounded": (13.1, 13.1)}


def grid_mdp(size: int) -> tuple[MDP, int, int]:
    """The grid MDP of the module docstring; returns (mdp, start, goal)."""
    n = size * size
    row, col = np.divmod(np.arange(n, dtype=np.int64), size)  # row 0 is the south edge
    start, goal = 0, n - 1
    moves = [("east", 0, 1), ("west", 0, -1), ("north", 1, 0), ("south", -1, 0)]
    choice_state, succ, fail = [], [], []
    for name, dr, dc in moves:
        ok = (row + dr >= 0) & (row + dr < size) & (col + dc >= 0) & (col + dc < size) & (np.arange(n) != goal)
        states = np.flatnonzero(ok)
        choice_state.append(states)
        succ.append(states + dr * size + dc)
        fail.append(np.full(states.shape[0], start) if name == "south" else states)
    choice_state.append(np.array([goal]))  # the goal is absorbing: one self-loop
    succ.append(np.array([goal]))
    fail.append(np.array([goal]))
    cs, s_to, f_to = (np.concatenate(a) for a in (choice_state, succ, fail))
    order = np.argsort(cs, kind="stable")
    cs, s_to, f_to = cs[order], s_to[order], f_to[order]
    rows = np.arange(cs.shape[0])
    is_goal = cs == goal
    data = np.concatenate([np.where(is_goal, 1.0, 0.9), np.where(is_goal, 0.0, 0.1)])
    matrix = sp.csr_matrix((data, (np.concatenate([rows, rows]), np.concatenate([s_to, f_to]))),
                           shape=(cs.shape[0], n))  # coinciding outcomes are summed into one entry
    matrix.eliminate_zeros()
    return MDP(n_states=n, choice_state=cs, probabilities=matrix), start, goal


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=700)
    parser.add_argument("--horizon", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    t_build, (mdp, start, goal) = median_time(lambda: grid_mdp(args.size), args.repeat)
    t_bounded, bounded = median_time(lambda: reach_probability(mdp, [goal], horizon=args.horizon), args.repeat)
    t_unbounded, unbounded = median_time(lambda: reach_probability(mdp, [goal], eps=1e-6), 1)
    nnz = mdp.probabilities.nnz
    print(f"grid MDP {args.size} x {args.size}: {mdp.n_states:,} states, {mdp.choice_state.shape[0]:,} choices, "
          f"{nnz:,} transitions")
    print()
    print("| step | this toolkit s | Storm s (700 x 700) | ratio | transitions x steps / s | result at the start |")
    print("|---|---|---|---|---|---|")
    lo, hi = STORM["build"]
    print(f"| build | {t_build:.2f} | {lo}-{hi} | {t_build / hi:.1f}-{t_build / lo:.1f}x | - | - |")
    lo, hi = STORM["bounded"]
    rate = nnz * args.horizon / t_bounded
    print(f"| max P(reach within {args.horizon}) | {t_bounded:.2f} | {lo} | {t_bounded / lo:.1f}x | {rate:.2e} | "
          f"{bounded.lower[start]:.6g} |")
    print(f"| max P(reach), interval iteration eps 1e-6 | {t_unbounded:.2f} | - | - | - | "
          f"[{unbounded.lower[start]:.6g}, {unbounded.upper[start]:.6g}] ({unbounded.iterations} iterations) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
