"""A step whose coupling solve fails is taken again as two halves (-run_step_retries).

The coarse set-up of the default formulation (refine 0.75, H = 1/12, 8 deg,
dt = 5e-4), 60 steps on 2 ranks. The test hook -run_test_fail_step 30 makes
the first attempt of step 30 fail after its solve, as a solve that does not
converge would (Coupling::Failure); the step is then restarted from the state
kept at its start and taken as two steps of dt/2. Checks:
  * the run completes, says so, and summary.json counts one halved step;
    timeseries.csv has the same rows and times as the run without the hook;
  * the end state (flap tips, hbar) within 5e-7 of the run without the hook,
    and not bitwise equal (the halves were taken). Measured on 2026-12-21:
    1.2e-7, kinetic energy 1.0e-7 relative. A restart that left the fluid's
    state of the failed attempt moves the tips by 2.3e-6 (and the kinetic
    energy by 2e-3), one that left the flaps' by 1.4e-4: both fail;
  * with -run_step_retries 0 the same failure ends the run with status 2, the
    cause in one line, summary.json "failed".
"""
import rftest

a = rftest.parse_args()
F = rftest.Failures()
O = rftest.RETINA_COARSE_CONSTRAINT + ["-max_steps", "60", "-io_initial_fields", "0", "-io_final_fields", "0",
                                       "-io_field_dt", "0"]
KEYS = ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right")

_, _, ref = rftest.run(a, "plain", O, ranks=2)
status, out, d = rftest.run(a, "halved", O + ["-run_test_fail_step", "30"], ranks=2, expect_ok=False)
s = rftest.summary(d)
F.check(status == 0 and s["status"] == "completed", "the run with the failed step completes (status %d, %s)"
        % (status, s["status"]))
F.check("step 30: test hook" in out and "taken again as two steps of 0.0002499" in out,
        "the failure and the retry are reported on the console")
F.check(s["run"]["steps_halved"] == 1, "summary.json: steps_halved = %d (1)" % s["run"]["steps_halved"])
h1, r1 = rftest.read_csv(ref + "/timeseries.csv")
h2, r2 = rftest.read_csv(d + "/timeseries.csv")
F.check(len(r1) == len(r2) and all(x[0] == y[0] for x, y in zip(r1, r2)),
        "timeseries.csv: %d rows at the same times as without the failure" % len(r2))
x, y = dict(zip(h1, r1[-1])), dict(zip(h2, r2[-1]))
diff = max(abs(x[k] - y[k]) for k in KEYS)
ke = abs(y["kinetic_energy"] / x["kinetic_energy"] - 1)
F.check(0 < diff <= 5e-7, "end state: tips and hbar differ by %.2e, in (0, 5e-7]; kinetic energy by %.2e relative"
        % (diff, ke))
F.check(ke <= 1e-5, "kinetic energy within 1e-5 relative (%.2e)" % ke)

status, out, d = rftest.run(a, "no_retry", O + ["-run_test_fail_step", "30", "-run_step_retries", "0"], ranks=2,
                            expect_ok=False)
s = rftest.summary(d)
F.check(status == 2 and "error: step 30: test hook: -run_test_fail_step 30" in out and s["status"].startswith("failed"),
        "without retries: status %d (2), the cause named, summary '%s'" % (status, s["status"][:60]))
F.exit()
