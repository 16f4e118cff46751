"""Stokes' second problem with the wall as an immersed boundary (VALIDATION.md section 3).

The flat wall oscillates with velocity cos(omega t) under fluid at rest
(alpha = 8 deg: Re = 128, T = 2.632, k = 12.36). After 4 periods, amplitude and
phase of u at y' = 0.5/k, 1/k, 2/k over the last period are compared with the
exact exp(-k y') cos(omega t - k y'). A regularised-delta wall acts as if it sat
about one cell higher, so the error is first order in dy; VALIDATION.md gives a
1-D model of the same scheme:

  kernel   dy     amplitude error   phase error (rad)
  peskin4  1/40   +24 .. +26 %      -0.29 .. -0.31
  peskin4  1/80   +12 %             -0.14
  roma3    1/40   +15 .. +16 %      -0.19 .. -0.20
  roma3    1/80   +8 %              -0.09

Checks: each error within 3 points (amplitude) / 0.03 rad (phase) of the model's
value (the table gives ranges at 1/40, the midpoint is used with the range's
half-width added); the errors fall at first order (ratio >= 1.6 per halving of
dy); the slip stays below 1e-2.
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
# (kernel, refine) -> (amplitude error, phase error, half-width of the model's range)
model = {("peskin4", 1): (0.25, -0.30, 0.01), ("peskin4", 2): (0.12, -0.14, 0.0),
         ("roma3", 1): (0.155, -0.195, 0.005), ("roma3", 2): (0.08, -0.09, 0.0)}
res = {}
for kernel in ("peskin4", "roma3"):
    for r in (1, 2):
        opts = ["-case", "stokes_layer", "-wall_treatment", "immersed", "-alpha_deg", "8", "-ib_kernel", kernel, "-grid_refine", str(r),
                "-dt", "2.5e-4", "-run_monitor_interval", "0", "-io_timeseries_interval", "20",
                "-io_initial_fields", "0", "-io_final_fields", "0"]
        _, _, out = rftest.run(a, "%s_r%d" % (kernel, r), opts, ranks=2 if r == 2 else 1)
        s = rftest.summary(out)
        st = s["stokes_layer"]
        F.check(st["analysed_period_complete"], "%s dy=1/%d: a full last period analysed" % (kernel, 40 * r))
        res[(kernel, r)] = st
        amp, ph = st["amplitude_rel_error"], st["phase_error"]
        print("%s dy = 1/%d: amplitude errors %s, phase errors %s, slip max %.2e"
              % (kernel, 40 * r, ", ".join("%+.4f" % x for x in amp), ", ".join("%+.4f" % x for x in ph),
                 s["wall"]["slip_max"]))
        ma, mp, hw = model[(kernel, r)]
        for h, ea, ep in zip((0.5, 1, 2), amp, ph):
            F.check(abs(ea - ma) <= 0.03 + hw, "%s dy=1/%d y'=%g/k: amplitude error %+.4f within 0.03 of the 1-D model's %+.3f"
                    % (kernel, 40 * r, h, ea, ma))
            F.check(abs(ep - mp) <= 0.03 + hw, "%s dy=1/%d y'=%g/k: phase error %+.4f within 0.03 of the 1-D model's %+.3f"
                    % (kernel, 40 * r, h, ep, mp))
        F.check(s["wall"]["slip_max"] < 1e-2, "%s dy=1/%d: slip %.2e < 1e-2" % (kernel, 40 * r, s["wall"]["slip_max"]))
    for m in range(3):
        ra = res[(kernel, 1)]["amplitude_rel_error"][m] / res[(kernel, 2)]["amplitude_rel_error"][m]
        rp = res[(kernel, 1)]["phase_error"][m] / res[(kernel, 2)]["phase_error"][m]
        F.check(ra >= 1.6 and rp >= 1.6, "%s sample %d: error ratios per halving of dy %.2f (amplitude), %.2f (phase) >= 1.6"
                % (kernel, m + 1, ra, rp))
F.exit()
