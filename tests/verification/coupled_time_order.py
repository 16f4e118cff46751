"""The coupled step's order in time (issue 29; docs/VERIFICATION.md, docs/NUMERICS.md).

The coarse retina set-up with the default formulation (the wall as the
boundary, the constraint coupling; refine 0.75, H = 1/12, 8 deg) and exact
Poisson solves (-pressure_fft: no solver tolerance blurs the differences),
constraint tolerance 1e-9. One period at dt0 = T / 1316 (about 2e-3) ends with a
checkpoint; from it, the same interval tau = 32 dt0 at dt0 / 4, / 8, / 16, / 32.
The flaps' tips at the end (four coordinates); the change between successive
time steps (largest over the coordinates) falls by 2^p per halving: observed
orders >= 1.7 (the flaps' four-level step, the velocity read at the
extrapolated X^{n+1}, the forces spread at X^{n+1/2}, the flaps' force
extrapolated to t^{n+1}). The first-order step this replaced measured 0.81,
0.87 here (docs/notebook/2026-12-22-second-order-step.md): a step that loses
any of these terms falls to order 1.
"""
import os
import shutil

import rftest

a = rftest.parse_args()
F = rftest.Failures()
BASE = rftest.RETINA_COARSE_CONSTRAINT + ["-pressure_fft", "-constraint_tol", "1e-9", "-io_field_interval", "0",
                                          "-io_initial_fields", "0", "-io_final_fields", "0"]
N0 = 1316  # steps per period of the warm-up

_, _, warm = rftest.run(a, "warm", BASE + ["-periods", "1", "-io_checkpoint_final", "true", "-dt", "0.002"])
s = rftest.summary(warm)
T = s["parameters"]["derived"]["period_T"]
checkpoints = [f for f in os.listdir(warm) if f.startswith("checkpoint_")]
F.check(len(checkpoints) == 1, "the warm-up period ends with one checkpoint (%s)" % checkpoints)

tips = []
for k in (2, 3, 4, 5):
    name = "dt%d" % 2 ** k
    out = os.path.join(a.workdir, name)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    for f in ["timeseries.csv", "periods.csv", "summary.json", "options_used.txt"] + checkpoints:
        if os.path.exists(os.path.join(warm, f)):
            shutil.copy(os.path.join(warm, f), out)
    rftest.run(a, name, BASE + ["-restart", "latest", "-periods", "0", "-dt", repr(T / (N0 * 2 ** k)),
                                "-t_final", repr(T * (1 + 32.0 / N0))], fresh=False)
    header, rows = rftest.read_csv(os.path.join(out, "timeseries.csv"))
    last = rows[-1]
    F.check(abs(last[header.index("t")] - T * (1 + 32.0 / N0)) < 1e-9 * T, "%s ends at t = T (1 + 32 / %d)" % (name, N0))
    tips.append([last[header.index(c)] for c in ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right")])
diff = [max(abs(p - q) for p, q in zip(tips[i], tips[i + 1])) for i in range(len(tips) - 1)]
p = rftest.orders(diff, 2)
print("tip changes between dt0 / 4 ... dt0 / 32: %s; observed orders %s"
      % (", ".join("%.3e" % d for d in diff), ", ".join("%.2f" % x for x in p)))
F.check(min(p) >= 1.7, "second-order step: observed orders %s >= 1.7" % ", ".join("%.2f" % x for x in p))
F.exit()
