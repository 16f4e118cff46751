"""1, 2 and 3 ranks give the same flaps with the constraint coupling.

The coarse retina set-up of regression.retina_constraint (the wall as the
boundary) on the grid 0.5 times the paper's (16 points per flap), the exact
FFT pressure solver: one period (5264 steps of dt = 5e-4) on 1 and 2 ranks,
its first 400 steps on 3 ranks (which oversubscribe the 2 cores of the test
machines). The Lagrangian data are replicated; the ranks differ only in the
order of the parallel sums, so:
  * the tips and mean heights of both flaps at every written row of the first
    4000 steps (t < 2, with the tip spring's first events) agree to 1e-10 on
    1, 2 and 3 ranks;
  * over the whole period the flaps' motion amplifies round-off (in its last
    quarter, at the tips' spring events: a difference of 1e-12 grows to 1e-8 -
    1e-6, on one rank as well, and with the first-order step at dt = 1.25e-4:
    9.5e-7; docs/VERIFICATION.md): the largest difference between 1 and 2
    ranks is then at most 10 times that between two 1-rank runs whose tip
    springs' rest lengths differ at round-off (1/3 and 0.333333333333334,
    a change of 6.7e-16, 1.5 ulp of the tips' x), and the period's hhat
    agrees to 1e-8.
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
base = list(rftest.RETINA_COARSE_CONSTRAINT)
base[base.index("-grid_refine") + 1] = "0.5"
opts = base + ["-periods", "1", "-run_until_periodic", "false", "-pressure_fft",
               "-io_initial_fields", "0", "-io_final_fields", "0", "-io_field_dt", "0",
               "-io_timeseries_interval", "50"]
COLS = ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right")
series, hhat = {}, {}
for n, extra in ((1, []), (2, []), (3, ["-max_steps", "400"]), ("twin", ["-flap_tip_gap", "0.333333333333334"])):
    _, _, out = rftest.run(a, "ranks%s" % n, opts + extra, ranks=n if n != "twin" else 1)
    series[n] = rftest.read_csv(out + "/timeseries.csv")
    if n != 3:
        ph, pr = rftest.read_csv(out + "/periods.csv")
        hhat[n] = (pr[0][ph.index("hhat_left")], pr[0][ph.index("hhat_right")])
h1, r1 = series[1]
istep = h1.index("step")


def largest(rows, first=0, last=None):
    """The largest difference from the 1-rank run over COLS and the rows with first <= step <= last."""
    return max(abs(x[h1.index(c)] - y[h1.index(c)]) for x, y in zip(r1, rows) for c in COLS
               if x[istep] >= first and (last is None or x[istep] <= last))


for n in (2, 3):
    hn, rn = series[n]
    F.check(h1 == hn and len(rn) == (len(r1) if n < 3 else 9) and len(r1) > 100,
            "1 and %d ranks: same columns, %d rows compared" % (n, len(rn)))
    for col in COLS:
        i = h1.index(col)
        d = max(abs(x[i] - y[i]) for x, y in zip(r1, rn) if x[istep] <= 4000)
        F.check(d <= 1e-10, "%s: max |1 rank - %d ranks| over the steps <= 4000 = %.2e <= 1e-10" % (col, n, d))
d2, dt = largest(series[2][1]), largest(series["twin"][1], first=4000)
F.check(d2 <= 10 * dt, "the whole period: max |1 rank - 2 ranks| = %.2e <= 10 x that of the 1-rank twin whose tip "
        "gap differs at round-off (%.2e)" % (d2, dt))
for side in (0, 1):
    d = abs(hhat[1][side] - hhat[2][side])
    F.check(d <= 1e-8, "hhat of flap %d: |1 rank - 2 ranks| = %.2e <= 1e-8 (hhat %.8f)" % (side, d, hhat[1][side]))
F.exit()
