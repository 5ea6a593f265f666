"""Grid games solved without a product game: the structural methods' algorithms.

Each module decides one shape of game on the grid directly (cuts, fixpoints
over cells, bit rows over positions), for the case kinds' solving methods
(:mod:`cases.methods`) to call:

* :mod:`~abstraction.grid_games.interdiction`: placements against a robot that knows them (most vital nodes, rounds);
* :mod:`~abstraction.grid_games.cell_strategies`: fixpoints over cells (a fresh placement before every move);
* :mod:`~abstraction.grid_games.connectivity`: separating cuts and disjoint walks (Menger);
* :mod:`~abstraction.grid_games.outrun`: routes no mover can block, and walks among frozen movers;
* :mod:`~abstraction.grid_games.gap_routes`, :mod:`~abstraction.grid_games.joint_routes`: routes chosen at decision cells;
* :mod:`~abstraction.grid_games.mover_bits`: the movers' exact positions as bit rows over the cells;
* :mod:`~abstraction.grid_games.bitset_attractor`: the robot against one one-cell mover, as bitsets.
"""
