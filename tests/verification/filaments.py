"""The filament solver without fluid (VALIDATION.md section 4).

  * cantilever, gamma = 0.0516 (the 8-degree retina value), unit inertia, started
    in its first mode with a 1 % tip deflection: omega_1 = 1.8751^2 sqrt(gamma)
    = 0.7987 (period 7.867) within 1 %, at two time steps (dt = 0.01 and 0.002,
    i.e. 20 and 100 times the explicit bending limit ~1e-4 of this ds);
  * static cantilever under a uniform load q = 0.008 (gravity, with damping):
    tip deflection q / (8 gamma) = 0.01938 (1.9 % of L) within 2 %;
  * hanging chain, gamma = 1e-3, g = 10, started straight at 0.1 pi from the
    vertical: period 4 pi / (2.4048 sqrt(g)) = 1.652 within 2 %;
  * inextensibility: max |X_s . X_s - 1| below 1e-4 in every run;
  * Kelvin-Voigt bending damping (-flap_bending_damping eta = 0.005): the
    first mode's amplitude decays at eta omega_1^2 / (2 gamma) = 0.03091 per
    unit time (modal equation q'' + (eta / gamma) omega_1^2 q' + omega_1^2 q
    = 0). Measured from the tip's peaks over five periods at dt = 0.01, less
    the same fit without damping (the time scheme's own damping: about 1e-5
    with the four-level step, 0.0032 with the three-level one), within 2 %;
  * order in time: the cantilever's tip at t = 20 at dt = 0.04 ... 0.0025;
    the change per halving falls by 2^p, 1.8 <= p <= 2.5 (the four-level step;
    the three-level one, now the paper's scheme's only, measured 0.86-0.96).
"""
import math

import rftest

a = rftest.parse_args()
F = rftest.Failures()
runs = [
    ("cantilever_dt0.01", ["-case", "cantilever", "-dt", "0.01"], "cantilever", "period_rel_error", 0.01),
    ("cantilever_dt0.002", ["-case", "cantilever", "-dt", "0.002"], "cantilever", "period_rel_error", 0.01),
    ("static", ["-case", "cantilever", "-dt", "0.005", "-gravity", "0,-0.008", "-flap_damping", "2",
                "-cantilever_deflection", "0", "-t_final", "40"], "cantilever", "static_rel_error", 0.02),
    ("chain", ["-case", "hanging_chain", "-dt", "0.001", "-flap_gamma", "1e-3", "-gravity", "0,-10"],
     "hanging_chain", "period_rel_error", 0.02),
]
for name, opts, key, err, tol in runs:
    _, _, out = rftest.run(a, name, opts + ["-run_monitor_interval", "0", "-io_initial_fields", "0",
                                            "-io_final_fields", "0", "-io_timeseries_interval", "10"])
    s = rftest.summary(out)
    e = s[key][err]
    print("%s: %s" % (name, {k: v for k, v in s[key].items()}))
    F.check(e is not None and abs(e) <= tol, "%s: |%s| = %.3e <= %g" % (name, err, abs(e) if e is not None else -1, tol))
    le = s["flaps"]["length_error_max"]
    F.check(le < 1e-4, "%s: inextensibility error %.2e < 1e-4" % (name, le))


def decay_rate(out):
    """Least-squares slope of -log(peak) against time over the tip's upward peaks."""
    header, rows = rftest.read_csv(out + "/timeseries.csv")
    it, iy = header.index("t"), header.index("tip_y_left")
    t, y = [r[it] for r in rows], [r[iy] for r in rows]
    pk = [i for i in range(1, len(y) - 1) if y[i] > 0 and y[i] > y[i - 1] and y[i] >= y[i + 1]]
    tp, lp = [t[i] for i in pk], [math.log(y[i]) for i in pk]
    tm, lm = sum(tp) / len(tp), sum(lp) / len(lp)
    slope = sum((a - tm) * (b - lm) for a, b in zip(tp, lp)) / sum((a - tm) ** 2 for a in tp)
    return -slope, len(pk)


eta, gamma = 0.005, 0.0516
expected = eta * (3.5160 ** 2 * gamma) / (2 * gamma)
rates = {}
for e in (0.0, eta):
    _, _, out = rftest.run(a, "cantilever_damped_%g" % e,
                           ["-case", "cantilever", "-dt", "0.01", "-flap_bending_damping", str(e),
                            "-run_monitor_interval", "0", "-io_initial_fields", "0", "-io_final_fields", "0",
                            "-io_timeseries_interval", "1"])
    rates[e] = decay_rate(out)
(r0, n0), (r1, n1) = rates[0.0], rates[eta]
print("bending damping: decay rate %.5f (%d peaks), without it %.5f (%d peaks), expected %.5f"
      % (r1, n1, r0, n0, expected))
F.check(n1 >= 4 and abs((r1 - r0) / expected - 1) <= 0.02,
        "bending damping eta = %g: decay rate %.5f - %.5f = %.5f within 2 %% of eta omega_1^2 / (2 gamma) = %.5f"
        % (eta, r1, r0, r1 - r0, expected))

tips = []
for dt in ("0.04", "0.02", "0.01", "0.005", "0.0025"):
    _, _, out = rftest.run(a, "cantilever_order_dt%s" % dt,
                           ["-case", "cantilever", "-dt", dt, "-t_final", "20", "-run_monitor_interval", "0",
                            "-io_initial_fields", "0", "-io_final_fields", "0"])
    header, rows = rftest.read_csv(out + "/timeseries.csv")
    tips.append((rows[-1][header.index("tip_x_left")], rows[-1][header.index("tip_y_left")]))
diff = [max(abs(p - q) for p, q in zip(tips[i], tips[i + 1])) for i in range(len(tips) - 1)]
p = rftest.orders(diff, 2)
print("order in time: tip changes %s; orders %s" % (", ".join("%.3e" % d for d in diff), ", ".join("%.2f" % x for x in p)))
F.check(all(1.8 <= x <= 2.5 for x in p), "observed orders in time %s within 1.8-2.5" % ", ".join("%.2f" % x for x in p))
F.exit()
