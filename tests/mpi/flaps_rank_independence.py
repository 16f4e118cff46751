"""1, 2 and 3 ranks give the same flap trajectories (VALIDATION.md section 5).

The coarse retina set-up of the regression test, 200 steps, Poisson rtol 1e-12:
the tip positions and mean heights of both flaps at every step agree between 1
and 2 ranks to 1e-9, and over the first 60 steps between 1 and 3 ranks (3
ranks oversubscribe the 2 cores of the test machines) (the Lagrangian data are replicated; only the order of the
Allreduce sums and of the AMG's work differs).
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
opts = rftest.RETINA_COARSE + ["-max_steps", "200", "-pressure_ksp_rtol", "1e-12", "-io_initial_fields", "0",
                               "-io_final_fields", "0"]
series = {}
for n in (1, 2, 3):
    _, _, out = rftest.run(a, "ranks%d" % n, opts + (["-max_steps", "60"] if n == 3 else []), ranks=n)
    series[n] = rftest.read_csv(out + "/timeseries.csv")
h1, r1 = series[1]
for n in (2, 3):
    hn, rn = series[n]
    rows = 201 if n < 3 else 61
    F.check(h1 == hn and len(r1) == 201 and len(rn) == rows, "1 and %d ranks: same columns, %d rows" % (n, rows))
    for col in ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right"):
        i = h1.index(col)
        d = max(abs(x[i] - y[i]) for x, y in zip(r1, rn))
        F.check(d <= 1e-9, "%s: max |1 rank - %d ranks| over %d steps = %.2e <= 1e-9" % (col, n, rows - 1, d))
F.exit()
