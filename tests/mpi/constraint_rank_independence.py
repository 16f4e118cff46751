"""1, 2 and 3 ranks give the same flaps with the constraint coupling.

The coarse retina set-up of regression.retina_constraint (the wall as the
boundary) on the grid 0.5 times the paper's (16 points per flap), one period
(5264 steps of dt = 5e-4), the exact FFT pressure solver: the tip positions and mean heights of both flaps at every
written row and the period's hhat of each flap agree between 1, 2 and 3 ranks
to 1e-10 (the Lagrangian data are replicated; the ranks differ only in the
order of the parallel sums).
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
base = list(rftest.RETINA_COARSE_CONSTRAINT)
base[base.index("-grid_refine") + 1] = "0.5"
opts = base + ["-periods", "1", "-run_until_periodic", "false", "-pressure_fft",
                                          "-io_initial_fields", "0", "-io_final_fields", "0", "-io_field_dt", "0",
                                          "-io_timeseries_interval", "50"]
series, hhat = {}, {}
for n in (1, 2, 3):
    _, _, out = rftest.run(a, "ranks%d" % n, opts, ranks=n)
    series[n] = rftest.read_csv(out + "/timeseries.csv")
    ph, pr = rftest.read_csv(out + "/periods.csv")
    hhat[n] = (pr[0][ph.index("hhat_left")], pr[0][ph.index("hhat_right")])
h1, r1 = series[1]
for n in (2, 3):
    hn, rn = series[n]
    F.check(h1 == hn and len(r1) == len(rn) and len(r1) > 100, "1 and %d ranks: same columns and %d rows" % (n, len(r1)))
    for col in ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right"):
        i = h1.index(col)
        d = max(abs(x[i] - y[i]) for x, y in zip(r1, rn))
        F.check(d <= 1e-10, "%s: max |1 rank - %d ranks| over the period = %.2e <= 1e-10" % (col, n, d))
    for side in (0, 1):
        d = abs(hhat[1][side] - hhat[n][side])
        F.check(d <= 1e-10, "hhat of flap %d: |1 rank - %d ranks| = %.2e <= 1e-10 (hhat %.8f)" % (side, n, d, hhat[1][side]))
F.exit()
