"""Verdicts: can the robot always reach the goal, and the proof either way.

* :mod:`~otg_games.verdicts.verdict` decides a case with its kind's methods
  (:func:`~otg_games.verdicts.verdict.solve_case`) and exports the product game;
* :mod:`~otg_games.verdicts.counterexample` plays the environment's win in
  the simulator and draws it as a trace;
* :mod:`~otg_games.verdicts.game_planner` plays the robot's win in the loop;
* :mod:`~otg_games.verdicts.experiments` and :mod:`~otg_games.verdicts.variants`
  decide the paper's 36 experiments and the held-out variant worlds.
"""
