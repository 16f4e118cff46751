"""Regression and checks of the default formulation: the wall as the no-slip
boundary in its frame and the constraint coupling (MODEL.md section 10).

H = 1/12, alpha = 8 deg, grid refined by 0.75 (270 x 57 cells), 24 points per
flap (30 x 0.75 + 1), 200 steps of dt = 5e-4 (t = 0.1, the first in sub-steps
from rest), Poisson rtol 1e-10, 2 ranks. Checks:
  * the largest slip over every flap and buckle point (timeseries column
    constraint_slip, the solve's residual |J u^{n+1} - V^{n+1}| at the step's
    points) at most 1e-5 in every step;
  * the force on the fluid equal and opposite to the force on the flaps
    (momentum_error) to 1e-12 relative in every step;
  * the tip distance within 1 % of Delta; the constraint solve's GMRES
    iterations and Poisson solves per step reported (and at least one);
  * the end state against stored numbers (regression/retina_constraint.json):
    1e-7 absolute on positions and heights, 1e-6 relative on the kinetic
    energy. Regenerate with --update after a deliberate change, and say why.
"""
import os

import rftest


def extra(p):
    p.add_argument("--update", action="store_true")


a = rftest.parse_args(extra)
F = rftest.Failures()
ref_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "retina_constraint.json")
opts = rftest.RETINA_COARSE_CONSTRAINT + ["-max_steps", "200", "-pressure_ksp_rtol", "1e-10",
                                          "-io_initial_fields", "0", "-io_final_fields", "0", "-io_field_dt", "0"]
_, _, out = rftest.run(a, "retina", opts, ranks=2)
s = rftest.summary(out)
header, rows = rftest.read_csv(out + "/timeseries.csv")
col = {c: [r[header.index(c)] for r in rows[1:]] for c in ("constraint_slip", "momentum_error", "constraint_gmres",
                                                             "constraint_poisson_solves", "tip_distance_ratio")}
F.check(len(rows) == 201, "201 rows (the initial state and 200 steps): %d" % len(rows))
smax = max(col["constraint_slip"])
F.check(smax <= 1e-5, "largest slip over every point and step %.3e <= 1e-5" % smax)
mmax = max(col["momentum_error"])
F.check(mmax <= 1e-12, "force on the fluid against the force on the flaps: largest relative difference %.2e <= 1e-12"
        % mmax)
emax = max(abs(x - 1) for x in col["tip_distance_ratio"])
F.check(emax < 0.01, "tip distance within %.2e of Delta (< 1 %%)" % emax)
c = s["flaps"]["constraint"]
print("GMRES per step %.2f (largest %d), Newton per step %.2f, Poisson solves per step %.2f, Newton steps halved %d"
      % (c["gmres_per_step"], c["gmres_max_step"], c["newton_per_step"], c["poisson_solves_per_step"],
         c["newton_backtracks"]))
F.check(c["poisson_solves_per_step"] >= 1 and min(col["constraint_poisson_solves"]) >= 1,
        "Poisson solves per step reported: %.2f" % c["poisson_solves_per_step"])
# timeseries.csv prints 12 significant digits: its largest slip may round up
# past the summary's by 5e-12 relative.
F.check(smax * (1 - 1e-11) <= c["slip_max"] <= 1e-5,
        "summary's slip_max %.3e (the start-up's sub-steps included) within [%.3e, 1e-5]" % (c["slip_max"], smax))
last = dict(zip(header, rows[-1]))
got = {k: last[k] for k in ("t", "tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right",
                            "kinetic_energy")}
rftest.compare_stored(F, got, ref_path, a.update)
F.exit()
