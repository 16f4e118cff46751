"""Taylor-Green vortex between free-slip walls (VALIDATION.md section 2).

Measures, from the application's own summary.json:
  * the observed spatial order of the max-norm velocity error at t = 1, Re = 100,
    on N x N/2 grids, N = 32, 64, 128 (uniform): must be >= 1.8;
  * the kinetic-energy decay rate on the finest grid: within 1 % of 4/Re;
  * the same order on a y-stretched grid (uniform to pi/2, ratio 1.05 above): >= 1.6;
  * the time order: at fixed grid, the change of the final velocity between dt
    and dt/2 must fall by the factor 4 of a second-order scheme (order >= 1.8).
The CFL target is fixed (0.2) in the spatial study, so dt ~ dx and the time error
(second order too) does not mask the spatial order.
"""
import h5py
import numpy as np

import rftest

a = rftest.parse_args()
F = rftest.Failures()
base = ["-case", "taylor_green", "-reynolds", "100", "-t_final", "1", "-run_cfl_target", "0.2",
        "-run_monitor_interval", "0", "-pressure_ksp_rtol", "1e-10", "-io_initial_fields", "0", "-io_field_dt", "0"]

for label, extra, need in [("uniform", [], 1.8),
                           ("stretched", ["-grid_y_uniform", "1.5707963267948966", "-grid_ny_uniform", "8",
                                          "-grid_stretch_ratio", "1.05"], 1.6)]:
    errs = []
    for r in (1, 2, 4):
        _, _, out = rftest.run(a, "%s_r%d" % (label, r), base + extra + ["-grid_refine", str(r)], ranks=2)
        s = rftest.summary(out)
        e = s["taylor_green"]["err_vel_max"]
        errs.append(e)
        print("%s N=%d (%d x %d): max velocity error %.4e, KE decay rate rel. error %.3e"
              % (label, 32 * r, s["grid"]["nx"], s["grid"]["ny"], e, s["taylor_green"]["ke_decay_rate_rel_error"]))
    p = rftest.orders(errs, 2)
    print("%s observed orders: %s" % (label, ", ".join("%.3f" % x for x in p)))
    F.check(min(p) >= need, "%s grids: spatial order %.3f >= %.1f" % (label, min(p), need))
    if label == "uniform":
        rel = abs(s["taylor_green"]["ke_decay_rate_rel_error"])
        F.check(rel <= 0.01, "finest uniform grid: KE decay rate within 1%% of 4/Re (off by %.3e)" % rel)

# Time order at fixed grid (N = 32), dt = 0.1 ... 0.0125, final fields compared pairwise.
fields = []
for dt in ("0.1", "0.05", "0.025", "0.0125"):
    _, _, out = rftest.run(a, "dt_" + dt, ["-case", "taylor_green", "-t_final", "1", "-dt", dt, "-grid_refine", "1",
                                            "-run_monitor_interval", "0", "-pressure_ksp_rtol", "1e-12",
                                            "-io_initial_fields", "0", "-io_field_dt", "0"])
    with h5py.File(out + "/fields_000000.h5", "r") as f:
        fields.append((f["u"][()], f["v"][()]))
diff = [max(np.abs(fields[k][0] - fields[k + 1][0]).max(), np.abs(fields[k][1] - fields[k + 1][1]).max())
        for k in range(3)]
p = rftest.orders(diff, 2)
print("time: |u(dt) - u(dt/2)|_max = %s; observed orders %s" % (", ".join("%.3e" % d for d in diff),
                                                                  ", ".join("%.3f" % x for x in p)))
F.check(min(p) >= 1.8, "time order %.3f >= 1.8 (Adams-Bashforth 2 with exact projection)" % min(p))
F.exit()
