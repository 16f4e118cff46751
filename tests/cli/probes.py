"""-probes writes the velocity at fixed points to probes.csv every step.

Taylor-Green (128 x 64): the probe values of the initial row and of the last row
must match the exact solution at the probe points to the accuracy of bilinear
interpolation (|error| < 1e-3, dx^2 |u''| / 8 ~ 3e-4); points near the walls and
across the periodic seam included. Bad probe lists are input errors.
"""
import math

import rftest

a = rftest.parse_args()
F = rftest.Failures()
pts = [(1.0, 1.0), (0.01, 0.02), (6.27, 3.13), (3.3, 1.5707963)]
arg = ",".join("%g,%g" % p for p in pts)
_, _, out = rftest.run(a, "tg", ["-case", "taylor_green", "-grid_refine", "4", "-dt", "0.01", "-t_final", "0.5",
                                 "-probes", arg, "-run_monitor_interval", "0", "-io_initial_fields", "0",
                                 "-io_final_fields", "0"])
header, rows = rftest.read_csv(out + "/probes.csv")
F.check(header == ["t"] + sum([["u_%d" % k, "v_%d" % k] for k in range(1, 5)], []), "probes.csv header %s" % header)
F.check(len(rows) == 51, "one row per step and the initial one (%d rows)" % len(rows))
for row in (rows[0], rows[-1]):
    t = row[0]
    Fd = math.exp(-2 * t / 100)
    for k, (x, y) in enumerate(pts):
        ue, ve = math.sin(x) * math.cos(y) * Fd, -math.cos(x) * math.sin(y) * Fd
        eu, ev = abs(row[1 + 2 * k] - ue), abs(row[2 + 2 * k] - ve)
        F.check(eu < 1e-3 and ev < 1e-3, "t=%g probe %d (%g, %g): |u - exact| %.2e, |v - exact| %.2e < 1e-3"
                % (t, k + 1, x, y, eu, ev))
for name, val, pattern in [("odd", "1,2,3", "needs pairs"), ("outside", "1,5", "outside the domain")]:
    status, text, outdir = rftest.run(a, name, ["-case", "taylor_green", "-dt", "0.01", "-probes", val], expect_ok=False)
    F.check(status == 1 and pattern in text, "-probes %s: input error mentioning '%s'" % (val, pattern))
F.exit()
