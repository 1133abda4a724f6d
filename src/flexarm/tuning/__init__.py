"""Tuning for settling time under the actuator's limits.

- :mod:`.points`: the robustness set of operating points (elevation x tip mass);
- :mod:`.objective`: one candidate spec evaluated at every point (designed once on the nominal arm;
  one :class:`~flexarm.experiments.Workspace` per point);
- :mod:`.grids`: the candidates, each search's default grid scaled by the design model;
- :mod:`.search`: coarse grid on both cores, then Nelder-Mead on the worst case;
- :mod:`.plant_check`: the winner on the linear and the Exudyn plant (``--check-plant exudyn``).

The candidates are the controller registry's specs (:mod:`flexarm.controllers.specs`), and the
winner is written to a gains file (:mod:`flexarm.controllers.gains_file`).  Import the submodules
directly.
"""
