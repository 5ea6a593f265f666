"""How often the robot arrives: exact probabilities and sweeps of seeded runs.

* :mod:`~otg_games.probability.exact`: the probability of reaching the goal
  under the case's random model (an MDP or Markov chain, interval iteration);
* :mod:`~otg_games.probability.rounds`: the same under a schedule whose periods grow;
* :mod:`~otg_games.probability.wavefront_tables`: the wavefront's moves as tables;
* :mod:`~otg_games.probability.sweep`: many seeded runs on Dask, with exact intervals.
"""
