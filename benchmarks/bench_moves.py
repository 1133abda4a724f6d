"""Luffing moves: the flat plan against the operator's trapezoid and the ZV, ZVD and EI shapers.

1. One move (30 -> 60 deg and the issue's 20 -> 45 deg, 3 s) with every profile, the same feedback
   (``adrc_tuned`` and ``lqg_tuned``), on the paper's arm and on a non-paper arm (a 3.6 m beam), each
   with the nominal tip, with 0.5 kg at the tip that the plan does not know, and with the same 0.5 kg
   estimated before the move from the holding command (``load_estimate="holding"``): the residual
   after the move (peak, RMS), the time until the tip stays within 0.5 deg, the peak command, and
   per row each profile's residual over the flat plan's; on the linear test arm.
2. The issue's move on the Exudyn arm (``adrc_tuned``, every profile along the exact statics, the
   flat plan also on the start's linear model), nominal and with 0.5 kg unknown.
3. The packaged electric cylinder (``data/examples/cylinder.toml``) as the actuator, its duty the
   command: the shortest feasible 25 deg move with the cruise transition and with the polynomial,
   beside the bound of the speed limit alone (ratios); every profile at the cruise's shortest time
   and at 10 s, nominal, with 0.5 kg unknown, and with it estimated from the readings' sag (the
   limit check off: a plan that does not fit runs with the gentlest ramps and says which limit it hit).

Run: ``.venv/bin/python benchmarks/bench_moves.py`` (about five minutes on the shared machine).
"""

from importlib import resources

from flexarm.arm import default_arm, load_arm, parse_arm
from flexarm.experiments import MoveOptions, Workspace, run_move
from flexarm.experiments.moves import PROFILES, shortest_move_time, speed_bound_time


def other_arm():
    from flexarm.arm import default_arm_text

    return parse_arm(default_arm_text().replace("length = 4.2 ", "length = 3.6 "), "<3.6 m beam>")


def fmt(v, spec="{:7.3f}"):
    return "  never" if v is None else spec.format(v)


HEAD = "profile           residual peak  RMS [deg]  <0.5 deg from [s]  peak u   limits  residual / flat's"


def table(rows, ref):
    for label, m in rows.items():
        print(f"{label:17s} {m.residual_peak_deg:13.3f} {m.residual_rms_deg:10.3f} "
              f"{fmt(m.within_half_deg_s, '{:18.3f}'):>18s} {m.peak_command:8.3g}  "
              f"{'held' if m.limits_held else ','.join(m.limits_exceeded):6s}  {m.residual_peak_deg / ref:8.2f}")


def linear_tables(arms):
    for (a, b, T) in [(30.0, 60.0, 3.0), (20.0, 45.0, 3.0)]:
        for arm_name, ws in arms.items():
            for controller in ("adrc_tuned", "lqg_tuned"):
                for tip, est in ((0.0, "none"), (0.5, "none"), (0.5, "holding")):
                    print(f"\n{arm_name}: {a:g} -> {b:g} deg in {T:g} s, {controller}, unknown tip mass {tip:g} kg"
                          + (", estimated from the holding command" if est != "none" else ""))
                    print(HEAD)
                    opts = dict(controller=controller, tip_mass=tip, load_estimate=est, check_limits=est == "none")
                    rows = {p: run_move(ws, a, b, T, MoveOptions(p, **opts)).metrics for p in PROFILES}
                    table(rows, rows["flat"].residual_peak_deg)


def exudyn_tables(ws):
    for tip in (0.0, 0.5):
        print(f"\npaper, Exudyn plant: 20 -> 45 deg in 3 s, adrc_tuned, unknown tip mass {tip:g} kg")
        print(HEAD)
        rows = {p: run_move(ws, 20.0, 45.0, 3.0, MoveOptions(p, tip_mass=tip, plant="exudyn")).metrics
                for p in PROFILES}
        rows["flat (linear)"] = run_move(ws, 20.0, 45.0, 3.0, MoveOptions("flat", tip_mass=tip, plant="exudyn",
                                                                          schedule=False)).metrics
        table(rows, rows["flat"].residual_peak_deg)
    exudyn_estimate_table(ws)


def exudyn_estimate_table(ws):
    print("\npaper, Exudyn plant: 20 -> 45 deg in 3 s, adrc_tuned, 0.5 kg estimated from the holding command")
    print(HEAD)
    rows = {p: run_move(ws, 20.0, 45.0, 3.0, MoveOptions(p, tip_mass=0.5, plant="exudyn",
                                                         load_estimate="holding")).metrics
            for p in ("flat", "zvd", "ei")}
    table(rows, rows["flat"].residual_peak_deg)


def cylinder_tables():
    arm = load_arm(resources.files("flexarm").joinpath("data/examples/cylinder.toml"))
    bound = speed_bound_time(arm, 20.0, 45.0)
    times = {(kind, sch): shortest_move_time(arm, 20.0, 45.0, MoveOptions(transition=kind, schedule=sch))
             for kind in ("cruise", "polynomial") for sch in (False, True)}
    print(f"\ncylinder: 20 -> 45 deg, any move at the no-load speed {bound:.3f} s")
    for (kind, sch), T in times.items():
        print(f"  shortest flat move, {kind:10s} {'exact geometry and statics' if sch else 'start linear model':27s}"
              f" {T:7.3f} s  ({T / bound:.2f} x the bound)")
    print(f"  the cruise against the polynomial: {times[('polynomial', False)] / times[('cruise', False)]:.2f} x "
          f"shorter")
    for T in (times[("cruise", False)], 10.0):
        for tip, est in ((0.0, "none"), (0.5, "none"), (0.5, "sag")):
            print(f"\ncylinder (duty), 20 -> 45 deg in {T:.3f} s, adrc_tuned, unknown tip mass {tip:g} kg"
                  + (", estimated from the readings' sag" if est != "none" else ""))
            print(HEAD)
            rows = {p: run_move(arm, 20.0, 45.0, T, MoveOptions(p, tip_mass=tip, load_estimate=est,
                                                                check_limits=False, tail=6.0)).metrics
                    for p in PROFILES}
            table(rows, rows["flat"].residual_peak_deg)


def main():
    arms = {"paper": Workspace(default_arm()), "3.6 m beam": Workspace(other_arm())}
    linear_tables(arms)
    exudyn_tables(arms["paper"])
    for arm_name, ws in arms.items():
        tmin = shortest_move_time(ws, 20.0, 45.0)
        m = run_move(ws, 20.0, 45.0, tmin).metrics
        print(f"\n{arm_name}: shortest flat 20 -> 45 deg move within the command limit: {tmin:.3f} s "
              f"(residual {m.residual_peak_deg:.3f} deg, within 0.5 deg from {fmt(m.within_half_deg_s)} s, "
              f"peak u {m.peak_command:.2f} N m of {ws.arm.actuator.torque_limit:g})")
    cylinder_tables()


if __name__ == "__main__":
    main()
