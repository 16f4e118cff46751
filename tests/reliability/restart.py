"""Checkpoint, restart, signals, and the protection of finished runs.

The coarse retina set-up (refine 0.75, H = 1/12, alpha = 8 deg), Poisson rtol
1e-10, snapshots every 50 steps. Against an uninterrupted 200-step run:
  1. stop at step 100 and restart on the same ranks: timeseries.csv, periods.csv
     and every snapshot bitwise identical (no duplicated or missing rows);
  2. restart on a different number of ranks: the same to 1e-8;
  3. the process dies while writing its second checkpoint (test hook): the
     first one is intact, `-restart latest` takes it, the result is identical;
  4. SIGTERM mid-run: exit status 3, a checkpoint, summary.json says
     "interrupted"; the restart continues to the identical result;
  5. a finished run's directory is not overwritten without -output_overwrite;
     a checkpoint of another grid is refused, naming -grid_refine;
  6. a restart after a completed period (dt = 2e-3, a period is 1316 steps):
     periods.csv and timeseries.csv bitwise identical to the uninterrupted run;
  7. a run that stopped itself at its periodic state (-run_until_periodic with a
     loose tolerance) extended by -restart with -run_until_periodic false and one
     more period: it runs that period (one more row in periods.csv);
  8. a changed -dt on restart: refused, naming -dt, from a checkpoint inside a
     period (and the run's files are left as they were); from the checkpoint
     that ends a period, accepted, and the next period is a whole period of
     the new steps (it ends at t = n T).
  10. a checkpoint of the paper's scheme restarted with the wall as the
     boundary (-wall_treatment boundary): refused with a message naming both
     formulations, the files untouched;
  11. the default formulation (the constraint coupling) stopped at step 100
     and restarted: timeseries.csv bitwise identical to its uninterrupted run;
  12. the same from a checkpoint without the flow's part of the pressure (an
     older version's): it continues, says so, and ends within 1e-7.
  9. a restart with other physics or discretisation (-flap_coupling false,
     -alpha_deg, -flap_youngs_modulus, -ib_kernel): refused, naming the option
     with both values, and the run's files (options_used.txt too) are left as
     they were.
"""
import filecmp
import json
import os
import re
import subprocess
import time

import h5py
import numpy as np

import rftest

a = rftest.parse_args()
F = rftest.Failures()
O = rftest.RETINA_COARSE + ["-io_field_interval", "50", "-pressure_ksp_rtol", "1e-10"]


def run(name, opts, ranks=2, fresh=True, base=None):
    """Like rftest.run but can continue in an existing directory (base: the options before opts, O by default)."""
    out = os.path.join(a.workdir, name)
    if fresh:
        subprocess.run(["rm", "-rf", out])
    cmd = [a.app] + (O if base is None else base) + opts + ["-output_dir", out, "-run_strict_options"]
    if ranks > 1:
        cmd = [a.mpiexec, "-n", str(ranks)] + cmd
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, text=True, timeout=900)
    return p.returncode, p.stdout, out


def period_rows(d):
    """Rows of d/periods.csv below its header (0 if there is none)."""
    path = os.path.join(d, "periods.csv")
    if not os.path.exists(path):
        return 0
    with open(path) as f:
        return len(f.readlines()) - 1


def json_periodic(d):
    with open(os.path.join(d, "summary.json")) as f:
        return bool(json.load(f).get("periodic"))


def same_snapshots(d1, d2, tol=0.0):
    worst = 0.0
    k = 0
    while os.path.exists(os.path.join(d1, "fields_%06d.h5" % k)):
        with h5py.File(os.path.join(d1, "fields_%06d.h5" % k)) as x, h5py.File(os.path.join(d2, "fields_%06d.h5" % k)) as y:
            for name in ("u", "v", "p", "bodies/flap_left/X", "bodies/flap_right/X"):
                worst = max(worst, float(np.abs(x[name][()] - y[name][()]).max()))
        k += 1
    return k, worst


status, _, ref = run("uninterrupted", ["-max_steps", "200"])
F.check(status == 0, "uninterrupted run")

