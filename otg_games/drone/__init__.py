"""The paper's drone: its model, routes, controllers and synthesized flight.

* :mod:`~otg_games.drone.model`: the kinematics and bounds (:class:`~otg_games.drone.model.DroneParams`, RK4);
* :mod:`~otg_games.drone.route`: the fastest route over the drone's move set;
* :mod:`~otg_games.drone.controller`: the look-ahead tracker that flies it;
* :mod:`~otg_games.drone.lattice`, :mod:`~otg_games.drone.synthesized`: the
  manoeuvre abstraction and the controller synthesized on it;
* :mod:`~otg_games.drone.vehicle`: SCOTS's vehicle, rebuilt (abstraction-based synthesis).
"""
