"""The long tier (not run by the default test command): one whole period of
the production case, H = 1/12, alpha = 8 deg, on the paper's grid with its
case file (petsc-options/retina_H12_a8.opts: the default formulation, the FFT
solver), 2 ranks, from rest, and its restart. Checks:
  * status completed, one row in periods.csv, hhat in (0.15, 0.30) for both
    flaps (the first period from rest; the converged study's value is 0.197);
  * every step: the largest slip over every flap and buckle point at most
    1e-5 (timeseries column constraint_slip, every 10th step written), the
    force on the fluid equal and opposite to the flaps' to 1e-12, the tip
    distance at most 1 % above Delta;
  * stopped half way (at a multiple of the time series' interval) and
    restarted with -restart latest:
    timeseries.csv and periods.csv bitwise identical to the uninterrupted run.
About 1 minute on 2 cores (5062 steps of the case file's dt, 5.2e-4).
  ctest --test-dir build -L long
"""
import filecmp
import os

import rftest

a = rftest.parse_args()
F = rftest.Failures()
BASE = ["-options_file", "petsc-options/retina_H12_a8.opts", "-periods", "1", "-run_until_periodic", "false",
        "-io_field_dt", "0", "-io_initial_fields", "0", "-io_final_fields", "0", "-run_monitor_interval", "0"]
status, out, d = rftest.run(a, "period", BASE, ranks=2, expect_ok=False)
s = rftest.summary(d) if os.path.exists(os.path.join(d, "summary.json")) else {}
F.check(status == 0 and s.get("status") == "completed", "one period: status %d, summary %s" % (status, s.get("status")))
steps = s.get("final", {}).get("step", 0)
_, prow = rftest.read_csv(os.path.join(d, "periods.csv")) if os.path.exists(os.path.join(d, "periods.csv")) else ([], [])
F.check(len(prow) == 1, "one row in periods.csv (%d)" % len(prow))
hl, hr = (s.get("hhat_left"), s.get("hhat_right"))
F.check(hl is not None and hr is not None and 0.15 < hl < 0.30 and 0.15 < hr < 0.30,
        "hhat of the first period in (0.15, 0.30): %s, %s" % (hl, hr))
header, rows = rftest.read_csv(os.path.join(d, "timeseries.csv"))
col = {c: [r[header.index(c)] for r in rows[1:]] for c in ("constraint_slip", "momentum_error", "tip_distance_ratio")}
F.check(steps > 5000 and len(rows) >= steps // 10, "%d rows of timeseries.csv over %d steps (one every 10)" % (len(rows), steps))
F.check(max(col["constraint_slip"]) <= 1e-5, "largest slip %.3e <= 1e-5" % max(col["constraint_slip"]))
F.check(max(col["momentum_error"]) <= 1e-12, "momentum error %.2e <= 1e-12" % max(col["momentum_error"]))
emax = max(x - 1 for x in col["tip_distance_ratio"])
F.check(emax < 0.01, "tip distance at most %.2e above Delta (< 1 %%; the spring slack leaves it below)" % emax)
# The restart: a checkpoint half way, then -restart latest to the end.
# At a multiple of the time series' interval (10): a run that ends elsewhere
# writes its last step as a row of its own, which a continuation keeps.
half = steps // 2 // 10 * 10
status1, _, _ = rftest.run(a, "restart", BASE + ["-max_steps", str(half)], ranks=2, expect_ok=False)
status2, _, out2 = rftest.run(a, "restart", BASE + ["-restart", "latest"], ranks=2, expect_ok=False, fresh=False)
same = status2 == 0 and all(filecmp.cmp(os.path.join(d, f), os.path.join(out2, f), shallow=False)
                            for f in ("timeseries.csv", "periods.csv"))
F.check(status1 == 0 and same,
        "stopped at step %d and restarted: timeseries.csv and periods.csv bitwise identical (statuses %d, %d)"
        % (half, status1, status2))
F.exit()
