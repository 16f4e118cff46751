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
These with `-constraint_recycle 0`: the preconditioner's kept products
(the default, 32) make it depend on the run's history, and the solution then
follows round-off at the level of the solve's tolerance from the first steps
on (tips 1e-10 apart after 400 steps, 1e-6 - 1e-5 after 1500, on one rank as
well; docs/NUMERICS.md). With the default the test asserts that level: over
the whole period, 1 and 2 ranks are at most 10 times as far apart as two
1-rank runs of the twins above, and the period's hhat of 1 and 2 ranks at most
10 times as far apart as the twins' (the larger of the two flaps' differences: each is
one sample of the level) and within 1e-5 of each other.
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
base = list(rftest.RETINA_COARSE_CONSTRAINT)
base[base.index("-grid_refine") + 1] = "0.5"
common = base + ["-periods", "1", "-run_until_periodic", "false", "-pressure_fft",
               "-io_initial_fields", "0", "-io_final_fields", "0", "-io_field_dt", "0",
               "-io_timeseries_interval", "50"]
opts = common + ["-constraint_recycle", "0"]
TWIN = ["-flap_tip_gap", "0.333333333333334"]
COLS = ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right")
series, hhat = {}, {}
RUNS = ((1, opts, 1), (2, opts, 2), (3, opts + ["-max_steps", "400"], 3), ("twin", opts + TWIN, 1),
        ("r1", common, 1), ("r2", common, 2), ("rtwin", common + TWIN, 1))
for n, o, ranks in RUNS:
    _, _, out = rftest.run(a, "ranks%s" % n, o, ranks=ranks)
    series[n] = rftest.read_csv(out + "/timeseries.csv")
    if n != 3:
        ph, pr = rftest.read_csv(out + "/periods.csv")
        hhat[n] = (pr[0][ph.index("hhat_left")], pr[0][ph.index("hhat_right")])
h1, r1 = series[1]
istep = h1.index("step")


def largest(rows, first=0, last=None, ref=None):
    """The largest difference from the 1-rank run (or ref) over COLS and the rows with first <= step <= last."""
    ref = r1 if ref is None else ref
    return max(abs(x[h1.index(c)] - y[h1.index(c)]) for x, y in zip(ref, rows) for c in COLS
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
# The default, the preconditioner's kept products on.
rr1 = series["r1"][1]
F.check(series["r2"][0] == h1 and len(series["r2"][1]) == len(rr1) == len(r1),
        "kept products: 1 and 2 ranks, same columns and %d rows" % len(rr1))
d2, dt = largest(series["r2"][1], ref=rr1), largest(series["rtwin"][1], ref=rr1)
F.check(d2 <= 10 * dt, "kept products, the whole period: max |1 rank - 2 ranks| = %.2e <= 10 x that of the twins "
        "(%.2e)" % (d2, dt))
# The twins' hhat difference is one sample of that level per flap, and one flap's can be
# small by chance (on 2026-12-23, 18d6a68: 4.1e-7 for flap 0, 4.4e-8 for flap 1, with
# 1 and 2 ranks 2.0e-6 and 5.0e-7 apart): the level is the larger of the two flaps'.
dtw = max(abs(hhat["r1"][side] - hhat["rtwin"][side]) for side in (0, 1))
for side in (0, 1):
    d = abs(hhat["r1"][side] - hhat["r2"][side])
    F.check(d <= 10 * dtw and d <= 1e-5, "kept products, hhat of flap %d: |1 rank - 2 ranks| = %.2e <= 10 x the "
            "twins' (the larger flap's, %.2e) and <= 1e-5 (hhat %.8f)" % (side, d, dtw, hhat["r1"][side]))
F.exit()