# 1. same ranks
run("same_ranks", ["-max_steps", "100"])
status, out, d = run("same_ranks", ["-max_steps", "200", "-restart", "latest"], fresh=False)
F.check(status == 0 and "continuing from" in out, "restart on 2 ranks runs")
F.check(filecmp.cmp(ref + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "same ranks: timeseries.csv bitwise identical (%d lines)" % len(open(d + "/timeseries.csv").readlines()))
F.check(filecmp.cmp(ref + "/periods.csv", d + "/periods.csv", shallow=False), "same ranks: periods.csv identical")
n, worst = same_snapshots(ref, d)
F.check(n == 5 and worst == 0.0, "same ranks: %d snapshots, max difference %.1e (bitwise)" % (n, worst))
xmf = open(d + "/fields.xmf").read()
F.check(xmf.count('<Grid Name="fluid" GridType="Uniform">') == 5 and "fields_000004.h5" in xmf,
        "fields.xmf lists the 5 snapshots of the fluid")

# 2. different ranks
run("other_ranks", ["-max_steps", "100"])
status, _, d = run("other_ranks", ["-max_steps", "200", "-restart", "latest"], ranks=1, fresh=False)
h1, r1 = rftest.read_csv(ref + "/timeseries.csv")
h2, r2 = rftest.read_csv(d + "/timeseries.csv")
cols = [h1.index(c) for c in ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "hbar_left", "hbar_right")]
diff = max(abs(x[i] - y[i]) for x, y in zip(r1, r2) for i in cols)
F.check(status == 0 and len(r1) == len(r2) and diff <= 1e-8,
        "2 ranks, restarted on 1: %d rows, flap trajectories differ by %.2e <= 1e-8" % (len(r2), diff))

# 3. killed while writing a checkpoint
status, out, d = run("killed", ["-max_steps", "200", "-io_checkpoint_interval", "50", "-io_checkpoint_test_abort", "2"])
files = sorted(os.listdir(d))
F.check(status != 0 and "checkpoint_000000050.h5" in files and "checkpoint_000000100.h5.tmp" in files
        and "checkpoint_000000100.h5" not in files,
        "killed during the 2nd checkpoint (status %d): the 1st intact, the 2nd only temporary" % status)
status, out, d = run("killed", ["-max_steps", "200", "-restart", "latest"], fresh=False)
F.check(status == 0 and "checkpoint_000000050.h5 at step 50" in out, "restart latest takes the intact checkpoint")
F.check(filecmp.cmp(ref + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "after the kill: timeseries.csv identical to the uninterrupted run")

# 4. SIGTERM
out_dir = os.path.join(a.workdir, "sigterm")
subprocess.run(["rm", "-rf", out_dir])
cmd = [a.mpiexec, "-n", "2", a.app] + O + ["-max_steps", "100000", "-output_dir", out_dir, "-run_strict_options"]
# mpirun kills the ranks its kill delay after the first one ends: 10 s lets
# both finish the checkpoint (as jobs/mpirun_stop_safe.sh sets it).
p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                     env=dict(rftest.ENV, OMPI_MCA_odls_base_sigkill_timeout="10"))
t0 = time.time()
while time.time() - t0 < 300:
    time.sleep(0.5)
    ts = os.path.join(out_dir, "timeseries.csv")
    if os.path.exists(ts) and len(open(ts).readlines()) > 60:
        break
