"""Regression: a short retina run on a coarse grid against stored numbers.

H = 1/12, alpha = 8 deg, grid refined by 0.75 (270 x 57 cells), 120 points per
flap, 200 steps of dt = 5e-4 (t = 0.1), Poisson rtol 1e-10, 2 ranks. The stored
values (regression/retina_coarse.json) come from the same command; they are
compared with a tolerance of 1e-7 absolute on positions and heights, 1e-6
relative on the kinetic energy (the pressure solve's tolerance and the order of
parallel sums allow differences well below that). Regenerate with --update
after a deliberate change of the numerics, and say why in the commit.

The run also writes snapshots every 50 steps and checks that a snapshot's
flaps hold the fluid's velocity of their own time: the largest
|fluid_velocity - velocity| over a snapshot's points equals the flap_slip that
timeseries.csv reports for the next step (measured at its start, from the same
u and X) to 1e-12.
"""
import os

import h5py
import numpy as np

import rftest


def extra(p):
    p.add_argument("--update", action="store_true")


a = rftest.parse_args(extra)
F = rftest.Failures()
ref_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "retina_coarse.json")
opts = rftest.RETINA_COARSE + ["-max_steps", "200", "-pressure_ksp_rtol", "1e-10", "-io_initial_fields", "0",
                               "-io_final_fields", "0", "-io_field_interval", "50"]
_, _, out = rftest.run(a, "retina", opts, ranks=2)
s = rftest.summary(out)
header, rows = rftest.read_csv(out + "/timeseries.csv")
last = dict(zip(header, rows[-1]))
got = {k: last[k] for k in ("t", "tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right",
                            "kinetic_energy")}
rftest.compare_stored(F, got, ref_path, a.update)
slip_of_step = {int(r[header.index("step")]): r[header.index("flap_slip")] for r in rows}
k = compared = 0
while os.path.exists(os.path.join(out, "fields_%06d.h5" % k)):
    with h5py.File(os.path.join(out, "fields_%06d.h5" % k), "r") as f:
        n = int(f.attrs["step"])
        d = max(np.hypot(*(f["bodies/flap_%s/fluid_velocity" % side][()] - f["bodies/flap_%s/velocity" % side][()]).T).max()
                for side in ("left", "right"))
    if n + 1 in slip_of_step:
        F.check(abs(d - slip_of_step[n + 1]) <= 1e-12, "snapshot %d (step %d): largest |fluid_velocity - velocity| "
                "%.10f = flap_slip of step %d %.10f" % (k, n, d, n + 1, slip_of_step[n + 1]))
        compared += 1
    k += 1
F.check(k >= 4 and compared >= 3, "%d snapshots written (4 expected: steps 50, 100, 150, 200), %d compared with "
        "the next step's row (3 expected)" % (k, compared))
F.check(s["flaps"]["tip_spring_max_excess"] < 0.01, "tip spring excess %.2e < 1 %%" % s["flaps"]["tip_spring_max_excess"])
F.exit()
