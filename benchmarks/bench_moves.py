"""Luffing moves: the flat plan against the operator's trapezoid and the ZV, ZVD and EI shapers.

One move (30 -> 60 deg in 3 s, and the issue's 20 -> 45 deg in 3 s) with every profile, the same
feedback (``adrc_tuned`` and ``lqg_tuned``), on the paper's arm and on a non-paper arm (a 3.6 m
beam), each with the nominal tip and with 0.5 kg at the tip that the plan does not know: the residual
vibration after the move (peak, RMS, tip about its final static value), the time until the tip
stays within 0.5 deg, the peak command; and per row the ratio of each profile's residual to the
flat plan's; all on the linear test arm.  Then the issue's move (20 -> 45 deg in 3 s, paper arm,
``adrc_tuned``) on the Exudyn arm, every profile planned along the exact statics and the flat plan
also on the start's linear model, nominal and with 0.5 kg; and the shortest feasible flat move of
25 deg.  Run: ``.venv/bin/python benchmarks/bench_moves.py`` (about three minutes).
"""

from flexarm.arm import default_arm, parse_arm
from flexarm.experiments import Workspace, run_move
from flexarm.experiments.moves import PROFILES, shortest_move_time


def other_arm():
    from flexarm.arm import default_arm_text

    return parse_arm(default_arm_text().replace("length = 4.2 ", "length = 3.6 "), "<3.6 m beam>")


def fmt(v, spec="{:7.3f}"):
    return "  never" if v is None else spec.format(v)


def main():
    arms = {"paper": Workspace(default_arm()), "3.6 m beam": Workspace(other_arm())}
    moves = [(30.0, 60.0, 3.0), (20.0, 45.0, 3.0)]
    for (a, b, T) in moves:
        for arm_name, ws in arms.items():
            for controller in ("adrc_tuned", "lqg_tuned"):
                for tip in (0.0, 0.5):
                    print(f"\n{arm_name}: {a:g} -> {b:g} deg in {T:g} s, {controller}, unknown tip mass {tip:g} kg")
                    print("profile    residual peak  RMS [deg]  <0.5 deg from [s]  peak u [N m]  limits  "
                          "residual / flat's")
                    rows = {p: run_move(ws, a, b, T, p, controller, tip_mass=tip).metrics for p in PROFILES}
                    ref = rows["flat"].residual_peak_deg
                    for p, m in rows.items():
                        print(f"{p:10s} {m.residual_peak_deg:13.3f} {m.residual_rms_deg:10.3f} "
                              f"{fmt(m.within_half_deg_s, '{:18.3f}'):>18s} {m.peak_command:13.2f}  "
                              f"{'held' if m.limits_held else 'HIT':6s}  {m.residual_peak_deg / ref:8.2f}")
    ws = arms["paper"]
    for tip in (0.0, 0.5):
        print(f"\npaper, Exudyn plant: 20 -> 45 deg in 3 s, adrc_tuned, unknown tip mass {tip:g} kg")
        print("profile           residual peak  RMS [deg]  <0.5 deg from [s]  peak u [N m]  limits  residual / flat's")
        rows = {(p, True): run_move(ws, 20.0, 45.0, 3.0, p, "adrc_tuned", tip_mass=tip, plant="exudyn").metrics
                for p in PROFILES}
        rows[("flat", False)] = run_move(ws, 20.0, 45.0, 3.0, "flat", "adrc_tuned", tip_mass=tip, plant="exudyn",
                                         schedule=False).metrics
        ref = rows[("flat", True)].residual_peak_deg
        for (p, sch), m in rows.items():
            label = p + ("" if sch else " (linear)")
            print(f"{label:17s} {m.residual_peak_deg:13.3f} {m.residual_rms_deg:10.3f} "
                  f"{fmt(m.within_half_deg_s, '{:18.3f}'):>18s} {m.peak_command:13.2f}  "
                  f"{'held' if m.limits_held else 'HIT':6s}  {m.residual_peak_deg / ref:8.2f}")
    for arm_name, ws in arms.items():
        tmin = shortest_move_time(ws, 20.0, 45.0)
        m = run_move(ws, 20.0, 45.0, tmin, "flat").metrics
        print(f"\n{arm_name}: shortest flat 20 -> 45 deg move within the command limit: {tmin:.3f} s "
              f"(residual {m.residual_peak_deg:.3f} deg, within 0.5 deg from {fmt(m.within_half_deg_s)} s, "
              f"peak u {m.peak_command:.2f} N m of {ws.arm.actuator.torque_limit:g})")


if __name__ == "__main__":
    main()