# The batch system signals every task (SLURM: --signal, scancel --signal): send
# SIGTERM to the application's processes (mpirun, signalled itself, forwards it
# but reports status 1).
subprocess.run(["pkill", "-TERM", "-f", "^" + a.app + ".*sigterm"])
text, _ = p.communicate(timeout=300)
s = rftest.summary(out_dir)
m = re.search(r"checkpoint written at step (\d+)", text)
F.check(p.returncode == 3 and m is not None, "SIGTERM: exit status %d == 3, %s" % (p.returncode, m.group(0) if m else text[-300:]))
F.check(s["status"].startswith("interrupted"), "SIGTERM: summary.json: %s" % s["status"])
stop = int(m.group(1)) if m else 0
status, out, d = run("sigterm", ["-max_steps", str(stop + 40), "-restart", "latest"], fresh=False)
status2, _, ref2 = run("sigterm_reference", ["-max_steps", str(stop + 40)])
F.check(status == 0 and status2 == 0 and filecmp.cmp(ref2 + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "SIGTERM at step %d, restart to %d: timeseries.csv identical to an uninterrupted run" % (stop, stop + 40))

# 5. protection, mismatched restart
status, out, _ = run("uninterrupted", ["-max_steps", "10"], fresh=False)
F.check(status == 1 and "holds a previous run" in out and "-output_overwrite" in out,
        "a finished run's directory is refused (status %d)" % status)
status, out, _ = run("uninterrupted", ["-max_steps", "10", "-output_overwrite"], fresh=False)
F.check(status == 0, "-output_overwrite starts afresh")
status, out, _ = run("same_ranks", ["-max_steps", "300", "-restart", "latest", "-grid_refine", "1"], fresh=False)
F.check(status == 1 and "was written for another run: -grid_refine 1 (the checkpoint's: 0.75)" in out,
        "a checkpoint of another grid is refused, naming -grid_refine: %s" % [l for l in out.splitlines() if "error" in l][:1])

# 6. across a completed period (the period statistics in the checkpoint, periods.csv reopened)
P = ["-dt", "2e-3", "-io_field_interval", "1000"]  # later options override O's
status, _, ref3 = run("period_reference", P + ["-max_steps", "1400"])
run("period_restart", P + ["-max_steps", "700"])
status2, out, d = run("period_restart", P + ["-max_steps", "1400", "-restart", "latest"], fresh=False)
rows = period_rows(ref3)
F.check(status == 0 and status2 == 0 and rows == 1
        and filecmp.cmp(ref3 + "/periods.csv", d + "/periods.csv", shallow=False)
        and filecmp.cmp(ref3 + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "restart at step 700 across the first period (%d row(s)): periods.csv and timeseries.csv identical (%s)"
        % (rows, [l for l in out.splitlines() if "error" in l][:1]))

# 7. extending a run that stopped at its periodic state
P = ["-dt", "2e-3", "-io_field_interval", "0", "-run_periodic_tol", "0.5"]
status, out, d = run("periodic_extend", P + ["-periods", "6", "-run_until_periodic"])
rows1 = period_rows(d)
F.check(status == 0 and json_periodic(d) and rows1 < 6, "a loose tolerance stops the run at its periodic state "
        "(%d periods, status %d)" % (rows1, status))
status, out, d = run("periodic_extend", P + ["-periods", str(rows1 + 1), "-run_until_periodic", "false",
                                             "-restart", "latest"], fresh=False)
rows2 = period_rows(d)
F.check(status == 0 and rows2 == rows1 + 1, "extended by one period without -run_until_periodic: %d -> %d rows "
        "of periods.csv (%s)" % (rows1, rows2, [l for l in out.splitlines() if "error" in l or "done" in l][:1]))

# 8. a changed -dt on restart
T = 2.631894506957162  # the period of the case (alpha = 8 deg) in the paper's scaling
d = os.path.join(a.workdir, "period_restart")  # its last checkpoint: step 1400, 84 steps into period 2
before = {f: open(os.path.join(d, f), "rb").read() for f in ("timeseries.csv", "periods.csv")}
status, out, _ = run("period_restart", ["-dt", "1e-3", "-io_field_interval", "1000", "-max_steps", "1600",
                                        "-restart", "latest"], fresh=False)
after = {f: open(os.path.join(d, f), "rb").read() for f in before}
F.check(status == 1 and re.search(r"-dt 0\.000999[0-9]* differs from the checkpoint's .* 84 steps into period 2", out)
        and before == after, "a changed -dt from a checkpoint inside a period is refused, the files untouched "
        "(status %d: %s)" % (status, [l for l in out.splitlines() if "error" in l.lower()][:1]))
# periodic_extend (case 7) ends with period rows2: its last checkpoint ends a period.
status, out, d = run("periodic_extend", ["-dt", "1e-3", "-io_field_interval", "0", "-run_periodic_tol", "0.5",
                                         "-periods", str(rows2 + 1), "-run_until_periodic", "false",
                                         "-restart", "latest"], fresh=False)
with open(os.path.join(d, "periods.csv")) as f:
    last = f.readlines()[-1].split(",")
F.check(status == 0 and period_rows(d) == rows2 + 1 and abs(float(last[1]) - (rows2 + 1) * T) < 1e-9
        and "2632 steps per period" in out,
        "a changed -dt from the checkpoint that ends period %d: period %d ends at t = %s (expected %.10f) "
        "with 2632 steps" % (rows2, rows2 + 1, last[1], (rows2 + 1) * T))

# 9. options that change the columns of timeseries.csv
d = os.path.join(a.workdir, "same_ranks")
before = {f: open(os.path.join(d, f), "rb").read()
          for f in ("timeseries.csv", "periods.csv", "fields.xmf", "options_used.txt")}
status, out, _ = run("same_ranks", ["-max_steps", "300", "-restart", "latest", "-flap_coupling", "false"],
                     fresh=False)
after = {f: open(os.path.join(d, f), "rb").read() for f in before}
F.check(status == 1 and "was written for another run: -flap_coupling 0 (the checkpoint's: 1)" in out
        and before == after, "a restart without the flaps' coupling is refused, naming -flap_coupling, the files "
        "(options_used.txt too) untouched (status %d: %s)"
        % (status, [l for l in out.splitlines() if "error" in l.lower()][:1]))
# The physics and the discretisation: each changed value named, the files untouched.
for opt, val, named in (("-alpha_deg", "12", "-alpha_deg 12 (the checkpoint's: 8)"),
                        ("-flap_youngs_modulus", "480", "-flap_youngs_modulus 480 (the checkpoint's: 240)"),
                        ("-ib_kernel", "roma3", "-ib_kernel (4: peskin4, 3: roma3) 3 (the checkpoint's: 4)")):
    status, out, _ = run("same_ranks", ["-max_steps", "300", "-restart", "latest", opt, val], fresh=False)
    after = {f: open(os.path.join(d, f), "rb").read() for f in before}
    F.check(status == 1 and named in out and before == after,
            "a restart with %s %s is refused, naming it, the files untouched (status %d: %s)"
            % (opt, val, status, [l for l in out.splitlines() if "error" in l.lower()][:1]))

# 10. a checkpoint of the other formulation
status, out, _ = run("same_ranks", ["-max_steps", "300", "-restart", "latest", "-wall_treatment", "boundary"],
                     fresh=False)
after = {f: open(os.path.join(d, f), "rb").read() for f in before}
F.check(status == 1 and re.search(r"written with -wall_treatment immersed; this run has -wall_treatment boundary", out)
        and before == after, "a checkpoint of the paper's scheme is refused with the wall as the boundary, the files "
        "untouched (status %d: %s)" % (status, [l for l in out.splitlines() if "error" in l.lower()][:1]))

# 11. the constraint coupling's state (its forces, the flaps) carries over a restart exactly
C = rftest.RETINA_COARSE_CONSTRAINT + ["-io_field_interval", "0", "-pressure_ksp_rtol", "1e-10"]
status, _, cref = run("constraint_uninterrupted", ["-max_steps", "200"], base=C)
run("constraint_restart", ["-max_steps", "100"], base=C)
status2, out, d = run("constraint_restart", ["-max_steps", "200", "-restart", "latest"], fresh=False, base=C)
F.check(status == 0 and status2 == 0 and filecmp.cmp(cref + "/timeseries.csv", d + "/timeseries.csv", shallow=False),
        "constraint coupling: restarted at step 100, timeseries.csv bitwise identical to the uninterrupted run")

# 12. a checkpoint of the constraint coupling without the flow's part of the
# pressure (written by a version before it was kept): the restart starts that
# part from the whole pressure, says so, and ends within the solver's
# tolerance of the uninterrupted run (1e-7 on the tips and the kinetic energy).
run("constraint_old", ["-max_steps", "100"], base=C)
d_old = os.path.join(a.workdir, "constraint_old")
ck = sorted(f for f in os.listdir(d_old) if f.startswith("checkpoint_") and f.endswith(".h5"))[-1]
with h5py.File(os.path.join(d_old, ck), "r+") as h:
    had = "p_flow" in h["fluid"]
    if had:
        del h["fluid/p_flow"]
status3, out3, d_old = run("constraint_old", ["-max_steps", "200", "-restart", "latest"], fresh=False, base=C)
hdr_r, rows_r = rftest.read_csv(cref + "/timeseries.csv")
hdr_o, rows_o = rftest.read_csv(d_old + "/timeseries.csv")
keys = ("tip_x_left", "tip_y_left", "tip_x_right", "tip_y_right", "kinetic_energy")
diff = max(abs(rows_r[-1][hdr_r.index(k)] - rows_o[-1][hdr_o.index(k)]) for k in keys) if status3 == 0 else float("inf")
F.check(had and status3 == 0 and "no flow part of the pressure" in out3 and len(rows_o) == len(rows_r) and diff < 1e-7,
        "constraint coupling: a checkpoint without p_flow (had it: %s) continues (status %d), says so, and ends %.1e "
        "from the uninterrupted run (< 1e-7)" % (had, status3, diff))
F.exit()
