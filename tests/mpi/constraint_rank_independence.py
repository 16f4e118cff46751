"""1, 2 and 3 ranks give the same flaps with the constraint coupling.

The coarse retina set-up of regression.retina_constraint (the wall as the
boundary) on the grid 0.5 times the paper's (16 points per flap), the exact
FFT pressure solver: over one period (5264 steps of dt = 5e-4) on 1 and 2
ranks, and its first 400 steps on 3 ranks (which oversubscribe the 2 cores of
the test machines), the tip positions and mean heights of both flaps at every
written row agree to 1e-10, and so does the period's hhat of each flap on 1
and 2 ranks (the Lagrangian data are replicated; the ranks differ only in the
order of the parallel sums). A whole period on 3 ranks agreed to 2e-12 as
well (docs/VERIFICATION.md).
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
    # 3 ranks oversubscribe the 2 cores of the test machines: only the first 400 steps there.
    _, _, out = rftest.run(a, "ranks%d" % n, opts + (["-max_steps", "400"] if n == 3 else []), ranks=n)
    series[n] = rftest.read_csv(out + "/timeseries.csv")
    if n < 3:
        ph, pr = rftest.read_csv(out + "/periods.csv")
        hhat[n] = (pr[0][ph.index("hhat_left")], pr[0][ph.index("hhat_right")])
h1, r1 = series[1]
for n in (2, 3):
    hn, rn = series[n]
    F.check(h1 == hn and len(rn) == (len(r1) if n < 3 else 9) and len(r1) > 100,
            "1 and %d ranks: same columns, %d rows compared" % (n, len(rn)))
    for col in ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right"):
        i = h1.index(col)
        d = max(abs(x[i] - y[i]) for x, y in zip(r1, rn))
        F.check(d <= 1e-10, "%s: max |1 rank - %d ranks| over %d rows = %.2e <= 1e-10" % (col, n, len(rn), d))
    if n == 3:
        continue
    for side in (0, 1):
        d = abs(hhat[1][side] - hhat[n][side])
        F.check(d <= 1e-10, "hhat of flap %d: |1 rank - %d ranks| = %.2e <= 1e-10 (hhat %.8f)" % (side, n, d, hhat[1][side]))
F.exit()
