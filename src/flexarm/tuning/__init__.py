"""Tuning for settling time under the actuator's limits (issue 6).

- :mod:`.points`: the robustness set of operating points (elevation x tip mass);
- :mod:`.objective`: one candidate evaluated at every point (designed once on the nominal arm);
- :mod:`.search`: coarse grid on both cores, then Nelder-Mead on the worst case;
- :mod:`.gains`: the gains file (``data/tuned_gains.toml``) read and write.

Import the submodules directly; :mod:`.gains` imports nothing downstream so that
:mod:`flexarm.sim.scenarios` can read the file.
"""
