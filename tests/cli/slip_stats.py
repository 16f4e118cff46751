"""jobs/slip_stats.py on a synthetic run (no run of the application).

A timeseries.csv of 3 periods (T = 1, dt = 0.01, rows at t = 0, 0.01, ..., 3) with a
slip of 0.005 everywhere except rows placed by construction:
  - the row at t = 1 (the end of period 1, to rounding) and one inside period 1: slip 0.5,
    which --after-periods 1 must leave out;
  - period 2: three rows of 0.02 next to a clamp (s = 0.05), two of 0.03 at a free end
    (s = 0.97), the row at t = 2 (the end of period 2) 0.015 in the middle (s = 0.5);
  - period 3: one row of 0.011 at s = 0.08.
Expected over periods 2-3 (200 rows): median 0.005, max 0.03, 7 rows above 1 % (3.50 %),
(4, 2, 1) next to a clamp / at a free end / elsewhere; per period 2: 100 rows, 6 above,
max 0.03; period 3: 100 rows, 1 above, max 0.011. Wall slip 0.007 in period 1, 0.004
in period 3: max 0.0040. Tip ratio 1.002 in period 2: excess 0.0020. --gains (the table
of jobs/gain_study.sh) on this run, a copy with a lower beta1 and a failed copy: the
figures as constructed (below), the runs sorted by beta1, the failed one named. Then: a directory
without summary.json and a run shorter than --after-periods give exit status 1 and a
message naming the cause.

Usage: /usr/bin/python3 tests/cli/slip_stats.py [--workdir DIR] [--app X] [--mpiexec Y]
(--app and --mpiexec, passed by the project's test driver, are ignored).
"""
import argparse
import csv
import json
import os
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "jobs", "slip_stats.py")
PYTHON = "/usr/bin/python3"

p = argparse.ArgumentParser()
p.add_argument("--workdir", default="/tmp/slip_stats_test")
p.add_argument("--app")
p.add_argument("--mpiexec")
a = p.parse_args()
run = os.path.join(a.workdir, "synthetic")
os.makedirs(run, exist_ok=True)

T, DT, N = 1.0, 0.01, 300
rows = []
for n in range(N + 1):
    t = n * DT * (1 + 1e-15 * (n % 3 - 1))  # rounding either side of k T
    r = {"t": t, "step": n, "dt": DT, "flap_slip": 0.005, "flap_slip_s": 0.3, "wall_slip": 0.001,
         "tip_distance_ratio": 0.99, "flap_slip_tip": 0.004,
         "flap_slip_rms": 0.002 if t > 2.005 else 0.001}
    rows.append(r)
rows[100].update(flap_slip=0.5)  # t = 1: period 1
rows[40].update(flap_slip=0.5, wall_slip=0.007)
for n in (120, 121, 122):
    rows[n].update(flap_slip=0.02, flap_slip_s=0.05)
for n in (150, 151):
    rows[n].update(flap_slip=0.03, flap_slip_s=0.97)
rows[200].update(flap_slip=0.015, flap_slip_s=0.5)  # t = 2: period 2
rows[250].update(flap_slip=0.011, flap_slip_s=0.08, wall_slip=0.004)
rows[160].update(tip_distance_ratio=1.002)
with open(os.path.join(run, "timeseries.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: repr(v) for k, v in r.items()})

def write_summary(d, beta1, status="completed"):
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"status": status, "parameters": {"derived": {"period_T": T}, "flaps": {"beta1": beta1, "beta2": -3e4}}},
              f)
    with open(os.path.join(d, "periods.csv"), "w") as f:
        f.write("period,hhat_left,hhat_right,tip_excess_max\n1,0.3,0.3,0.01\n2,0.22,0.19,0.005\n3,0.21,0.2,0.0042\n")


write_summary(run, -1e7)

failures = []


def check(ok, what):
    print("%s  %s" % ("ok  " if ok else "FAIL", what))
    if not ok:
        failures.append(what)


def table(args):
    p = subprocess.run([PYTHON, SCRIPT] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = [l for l in p.stdout.splitlines() if l.startswith("| synthetic")]
    return p.returncode, [[c.strip() for c in l.strip("|").split("|")] for l in lines], p.stderr


status, t, err = table(["--per-period", run])
print("\n".join(" | ".join(r) for r in t))
check(status == 0 and len(t) == 3, "exit status 0 and three lines (periods 2-3, 2, 3): status %d, %d lines %s"
      % (status, len(t), err.strip()))
if len(t) == 3:
    expect = [
        ["synthetic", "2-3", "200", "0.0050", None, None, "0.0300", "3.50 %", "(4, 2, 1)", "0.0040", "0.0020"],
        ["synthetic", "2", "100", "0.0050", None, None, "0.0300", "6.00 %", "(3, 2, 1)", "0.0010", "0.0020"],
        ["synthetic", "3", "100", "0.0050", None, None, "0.0110", "1.00 %", "(1, 0, 0)", "0.0040", "-0.0100"],
    ]
    for got, want in zip(t, expect):
        bad = [(g, w) for g, w in zip(got, want) if w is not None and g != w]
        check(not bad, "period(s) %s: %s" % (want[1], "as constructed" if not bad else "got/expected %s" % bad))
    mean = (193 * 0.005 + 3 * 0.02 + 2 * 0.03 + 0.015 + 0.011) / 200
    check(abs(float(t[0][4]) - mean) < 5e-5, "mean over periods 2-3: %s (expected %.4f)" % (t[0][4], mean))

# --gains (the table of jobs/gain_study.sh): over periods 2-3, the slip's median 0.005,
# mean 0.00556, max 0.03; the free ends' median 0.004; the RMS 0.001 in period 2 and
# 0.002 in period 3 (median and mean 0.0015); the wall's max 0.004; the last period of
# periods.csv. A copy with beta1 = -1e6 is printed first (the runs sorted by |beta1|); a
# failed run is named on stderr, with exit status 1.
low = os.path.join(a.workdir, "low_gain")
failed_run = os.path.join(a.workdir, "failed_run")
for d in (low, failed_run):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(run, "timeseries.csv")) as src, open(os.path.join(d, "timeseries.csv"), "w") as dst:
        dst.write(src.read())
write_summary(low, -1e6)
write_summary(failed_run, -1e5, status="failed: the flaps diverged")
p = subprocess.run([PYTHON, SCRIPT, "--gains", "--after-periods", "1", run, failed_run, low], stdout=subprocess.PIPE,
                   stderr=subprocess.PIPE, text=True)
rows = [[c.strip() for c in l.strip("|").split("|")] for l in p.stdout.splitlines() if l.startswith("| -")]
print("\n".join(" | ".join(r) for r in rows))
want = ["0.005, 0.006, 0.03", "0.004", "0.0015, 0.0015", "0.004", "0.42 %", "0.2100, 0.2000"]
check(len(rows) == 2 and [r[0] for r in rows] == ["-1e+06", "-1e+07"] and all(r[2:] == want for r in rows),
      "--gains: two lines, sorted by beta1, with %s: got %s" % (want, rows))
check(p.returncode == 1 and "failed_run" in p.stderr and "not completed" in p.stderr,
      "--gains names the failed run: status %d, %s" % (p.returncode, p.stderr.strip()))

# Bad input: no summary.json; a run shorter than --after-periods.
empty = os.path.join(a.workdir, "no_summary")
os.makedirs(empty, exist_ok=True)
with open(os.path.join(empty, "timeseries.csv"), "w") as f:
    f.write("t,step,dt,flap_slip\n0,0,0.01,0\n")
if os.path.exists(os.path.join(empty, "summary.json")):
    os.remove(os.path.join(empty, "summary.json"))
status, _, err = table([empty])
check(status == 1 and "summary.json" in err, "a run without summary.json: status %d, %s" % (status, err.strip()))
status, _, err = table(["--after-periods", "5", run])
check(status == 1 and "no rows after period 5" in err, "--after-periods beyond the run: status %d, %s"
      % (status, err.strip()))

print("%d failure(s)" % len(failures) if failures else "all checks passed")
sys.exit(1 if failures else 0)
